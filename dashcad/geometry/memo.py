"""Memoised solids: a pure solid builder called again with the same inputs returns the
solid it built before, within one process. A worker building design after design (a
sweep, a search) then builds each distinct link, housing or pulley once, and a second
session of the same design (a score after its build) costs nothing.

Keys are *exact*: floats compare by their bits (0.0 and -0.0 differ), arrays by dtype,
shape and bytes, so a hit returns exactly what the builder would have returned (solids
are immutable). ``DASHCAD_MEMO=0`` turns memoisation off (for comparisons).
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import os
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any

import numpy as np


def exact_key(obj: Any) -> Hashable:
    """A hashable key equal only for bit-for-bit equal inputs."""
    if isinstance(obj, bool) or obj is None or isinstance(obj, str | int):
        return (type(obj).__name__, obj)
    if isinstance(obj, float | np.floating):
        return ("f", float(obj).hex())
    if isinstance(obj, enum.Enum):
        return ("e", type(obj).__qualname__, obj.value)
    if isinstance(obj, np.ndarray):
        return ("a", obj.dtype.str, obj.shape, obj.tobytes())
    if dataclasses.is_dataclass(obj):
        return _dataclass_key(obj)
    if isinstance(obj, tuple | list):
        return (type(obj).__name__,) + tuple(exact_key(v) for v in obj)
    if isinstance(obj, dict):
        return ("d",) + tuple(sorted((str(k), exact_key(v)) for k, v in obj.items()))
    if callable(obj):
        return ("c", id(obj))
    raise TypeError(f"no exact key for {type(obj).__name__}")


class ByIdentity:
    """Values computed from objects, kept with the objects themselves and found by their
    identity (an object kept cannot give its id to another), the least recently used
    dropped past ``maxsize``: for what is costly to compute from immutable objects that
    are not hashable (solids, arrays) or slow to hash (parameter trees)."""

    def __init__(self, maxsize: int):
        self.maxsize = maxsize
        self.store: OrderedDict[tuple[int, ...], tuple[tuple, Any]] = OrderedDict()

    def get(self, objs: tuple, compute: Callable[[], Any], keep: bool = True) -> Any:
        """The value computed from ``objs`` (computed now unless kept); ``keep=False``
        computes without keeping (objects that may still change)."""
        key = tuple(id(o) for o in objs)
        kept = self.store.get(key)
        if kept is not None and all(a is b for a, b in zip(kept[0], objs, strict=True)):
            self.store.move_to_end(key)
            return kept[1]
        value = compute()
        if keep:
            self.store[key] = (objs, value)
            if len(self.store) > self.maxsize:
                self.store.popitem(last=False)
        return value


# one design's parameters and layout are keyed by many builders
_KEYS = ByIdentity(256)


def _dataclass_key(obj: Any) -> Hashable:
    """A dataclass's key; a frozen one's is kept for the next key that holds it."""
    def key() -> Hashable:
        return (type(obj).__qualname__,) + tuple(exact_key(getattr(obj, f.name)) for f in dataclasses.fields(obj))
    return _KEYS.get((obj,), key, keep=type(obj).__dataclass_params__.frozen)


@dataclasses.dataclass
class Stats:
    hits: int = 0
    misses: int = 0


class Memo:
    """A least-recently-used store of built solids by key."""

    def __init__(self, maxsize: int):
        self.maxsize = maxsize
        self.store: OrderedDict = OrderedDict()
        self.stats = Stats()

    def get(self, key: Hashable, build: Callable[[], Any]) -> Any:
        if os.environ.get("DASHCAD_MEMO", "1") == "0":
            return build()
        if key in self.store:
            self.store.move_to_end(key)
            self.stats.hits += 1
            return self.store[key]
        self.stats.misses += 1
        value = build()
        self.store[key] = value
        if len(self.store) > self.maxsize:
            self.store.popitem(last=False)
        return value

    def clear(self) -> None:
        self.store.clear()
        self.stats = Stats()


# Two stores, so that the solids one design needs twice (its build, then its score) do not
# push out the few that many designs share (a housing per palm width, a link per length).
SOLIDS = Memo(48)  # recent designs' own solids
SHARED = Memo(384)  # solids shared across designs


def memoised(key: Callable[..., Hashable], shared: bool = False) -> Callable:
    """Decorate a pure builder: ``key(*args, **kwargs)`` names what its result depends on;
    ``shared`` for a solid that many designs have in common."""
    store = SHARED if shared else SOLIDS

    def wrap(fn: Callable) -> Callable:
        @functools.wraps(fn)
        def inner(*args, **kwargs):
            return store.get((fn.__module__, fn.__qualname__, key(*args, **kwargs)), lambda: fn(*args, **kwargs))
        return inner
    return wrap


def clear() -> None:
    SOLIDS.clear()
    SHARED.clear()
