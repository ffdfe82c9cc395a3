"""Observation and action spaces: gymnasium.spaces when gymnasium is importable, else the same
few spaces in plain Python (Box, MultiBinary, Dict) with shape, dtype, sample(), contains() and seed().
"""

import numpy as np

try:
    from gymnasium import spaces as _gym_spaces
except ImportError:
    _gym_spaces = None


class _Space:
    def __init__(self, shape, dtype):
        self.shape = None if shape is None else tuple(shape)
        self.dtype = None if dtype is None else np.dtype(dtype)
        self._rng = np.random.default_rng()

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]


class Box(_Space):
    """Arrays of one shape and dtype with every entry in [low, high] (bounds may be infinite)."""

    def __init__(self, low, high, shape=None, dtype=np.float64):
        if shape is None:
            shape = np.broadcast(np.asarray(low), np.asarray(high)).shape
        super().__init__(shape, dtype)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and np.can_cast(x.dtype, self.dtype, "same_kind") and bool(
            np.all(x >= self.low) and np.all(x <= self.high))

    def sample(self):
        if np.issubdtype(self.dtype, np.integer):
            low = np.maximum(self.low, np.iinfo(np.int32).min)
            high = np.minimum(self.high, np.iinfo(np.int32).max)
            return self._rng.integers(low, high, endpoint=True, size=self.shape).astype(self.dtype)
        low = np.where(np.isfinite(self.low), self.low, -1.0)
        high = np.where(np.isfinite(self.high), self.high, low + 2.0)
        return self._rng.uniform(low, high, size=self.shape).astype(self.dtype)

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


class MultiBinary(_Space):
    """Arrays of n zeros and ones (or booleans)."""

    def __init__(self, n):
        super().__init__((n,), np.int8)
        self.n = n

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all((x == 0) | (x == 1)))

    def sample(self):
        return self._rng.integers(0, 2, size=self.shape).astype(np.int8)

    def __repr__(self):
        return f"MultiBinary({self.n})"


class Dict(_Space):
    """A dict of named spaces."""

    def __init__(self, spaces):
        super().__init__(None, None)
        self.spaces = dict(spaces)

    def __getitem__(self, key):
        return self.spaces[key]

    def keys(self):
        return self.spaces.keys()

    def contains(self, x):
        return isinstance(x, dict) and set(x) == set(self.spaces) and all(s.contains(x[k]) for k, s in self.spaces.items())

    def sample(self):
        return {k: s.sample() for k, s in self.spaces.items()}

    def seed(self, seed=None):
        for i, s in enumerate(self.spaces.values()):
            s.seed(None if seed is None else seed + i)
        return [seed]

    def __repr__(self):
        return "Dict(" + ", ".join(f"{k}: {s!r}" for k, s in self.spaces.items()) + ")"


if _gym_spaces is not None:
    Box, MultiBinary, Dict = _gym_spaces.Box, _gym_spaces.MultiBinary, _gym_spaces.Dict  # noqa: F811

__all__ = ["Box", "Dict", "MultiBinary"]
