"""Command-line values every command shares: finite numbers inside a stated range, and
commands whose positional numbers may be negative (``dashcad delta ik delta-pp -5 3 58``).
Used by the CLI and by the families' own commands; ``CommandGroup`` tells the error handler
which command failed."""

from __future__ import annotations

import math
import re

import click

NEGATIVE_NUMBER = re.compile(r"^-(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?$")


class Number(click.ParamType):
    """A finite number in [lo, hi] (``unit`` for messages); nan, inf and 1e308 are refused
    with the range to use."""

    name = "number"

    def __init__(self, lo: float, hi: float, unit: str = "", gt: bool = False):
        self.lo, self.hi, self.unit, self.gt = lo, hi, unit, gt

    def convert(self, value, param, ctx):
        if isinstance(value, int | float) and not isinstance(value, bool):
            x = float(value)
        else:
            try:
                x = float(str(value).strip())
            except ValueError:
                self.fail(f"{value!r} is not a number; {self.span()}", param, ctx)
        if not math.isfinite(x):
            self.fail(f"{value!r} is not a finite number; {self.span()}", param, ctx)
        if x < self.lo or x > self.hi or (self.gt and x <= self.lo):
            self.fail(f"{value} is out of range; {self.span()}", param, ctx)
        return x

    def span(self) -> str:
        unit = f" {self.unit}" if self.unit else ""
        low = f"above {self.lo:g}" if self.gt else f"at least {self.lo:g}"
        return f"give a number {low} and at most {self.hi:g}{unit}"


class NumbersCommand(click.Command):
    """A command whose positional arguments may be negative numbers: ``-5`` is an
    argument, not an unknown option ``-5``."""

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        if "--" in args or not any(NEGATIVE_NUMBER.match(a) for a in args):
            return super().parse_args(ctx, args)
        takes_value = {name for p in self.params if isinstance(p, click.Option) and not p.is_flag and not p.count
                       for name in (*p.opts, *p.secondary_opts)}
        options: list[str] = []
        positional: list[str] = []
        it = iter(args)
        for tok in it:
            if NEGATIVE_NUMBER.match(tok) or not tok.startswith("-") or tok == "-":
                positional.append(tok)
                continue
            options.append(tok)
            if tok in takes_value:
                nxt = next(it, None)
                if nxt is not None:
                    options.append(nxt)
        return super().parse_args(ctx, options + ["--"] + positional)


COMMAND_KEY = "dashcad.command"  # the command being run, in click's shared ctx.meta


class CommandGroup(click.Group):
    """A group that records the command it resolves, so an error caught at the top knows
    which command failed (its output option, for the fix)."""

    def resolve_command(self, ctx: click.Context, args):
        name, cmd, rest = super().resolve_command(ctx, args)
        ctx.meta[COMMAND_KEY] = cmd
        return name, cmd, rest


def output_option(cmd: click.Command | None) -> str | None:
    """The command's output option as a fix names it (``--out DIR``, ``-o FILE``), or None."""
    for p in getattr(cmd, "params", ()):
        if isinstance(p, click.Option):
            if "--out" in p.opts:
                return "--out DIR"
            if "--output" in p.opts:
                return f"{min(p.opts, key=len)} FILE"
    return None
