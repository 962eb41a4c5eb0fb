"""Operators on points of a design space (float vectors, see :mod:`dashcad.search.space`):
sampling, crossover, mutation, distance and the interpolation path, all seeded through a
``numpy.random.Generator`` and all returning points inside the bounds.

Distances and the step size xi are measured in normalised units: every numeric range is
1 long, so millimetres and degrees weigh alike. A choice parameter counts 1 when two
points differ in it and switches half-way along an interpolation path.
"""

from __future__ import annotations

import math

import numpy as np

from dashcad.search.space import Space

METHODS = ("lhs", "uniform")


def snap(space: Space, x: np.ndarray) -> np.ndarray:
    """Round to each parameter's resolution (choices to an index), then clip to the bounds."""
    out = np.array(x, dtype=float)
    for i, p in enumerate(space.params):
        v = out[i]
        if not p.numeric:
            v = float(round(v))
        elif p.resolution:
            v = p.lo + round((v - p.lo) / p.resolution) * p.resolution
        out[i] = round(min(max(v, space.lower[i]), space.upper[i]), 9)
    return out


def inside(space: Space, x: np.ndarray) -> bool:
    return bool(np.all(x >= space.lower) and np.all(x <= space.upper))


def _numeric(space: Space) -> np.ndarray:
    return np.array([p.numeric for p in space.params])


def normalised(space: Space, x: np.ndarray) -> np.ndarray:
    """Numeric entries mapped to [0, 1] over their range (choices left as indices)."""
    lo, span = space.lower, np.array([max(p.span, 1e-12) for p in space.params])
    return np.where(_numeric(space), (np.asarray(x, dtype=float) - lo) / span, x)


def distance(space: Space, a: np.ndarray, b: np.ndarray) -> float:
    num = _numeric(space)
    ua, ub = normalised(space, a), normalised(space, b)
    d2 = float(np.sum((ua[num] - ub[num]) ** 2)) + float(np.sum(a[~num] != b[~num]))
    return math.sqrt(d2)


def sample(space: Space, n: int, rng: np.random.Generator, method: str = "lhs") -> np.ndarray:
    """``n`` points: uniform, or a Latin hypercube (each parameter's range cut into ``n``
    equal strata, one point in each, strata paired at random across parameters)."""
    if method not in METHODS:
        raise ValueError(f"unknown sampling method {method!r}")
    if method == "uniform":
        u = rng.random((n, space.dim))
    else:
        u = (np.argsort(rng.random((n, space.dim)), axis=0) + rng.random((n, space.dim))) / n
    return np.array([snap(space, _from_unit(space, row)) for row in u]).reshape(n, space.dim)


def _from_unit(space: Space, u: np.ndarray) -> np.ndarray:
    """A point from per-parameter fractions in [0, 1)."""
    out = np.empty(space.dim)
    for i, p in enumerate(space.params):
        if p.numeric:
            out[i] = p.lo + u[i] * (p.hi - p.lo)
        else:
            out[i] = min(int(u[i] * len(p.choices)), len(p.choices) - 1)
    return out


def crossover(space: Space, a: np.ndarray, b: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Element-wise random crossover: each parameter from ``a`` or ``b`` with equal odds."""
    take_a = rng.random(space.dim) < 0.5
    return snap(space, np.where(take_a, a, b))


def mutate(space: Space, x: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Uniform noise in [-theta_M, theta_M] on each numeric parameter, a switch to another
    choice with probability ``mutation``; clipped to the bounds (Algorithm 2, lines 5-7)."""
    out = np.array(x, dtype=float)
    noise = rng.uniform(-1.0, 1.0, space.dim)
    switch = rng.random(space.dim)
    pick = rng.random(space.dim)
    for i, p in enumerate(space.params):
        if p.numeric:
            out[i] += noise[i] * p.mutation
        elif switch[i] < p.mutation:
            others = [k for k in range(len(p.choices)) if k != int(round(x[i]))]
            out[i] = others[min(int(pick[i] * len(others)), len(others) - 1)]
    return snap(space, out)


def offspring(space: Space, a: np.ndarray, b: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """theta_new = clip(random_crossover(a, b) + n), n ~ U([-theta_M, theta_M])."""
    take_a = rng.random(space.dim) < 0.5
    return mutate(space, np.where(take_a, a, b), rng)


def nearest(space: Space, pool: list[np.ndarray], x: np.ndarray, rng: np.random.Generator | None = None) -> int:
    """Index of the pool point closest to ``x``; among equally close ones, one drawn with
    ``rng`` (the first without one)."""
    d = np.array([distance(space, p, x) for p in pool])
    ties = np.flatnonzero(d <= d.min() + 1e-12)
    return int(ties[0] if rng is None or len(ties) == 1 else ties[rng.integers(len(ties))])


def path(space: Space, a: np.ndarray, b: np.ndarray, step: float) -> list[np.ndarray]:
    """The stepping stones from ``a`` (excluded) to ``b`` (included, the last stone):
    theta <- theta + xi (b - theta) / |b - theta| until b is reached, the last step
    shorter (Algorithm 2, lines 12-13), each stone rounded to the resolution. Choices
    switch at the first stone past half-way; stones equal to the one before are dropped."""
    num = _numeric(space)
    ua, ub = normalised(space, a), normalised(space, b)
    d = float(np.linalg.norm((ub - ua)[num]))
    k = max(1, math.ceil(d / step - 1e-9)) if d > 0 else 1
    span = np.array([p.span for p in space.params])
    stones: list[np.ndarray] = []
    prev = np.array(a, dtype=float)
    for i in range(1, k + 1):
        t = 1.0 if i == k else i * step / d
        x = np.where(num, space.lower + (ua + t * (ub - ua)) * span, np.where(t >= 0.5, b, a))
        x = np.array(b, dtype=float) if i == k else snap(space, x)
        if not np.array_equal(x, prev):
            stones.append(x)
            prev = x
    return stones
