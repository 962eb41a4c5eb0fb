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


_KEYS: OrderedDict[int, tuple[Any, Hashable]] = OrderedDict()
KEYS_KEPT = 256


def _dataclass_key(obj: Any) -> Hashable:
    """A dataclass's key; a frozen one's is kept (with the object, so its id stays its
    own) for the next key that holds it: one design's parameters and layout are keyed by
    many builders."""
    frozen = type(obj).__dataclass_params__.frozen
    kept = _KEYS.get(id(obj)) if frozen else None
    if kept is not None and kept[0] is obj:
        return kept[1]
    key = (type(obj).__qualname__,) + tuple(exact_key(getattr(obj, f.name)) for f in dataclasses.fields(obj))
    if frozen:
        _KEYS[id(obj)] = (obj, key)
        if len(_KEYS) > KEYS_KEPT:
            _KEYS.popitem(last=False)
    return key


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
