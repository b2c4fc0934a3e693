"""A few read-only results kept per exact key (a small, bounded per-process cache).

Used where every design of a study asks for the same derived arrays again (the trigonometric
matrices of a Fourier series or of the harmonic guess at the same times over the same period,
the Lagrange bases of the solution samples): the key is everything the arrays depend on, exactly
(floats and the bytes of the time arrays), so a hit returns the numbers a fresh computation
would give. The arrays are made read-only; the oldest entry goes first when the cache is full.
"""

from __future__ import annotations

from typing import Callable, Hashable

import numpy as np


class Kept:
    """At most ``size`` results (tuples of arrays, or one array) per key."""

    def __init__(self, size: int = 8):
        self.size = int(size)
        self._items: dict = {}

    def get(self, key: Hashable | None, make: Callable):
        """The result kept for ``key``, else ``make()`` (kept unless ``key`` is None)."""
        if key is None:
            return make()
        hit = self._items.get(key)
        if hit is None:
            hit = make()
            for a in (hit if isinstance(hit, tuple) else (hit,)):
                if isinstance(a, np.ndarray):
                    a.setflags(write=False)
            if len(self._items) >= self.size:
                try:  # another thread may have evicted it first: a cache, nothing lost
                    self._items.pop(next(iter(self._items)), None)
                except (StopIteration, RuntimeError):
                    pass
            self._items[key] = hit
        return hit

    def clear(self) -> None:
        self._items.clear()

    def __len__(self) -> int:
        return len(self._items)
