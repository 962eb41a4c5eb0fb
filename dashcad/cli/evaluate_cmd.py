"""dashcad evaluate: a family's task benchmark, one design or several side by side."""

from __future__ import annotations

import json
import time
from pathlib import Path

import click

from dashcad.cli.progress import Reporter, collision_option
from dashcad.errors import DashcadError
from dashcad.family import EvalOptions
from dashcad.paths import check_new_file
from dashcad.render import checked_png_path


class RateReporter(Reporter):
    """The build's stages as usual; long stages with a rate and an ETA, redrawn at most
    twice a second on a terminal and every ~10 % otherwise."""

    def __init__(self, quiet: bool = False, prefix: str = ""):
        super().__init__(quiet)
        self.prefix = prefix
        self._t_stage = time.perf_counter()
        self._last = 0.0
        self._shown = -1

    def __call__(self, stage: str, done: int, total: int) -> None:
        if self.quiet:
            return
        if total < 20:
            return super().__call__(stage, done, total)
        if stage != self.stage:
            if self.stage is not None and self.tty:
                click.echo("", err=True)
            self.stage, self._t_stage, self._shown = stage, time.perf_counter(), -1
        now = time.perf_counter()
        tenth = 10 * done // total
        if self.tty and now - self._last < 0.5 and done < total:
            return
        if not self.tty and tenth == self._shown:
            return
        self._last, self._shown = now, tenth
        el = now - self._t_stage
        rate = done / el if el > 0 else 0.0
        if el < 1.0 and done < total:
            line = f"  {self.prefix}{stage} {done}/{total}"
        else:
            eta = f"ETA {(total - done) / rate:4.0f} s" if rate > 0 and done < total else "done"
            line = f"  {self.prefix}{stage} {done}/{total}  {rate:6.1f}/s  {eta}  ({el:.0f} s)"
        click.echo(f"\r{line}" if self.tty else line, err=True, nl=not self.tty)


def _floats(text: str | None, what: str) -> tuple[float, ...]:
    if not text:
        return ()
    try:
        return tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise DashcadError(f"--{what} must be numbers separated by commas (got '{text}')\n"
                           f"  fix:  e.g. --{what} 0.75,1,1.25") from None


@click.command("evaluate")
@click.argument("designs", nargs=-1, required=True)
@click.option("--compare", is_flag=True, help="Several designs side by side (one column each).")
@click.option("--objects", help="Objects to run, comma separated (default: all).")
@click.option("--scales", help="Scales to run, comma separated (default: the benchmark's).")
@click.option("--forces", type=click.IntRange(2, 101), help="Force levels from 0 to F_max (default 11).")
@click.option("--trials", type=click.IntRange(1, 4096), help="Force directions per level and instance (default 8).")
@click.option("--seed", default=0, show_default=True, type=click.IntRange(0, None), help="Seed of the directions.")
@click.option("--seeds", "n_seeds", default=1, show_default=True, type=click.IntRange(1, 20),
              help="Run this many seeds (seed, seed+1, ...) and report the spread of the score.")
@click.option("--json", "json_path",
              help="The full report (every instance and force level); default OUT/evaluate/<designs>.json.")
@click.option("--png", "png_path", help="Success rate against force per object; default OUT/evaluate/<designs>.png.")
@click.option("-j", "--jobs", type=click.IntRange(1, 256), help="Parallel simulations (default: all cores).")
@click.option("--backend", type=click.Choice(["auto", "rollout", "pool"]), default="auto", show_default=True,
              help="MuJoCo's rollout threads or a process pool (auto: the faster, measured).")
@click.option("--out", "out_dir", default="out", show_default=True, type=click.Path(file_okay=False),
              help="Output folder: the designs' sim models go to OUT/evaluate/models/ (reused when up to "
                   "date), the reports to OUT/evaluate/.")
@collision_option("Collision meshes of the sim models built for the benchmark (as dashcad build).")
@click.option("--cache", "cache_dir", type=click.Path(file_okay=False), envvar="DASHCAD_CACHE",
              help="Cache of episode results (default: the user's cache folder; also $DASHCAD_CACHE).")
@click.option("--benchmark", "definition", type=click.Path(dir_okay=False),
              help="The benchmark's definition (default: the family's template, templates/hand-benchmark.yaml).")
@click.option("--measure-backends", is_flag=True,
              help="Time the same episodes on each backend (MuJoCo's rollout, a process pool) and stop.")
@click.option("-q", "--quiet", is_flag=True, help="No progress output.")
@click.pass_obj
def evaluate_cmd(obj, designs, compare, objects, scales, forces, trials, seed, n_seeds, json_path, png_path, jobs,
                 backend, out_dir, collision, cache_dir, definition, measure_backends, quiet) -> None:
    """Score designs on their family's simulation benchmark.

    The hand: the thesis's six objects at three scales, picked up and held while an
    unknown external force acts on them; the score is the area under success rate against
    force (eq. 7.2), printed beside Table 7.4. `dashcad evaluate v7`, or
    `dashcad evaluate --compare v3 v5 v6 v7 v7-wedge`."""
    loaded = [obj["load"](d) for d in designs]
    stem = "-".join(d.name for d in loaded) if len(loaded) < 6 else f"{loaded[0].name}-and-{len(loaded) - 1}-more"
    if not (json_path and png_path):
        (Path(out_dir) / "evaluate").mkdir(parents=True, exist_ok=True)
    png = checked_png_path(png_path or str(Path(out_dir) / "evaluate" / f"{stem}.png"))
    json_file = Path(json_path or Path(out_dir) / "evaluate" / f"{stem}.json")
    check_new_file(json_file)  # before the benchmark runs: proven writable with a probe
    if len(loaded) > 1 and not compare:
        raise DashcadError("several designs given\n  fix:  add --compare to score them side by side")
    for d in loaded:
        if d.family.evaluator is None:
            raise DashcadError(f"{d.name} is a {d.family.name} design: its family has no task benchmark\n"
                               f"  fix:  evaluate a design of a family with one (dash_hand: v1 .. v7, v7-wedge)")
    if len({d.family.name for d in loaded}) > 1:
        raise DashcadError("cannot compare designs of different families\n  fix:  compare designs of one family")
    opts = EvalOptions(tuple(o.strip() for o in objects.split(",") if o.strip()) if objects else (),
                       _floats(scales, "scales"), forces, trials, tuple(range(seed, seed + n_seeds)), jobs, backend,
                       Path(out_dir), Path(cache_dir) if cache_dir else None, collision,
                       Path(definition) if definition else None)
    ev = loaded[0].family.evaluator
    if measure_backends:
        if ev.measure is None:
            raise DashcadError(f"the {loaded[0].family.name} benchmark has no backends to measure")
        _measure(ev, loaded[0], opts, quiet)
        return
    reports = []
    t0 = time.perf_counter()
    for d in loaded:
        rep = RateReporter(quiet, f"{d.name}: " if len(loaded) > 1 else "")
        try:
            reports.append(ev.run(d, opts, rep))
        finally:
            rep.close()
    for r in reports:
        for w in r.get("warnings", []):
            click.echo(f"warning: {w}", err=True)
    click.echo(ev.table(reports))
    if len(reports) > 1:
        click.echo(f"total wall time {time.perf_counter() - t0:.1f} s")
    json_file.write_text(json.dumps(reports if len(reports) > 1 else reports[0], indent=1) + "\n")
    ev.plot(reports, png)
    click.echo(f"report: {json_file}\npicture: {png}")


def _measure(ev, design, opts: EvalOptions, quiet: bool) -> None:
    rep = RateReporter(quiet)
    try:
        rows = ev.measure(design, opts, rep)
    finally:
        rep.close()
    click.echo(f"{'backend':10}{'jobs':>5}{'holds s':>9}{'episodes/s':>12}{'sim/wall':>10}{'cpu s':>8}{'load':>7}")
    for r in rows:
        click.echo(f"{r['backend']:10}{r['jobs']:>5}{r['holds_wall_s']:>9.2f}{r['episodes_per_s']:>12.1f}"
                   f"{r['sim_to_wall']:>10.1f}{r['cpu_s']:>8.1f}{r['load_avg_1min']:>7.2f}")
    click.echo("identical results" if rows[0]["identical"] else "RESULTS DIFFER between the backends")

