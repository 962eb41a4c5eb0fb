"""dashcad sweep / evolve: build and score many designs on local worker processes or a
Dask cluster."""

from __future__ import annotations

import time
from pathlib import Path

import click

from dashcad import families
from dashcad.argtypes import Number
from dashcad.cli.progress import COLLISION_HELP, CountBar, collision_option
from dashcad.errors import DashcadError
from dashcad.params.resolve import find_design, params_dir, shown_path
from dashcad.search import designs as dz
from dashcad.search import evolve as evo
from dashcad.search import index, report, scores
from dashcad.search import operators as op
from dashcad.search.executors import EXECUTORS, executor
from dashcad.search.space import load_space
from dashcad.search.sweep import Runner, exclusive, no_links, run_sweep
from dashcad.search.worker import OK, SweepConfig


def run_options(f):
    """Options shared by sweep and evolve: how and where designs are built."""
    opts = [
        collision_option(COLLISION_HELP + " CoACD's cache is shared by the workers."),
        click.option("-j", "--jobs", type=click.IntRange(1, 1024), help="Worker processes (default: all cores)."),
        click.option("--executor", "kind", type=click.Choice(EXECUTORS), default="local", show_default=True,
                     help="local worker processes, or a Dask distributed cluster."),
        click.option("--scheduler", help="Dask scheduler address (tcp://HOST:8786); without it, a local Dask cluster."),
        click.option("--cache", "cache_dir", type=click.Path(file_okay=False), envvar="DASHCAD_CACHE",
                     help="Collision cache folder, shared by every worker (on a cluster: a shared folder)."),
        click.option("--score", "score", default=None,
                     help="Score: auto (the family's evaluator, else its proxy), evaluate, proxy, or module:function."),
        click.option("-q", "--quiet", is_flag=True, help="No progress bar."),
    ]
    for o in reversed(opts):
        f = o(f)
    return f


def _pdir(obj) -> str:
    """The params folder as an absolute path: workers elsewhere resolve designs with it."""
    return str(params_dir(obj["params_dir"]).resolve())


def _cache(cache_dir: str | None) -> Path | None:
    return Path(cache_dir).resolve() if cache_dir else None


@click.command("sweep")
@click.argument("designs", nargs=-1)
@click.option("--sample", "sample_n", type=click.IntRange(1, 1_000_000), help="Sample N designs of the space instead.")
@click.option("--seed", default=0, show_default=True, type=int, help="Seed of --sample.")
@click.option("--method", type=click.Choice(op.METHODS), default="lhs", show_default=True, help="Sampling method.")
@click.option("--space", "space_ref", help="Design space of --sample (and the index's parameter columns).")
@click.option("--base", help="Design the samples extend (default: the space's base).")
@click.option("--out", "out_dir", default="out/sweep", show_default=True, type=click.Path(file_okay=False),
              help="Sweep folder: builds/, designs/, index.csv, index.json, journal.jsonl.")
@click.option("--print", "with_print", is_flag=True, help="Build the print files too (default: simulation only).")
@click.option("--evaluate", is_flag=True, help="Score every design (--score, default auto).")
@click.option("--metrics", is_flag=True, help="Add the family's design metrics to the index (slower).")
@click.option("--report", "with_report", is_flag=True, help="Write each build's report.html too (slower).")
@click.option("--no-validate", is_flag=True, help="Skip loading every URDF and compiling every MJCF.")
@run_options
@click.pass_obj
def sweep_cmd(obj, designs, sample_n, seed, method, space_ref, base, out_dir, with_print, evaluate, metrics,
              with_report, no_validate, collision, jobs, kind, scheduler, cache_dir, score, quiet) -> None:
    """Build many designs (DESIGNS..., or --sample N --seed S of a design space) with a
    shared collision cache; resumable; writes an index of every design. Exits 1 if a
    design failed, 2 if one was rejected by the validation (the others are built)."""
    if bool(designs) == bool(sample_n):
        raise DashcadError("give designs to sweep, or --sample N (not both)\n"
                           "  fix:  'dashcad sweep v3 v5 v7' or 'dashcad sweep --sample 100 --seed 0'")
    out, pdir = Path(out_dir).resolve(), _pdir(obj)
    no_links(out)  # before the sampled designs are written into it
    space = load_space(space_ref, params_dir(pdir)) if sample_n or space_ref else None
    cfg = SweepConfig(out=out, params_dir=pdir, collision=collision, only=None if with_print else "sim",
                      cache_dir=_cache(cache_dir), validate=not no_validate,
                      score=(score or "auto") if evaluate or score else None,
                      columns=tuple(p.path for p in space.params) if space else (), metrics=metrics,
                      report=with_report)
    if cfg.score and designs:
        scores.resolve(cfg.score, obj["load"](designs[0]))
    elif cfg.score:
        scores.resolve(cfg.score, obj["load"](base or space.base or ""))
    ex = executor(kind, jobs, scheduler)
    cfg = _with_lock(cfg, ex)
    try:
        t0 = time.perf_counter()
        pairs = (_sampled(obj, space, sample_n, seed, method, base, out, ex, quiet) if sample_n
                 else _listed(obj, designs))
        t_sample = time.perf_counter() - t0
        bar = CountBar("sweep", quiet)
        if not quiet:
            click.echo(f"sweep: {len(pairs)} designs -> {shown_path(out)} ({ex.name}, {ex.workers} workers, "
                       f"{collision} collision)", err=True)
        try:
            res = run_sweep(pairs, cfg, ex, families.load_design, bar,
                            meta={"seed": seed if sample_n else None, "space": space.name if space else None})
        finally:
            bar.close()
    finally:
        ex.close()
    _summary(res, out, t_sample)
    if res.count("failed") or res.count("rejected"):  # every design was tried; the exit code tells a script
        click.get_current_context().exit(1 if res.count("failed") else 2)


def _with_lock(cfg: SweepConfig, ex) -> SweepConfig:
    from dataclasses import replace
    return replace(cfg, lock=ex.lock)


def _listed(obj, designs) -> list[tuple[str, str]]:
    root = params_dir(obj["params_dir"])
    return [(p.stem, str(p.resolve())) for p in (find_design(d, root) for d in designs)]


def _sampled(obj, space, n, seed, method, base, out: Path, ex, quiet) -> list[tuple[str, str]]:
    base_d = obj["load"](base or space.base or "")
    check = dz.parallel_checker(ex, families.load_design, space, base_d, _pdir(obj))
    bar = CountBar("sample", quiet)
    try:
        res = dz.sample_designs(space, n, seed, method, base_d, out / "designs", obj["params_dir"], check=check,
                                on_draw=lambda k, total: bar(k, total))
    finally:
        bar.close()
    if not quiet:
        click.echo(f"sample: {n} designs of {space.name} around {base_d.name} ({method}, seed {seed}) from "
                   f"{res.draws} draws; {len(res.rejected)} rejected by the validation, not counted:", err=True)
        for k, rule in dz.rejection_reasons(res.rejected, 3):
            click.echo(f"  {k:6d} x {rule}", err=True)
    return [(m.name, str(m.path)) for m in res.designs]


def _summary(res, out: Path, t_sample: float) -> None:
    recs = res.records
    counts = {s: res.count(s) for s in ("built", "up to date", "failed", "rejected")}
    rate = 60.0 * len(recs) / res.seconds if res.seconds > 0 else 0.0
    click.echo(f"sweep: {len(recs)} designs in {res.seconds:.1f} s ({rate:.0f} designs/min"
               + (f"; sampling took {t_sample:.1f} s more" if t_sample > 0.5 else "") + "): "
               + ", ".join(f"{v} {k}" for k, v in counts.items() if v))
    ran = sum(r.get("collision", {}).get("decomposed", 0) for r in recs)
    hit = sum(r.get("collision", {}).get("cached", 0) for r in recs)
    if ran + hit:
        click.echo(f"  collision: {ran} links decomposed, {hit} from the cache "
                   f"(hit rate {100.0 * hit / (ran + hit):.1f} %)")
    for r in [r for r in recs if r["status"] not in OK][:10]:
        first = (r.get("message") or "").splitlines()[:1]
        click.echo(f"  {r['status']} {r['name']}: {first[0] if first else ''}", err=True)
    click.echo(f"  index: {shown_path(out / 'index.csv')}, {shown_path(out / 'index.json')}")


@click.command("evolve")
@click.argument("more_init", nargs=-1)
@click.option("--space", "space_ref", help="Design-space file or name (default: the params folder's only one).")
@click.option("--init", "init", multiple=True, help="Initial designs (the elite pool): --init v3 v5 ...")
@click.option("--iterations", default=20, show_default=True, type=click.IntRange(0, 100_000))
@click.option("--seed", default=0, show_default=True, type=int)
@click.option("--step", type=Number(1e-6, 1e3), help="Step size xi (normalised; default: the space's).")
@click.option("--threshold", type=Number(-1e6, 1e6),
              help="Elite threshold q (default: the space's, else the lowest initial).")
@click.option("--top", default=5, show_default=True, type=click.IntRange(1, 1000), help="Top designs written to top/.")
@click.option("--out", "out_dir", default="out/evolve", show_default=True, type=click.Path(file_okay=False))
@run_options
@click.pass_obj
def evolve_cmd(obj, more_init, space_ref, init, iterations, seed, step, threshold, top, out_dir,
               collision, jobs, kind, scheduler, cache_dir, score, quiet) -> None:
    """Algorithm 2: evolve designs of a space from the initial designs, scoring every
    stepping stone; writes the elite pool, the genealogy, scores.png and top/."""
    names = list(init) + list(more_init)
    if not names:
        raise DashcadError("evolve needs initial designs\n  fix:  --init v3 v5")
    space = load_space(space_ref, params_dir(obj["params_dir"]))
    start = [obj["load"](n) for n in names]
    scores.resolve(score or "auto", start[0])  # an unknown score is an error before anything is built
    out = Path(out_dir).resolve()
    settings = evo.Settings(iterations, seed, step or space.search.step,
                            threshold if threshold is not None else space.search.threshold, top)
    cfg = SweepConfig(out=out, params_dir=_pdir(obj), collision=collision, cache_dir=_cache(cache_dir),
                      score=score or "auto", columns=tuple(p.path for p in space.params))
    ex = executor(kind, jobs, scheduler)
    bar = CountBar("evolve", quiet, unit="iterations")
    try:
        with exclusive(out):
            runner = Runner(_with_lock(cfg, ex), ex, families.load_design)
            result = evo.run(space, start, settings, runner, progress=lambda i, n, r: bar(i, n))
            name = next((r.get("score_name") for r in runner.records.values() if r.get("score_name")), cfg.score)
            paths = report.write(out, space, settings, result, name)
            index.write(out, list(runner.records.values()), runner.cfg,
                        {"search": "evolve", "seed": seed, "space": space.name})
    finally:
        bar.close()
        ex.close()
    best = max(result.pool, key=lambda e: e.score)
    new = [e for e in result.entries if e.same_as is None and e.role != "init"]
    scored = sum(1 for e in new if e.score is not None)
    rejected = sum(1 for e in new if e.status == "rejected")
    click.echo(f"evolve: {iterations} iterations, {scored} designs built and scored, {rejected} rejected by the "
               f"validation, {len(new) - scored - rejected} failed; {len(result.pool)} elites "
               f"(q = {result.threshold:.4g}, score {name}); best {best.name} = {best.score:.4g}")
    for e in sorted(result.pool, key=lambda e: -e.score)[:top]:
        click.echo(f"  {e.score:10.4g}  {e.name}  ({e.role}, from {e.base})")
    click.echo(f"  {shown_path(paths['genealogy'])}, {shown_path(paths['elite'])}, {shown_path(paths['plot'])}, "
               f"{shown_path(paths['top'])}/")
