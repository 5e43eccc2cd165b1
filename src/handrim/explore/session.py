"""The explorer's what-if engine: one built NLP, answers at any seat (no web code here).

:class:`SeatExplorer` solves the base scenario once when it starts, exactly as the predictive
stage does (:func:`handrim.predictive.solve.solve_scenario`: guess, mesh refinement,
verification); that builds the NLP, whose parameters are the seat offset and the time weight.
An answer at another seat (:meth:`SeatExplorer.at_seat`) is then

1. **reach**: a seat from which the arm cannot reach the rim at the start of the arc, or at its
   end for any torso angle, is ``infeasible`` with the reason — no solve;
2. **warm re-solve** of the same NLP at that seat (:func:`handrim.predictive.solve.resolve_at_seat`),
   from the nearest seat answered so far or solved by the sweep (primal and dual values, on that
   solution's mesh; the base seat to begin with), then the independent CVODES verification of the
   predictive stage. The sweep's solutions (``warm_library``, :func:`load_warm_library`: its
   verified seats on their final meshes, when its base mesh and time weight are this explorer's)
   put a start within half a grid step of any seat in the grid; the answer is still this
   explorer's own solve and verification. If the warm start does not converge, it is retried
   from the base solution;
3. **mesh refinement** when the solution converges but does not verify on its warm start's mesh
   (the mesh was refined for another seat): the predictive stage's refinement
   (:func:`handrim.predictive.solve.refine_solution`: split until the mesh tolerances are met,
   cut where a failing whole-horizon deviation starts, then tighten, warm from the previous
   round), verified again.

The figures of merit are those of ``summary.json`` (:func:`handrim.predictive.outputs.metrics`);
a seat's answer is kept, so returning to a seat shows the same answer at once. An answer that
did not verify is reported with the verifier's reason and no numbers are presented as a result.
Access is serialised by a lock: one NLP, one solve at a time.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from handrim.ocp import SolverOptions, TranscriptionCache
from handrim.ocp.collocation import OCPSolution
from handrim.predictive import outputs
from handrim.predictive.inputs import ReferencePush
from handrim.predictive.problem import P, ProblemInputs
from handrim.predictive.settings import ScenarioSettings, seat_offset_m
from handrim.predictive.solve import (
    ScenarioResult,
    refine_solution,
    resolve_at_seat,
    solve_scenario,
    verification_tolerances,
)

log = logging.getLogger(__name__)


class ExplorerError(RuntimeError):
    """The explorer cannot start (the base scenario did not solve and verify)."""


@dataclass
class SeatAnswer:
    """The answer at one seat (offsets in cm from the session's seat).

    ``status``: ``solved`` (optimal and verified), ``unverified``, ``failed``, ``infeasible``
    (unreachable seat), ``error``; ``push_time_s``/``peak_shoulder_torque_nm`` are set only when
    ``status == "solved"``. ``timing`` holds wall times (s): ``solve_s`` (IPOPT, warm),
    ``verify_s``, ``refine_s``, ``total_s``; and ``cpu_s``, the process's CPU time for the answer.
    """

    dx_cm: float
    dy_cm: float
    status: str
    reason: str
    push_time_s: float | None = None
    peak_shoulder_torque_nm: float | None = None
    mesh_intervals: int | None = None
    warm_from: str = ""
    trajectory: pd.DataFrame | None = None
    timing: dict[str, float] = field(default_factory=dict)
    source: OCPSolution | None = field(default=None, repr=False)  # the warm source for later seats
    final: OCPSolution | None = field(default=None, repr=False)  # the solution the numbers are of

    @property
    def verified(self) -> bool:
        return self.status == "solved"

    @property
    def seat_offset_cm(self) -> list[float]:
        return [self.dx_cm, self.dy_cm]

    def summary(self, label: str = "", subject: str = "") -> dict[str, Any]:
        """The fields of a ``summary.json`` the figures need (status, reason, seat, label)."""
        return {
            "status": self.status,
            "reason": self.reason,
            "seat_offset_cm": self.seat_offset_cm,
            "label": label,
            "subject": subject,
            "verified": self.verified,
        }


def seat_label(dx_cm: float, dy_cm: float) -> str:
    return f"({dx_cm:+g}, {dy_cm:+g}) cm"


class SeatExplorer:
    """The base scenario solved once, and answers at other seats on its NLP."""

    def __init__(
        self,
        inputs: ProblemInputs,
        settings: ScenarioSettings,
        reference: ReferencePush | None = None,
        subject: str = "",
        warm_library: dict[tuple[float, float], OCPSolution] | None = None,
    ):
        t0 = time.perf_counter()
        if settings.kind != "max_effort":
            log.info(
                "explorer base scenario %s is %s (fixed push time): the push time will not move",
                settings.name,
                settings.kind,
            )
        self.subject = subject
        self.inputs = inputs
        self.base: ScenarioResult = solve_scenario(inputs, settings, reference)
        if not self.base.ok:
            raise ExplorerError(
                f"base scenario {settings.name} at seat "
                f"{seat_label(*(100 * v for v in settings.seat_offset_m))}: "
                f"{self.base.status} — {self.base.reason}"
            )
        self.settings = self.base.settings
        self.label = self.settings.label or self.settings.name
        self.model = self.base.problem.model
        self.wheel_radius_m = float(inputs.session.wheel_radius_m)
        self._lock = threading.Lock()
        dx, dy = (round(100 * v, 6) for v in self.settings.seat_offset_m)
        self.base_seat_cm = (dx, dy)
        self._answers: dict[tuple[float, float], SeatAnswer] = {}
        self.warm_library = dict(warm_library or {})
        self.warm_library_note = f"{len(self.warm_library)} seats given" if warm_library else "none"
        #: the base problem's NLP on a mesh (the base mesh's is the base solve's; others are built
        #: once, for warm starts from the sweep's refined solutions)
        self.transcription = TranscriptionCache(
            self.base.problem.ocp, SolverOptions.from_dict(self.settings.solver), known=[self.base.transcription]
        )
        self._answers[self.base_seat_cm] = self._answer(
            dx, dy, "solved", self.base.reason, self.base.solution, self.base.solution, "cold (explorer start)", {}
        )
        self.startup_s = time.perf_counter() - t0

    # ------------------------------------------------------------------------------ answers
    def at_seat(self, dx_cm: float, dy_cm: float) -> SeatAnswer:
        """The answer at seat offset (dx, dy) cm (see the module docstring)."""
        key = (round(float(dx_cm), 6), round(float(dy_cm), 6))
        with self._lock:
            if key not in self._answers:
                c0 = time.process_time()
                ans = self._solve(*key)
                # CPU seconds of this process for the answer: about the wall time on an idle core
                ans.timing["cpu_s"] = time.process_time() - c0
                self._answers[key] = ans
            return self._answers[key]

    def _nearest_solved(self, key: tuple[float, float]) -> tuple[str, tuple[float, float], OCPSolution]:
        """The nearest seat with a converged solution: answered here (ties: the earliest answered)
        or, strictly nearer, solved by the sweep. Returns ``(whose, seat, solution)``."""
        best = None
        for k, a in self._answers.items():
            if a.source is None:
                continue
            d = math.hypot(k[0] - key[0], k[1] - key[1])
            if best is None or d < best[0] - 1e-12:
                best = (d, "seat", k, a.source)
        assert best is not None  # the base seat is always there
        for k, sol in self.warm_library.items():
            d = math.hypot(k[0] - key[0], k[1] - key[1])
            if d < best[0] - 1e-12:
                best = (d, "the sweep's seat", k, sol)
        return best[1], best[2], best[3]

    def _solve(self, dx: float, dy: float) -> SeatAnswer:
        t0 = time.perf_counter()
        timing: dict[str, float] = {}
        seat_m = seat_offset_m((dx, dy))
        whose, near_key, near = self._nearest_solved((dx, dy))
        warm_from = f"warm from {whose} {seat_label(*near_key)}"
        try:
            status, sol, rep, reason = resolve_at_seat(
                self.base, seat_m, warm_from=near, transcription=self.transcription(near.mesh)
            )
            solve_s = sol.solve_time if sol is not None else 0.0
            if status == "failed" and near_key != self.base_seat_cm:
                warm_from = (
                    f"warm from the base seat {seat_label(*self.base_seat_cm)} (from {seat_label(*near_key)}: {reason})"
                )
                status, sol, rep, reason = resolve_at_seat(self.base, seat_m, warm_from=self.base.solution)
                solve_s += sol.solve_time if sol is not None else 0.0
            timing["solve_s"] = solve_s
            if rep is None:  # infeasible (no solve), failed or error
                return self._answer(
                    dx,
                    dy,
                    status,
                    reason,
                    sol if sol is not None and sol.success else None,
                    None,
                    warm_from,
                    timing,
                    t0,
                )
            timing["verify_s"] = time.perf_counter() - t0 - solve_s  # and the reach check (ms)
            final = sol
            if rep.verified:
                status, reason = "solved", "optimal and verified"
            else:
                base_reason = "; ".join(rep.reasons)
                t2 = time.perf_counter()
                final, rep2, how = self._refine(sol, rep)
                timing["refine_s"] = time.perf_counter() - t2
                if rep2 is not None and rep2.verified:
                    status = "solved"
                    reason = (
                        f"optimal and verified after mesh refinement to {final.mesh.n_intervals} intervals "
                        f"(on the {sol.mesh.n_intervals}-interval mesh of its warm start: {base_reason})"
                    )
                else:
                    status = "unverified"
                    reason = (
                        f"{base_reason}; mesh refinement: {how}"
                        if rep2 is None
                        else "; ".join(rep2.reasons) + f" (after refinement to {final.mesh.n_intervals} intervals)"
                    )
            return self._answer(dx, dy, status, reason, sol, final, warm_from, timing, t0)
        except Exception as exc:  # numerical breakdown: shown as such, the explorer keeps running
            log.exception("seat %s: unexpected error", seat_label(dx, dy))
            return self._answer(dx, dy, "error", f"{type(exc).__name__}: {exc}", None, None, warm_from, timing, t0)

    def verify(self, sol: OCPSolution):
        return self.base.verifier.verify(sol, verification_tolerances(self.settings))

    def _refine(self, sol: OCPSolution, report=None):
        """Refine the mesh from ``sol`` (verified as ``report``) by the predictive stage's rule
        (:func:`handrim.predictive.solve.refine_solution`); returns ``(solution, verification or
        None, how it ended)``."""
        solver = SolverOptions.from_dict(self.settings.solver)
        return refine_solution(
            self.base.problem,
            self.settings,
            self.base.verifier,
            sol,
            solver,
            transcription=self.transcription(sol.mesh),
            report=report,
        )

    def _answer(
        self,
        dx: float,
        dy: float,
        status: str,
        reason: str,
        source: OCPSolution | None,
        final: OCPSolution | None,
        warm_from: str,
        timing: dict[str, float],
        t0: float | None = None,
    ) -> SeatAnswer:
        ans = SeatAnswer(dx, dy, status, reason, warm_from=warm_from, timing=timing, source=source, final=final)
        if final is not None and status in ("solved", "unverified"):
            pb = self.base.problem
            nv = outputs.node_values(pb, final)
            ans.trajectory = outputs.trajectory_table(pb, final, nv)
            ans.mesh_intervals = final.mesh.n_intervals
            if status == "solved":
                m = outputs.metrics(pb, final, nv)
                ans.push_time_s = float(m["push_time_s"])
                ans.peak_shoulder_torque_nm = float(m["peak_shoulder_torque_nm"])
        if t0 is not None:
            timing["total_s"] = time.perf_counter() - t0
        return ans

    def answered(self) -> list[SeatAnswer]:
        with self._lock:
            return list(self._answers.values())


def load_warm_library(sweep_dir: str | Path, config: dict, base: OCPSolution) -> tuple[dict, str]:
    """Warm starts from a sweep folder (``results/{subject}/sweep``): ``({(dx, dy) cm: solution},
    why)`` — each verified seat's final solution (refined mesh where it was refined). Empty, with
    the reason, when the folder is missing or its sweep was not made on ``base``'s mesh and time
    weight (another config or stale results: its solutions would start another problem)."""
    from handrim.sweep.outputs import BASE_JSON, BASE_NPZ, FINAL, GRID, read_doc
    from handrim.sweep.settings import SweepSettings
    from handrim.sweep.store import load_solutions

    folder = Path(sweep_dir)
    if not (folder / BASE_JSON).is_file() or not (folder / GRID).is_file():
        return {}, f"no sweep results in {folder}"
    doc = read_doc(folder / BASE_JSON, "base")
    settings = SweepSettings.from_config(config.get("sweep") or {})
    time_weight = float(base.p[P["time_weight"]])
    spec, base_sols, _meta = load_solutions(folder / BASE_NPZ)
    if spec.mesh() != base.mesh or not math.isclose(float(doc["time_weight"]), time_weight, rel_tol=1e-12):
        return {}, f"the sweep in {folder} was made on another base mesh or time weight"
    if list(doc["x_cm"]) != list(settings.x_cm) or list(doc["y_cm"]) != list(settings.y_cm):
        return {}, f"the sweep in {folder} has another grid than the config"
    grid = pd.read_csv(folder / GRID)
    solved = {(int(r.row), int(r.col)) for r in grid.itertuples() if r.status == "solved"}
    library: dict[tuple[float, float], OCPSolution] = {}
    others = [p for p in sorted(folder.glob("base/*.npz")) if p != folder / BASE_NPZ] + sorted(
        folder.glob("rows/*.npz")
    )
    for sols in [base_sols, *(load_solutions(p)[1] for p in others)]:
        for key, sol in sols.items():
            i, j = (int(v) for v in key.removesuffix(FINAL).split(","))
            if (i, j) not in solved or not sol.success:
                continue
            seat = tuple(float(v) for v in settings.seat(i, j))
            if key.endswith(FINAL) or seat not in library:
                library[seat] = sol
    return library, f"{len(library)} verified seats of the sweep in {folder}"


def load_grid(path: str | Path | None) -> pd.DataFrame | None:
    """The sweep's ``grid.csv`` (one row per seat), or ``None`` when it does not exist."""
    if path is None or not Path(path).is_file():
        return None
    from handrim.errors import InputError

    grid = pd.read_csv(path)
    missing = {"x_cm", "y_cm", "status", "push_time_s"} - set(grid.columns)
    if missing:
        raise InputError(path, f"not a sweep grid.csv (missing columns {', '.join(sorted(missing))})", line=1)
    return grid
