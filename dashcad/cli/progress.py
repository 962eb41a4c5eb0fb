"""Progress on stderr: a line per stage, a bar for long multi-step stages on a terminal."""

from __future__ import annotations

import sys
import time

import click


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
