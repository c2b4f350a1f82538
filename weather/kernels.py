"""The run-length and next-event kernels behind events, windows and the simulation.

Three vectorised primitives (no Python loop over steps), shared so that "the next step where
X holds" means the same thing everywhere (docs/methods.md 1, 2.5, 6):

* :func:`runs`: run-length encoding of a 1-D array.
* :func:`next_index`: for each step, the first step at or after it where a flag holds
  (a reverse running minimum).
* :func:`run_remaining`: for each step, how many consecutive steps from it on hold a flag
  (the calm run left at ``t``; 0 where it does not hold).
* :func:`window_begins`: the sorted steps at which ``n`` consecutive flagged steps begin
  (one difference of a cumulative sum).
"""

from __future__ import annotations

import numpy as np

__all__ = ["runs", "next_index", "run_remaining", "window_begins", "index_dtype"]


def index_dtype(n: int) -> type[np.signedinteger]:
    """int32 for arrays shorter than 2**31 - 1 steps (half the memory traffic), else int64."""
    return np.int32 if n < 2**31 - 1 else np.int64


def runs(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run-length encoding: ``(starts, lengths, values)`` of the maximal runs of equal values."""
    x = np.asarray(x)
    n = x.size
    if n == 0:
        e = np.array([], dtype=np.int64)
        return e, e, x[:0]
    change = np.flatnonzero(x[1:] != x[:-1]) + 1
    starts = np.concatenate(([0], change)).astype(np.int64)
    lengths = np.diff(np.concatenate((starts, [n]))).astype(np.int64)
    return starts, lengths, x[starts]


def next_index(flag: np.ndarray) -> np.ndarray:
    """For each ``t``, the smallest ``j >= t`` with ``flag[j]`` (``len(flag)`` if none)."""
    n = flag.size
    dtype = index_dtype(n)
    idx = np.where(flag, np.arange(n, dtype=dtype), dtype(n))
    return np.minimum.accumulate(idx[::-1])[::-1]


def run_remaining(flag: np.ndarray) -> np.ndarray:
    """Consecutive steps from ``t`` on where ``flag`` holds (0 where ``flag[t]`` is False)."""
    t = np.arange(flag.size, dtype=index_dtype(flag.size))
    return next_index(~np.asarray(flag, dtype=bool)) - t


def window_begins(flag: np.ndarray, n_steps: int, cumsum: np.ndarray | None = None) -> np.ndarray:
    """Sorted steps ``s`` with ``flag[s .. s + n_steps - 1]`` all True.

    ``cumsum`` may pass ``cw`` with ``cw[0] = 0`` and ``cw[t] = sum(flag[:t])`` when the caller
    already holds it (length ``len(flag) + 1``).
    """
    n = flag.size
    if n_steps <= 0:
        return np.arange(n, dtype=np.int64)
    if n_steps > n:
        return np.zeros(0, dtype=np.int64)
    cw = cumsum
    if cw is None:
        cw = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(flag, out=cw[1:])
    return np.flatnonzero(cw[n_steps:] - cw[:-n_steps] == n_steps)
