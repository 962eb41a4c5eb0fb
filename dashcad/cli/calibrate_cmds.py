"""``dashcad calibrate``: synthetic data for any family that can be calibrated, and each
family's own calibration commands (the hand: fit, apply; the delta: delta)."""

from __future__ import annotations

import inspect

import click

from dashcad import families
from dashcad.argtypes import CommandGroup
from dashcad.calibration.writeback import create_exclusive
from dashcad.errors import DashcadError
from dashcad.params.resolve import shown_path


@click.group("calibrate", cls=CommandGroup)
def calibrate_group() -> None:
    """Fit, store and apply calibrations of the models dashcad generates.

    A fit is written back with --write as a new design file that extends the design."""


@calibrate_group.command("synth")
@click.argument("design")
@click.option("--rows", type=click.IntRange(1, 20_000), required=True,
              help="How many rows (hand: per finger; at most 20000, seconds of work).")
@click.option("--noise", type=float, required=True, help="Noise sd (hand: normalised motor angle; delta: mm).")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("-o", "--output", metavar="FILE", help="Write a new CSV file (default: stdout).")
@click.pass_obj
def synth_cmd(obj, design, rows, noise, seed, output) -> None:
    """Synthetic calibration data of DESIGN: a known model plus Gaussian noise."""
    from pathlib import Path
    target = Path(output) if output else None
    if target is not None and target.exists():
        raise DashcadError(f"{shown_path(target)} already exists\n  fix:  pick another name")
    d = obj["load"](design)
    cal = d.family.calibration
    if cal is None:
        offer = ", ".join(f.name for f in families.REGISTRY.values() if f.calibration)
        raise DashcadError(f"{d.name} is a {d.family.name} design: it has nothing to calibrate\n"
                           f"  fix:  use a design of a family that has ({offer})")
    data = cal.synth(d, rows, noise, seed)
    if target is None:
        click.echo(data.csv, nl=False)
    else:
        create_exclusive(target, data.csv.encode())
    click.echo(f"synthetic: {data.truth}" + (f"; wrote {target}" if target else ""), err=True)


def add_family_commands() -> None:
    """Each family's calibration commands; the group's help says what each family calibrates."""
    lines = []
    for fam in families.REGISTRY.values():
        if fam.calibration:
            names = ", ".join(c.name for c in fam.calibration.commands)
            lines.append(f"{fam.name}: {fam.calibration.about} ({names}; synth: {fam.calibration.synth_units}).")
    calibrate_group.help = inspect.cleandoc(calibrate_group.help or "") + "\n\n" + "\n\n".join(lines)
    for fam in families.REGISTRY.values():
        for command in fam.calibration.commands if fam.calibration else ():
            if command.name in calibrate_group.commands and calibrate_group.commands[command.name] is not command:
                raise RuntimeError(f"two families define 'dashcad calibrate {command.name}'")
            calibrate_group.add_command(command)


add_family_commands()
