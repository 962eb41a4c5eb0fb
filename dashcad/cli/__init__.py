"""The ``dashcad`` command: a thin click layer over the library.

Every :class:`~dashcad.errors.DashcadError` becomes a message on stderr and its exit code
(2: bad input; 1: the machine, e.g. a full disk); an operating-system error is a one-line
message and exit code 1; Ctrl-C exits with 130. Nothing a user types produces a
traceback (``DASHCAD_DEBUG=1`` shows one for a bug).
"""

from __future__ import annotations

import os
import signal
import sys

import click

from dashcad import __version__, families
from dashcad.argtypes import COMMAND_KEY, CommandGroup, output_option
from dashcad.cli import (
    analysis_cmds,
    build_cmd,
    calibrate_cmds,
    evaluate_cmd,
    export_cmds,
    params_cmds,
    report_cmd,
    space_cmds,
    sweep_cmds,
)
from dashcad.errors import DashcadError
from dashcad.paths import describe_os_error

MAX_MESSAGE_CHARS = 12_000  # an error message longer than this is cut, saying how much was left out


class Terminated(BaseException):
    """SIGTERM: stop like Ctrl-C (temporary folders removed, workers killed), exit 143."""


def _on_sigterm(signum, frame):
    raise Terminated()


def _stop_quietly() -> None:
    """The work is cleaned up: a second Ctrl-C while the process exits changes nothing."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def capped(text: str, limit: int = MAX_MESSAGE_CHARS) -> str:
    if len(text) <= limit:
        return text
    cut = text[:limit].rsplit("\n", 1)[0]
    return f"{cut}\n... ({len(text) - len(cut)} more characters not shown)"


def report(ctx: click.Context, message: str, code: int) -> None:
    click.echo(capped(f"error: {message}"), err=True)
    ctx.exit(code)


class DashcadGroup(CommandGroup):
    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except (click.exceptions.Exit, click.ClickException, click.exceptions.Abort):
            raise
        except DashcadError as e:
            report(ctx, e.render(), e.exit_code)
        except KeyboardInterrupt:
            _stop_quietly()
            click.echo("interrupted", err=True)
            ctx.exit(130)
        except Terminated:
            _stop_quietly()
            click.echo("terminated", err=True)
            ctx.exit(143)
        except BrokenPipeError:
            raise
        except MemoryError:
            report(ctx, "out of memory\n  fix:  close other programs, or build fewer designs at once", 1)
        except OSError as e:
            option = output_option(ctx.meta.get(COMMAND_KEY))
            report(ctx, describe_os_error(e, "the operating system refused", option), 1)
        except Exception as e:  # a bug: one line, the traceback on demand
            if os.environ.get("DASHCAD_DEBUG"):
                raise
            report(ctx, f"internal error ({type(e).__name__}: {capped(str(e), 300)})\n"
                        "  fix:  this is a bug in dashcad; run again with DASHCAD_DEBUG=1 for the details "
                        "and report them", 1)


@click.group(cls=DashcadGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="dashcad")
@click.option("--params", "params_dir", type=click.Path(file_okay=False), envvar="DASHCAD_PARAMS",
              help="Folder of designs (default ./params; also $DASHCAD_PARAMS).")
@click.pass_context
def cli(ctx: click.Context, params_dir: str | None) -> None:
    """Parametric CAD, print files and simulation models for compliant manipulators.

    A DESIGN is a name in the params folder (v1 .. v7, v7-wedge, delta-pp, ...) or a path
    to a YAML file.
    """
    ctx.obj = {"params_dir": params_dir, "load": lambda design: families.load_design(design, params_dir)}


def main() -> None:
    signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        cli(prog_name="dashcad")
    except KeyboardInterrupt:
        click.echo("interrupted", err=True)
        sys.exit(130)
    except BrokenPipeError:  # `dashcad show v7 | head`: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(1)


for _command in (build_cmd.build_cmd, params_cmds.list_cmd, params_cmds.show_cmd, params_cmds.new_cmd,
                 analysis_cmds.diff_cmd, analysis_cmds.metrics_cmd, analysis_cmds.render_cmd,
                 calibrate_cmds.calibrate_group, report_cmd.report_cmd, export_cmds.export_group,
                 evaluate_cmd.evaluate_cmd,
                 space_cmds.sample_cmd, space_cmds.mutate_cmd, space_cmds.crossover_cmd, space_cmds.interpolate_cmd,
                 sweep_cmds.sweep_cmd, sweep_cmds.evolve_cmd):
    cli.add_command(_command)
for _family in families.REGISTRY.values():  # each family's own commands (dashcad delta ...)
    for _command in _family.commands:
        cli.add_command(_command)
