"""Collision meshes: CoACD per link (never across links), cached, parallel, isolated.

* The input is the link's *envelope* (tendon channels filled): internal channels never
  touch anything, and CoACD's run time follows concavity, so channels only cost time.
* Each unique envelope is decomposed once, ever: results are cached on disk under a key
  made of the mesh's canonical hash, the CoACD version, its settings and seed. Four
  identical fingers and an unchanged palm cost nothing on the next build.
* Jobs run one CoACD per process (OMP_NUM_THREADS=1, the best throughput on few cores),
  ``jobs`` at a time, each with a timeout. A crash or timeout falls back to the convex
  hull of the envelope and is reported, never raised.
* The hull budget per link is enforced by merging hulls afterwards (greedily, smallest
  added volume first), because CoACD's own max_convex_hull can abort the process.
* A mesh that is already convex (e.g. the MCP cylinder) is its own hull; no CoACD run.
* The cache heals: every entry carries its format version, key and a checksum, and its
  hulls are checked (finite vertices, face indices in range, positive volume); an entry
  that fails is reported once as a warning, deleted and recomputed. A fallback hull is
  never cached. An unwritable cache is a warning (every build then re-runs CoACD).
* Workers die with the build: each kills itself when its parent dies (Linux
  PR_SET_PDEATHSIG), a failed or interrupted build kills the ones still running, and
  temporary folders left by killed builds are removed by the next one.
* ``method="construct"``: a job that carries a :class:`~dashcad.geometry.cover.Cover` (the
  convex pieces its part was built from) gets those pieces, pruned and merged to the
  budget, once the check against its envelope accepts them; CoACD (or, without CoACD
  settings, the hull) does the rest, and every cover the check rejects, with a note.
* Every result is measured against its envelope (:class:`~dashcad.geometry.deviation.Fit`:
  excess volume, surface deviations both ways) for the manifest.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import weakref
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dashcad.export import cachefile
from dashcad.faults import checkpoint
from dashcad.geometry.cover import Cover
from dashcad.geometry.deviation import Fit, fit, solid64
from dashcad.geometry.identity import canonical_hash
from dashcad.geometry.primitives import hull
from dashcad.geometry.solid import canonical_order
from dashcad.paths import pid_alive

FORMAT = 3  # bump when what is cached changes (2: entries carry a format record and a checksum;
#             3: decomposed from meshes in canonical order, which CoACD's output depends on)
KIND = "coacd"
TEMP_PREFIX = "dashcad-coacd-"


@dataclass(frozen=True)
class Job:
    name: str
    vertices: np.ndarray  # mm: the envelope the collision stands for
    faces: np.ndarray
    cover: Cover | None = None  # its convex pieces from construction, when the part knows them


@dataclass
class Result:
    name: str
    hulls: list[tuple[np.ndarray, np.ndarray]]
    method: str  # "construct", "coacd", "convex" (input already convex), "hull" (requested), "fallback"
    seconds: float
    cached: bool
    note: str = ""
    excess_pct: float = 0.0
    fit: Fit | None = None  # the hulls against the envelope
    flexures: tuple[str, ...] = ()  # per hull: its flexure group, "" if rigid (construct; empty: all rigid)


def coacd_version() -> str:
    try:
        from importlib.metadata import version
        return version("coacd")
    except Exception:  # noqa: BLE001
        return "unknown"


def coacd_settings(c) -> dict:
    return {"threshold": c.threshold, "mcts_iterations": c.mcts_iterations, "mcts_max_depth": c.mcts_max_depth,
            "mcts_nodes": c.mcts_nodes, "preprocess_resolution": c.preprocess_resolution,
            "resolution": c.resolution, "seed": c.seed}


def describe(c) -> dict:
    """The CoACD settings, version and hull budget, as the manifest records them."""
    return {**coacd_settings(c), "version": coacd_version(), "max_hulls": c.max_hulls}


def default_cache_dir() -> Path:
    env = os.environ.get("DASHCAD_CACHE")
    if env:
        return Path(env)
    import platformdirs
    return Path(platformdirs.user_cache_dir("dashcad"))


def cache_key(job: Job, settings: dict, max_hulls: int) -> str:
    blob = json.dumps({"mesh": canonical_hash(job.vertices, job.faces), "coacd": coacd_version(),
                       "settings": settings, "max_hulls": max_hulls, "format": FORMAT}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()


def convex_hull(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The convex hull of points, as (vertices, faces)."""
    m = hull(vertices).to_mesh64()
    return canonical_order(m.vert_properties[:, :3], m.tri_verts)


def mesh_volume(v, f) -> float:
    """Signed volume of a closed mesh (divergence theorem)."""
    v, f = np.asarray(v, dtype=np.float64), np.asarray(f)
    return float(np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum() / 6.0)


def merge_to_budget(hulls: list[tuple[np.ndarray, np.ndarray]], budget: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Merge the pair whose joint hull adds the least volume until ``budget`` remain."""
    hulls = [(np.asarray(v), np.asarray(f)) for v, f in hulls]
    vols = [mesh_volume(v, f) for v, f in hulls]
    while len(hulls) > budget:
        best = None
        for i in range(len(hulls)):
            for j in range(i + 1, len(hulls)):
                hv, hf = convex_hull(np.vstack([hulls[i][0], hulls[j][0]]))
                cost = mesh_volume(hv, hf) - vols[i] - vols[j]
                if best is None or cost < best[0]:
                    best = (cost, i, j, (hv, hf))
        _, i, j, merged = best
        hulls = [h for k, h in enumerate(hulls) if k not in (i, j)] + [merged]
        vols = [v for k, v in enumerate(vols) if k not in (i, j)] + [mesh_volume(*merged)]
    return hulls


def hull_arrays(hulls) -> dict[str, np.ndarray]:
    arrays = {"n": np.array(len(hulls))}
    for i, (v, f) in enumerate(hulls):
        arrays[f"v{i}"] = np.asarray(v, dtype=np.float64)
        arrays[f"f{i}"] = np.asarray(f, dtype=np.int64)
    return arrays


def hulls_of(arrays: dict[str, np.ndarray]) -> list[tuple[np.ndarray, np.ndarray]]:
    """The hulls stored in ``arrays``, each proven usable, or :class:`cachefile.Damaged`."""
    try:
        n = int(arrays["n"])
        hulls = [(np.asarray(arrays[f"v{i}"]), np.asarray(arrays[f"f{i}"])) for i in range(n)]
    except (KeyError, TypeError, ValueError) as e:
        raise cachefile.Damaged(f"its hull list is incomplete ({e})") from e
    if not hulls:
        raise cachefile.Damaged("it holds no hulls")
    for i, (v, f) in enumerate(hulls):
        if v.ndim != 2 or v.shape[1] != 3 or len(v) < 4 or v.dtype.kind != "f":
            raise cachefile.Damaged(f"hull {i} has no usable vertex array")
        if not np.isfinite(v).all():
            raise cachefile.Damaged(f"hull {i} has non-finite vertices")
        if f.ndim != 2 or f.shape[1] != 3 or len(f) < 4 or f.dtype.kind not in "iu":
            raise cachefile.Damaged(f"hull {i} has no usable face array")
        if f.min() < 0 or f.max() >= len(v):
            raise cachefile.Damaged(f"hull {i} has face indices out of range")
        if not mesh_volume(v, f) > 0:
            raise cachefile.Damaged(f"hull {i} encloses no volume")
    return [canonical_order(v, f) for v, f in hulls]  # as every other mesh: fresh and cached alike


def save_entry(path: Path, key: str, hulls) -> None:
    cachefile.save(path, hull_arrays(hulls), KIND, FORMAT, key)


def load_entry(path: Path, key: str) -> list[tuple[np.ndarray, np.ndarray]]:
    return hulls_of(cachefile.load(path, KIND, FORMAT, key))


FIT_FORMAT = 3  # bump when Fit's fields or the deviation measurement change
FIT_KIND = "fit"


class FitCache:
    """Measured fits (:class:`Fit`) on disk, keyed by the envelope's exact arrays (the
    samples follow its triangle order), the hulls' points and the sampling: measuring is
    most of a construction build's collision time, and an unchanged link needs it once.
    Damaged entries heal as CoACD's do; an unwritable folder only costs time. ``root`` None: nothing is cached."""

    def __init__(self, root: Path | None, warnings: list[str]):
        self.dir = root / "fit" if root is not None else None
        self.warnings = warnings

    def key(self, job: Job, hull_points: list[np.ndarray], sampling: tuple[float, int],
            contains: bool = False) -> str:
        pts = {f"p{i}": np.asarray(v, dtype=np.float64) for i, v in enumerate(hull_points)}
        mesh = cachefile.digest({"v": np.asarray(job.vertices, dtype=np.float64),
                                 "f": np.asarray(job.faces, dtype=np.int64)})  # exact: sampling follows the order
        blob = json.dumps({"mesh": mesh, "hulls": cachefile.digest(pts), "contains": contains,
                           "sampling": list(sampling), "format": FIT_FORMAT}, sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()

    def get(self, job: Job, hull_points: list[np.ndarray], sampling: tuple[float, int],
            compute: Callable[[], Fit], contains: bool = False) -> Fit:
        """The fit ``compute()`` measures (``contains``: the way of :func:`containing_fit`,
        part of the key, as the two ways sample differently)."""
        if self.dir is None:
            return compute()
        key = self.key(job, hull_points, sampling, contains)
        path = self.dir / f"{key}.npz"
        if path.is_file():
            try:
                return fit_of(cachefile.load(path, FIT_KIND, FIT_FORMAT, key))
            except (OSError, cachefile.Damaged) as e:
                self.warnings.append(cachefile.heal(path, str(e), f"fit ({job.name})"))
        measured = compute()
        with contextlib.suppress(OSError):  # an unwritable cache costs time only (CoACD's cache reports it)
            cachefile.save(path, fit_arrays(measured), FIT_KIND, FIT_FORMAT, key)
        return measured


def fit_arrays(f: Fit) -> dict[str, np.ndarray]:
    return {"values": np.array([f.excess_pct, f.outside_pct, f.missing_pct, f.outward_mm, f.inward_mm],
                               dtype=np.float64), "samples": np.array(f.samples, dtype=np.int64)}


def fit_of(arrays: dict[str, np.ndarray]) -> Fit:
    """The fit stored in ``arrays``, or :class:`cachefile.Damaged`."""
    try:
        values, samples = np.asarray(arrays["values"], dtype=np.float64), int(arrays["samples"])
    except (KeyError, TypeError, ValueError) as e:
        raise cachefile.Damaged(f"its fit record is incomplete ({e})") from e
    if values.shape != (5,) or np.isnan(values).any() or samples < 0 or (values[3:] < 0).any():
        raise cachefile.Damaged("its fit record holds impossible values")
    return Fit(*(float(x) for x in values), samples)


def _load_worker_output(path: Path) -> list[tuple[np.ndarray, np.ndarray]]:
    with np.load(path, allow_pickle=False) as d:
        return hulls_of({k: d[k] for k in d.files})


_LIVE: set[subprocess.Popen] = set()  # running workers, killed if the build fails or exits
_PENDING: weakref.WeakSet = weakref.WeakSet()  # batches not yet collected
_LIVE_LOCK = threading.Lock()


def kill_workers() -> None:
    """Kill every CoACD worker this process still runs (a failed or interrupted build)."""
    with _LIVE_LOCK:
        procs = list(_LIVE)
    for proc in procs:
        if proc.poll() is None:
            proc.kill()


def remove_stale_temp() -> int:
    """Remove the temporary folders of CoACD runs whose build process is gone (a build
    killed with SIGKILL cannot clean up after itself). Returns how many were removed."""
    removed = 0
    for p in Path(tempfile.gettempdir()).glob(f"{TEMP_PREFIX}*-*"):
        pid = p.name[len(TEMP_PREFIX):].split("-", 1)[0]
        if pid.isdigit() and int(pid) != os.getpid() and not pid_alive(int(pid)):
            shutil.rmtree(p, ignore_errors=True)
            removed += 1
    return removed


def _run_isolated(job: Job, settings: dict, timeout_s: float, stop: threading.Event | None = None
                  ) -> tuple[list | None, str]:
    with tempfile.TemporaryDirectory(prefix=f"{TEMP_PREFIX}{os.getpid()}-") as tmp:
        src, dst = os.path.join(tmp, "in.npz"), os.path.join(tmp, "out.npz")
        np.savez(src, vertices=job.vertices, faces=job.faces, settings=np.array(json.dumps(settings)),
                 name=np.array(job.name))
        env = dict(os.environ, OMP_NUM_THREADS="1", DASHCAD_PARENT_PID=str(os.getpid()))
        with _LIVE_LOCK:  # started and registered at once: kill_workers sees every worker
            if stop is not None and stop.is_set():
                return None, "cancelled"
            proc = subprocess.Popen([sys.executable, "-m", "dashcad.export.coacd_worker", src, dst], env=env,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL)
            _LIVE.add(proc)
        try:
            checkpoint("coacd-running")
            try:
                _, err = proc.communicate(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.communicate()
                return None, f"CoACD timed out after {timeout_s:.0f} s"
        finally:
            with _LIVE_LOCK:
                _LIVE.discard(proc)
        if proc.returncode != 0 or not os.path.exists(dst):
            code = proc.returncode
            how = f"exit code {code}" + (f": killed by signal {-code}" if code is not None and code < 0 else "")
            tail = err.decode(errors="replace").strip().splitlines()[-1:] or [""]
            return None, f"CoACD failed ({how}) {tail[0][:200]}".strip()
        try:
            return _load_worker_output(Path(dst)), ""
        except cachefile.Damaged as e:
            return None, f"CoACD returned unusable hulls ({e})"
        except Exception as e:  # noqa: BLE001 - a garbled worker file
            return None, f"CoACD returned an unreadable file ({type(e).__name__})"


class Pending:
    """Decompositions running in the background (subprocesses waited on by threads);
    ``results()`` collects them, reporting progress as they finish."""

    def __init__(self, jobs, done, futures, pool, progress, warnings=None, stop=None, notes=None,
                 sampling=(0.2, 1500), fits: FitCache | None = None):
        self._jobs, self._done, self._futures, self._pool, self._progress = jobs, done, futures, pool, progress
        self.warnings: list[str] = warnings if warnings is not None else []  # damaged or unwritable cache
        self._stop = stop or threading.Event()
        self._notes, self._sampling = notes or {}, sampling
        self._fits = fits or FitCache(None, self.warnings)
        with _LIVE_LOCK:
            _PENDING.add(self)

    def cancel(self) -> None:
        """Stop: drop the queued jobs, kill the running workers and wait for their threads
        (which remove the workers' temporary folders)."""
        self._stop.set()
        for fut in self._futures:
            fut.cancel()
        kill_workers()
        self._pool.shutdown(wait=True, cancel_futures=True)
        with _LIVE_LOCK:
            _PENDING.discard(self)

    def results(self) -> dict[str, Result]:
        results = dict(self._done)
        total = len(self._futures)
        if self._progress:
            self._progress("collision", 0, total)
        for n, fut in enumerate(as_completed(self._futures), start=1):
            res = fut.result()
            results[res.name] = res
            if self._progress:
                self._progress("collision", n, total)
        self._pool.shutdown()
        with _LIVE_LOCK:
            _PENDING.discard(self)
        for job in self._jobs:
            r = results[job.name]
            if r.fit is None:
                holds = r.method in ("hull", "convex")  # the convex hull of the envelope's own vertices
                r.fit = self._fits.get(job, [v for v, _ in r.hulls], self._sampling,
                                       lambda r=r, job=job, holds=holds: measure(r.hulls, job, *self._sampling,
                                                                                 contains=holds), holds)
            r.excess_pct = r.fit.excess_pct
            if job.name in self._notes:
                r.note = "; ".join(n for n in (self._notes[job.name], r.note) if n)
        return results


def cancel_all() -> None:
    """Cancel every decomposition this process still runs (a failed or interrupted build,
    wherever it stopped)."""
    with _LIVE_LOCK:
        pending = list(_PENDING)
    for p in pending:
        p.cancel()
    kill_workers()


class Combined:
    """Several batches started at different times, collected as one; ``coacd`` is the
    CoACD configuration they ran with (None: convex hulls only)."""

    def __init__(self, batches: list[Pending], progress=None, coacd=None):
        self._batches, self._progress, self.coacd = batches, progress, coacd

    @property
    def warnings(self) -> list[str]:
        """Each cache problem once, in a fixed order."""
        return sorted({w for b in self._batches for w in b.warnings})

    def results(self) -> dict[str, Result]:
        total = sum(len(b._futures) for b in self._batches)
        done = 0
        if self._progress:
            self._progress("collision", 0, total)
        out = {}
        for b in self._batches:
            def step(stage, n, tot, base=done):
                if self._progress and n:
                    self._progress("collision", base + n, total)
            b._progress = step
            out.update(b.results())
            done += len(b._futures)
        return out


def measure(hulls, job: Job, spacing_mm: float = 0.2, max_samples: int = 1500, contains: bool = False) -> Fit:
    """The hulls against the job's envelope (``contains``: a hull of the envelope's own
    vertices, which holds all of it)."""
    solids = [hull(v) for v, _ in hulls]
    return fit(solids, solid64(job.vertices, job.faces), spacing_mm, max_samples, contains)


def sampling(covers_cfg) -> tuple[float, int]:
    """(spacing mm, max samples) of the deviation measurement."""
    return (covers_cfg.sample_spacing_mm, covers_cfg.max_samples) if covers_cfg is not None else (0.2, 1500)


def construct(jobs: list[Job], covers_cfg, fits: FitCache | None = None
              ) -> tuple[dict[str, Result], dict[str, str]]:
    """The jobs whose cover the check accepts (pruned, merged to the budget), and for the
    others that carry one, why it was rejected (fits measured once, through ``fits``)."""
    fits = fits or FitCache(None, [])
    accepted: dict[str, Result] = {}
    rejected: dict[str, str] = {}
    for job in jobs:
        if job.cover is None or covers_cfg is None:
            continue
        t0 = time.perf_counter()
        cover = job.cover.pruned().within(covers_cfg.max_pieces)
        measured = fits.get(job, [p.points for p in cover.pieces], sampling(covers_cfg),
                            lambda job=job, cover=cover: cover.measured(solid64(job.vertices, job.faces),
                                                                        *sampling(covers_cfg)))
        checked = cover.judged(measured, covers_cfg.deviation_mm, covers_cfg.volume_pct)
        if not checked.ok:
            rejected[job.name] = f"construction cover rejected: {checked.reason}"
            continue
        note = f"{len(cover)} piece{'s' if len(cover) > 1 else ''}" + (
            f", {cover.merged} merged to the budget" if cover.merged else "")
        note += f"; {cover.note}" if cover.note else ""
        accepted[job.name] = Result(job.name, cover.meshes(), "construct", time.perf_counter() - t0, False, note,
                                    fit=checked.fit, flexures=cover.flexures)
    return accepted, rejected


def start(jobs: list[Job], coacd_cfg, method: str = "coacd", n_jobs: int | None = None,
          cache_dir: Path | None = None, progress: Callable[[str, int, int], None] | None = None,
          covers_cfg=None) -> Pending:
    """Start decomposing every job; cached, convex and constructed ones are answered at
    once. ``method``: "construct" (checked covers, CoACD for the rest), "coacd" or "hull";
    ``covers_cfg``: the family's cover tolerances (None: covers are not used)."""
    settings = coacd_settings(coacd_cfg) if coacd_cfg is not None else {}
    cache = (cache_dir or default_cache_dir()) / "coacd"
    done: dict[str, Result] = {}
    notes: dict[str, str] = {}
    warnings: list[str] = []
    fits = FitCache(cache_dir or default_cache_dir(), warnings)
    if method == "construct":
        done, notes = construct(jobs, covers_cfg, fits)
        method = "coacd"  # CoACD (a hull without CoACD settings) for everything else
    todo: list[Job] = []
    for job in jobs:
        if job.name in done:
            continue
        coacd_wanted = method == "coacd" and coacd_cfg is not None
        if coacd_wanted:
            key = cache_key(job, settings, coacd_cfg.max_hulls)
            path = cache / f"{key}.npz"
            if path.is_file():
                try:
                    done[job.name] = Result(job.name, load_entry(path, key), "coacd", 0.0, True)
                    continue
                except (OSError, cachefile.Damaged) as e:  # healed: deleted, reported, recomputed
                    warnings.append(cachefile.heal(path, str(e), f"CoACD ({job.name})"))
        hv, hf = convex_hull(job.vertices)
        convex = mesh_volume(hv, hf) <= mesh_volume(job.vertices, job.faces) * 1.001
        if not coacd_wanted or convex:
            done[job.name] = Result(job.name, [(hv, hf)], "convex" if convex else "hull", 0.0, False)
            continue
        todo.append(job)

    stop = threading.Event()

    def work(job: Job) -> Result:
        t0 = time.perf_counter()
        if stop.is_set():
            return Result(job.name, [], "fallback", 0.0, False, "cancelled")
        hulls, err = _run_isolated(job, settings, coacd_cfg.timeout_s, stop)
        dt = time.perf_counter() - t0
        if hulls is None or not hulls:
            return Result(job.name, [convex_hull(job.vertices)], "fallback", dt, False,
                          (err or "CoACD returned no hulls") + "; used the convex hull")
        hulls = merge_to_budget(hulls, coacd_cfg.max_hulls)
        key = cache_key(job, settings, coacd_cfg.max_hulls)
        try:
            save_entry(cache / f"{key}.npz", key, hulls)
        except OSError as e:  # an unwritable cache only costs time, but say so
            warnings.append(f"cannot write the CoACD cache in {cache} ({e.strerror or e}): every build will "
                            "re-run CoACD; set --cache DIR (or $DASHCAD_CACHE) to a writable folder")
        return Result(job.name, hulls, "coacd", dt, False)

    if todo:
        remove_stale_temp()
        cachefile.remove_stale_temps(cache)
    workers = max(1, min(n_jobs or os.cpu_count() or 1, len(todo) or 1))
    pool = ThreadPoolExecutor(workers)
    pending = Pending(jobs, done, [], pool, progress, warnings, stop, notes,
                      sampling(covers_cfg), fits)  # registered before any job starts
    pending._futures.extend(pool.submit(work, job) for job in todo)
    return pending


def decompose(jobs: list[Job], coacd_cfg, method: str = "coacd", n_jobs: int | None = None,
              cache_dir: Path | None = None,
              progress: Callable[[str, int, int], None] | None = None, covers_cfg=None) -> dict[str, Result]:
    """Collision hulls for every job (by name)."""
    return start(jobs, coacd_cfg, method, n_jobs, cache_dir, progress, covers_cfg).results()
