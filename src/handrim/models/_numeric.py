"""numpy <-> casadi helpers shared by the model classes (numpy in, numpy out)."""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np


def evaluate(fn: ca.Function, *args: Any) -> list[np.ndarray]:
    """Evaluate ``fn`` at numeric arguments; outputs as numpy arrays (column vectors flattened)."""
    res = fn(*[np.asarray(a, dtype=float) for a in args])
    if not isinstance(res, tuple | list):
        res = [res]
    out = []
    for r in res:
        a = np.array(r, dtype=float)
        out.append(a.ravel() if a.ndim == 2 and a.shape[1] == 1 else a)
    return out


def evaluate_series(fn: ca.Function, series: list[Any], constants: list[Any], order: list[str]) -> list[np.ndarray]:
    """Evaluate ``fn`` along a time series.

    ``series`` are (N, k) arrays (one row per sample), ``constants`` are fixed arrays; ``order``
    lists, for every input of ``fn``, ``"s"`` (next series) or ``"c"`` (next constant).
    Returns one array per output with the sample index first: (N, ...) .
    """
    arrs = [np.atleast_2d(np.asarray(s, dtype=float)) for s in series]
    N = arrs[0].shape[0]
    for a in arrs:
        if a.shape[0] != N:
            raise ValueError("all time series must have the same number of samples")
    fmap = fn.map(N)
    si, ci, args = iter(arrs), iter(constants), []
    for o in order:
        args.append(next(si).T if o == "s" else np.asarray(next(ci), dtype=float))
    res = fmap(*args)
    if not isinstance(res, tuple | list):
        res = [res]
    out = []
    for k, r in enumerate(res):
        a = np.array(r, dtype=float)
        rows, cols = fn.size_out(k)
        if cols == 1:
            out.append(a.T)  # (N, rows)
        else:
            out.append(a.reshape(rows, N, cols).transpose(1, 0, 2))
    return out
