"""dashcad build."""

from __future__ import annotations

import time
from pathlib import Path

import click

from dashcad.argtypes import Number
from dashcad.build import BuildOptions, warm
from dashcad.cli.progress import built, collision_option
from dashcad.params.resolve import shown_path
from dashcad.watch import watch as watch_design


@click.command("build")
@click.argument("design")
@click.option("--out", "out_dir", default="out", show_default=True, type=click.Path(file_okay=False),
              help="Output folder; the build goes to OUT/<design>/.")
@click.option("--only", type=click.Choice(["print", "sim"]), help="Build only the print files or the sim model.")
@collision_option()
@click.option("-j", "--jobs", type=click.IntRange(1, 256), help="Parallel CoACD processes (default: all cores).")
@click.option("--cache", "cache_dir", type=click.Path(file_okay=False), envvar="DASHCAD_CACHE",
              help="CoACD cache folder (default: the user's cache folder; also $DASHCAD_CACHE).")
@click.option("--force", is_flag=True, help="Rebuild even if the outputs are up to date.")
@click.option("--no-preview", is_flag=True, help="Skip preview.png.")
@click.option("--no-report", is_flag=True, help="Skip report.html (the build on one page, with the model in 3D).")
@click.option("-q", "--quiet", is_flag=True, help="No progress output.")
@click.option("--wait/--no-wait", default=True, show_default=True,
              help="If another build of DESIGN is writing OUT/<design>, wait for it (else fail at once).")
@click.option("--watch", is_flag=True,
              help="Stay running: rebuild whenever the design file or a file it extends changes (Ctrl-C stops).")
@click.option("--interval", type=Number(0.05, 60.0, "s"), default=0.3, show_default=True,
              help="With --watch: seconds between looks at the files.")
@click.pass_obj
def build_cmd(obj, design, out_dir, only, collision, jobs, cache_dir, force, no_preview, no_report, quiet,
              wait, watch, interval) -> None:
    """Build print files (STL, 3MF) and the simulation model (URDF, MJCF) of DESIGN."""
    if watch:
        opts = _options(out_dir, only, collision, jobs, cache_dir, force, no_preview, no_report, wait)
        return _watch(obj, design, opts, interval, quiet)
    d = obj["load"](design)
    opts = _options(out_dir, only, collision, jobs, cache_dir, force, no_preview, no_report, wait)
    if not quiet:
        click.echo(f"building {d.name} ({d.family.name}, {shown_path(d.path)}) -> {opts.out_dir / d.name}",
                   err=True)
    res = built(d, opts, quiet)
    _summary(d, res)


def _options(out_dir, only, collision, jobs, cache_dir, force, no_preview, no_report, wait) -> BuildOptions:
    return BuildOptions(out_dir=Path(out_dir), only=only, collision=collision, jobs=jobs,
                        cache_dir=Path(cache_dir) if cache_dir else None, force=force, preview=not no_preview,
                        report=not no_report, lock_wait_s=3600.0 if wait else 0.0)


def _watch(obj, design: str, opts: BuildOptions, interval: float, quiet: bool) -> None:
    """The --watch loop: each event is a line (a rebuild's summary, or what is wrong)."""
    first = obj["load"](design)  # a design that does not load at all is an error, as without --watch
    click.echo(f"watching {first.name} ({len(first.resolved.chain)} files); Ctrl-C stops", err=True)
    rebuild = _Rebuild(opts, quiet)
    try:
        for ev in watch_design(first.path, lambda: obj["load"](design), rebuild, lambda d: list(d.resolved.chain),
                               interval):
            what = ", ".join(p.name for p in ev.changed)
            if ev.kind == "failed":
                click.echo(f"error: {ev.error}\n  (still watching: fix {what or first.path.name} and save it)",
                           err=True)
                continue
            d, res = ev.result
            if not res.up_to_date:
                _summary(d, res)
            ready, rebuild.warm_s = rebuild.warm_s, 0.0
            also = f"; ready for changes after {ready:.1f} s of rehearsal" if ready else ""
            why = f"changed: {what}" if what else "first build"
            click.echo(f"{d.name}: {'up to date' if res.up_to_date else 'built'} in {ev.seconds - ready:.2f} s "
                       f"({why}{also})", err=True)
    except KeyboardInterrupt:
        click.echo("stopped watching", err=True)
        if rebuild.busy:
            raise


class _Rebuild:
    """One pass of the --watch loop: build, and remember whether it is still building (a
    Ctrl-C then exits 130), whether it has built before and how long its rehearsal took."""

    def __init__(self, opts: BuildOptions, quiet: bool):
        self.opts, self.quiet = opts, quiet
        self.busy, self.passes, self.warm_s = False, 0, 0.0

    def __call__(self, d):
        self.busy = True
        try:
            res = built(d, self.opts, self.quiet)
            if res.up_to_date and not self.passes:  # nothing to build: rehearse it, so the first change is fast
                t0 = time.perf_counter()
                warm(d, self.opts)
                self.warm_s = time.perf_counter() - t0
        except KeyboardInterrupt:
            raise  # still busy: the watch exits 130
        except BaseException:
            self.busy = False
            raise
        self.busy = False
        self.passes += 1
        return d, res


def _summary(d, res) -> None:
    """What a finished build says: warnings, print totals, collision, sim, timings."""
    for w in res.notices:
        click.echo(f"warning: {w}", err=True)
    if res.up_to_date:
        click.echo(f"{d.name}: up to date ({res.out})")
        return
    for w in res.warnings:
        click.echo(f"warning: {w}", err=True)
    m = res.manifest
    pr = m["targets"].get("print")
    if pr:
        for mat, tot in pr["totals"].items():
            click.echo(f"  {mat}: {tot['pieces']} pieces, {tot['mass_g']:.0f} g, ~{tot['print_time_h']:.1f} h")
    if res.collision_stats:
        st = res.collision_stats.values()
        ran = [c for c in st if c["method"] in ("coacd", "fallback") and not c["cached"]]
        cached = sum(1 for c in st if c["cached"])
        convex = sum(1 for c in st if c["method"] in ("convex", "hull"))
        secs = sum(c["seconds"] for c in ran)
        constructed = sum(1 for c in st if c["method"] == "construct")
        click.echo(f"  collision: {constructed} from construction, {len(ran)} decomposed ({secs:.1f} s of CoACD), "
                   f"{cached} from the cache, {convex} convex hulls")
    sim = m["targets"].get("sim")
    if sim:
        click.echo(f"  sim: {sim['model']}, {sim['scene']} ({sim['links']} links, {sim['joints']} joints, "
                   f"{sim['total_mass_kg'] * 1000:.0f} g)")
    t = " + ".join(f"{k} {v:.1f} s" for k, v in res.timings.items())
    click.echo(f"{d.name}: built {res.out} ({t})")
