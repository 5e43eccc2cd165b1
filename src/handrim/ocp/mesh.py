"""Meshes for Legendre–Gauss–Radau collocation and error-driven h-refinement.

A :class:`Mesh` is a partition of the normalised horizon ``[0, 1]`` into intervals, each carrying
``degree`` Radau collocation points (the interval's right end is one of them). Refinement
(:func:`refine`) re-solves on finer meshes until the per-interval error estimate — the deviation
between the collocation states and an independent re-integration of the optimal controls across
each interval (see :func:`handrim.ocp.verify.interval_errors`) — is below a tolerance, or until a
budget of intervals or rounds is spent. Every round is recorded in the history.

Splitting rule: an interval with error ``e > tol`` is cut into
``n = clip(ceil((e / tol) ** (1 / (degree + 1))), 2, max_split)`` equal parts (the local error of
Radau collocation at the stage points scales like ``h ** (degree + 1)``). When the budget would be
exceeded, the intervals with the largest errors are split first.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field

import casadi as ca
import numpy as np


def normalised_fractions(f) -> tuple[float, ...]:
    """``f`` scaled to sum to 1 — unless it already does to within round-off, then unchanged.

    Idempotent: dividing by the sum leaves a vector whose (correctly rounded, ``math.fsum``) sum
    is within a few ulps of 1, which the test accepts, so ``Mesh(m.fractions) == m`` exactly.
    (Always dividing, as before, moved the last bit in about two thirds of random cases, and a
    mesh that compares unequal turns a warm start into a cold one.) Fractions that are already
    normalised — ``Mesh.uniform``, ``split``, a mesh read back from a file — are kept bit for bit.
    """
    f = np.asarray(f, dtype=float)
    tol = 4.0 * f.size * np.finfo(float).eps
    for _ in range(4):  # one division suffices in practice; the loop only guards the tolerance
        if abs(math.fsum(f) - 1.0) <= tol:
            break
        f = f / math.fsum(f)
    return tuple(float(v) for v in f)


@dataclass(frozen=True)
class Mesh:
    """Interval lengths as fractions of the horizon (summing to 1) and the collocation degree."""

    fractions: tuple[float, ...]
    degree: int = 3

    def __post_init__(self):
        f = np.asarray(self.fractions, dtype=float)
        if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)) or np.any(f <= 0):
            raise ValueError("mesh fractions must be a non-empty list of positive numbers")
        object.__setattr__(self, "fractions", normalised_fractions(f))
        if self.degree < 1:
            raise ValueError("collocation degree must be >= 1")

    @classmethod
    def uniform(cls, n_intervals: int, degree: int = 3) -> Mesh:
        return cls(tuple([1.0 / n_intervals] * int(n_intervals)), int(degree))

    @property
    def n_intervals(self) -> int:
        return len(self.fractions)

    @property
    def breakpoints(self) -> np.ndarray:
        """Normalised mesh points ``0 = s_0 < … < s_N = 1``."""
        b = np.concatenate([[0.0], np.cumsum(self.fractions)])
        b[-1] = 1.0
        return b

    @property
    def tau(self) -> np.ndarray:
        """Radau collocation points in ``(0, 1]`` of one interval."""
        return np.asarray(ca.collocation_points(self.degree, "radau"), dtype=float)

    def node_positions(self) -> np.ndarray:
        """Normalised times of every state node: 0, then each interval's collocation points."""
        b = self.breakpoints
        f = np.asarray(self.fractions)
        inner = (b[:-1, None] + f[:, None] * self.tau[None, :]).reshape(-1)
        return np.concatenate([[0.0], inner])

    def split(self, parts: Sequence[int]) -> Mesh:
        """Cut interval ``k`` into ``parts[k]`` equal pieces (1 = unchanged)."""
        if len(parts) != self.n_intervals:
            raise ValueError("one entry per interval expected")
        new: list[float] = []
        for frac, n in zip(self.fractions, parts):
            new.extend([frac / int(n)] * int(n))
        return Mesh(tuple(new), self.degree)


def split_counts(errors: np.ndarray, tol: float, degree: int, max_intervals: int, max_split: int = 4) -> np.ndarray:
    """How many pieces each interval is cut into (see the module docstring)."""
    errors = np.asarray(errors, dtype=float)
    parts = np.ones(errors.size, dtype=int)
    bad = np.where(~np.isfinite(errors) | (errors > tol))[0]
    if bad.size == 0:
        return parts
    ratio = np.where(np.isfinite(errors[bad]), errors[bad] / tol, 1e6)
    want = np.clip(np.ceil(ratio ** (1.0 / (degree + 1))), 2, max_split).astype(int)
    budget = max_intervals - errors.size
    order = np.argsort(-np.where(np.isfinite(errors[bad]), errors[bad], np.inf), kind="stable")
    for i in order:
        extra = min(want[i] - 1, budget)
        if extra <= 0:
            break
        parts[bad[i]] += extra
        budget -= extra
    return parts


@dataclass
class MeshRound:
    """One round of mesh refinement, as recorded in the history. ``max_error`` is in the units of
    the error estimate (the push problem passes multiples of its tolerances), ``tolerance`` the
    tolerance it was compared with in this round."""

    round: int
    n_intervals: int
    n_variables: int
    n_constraints: int
    status: str
    success: bool
    ipopt_iterations: int
    objective: float | None
    max_error: float | None
    intervals_above_tol: int | None
    tolerance: float
    build_time_s: float
    solve_time_s: float
    error_time_s: float
    note: str = ""

    def to_dict(self, timing: bool = True) -> dict:
        d = asdict(self)
        if not timing:
            for key in ("build_time_s", "solve_time_s", "error_time_s"):
                d.pop(key)
        return d


@dataclass(frozen=True)
class SplitRequest:
    """An ``accept`` hook's answer that names the intervals to cut (``parts[k]`` pieces each, 1 =
    keep) instead of tightening the tolerance (see :func:`refine`)."""

    parts: np.ndarray
    note: str = ""


def targeted_split_counts(
    shares: np.ndarray, target: float, degree: int, max_split: int = 4, already: np.ndarray | None = None
) -> np.ndarray:
    """The fewest further cuts so that the shares of an error sum to at most ``target``.

    ``shares[k]`` is interval ``k``'s share of a whole-solution error (e.g.
    :func:`handrim.ocp.verify.horizon_error_contributions`); ``already[k]``: the pieces the interval
    is cut into anyway (e.g. by the tolerance rule, :func:`split_counts`; default 1). Cutting an
    interval into ``p`` pieces is taken to divide its share by ``p ** (degree + 1)`` (the
    stage-point error order; the interval-end error of Radau collocation falls faster, as
    ``h ** (2·degree − 1)``). The largest remaining shares are cut first, each into the fewest
    pieces (2 … ``max_split``) that bring it to at most ``target`` / (2 × the number cut). Returns
    the pieces per interval (at least ``already``); ``already`` itself when the shares then sum to
    at most ``target``, or when they are not finite (nothing to aim at).
    """
    shares = np.asarray(shares, dtype=float)
    parts = np.ones(shares.size, dtype=int) if already is None else np.asarray(already, dtype=int).copy()
    if shares.size == 0 or not np.all(np.isfinite(shares)):
        return parts
    left = shares / parts.astype(float) ** (degree + 1)
    total = left.sum()
    if total <= target:
        return parts
    order = np.argsort(-left, kind="stable")
    for n in range(1, shares.size + 1):
        cut = order[:n]
        if total - left[cut].sum() * (1.0 - 2.0 ** -(degree + 1)) <= target:
            break
    per_cut = target / (2.0 * n)
    want = np.ceil(parts[cut] * (left[cut] / per_cut) ** (1.0 / (degree + 1)))
    parts[cut] = np.clip(want, 2 * parts[cut], max(max_split, 2)).astype(int)
    return parts


def _unmet(max_err: float, tol: float) -> str:
    """What a refinement that stopped unconverged had still to meet."""
    return f"error {max_err:.2e} > tolerance {tol:.2e}" if max_err > tol else "the whole-solution check failed"


@dataclass
class RefinementResult:
    solution: object  # OCPSolution of the last round
    transcription: object  # the Collocation of the last round
    history: list[MeshRound] = field(default_factory=list)
    converged: bool = False
    reason: str = ""
    tolerance: float = 0.0  # the (possibly tightened) tolerance of the last round


def refine(
    make_transcription: Callable[[Mesh], object],
    mesh: Mesh,
    p,
    guess,
    interval_errors: Callable[[object], np.ndarray],
    tol: float,
    max_intervals: int,
    max_rounds: int,
    max_split: int = 4,
    first_solve: Callable[[object, object, object], object] | None = None,
    accept: Callable[[object], float | SplitRequest | None] | None = None,
    start: tuple[object, object] | None = None,
    first_split: np.ndarray | None = None,
) -> RefinementResult:
    """Solve, estimate per-interval errors, split, re-solve (warm from the previous round).

    ``make_transcription(mesh)`` returns a :class:`~handrim.ocp.collocation.Collocation`;
    ``interval_errors(solution)`` returns one error per interval (the same measure the
    verification uses). ``first_solve(transcription, p, guess)`` replaces the plain cold solve of
    the first round (e.g. a continuation in a parameter); later rounds start from the previous
    round's solution.

    Once every interval's error is at most ``tol``, ``accept(solution)`` (if given) judges the
    solution as a whole — e.g. by a whole-horizon re-integration, whose error the local
    estimate does not bound: it returns ``None`` to accept, or a factor ``f > 1``; the tolerance
    becomes the round's error divided by ``f`` and refinement goes on — or a :class:`SplitRequest`: those intervals
    are cut as well (the tolerance unchanged) and refinement goes on. Stops when accepted
    (converged), when a solve fails, or when ``max_rounds``/``max_intervals`` is reached (not
    converged; reason said). ``start = (transcription, solution)``: a solution already computed on
    ``mesh`` (round 1 then only estimates its errors); ``first_split``: pieces per interval already
    asked for that solution by a whole-solution check the caller made (``accept`` is then not
    called in round 1; a request that cuts nothing is ignored). A request that would exceed
    ``max_intervals`` is dropped (the tolerance split alone is made).
    """
    if first_split is not None and np.shape(first_split) != (mesh.n_intervals,):
        raise ValueError(f"first_split has {np.size(first_split)} entries for a mesh of {mesh.n_intervals} intervals")
    history: list[MeshRound] = []
    solution = transcription = None
    reason = ""
    converged = False
    for rnd in range(1, max_rounds + 1):
        t0 = time.perf_counter()
        if rnd == 1 and start is not None:
            transcription, solution = start
            build = 0.0
        else:
            transcription = make_transcription(mesh)
            build = time.perf_counter() - t0
        if rnd == 1 and start is not None:
            pass
        elif rnd == 1 and first_solve is not None:
            solution = first_solve(transcription, p, guess)
        else:
            solution = transcription.solve(p, guess, warm_primal=rnd > 1)
        t1 = time.perf_counter()
        errors = interval_errors(solution) if solution.success else None
        max_err = float(np.max(errors)) if errors is not None else None
        round_tol = tol
        note = ""
        request = None
        if rnd == 1 and start is not None and first_split is not None and np.any(np.asarray(first_split) > 1):
            request = np.asarray(first_split, dtype=int)
            note = f"whole-solution check of the start: {int(np.sum(request > 1))} interval(s) cut"
        elif max_err is not None and max_err <= tol and accept is not None:
            factor = accept(solution)
            if isinstance(factor, SplitRequest):
                request, note = np.asarray(factor.parts, dtype=int), factor.note
                if request.shape != (mesh.n_intervals,) or not np.any(request > 1):
                    raise ValueError("accept() returned a SplitRequest that cuts no interval of this mesh")
            elif factor is not None:
                if not factor > 1:
                    raise ValueError("accept() must return None or a tightening factor > 1")
                # relative to the error reached (not the tolerance it met), so that the next round
                # always refines: a solution that failed the check is never declared converged
                tol = min(tol, max_err) / float(factor)
                note = f"whole-solution check failed: tolerance = this round's error / {factor:.3g}"
        err_time = time.perf_counter() - t1
        n_bad = int(np.sum(~(errors <= round_tol))) if errors is not None else None
        history.append(
            MeshRound(
                rnd,
                mesh.n_intervals,
                transcription.n_variables,
                transcription.n_constraints,
                solution.status,
                solution.success,
                solution.iterations,
                solution.objective if solution.success else None,
                max_err,
                n_bad,
                round_tol,
                build,
                solution.solve_time,
                err_time,
                note,
            )
        )
        if not solution.success:
            reason = f"NLP solve failed in mesh round {rnd}: {solution.reason}"
            break
        if max_err is not None and max_err <= tol and request is None:
            converged = True
            reason = f"mesh error {max_err:.2e} <= tolerance {tol:.2e} after {rnd} round(s)"
            break
        if rnd == max_rounds:
            reason = f"mesh round budget ({max_rounds}) spent; {_unmet(max_err, tol)}"
            break
        parts = split_counts(errors, tol, mesh.degree, max_intervals, max_split)
        if request is not None:
            wanted = np.maximum(parts, request)
            if int(wanted.sum()) <= max_intervals:
                parts = wanted
        if np.all(parts == 1):
            reason = f"mesh interval budget ({max_intervals}) reached; {_unmet(max_err, tol)}"
            break
        mesh = mesh.split(parts)
        guess = solution
    return RefinementResult(solution, transcription, history, converged, reason, tol)
