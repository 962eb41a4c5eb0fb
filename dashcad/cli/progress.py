"""Progress on stderr: a line per stage, a bar for long multi-step stages on a terminal."""

from __future__ import annotations

import sys
import time

import click

from dashcad.build import build


class Reporter:
    def __init__(self, quiet: bool = False):
        self.quiet = quiet
        self.stage = None
        self.t0 = time.perf_counter()
        self.tty = sys.stderr.isatty()

    def __call__(self, stage: str, done: int, total: int) -> None:
        if self.quiet:
            return
        if stage != self.stage:
            if self.stage is not None and self.tty:
                click.echo("", err=True)
            self.stage = stage
            if not self.tty:
                click.echo(f"  {stage} ...", err=True)
        if self.tty:
            width = 24
            filled = int(width * done / max(total, 1))
            bar = "#" * filled + "-" * (width - filled)
            click.echo(f"\r  {stage:<14} [{bar}] {done}/{total}  {time.perf_counter() - self.t0:5.1f} s",
                       err=True, nl=False)
        elif total > 1 and done > 0:
            click.echo(f"    {done}/{total}", err=True)

    def close(self) -> None:
        if self.stage is not None and self.tty and not self.quiet:
            click.echo("", err=True)


COLLISION_METHODS = ("construct", "coacd", "hull")
COLLISION_HELP = ("Collision meshes: the convex pieces each part is built from, checked against it (CoACD "
                  "where a check fails); CoACD for every link; or one convex hull per link.")


def collision_option(help_text: str = COLLISION_HELP):
    """The --collision option every command that builds takes, with build's default (the
    same options reuse the same up-to-date build)."""
    return click.option("--collision", type=click.Choice(COLLISION_METHODS), default="construct",
                        show_default=True, help=help_text)


def built(design, opts, quiet: bool = False, reporter: Reporter | None = None):
    """``build(design, opts)`` with its stages shown on stderr (the BuildResult)."""
    rep = reporter or Reporter(quiet)
    try:
        return build(design, opts, rep)
    finally:
        rep.close()


def per_time(per_s: float, unit: str = "") -> str:
    """A rate a person reads at a glance: per minute, with a decimal below ten, per hour
    below one a minute (an evolve iteration takes minutes)."""
    unit = f" {unit}" if unit else ""
    per_min = 60.0 * per_s
    if per_min >= 10 or per_min == 0:
        return f"{per_min:.0f}{unit}/min"
    if per_min >= 1:
        return f"{per_min:.1f}{unit}/min"
    return f"{60.0 * per_min:.1f}{unit}/h"


class CountBar:
    """Progress of many items (designs of a sweep): a bar with the rate and the time
    left on a terminal, a line every tenth (or every 30 s) otherwise."""

    def __init__(self, label: str, quiet: bool = False, unit: str = ""):
        self.label, self.quiet, self.unit = label, quiet, unit
        self.t0 = time.perf_counter()
        self.tty = sys.stderr.isatty()
        self.last = 0.0
        self.shown = -1
        self.counts: dict[str, int] = {}

    def __call__(self, done: int, total: int, rec: dict | None = None) -> None:
        if rec is not None:
            self.counts[rec.get("status", "?")] = self.counts.get(rec.get("status", "?"), 0) + 1
        if self.quiet:
            return
        now = time.perf_counter()
        elapsed = now - self.t0
        rate = done / elapsed if elapsed > 0 else 0.0
        eta = (total - done) / rate if rate > 0 else 0.0
        states = "  ".join(f"{k} {v}" for k, v in sorted(self.counts.items()))
        text = f"{done}/{total}  {per_time(rate, self.unit)}  ETA {_clock(eta)}  {states}"
        if self.tty:
            if now - self.last < 0.1 and done < total:
                return
            width = 24
            filled = int(width * done / max(total, 1))
            click.echo(f"\r  {self.label} [{'#' * filled}{'-' * (width - filled)}] {text}\033[K", err=True, nl=False)
        else:
            tenth = int(10 * done / max(total, 1))
            if tenth == self.shown and now - self.last < 30 and done < total:
                return
            self.shown = tenth
            click.echo(f"  {self.label} {text}", err=True)
        self.last = now

    def close(self) -> None:
        if self.tty and not self.quiet and self.last:
            click.echo("", err=True)


def _clock(seconds: float) -> str:
    s = int(round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"
