"""dashcad sample / mutate / crossover / interpolate: design files at points of a design
space, each extending a base design, with its provenance."""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from dashcad import families
from dashcad.argtypes import Number
from dashcad.errors import DashcadError
from dashcad.params.resolve import params_dir, shown_path
from dashcad.paths import NAME_RULE, is_safe_name
from dashcad.search import designs as dz
from dashcad.search import operators as op
from dashcad.search.space import load_space

SPACE = click.option("--space", "space_ref", help="Design-space file or name (default: the params folder's only one).")
OUT = click.option("--out", "out_dir", default="out/designs", show_default=True, type=click.Path(file_okay=False),
                   help="Folder the design files are written to.")
SEED = click.option("--seed", default=0, show_default=True, type=int, help="Random seed (same seed, same designs).")


def space_of(obj, ref):
    return load_space(ref, params_dir(obj["params_dir"]))


def report(made: list[dz.Made], what: str) -> None:
    ok = [m for m in made if m.ok]
    for m in made:
        if m.ok:
            click.echo(f"  {shown_path(m.path)}")
        else:
            click.echo(f"  rejected {m.name} (kept in {shown_path(m.path)}):", err=True)
            for p in m.problems:
                click.echo("    " + p.replace("\n", "\n    "), err=True)
    click.echo(f"{what}: {len(ok)} design{'s' if len(ok) != 1 else ''} written"
               + (f", {len(made) - len(ok)} rejected by the validation (not counted)" if len(ok) < len(made) else ""))


def drawn(res: dz.Sampled, what: str, of: str) -> None:
    """What a command that draws until valid says: the files, the draws, why some failed."""
    for m in res.designs:
        click.echo(f"  {shown_path(m.path)}")
    click.echo(f"{what}: {of}, {res.draws} draw{'s' if res.draws != 1 else ''}, "
               f"{len(res.rejected)} rejected by the validation (not written)")
    for n, rule in dz.rejection_reasons(res.rejected):
        click.echo(f"  {n:6d} x {rule}")


@click.command("sample")
@SPACE
@click.option("-n", "count", default=10, show_default=True, type=click.IntRange(1, 1_000_000))
@SEED
@click.option("--method", type=click.Choice(op.METHODS), default="lhs", show_default=True,
              help="Latin hypercube or uniform sampling.")
@click.option("--base", help="Design the samples extend (default: the space's base).")
@click.option("--prefix", callback=lambda ctx, param, v: _file_name(v),
              help="Name prefix of the files (default <space>-lhs-n<n>-s<seed>, or <space>-uniform-s<seed>).")
@OUT
@click.pass_obj
def sample_cmd(obj, space_ref, count, seed, method, base, prefix, out_dir) -> None:
    """Sample N valid designs of a design space (rejected draws are reported, not counted)."""
    space = space_of(obj, space_ref)
    base_d = obj["load"](base or _need_base(space))
    res = dz.sample_designs(space, count, seed, method, base_d, Path(out_dir), obj["params_dir"], prefix)
    drawn(res, "sample", f"{len(res.designs)} designs from {space.name} around {base_d.name} ({method}, seed {seed})")


def _file_name(value: str | None) -> str | None:
    if value is not None and not is_safe_name(value):
        raise click.BadParameter(f"'{value}' is not one file name: {NAME_RULE}", param_hint="'--prefix'")
    return value


def _need_base(space) -> str:
    if not space.base:
        raise DashcadError(f"the design space {space.name} names no base design\n"
                           "  fix:  pass --base DESIGN, or add 'base: <design>' to the space file")
    return space.base


def _names(stem: str, n: int) -> list[str]:
    return [stem] if n == 1 else [f"{stem}-{i:02d}" for i in range(1, n + 1)]


@click.command("mutate")
@click.argument("design")
@SPACE
@SEED
@click.option("-n", "count", default=1, show_default=True, type=click.IntRange(1, 10_000))
@OUT
@click.pass_obj
def mutate_cmd(obj, design, space_ref, seed, count, out_dir) -> None:
    """Mutate DESIGN N times: uniform noise in [-theta_M, theta_M] on every space
    parameter, clipped; a mutant the validation rejects is drawn again (reported, not
    counted)."""
    space, d = space_of(obj, space_ref), obj["load"](design)
    x = space.point_of(d.resolved.data, shown_path(d.path))
    rng = np.random.default_rng(seed)
    res = dz.drawn_designs(space, _names(f"{d.name}-m{seed}", count), lambda: op.mutate(space, x, rng), d,
                           Path(out_dir), lambda i, k: dz.provenance("mutate", space, [d.name], seed, index=i, draw=k),
                           obj["params_dir"])
    drawn(res, "mutate", f"{count} mutant{'s' if count != 1 else ''} of {d.name}")


@click.command("crossover")
@click.argument("a")
@click.argument("b")
@SPACE
@SEED
@click.option("-n", "count", default=1, show_default=True, type=click.IntRange(1, 10_000))
@click.option("--mutate/--no-mutate", "with_mutation", default=False, show_default=True,
              help="Add Algorithm 2's mutation noise to each child.")
@OUT
@click.pass_obj
def crossover_cmd(obj, a, b, space_ref, seed, count, with_mutation, out_dir) -> None:
    """Element-wise random crossover of A and B (each space parameter from either; the
    other parameters are A's); a child the validation rejects is drawn again (reported,
    not counted)."""
    space = space_of(obj, space_ref)
    da, db = obj["load"](a), obj["load"](b)
    xa, xb = (space.point_of(d.resolved.data, shown_path(d.path)) for d in (da, db))
    rng = np.random.default_rng(seed)
    what = "crossover" + (" + mutate" if with_mutation else "")

    def child() -> np.ndarray:
        return op.offspring(space, xa, xb, rng) if with_mutation else op.crossover(space, xa, xb, rng)

    stem = f"{da.name}-x{'m' if with_mutation else ''}-{db.name}-s{seed}"
    res = dz.drawn_designs(space, _names(stem, count), child, da, Path(out_dir),
                           lambda i, k: dz.provenance(what, space, [da.name, db.name], seed, index=i, draw=k),
                           obj["params_dir"])
    drawn(res, "crossover", f"{count} child{'ren' if count != 1 else ''} of {da.name} and {db.name}")


@click.command("interpolate")
@click.argument("a")
@click.argument("b")
@SPACE
@click.option("--step", "step", type=Number(1e-6, 1e3),
              help="Step size xi in normalised units (every range = 1; default: the space's).")
@OUT
@click.pass_obj
def interpolate_cmd(obj, a, b, space_ref, step, out_dir) -> None:
    """The stepping stones from A toward B in steps of XI (A's other parameters; the last
    one has B's space parameters)."""
    space = space_of(obj, space_ref)
    da, db = obj["load"](a), obj["load"](b)
    xa, xb = (space.point_of(d.resolved.data, shown_path(d.path)) for d in (da, db))
    xi = step or space.search.step
    stones = op.path(space, xa, xb, xi)
    if np.array_equal(xa, xb):
        raise DashcadError(f"{da.name} and {db.name} are the same point of {space.name}\n"
                           "  fix:  interpolate between designs that differ in the space's parameters")
    made = []
    for k, x in enumerate(stones, start=1):
        prov = dz.provenance("interpolate", space, [da.name, db.name], None, step=xi, stone=f"{k} of {len(stones)}")
        made.append(dz.make(space, x, da, f"{da.name}-to-{db.name}-{k:02d}", Path(out_dir), prov, families.load_design,
                            obj["params_dir"]))
    click.echo(f"distance {op.distance(space, xa, xb):.3f} (normalised), step {xi:g}: {len(stones)} stones")
    report(made, "interpolate")
