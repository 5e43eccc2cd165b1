"""Continuation over seat offsets on one built NLP (docs/method.md §9).

The maximum-effort problem of the base scenario is built once per job (:class:`SeatSweep`):
the seat offset is an NLP parameter (``p`` = seat_dx, seat_dy, time_weight, velocity_stabilisation) and the mesh is the
final mesh of the base scenario's own refined solve, so every grid point is a re-solve of the
same NLP with another parameter value.

One point (:meth:`SeatSweep.solve_point`):

1. **Reach.** If the arm cannot reach the rim at the start of the arc, or at its end for any torso
   angle within bounds, the point is ``infeasible`` with the reason — a data point, no solve.
2. **Warm start** from the nearest solved seat (primal and dual values, IPOPT's
   ``warm_start_init_point``; ``start = warm:<seat>``). When it does not converge, the same
   source is continued to the seat in ``warm_substeps`` equal steps of the seat offset, each
   warm from the previous (``start = warm:<seat>/<steps>``).
3. **Cold restart** (``cold_restart``) when the warm start fails (IPOPT does not converge) or
   there is no solved seat to start from: a cold solve from the predictive stage's initial guess
   (``start = cold:0``). A warm start that converges but does not verify is a mesh question, not
   a branch question: it goes to step 7.
   Every solve of the sweep uses ``predictive.solver`` with ``sweep.solver`` on top (default: the
   monotone barrier update, which also avoids the adaptive update's occasional very expensive
   iterations on cold starts); cold starts are capped at ``cold_max_iter`` iterations, warm
   starts at ``warm_max_iter``.
4. **Multistarts** at fixed points (every ``stride``-th row and column from the base seat):
   ``starts`` cold solves, start 0 the predictive stage's initial guess (at the base seat, whose
   own solve started from that guess, the numbering starts at 1), start *k* > 0 the guess built for a push
   time drawn uniformly within ±``push_time_spread`` of the guess's and with constant
   activation torques drawn within ±``activation_spread`` of each joint's bounds added — both
   from ``numpy.random.default_rng(seed + k)``, so the perturbations are fixed.
5. **Verification** of every converged start: independent CVODES re-integration, per interval
   and over the whole horizon from the initial state, with every check of the predictive stage
   (``predictive.verification``: angle and speed deviations, position and velocity closure,
   objective quadrature, IPOPT status ``Solve_Succeeded``) — :class:`handrim.ocp.Verifier`.
6. **Acceptance.** The lowest objective among *verified* starts is accepted; its ``start`` is
   recorded. Objectives within ``branch_tolerance`` (relative) of each other count as the same
   optimum and the earliest start wins (the continuation's); two converged starts further apart
   mark a ``branch_switch`` — the continuation had followed another local optimum, and the lower
   one is taken from then on.
7. **Refinement** (``refine_unverified``): when no start verifies on the sweep mesh (the mesh was
   refined for the base seat, and the switching times move with the seat), the best converged
   start is refined as the predictive stage refines (split intervals until the mesh tolerances
   are met — in the first round also the intervals its failing horizon checks point at — cut or
   tighten while a deviation check fails, re-solve warm) and verified again
   (``start`` gets ``+refined``). The continuation
   itself stays on the sweep mesh: neighbours warm-start from the unrefined solution.

A point whose accepted result is not verified is ``unverified`` (or ``failed`` when no start
converged); its figures of merit are left empty in ``grid.csv`` and it is never plotted as a
solution.

The walk order and the choice of warm source are pure functions of the grid and of earlier
results, and IPOPT (MUMPS, one thread) is deterministic, so two runs give identical records.
"""

from __future__ import annotations

import copy
import logging
import math
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from handrim.ocp import Collocation, Mesh, OCPSolution, SolverOptions, TranscriptionCache
from handrim.ocp.verify import VerificationReport
from handrim.predictive import outputs
from handrim.predictive.actuators import JOINTS
from handrim.predictive.problem import InfeasibleScenario, ProblemInputs, PushProblem
from handrim.predictive.settings import ScenarioSettings, resolve_scenario, seat_offset_m
from handrim.predictive.solve import (
    CHECKS,
    classify_unsolved,
    initial_wheel_speed,
    interval_error_estimate,
    make_verifier,
    refine_solution,
    stabilised_cold_solve,
    verification_tolerances,
)
from handrim.sweep.settings import SweepSettings, label

log = logging.getLogger(__name__)

#: columns of grid.csv (one row per seat), in order
POINT_COLUMNS = [
    "row",
    "col",
    "x_cm",
    "y_cm",
    "status",
    "verified",
    "start",
    "reason",
    "cold_restart",
    "multistart",
    "n_starts",
    "n_verified_starts",
    "branch_switch",
    "objective_spread_rel",
    "refined",
    "mesh_intervals",
    "iterations",
    "objective",
    "push_time_s",
    "peak_shoulder_torque_nm",
    "peak_abs_torso_torque_nm",
    "peak_abs_shoulder_torque_nm",
    "peak_abs_elbow_torque_nm",
    "peak_abs_wrist_torque_nm",
    "fef_time_mean",
    "fef_impulse",
    "elbow_tdc_deg",
    "shoulder_hub_deg",
    "shoulder_hub_geometric_deg",
    "peak_tangential_force_n",
    "min_normal_force_n",
    "max_normal_force_n",
    # what both formulation families' costs maximise, and the credible family's acceptance
    # (docs/method.md §8.7: least tangential force over the last 90 % / its peak, largest |ω|/ωmax)
    "arc_deg",
    "mean_wheel_speed_rad_s",
    "min_tangential_ratio_last90",
    "max_speed_over_wmax",
    "peak_grip_moment_nm",
    # the verification checks of the accepted solution (values; tolerances in summary.json), as
    # in the predictive stage's summary.json; `verified` is true exactly when all of them passed
    "solver_status",
    *CHECKS,
    "failed_checks",
]
#: columns that only a verified point fills
METRIC_COLUMNS = POINT_COLUMNS[POINT_COLUMNS.index("push_time_s") : POINT_COLUMNS.index("solver_status")]
STATUSES = (
    "solved",
    "unverified",
    "solved_acceptable",
    "iteration_limit",
    "time_limit",
    "failed",
    "infeasible",
    "error",
)


def base_scenario_settings(pconf: dict, name: str, formulation: str = "thesis") -> ScenarioSettings:
    """The base scenario's settings for the sweep under ``formulation`` (the ten-times-weight
    check is the predictive stage's report, not repeated here)."""
    conf = copy.deepcopy(pconf)
    conf["time_weight_check_factor"] = 0.0
    settings = resolve_scenario(conf, name, formulation=formulation)
    if settings.kind != "max_effort":
        from handrim.errors import ConfigError

        raise ConfigError(f"sweep.base_scenario {name!r} is a {settings.kind} scenario; the sweep needs max_effort")
    return settings


@dataclass
class Attempt:
    """One start at one seat."""

    start: str
    solution: OCPSolution | None  # on the sweep mesh (the warm source for neighbours)
    status: str  # solved | unverified | failed | error
    reason: str
    verification: VerificationReport | None = None
    timing: dict[str, float] = field(default_factory=dict)

    @property
    def objective(self) -> float:
        return float(self.solution.objective) if self.solution is not None and self.solution.success else math.inf


@dataclass
class PointResult:
    """The outcome at one seat: the grid.csv record, the warm source for neighbours, timings."""

    record: dict[str, Any]
    source: OCPSolution | None = None
    final: OCPSolution | None = None
    timing: dict[str, Any] = field(default_factory=dict)

    @property
    def status(self) -> str:
        return self.record["status"]

    @property
    def key(self) -> tuple[int, int]:
        return int(self.record["row"]), int(self.record["col"])


def empty_record(row: int, col: int, x_cm: float, y_cm: float) -> dict[str, Any]:
    rec: dict[str, Any] = {c: None for c in POINT_COLUMNS}
    rec.update(
        row=row,
        col=col,
        x_cm=x_cm,
        y_cm=y_cm,
        verified=False,
        cold_restart=False,
        multistart=False,
        n_starts=0,
        n_verified_starts=0,
        branch_switch=False,
        refined=False,
        start="",
        reason="",
    )
    return rec


def check_columns(sol: OCPSolution | None, rep: VerificationReport | None) -> dict[str, Any]:
    """grid.csv's verification columns: the solver status, each check's measured value, the
    names of the failed checks (empty when verified)."""
    out: dict[str, Any] = {"solver_status": sol.status if sol is not None else None}
    if rep is not None:
        for c in rep.checks:
            if c.name != "solver_status":
                out[c.name] = c.value if math.isfinite(c.value) else None
        out["failed_checks"] = " ".join(rep.failed_checks)
    return out


def metrics_record(pb: PushProblem, sol: OCPSolution) -> dict[str, Any]:
    """The grid.csv figures of merit of a solution (see :func:`handrim.predictive.outputs.metrics`).

    ``peak_shoulder_torque_nm`` is the largest flexion-positive net shoulder torque (the quantity
    of the thesis's Table 5.2 and of the predictive seat table); ``peak_abs_*`` are max |net torque|.
    """
    m = outputs.metrics(pb, sol)
    peaks = m["peak_net_torque_nm"]
    tdc = m["elbow_angle_at_tdc_deg"]["trajectory"]
    return {
        "push_time_s": m["push_time_s"],
        "peak_shoulder_torque_nm": m["peak_shoulder_torque_nm"],
        "peak_abs_torso_torque_nm": peaks["torso"]["abs"],
        "peak_abs_shoulder_torque_nm": peaks["shoulder"]["abs"],
        "peak_abs_elbow_torque_nm": peaks["elbow"]["abs"],
        "peak_abs_wrist_torque_nm": peaks["wrist"]["abs"],
        "fef_time_mean": m["fef"]["time_mean"],
        "fef_impulse": m["fef"]["impulse"],
        "elbow_tdc_deg": tdc,
        "shoulder_hub_deg": m["shoulder_wheel_hub_angle_deg"]["thesis"],
        "shoulder_hub_geometric_deg": m["shoulder_wheel_hub_angle_deg"]["geometric"],
        "peak_tangential_force_n": m["peak_hand_force_n"]["tangential_max"],
        "min_normal_force_n": m["peak_hand_force_n"]["normal_min"],
        "max_normal_force_n": m["peak_hand_force_n"]["normal_max"],
        "arc_deg": m["arc_deg"],
        "mean_wheel_speed_rad_s": m["mean_wheel_speed_rad_s"],
        "min_tangential_ratio_last90": m["release"]["min_tangential_ratio"],
        "max_speed_over_wmax": m["joint_speed_over_wmax"]["max"],
        "peak_grip_moment_nm": m["peak_grip_moment_nm"],
    }


def variable_scales(ocp, mesh: Mesh) -> np.ndarray:
    """Scale of every NLP variable (``physical = scale · w``) in the order of
    :class:`~handrim.ocp.collocation.Collocation`'s decision vector: ``x(0)``, then states,
    controls and algebraics at each collocation point, then ``t_f`` when it is free."""
    n = mesh.n_intervals * mesh.degree
    parts = [ocp.x_scale, np.tile(np.concatenate([ocp.x_scale, ocp.u_scale, ocp.z_scale]), n)]
    if ocp.free_final_time:
        parts.append([ocp.tf_scale])
    return np.concatenate(parts).astype(float)


def rescaled(sol: OCPSolution, old_scales: np.ndarray, new_scales: np.ndarray) -> OCPSolution:
    """``sol`` expressed for an NLP whose variable scales changed (same mesh and constraints):
    the physical point is kept (``w' = w·s/s'``) and so are the bound multipliers' physical
    values (``λ' = λ·s'/s``), so a warm start from it is a true primal-dual warm start."""
    if np.array_equal(old_scales, new_scales):
        return sol
    ratio = old_scales / new_scales
    return replace(sol, w=sol.w * ratio, lam_x=sol.lam_x / ratio)


class SeatSweep:
    """The sweep's NLP (base scenario, sweep mesh), its verifier and the point procedure.

    ``inputs``/``scenario`` may differ from the workflow's (the sensitivity re-solves pass
    modified torque parameters or activation bounds); the mesh and the time weight are the
    base solve's.
    """

    def __init__(
        self, inputs: ProblemInputs, scenario: ScenarioSettings, settings: SweepSettings, mesh: Mesh, time_weight: float
    ):
        t0 = time.perf_counter()
        self.settings = settings
        self.pb = PushProblem(inputs, scenario)
        omega0, _src = initial_wheel_speed(self.pb.settings, None)
        self.pb.set_initial_wheel_speed(omega0)
        s = self.pb.settings
        self.mesh = mesh
        self.time_weight = float(time_weight)
        # every solve of the sweep: predictive.solver with sweep.solver on top; cold starts capped
        # (a cold start can wander: IPOPT's adaptive barrier update once spent 0.4 s per iteration)
        self.options = SolverOptions.from_dict({**(s.solver or {}), **settings.solver})
        self.cold_options = replace(self.options, max_iter=settings.cold_max_iter)  # for refined meshes
        self.tr = Collocation(self.pb.ocp, mesh, self.options)
        self.tr.prepare_warm()
        #: the NLP on a mesh: the sweep's own, or one built (and kept) for a refined mesh
        self.transcription = TranscriptionCache(self.pb.ocp, self.options, known=[self.tr])
        self.scales = variable_scales(self.pb.ocp, mesh)
        if self.scales.size != self.tr.n_variables:  # pragma: no cover - layout changed in handrim.ocp
            raise RuntimeError("variable_scales does not match the transcription's decision vector")
        self.tolerances = verification_tolerances(s)
        self.verifier = make_verifier(self.pb, s, mesh.degree)
        self.interval_errors = interval_error_estimate(self.verifier, s)
        self.mesh_cfg = dict(s.mesh)
        self.build_time_s = time.perf_counter() - t0

    # -------------------------------------------------------------------------- one start
    def params(self, x_cm: float, y_cm: float) -> np.ndarray:
        return self.pb.parameters(seat_offset_m=seat_offset_m((x_cm, y_cm)), time_weight=self.time_weight)

    def verify(self, sol: OCPSolution) -> VerificationReport:
        return self.verifier.verify(sol, self.tolerances)

    def _finish(self, start: str, sol: OCPSolution, timing: dict[str, float]) -> Attempt:
        timing["solve_s"] = sol.solve_time
        if not sol.success:
            status, reason = classify_unsolved(sol)
            return Attempt(start, sol, status, reason, timing=timing)
        t0 = time.perf_counter()
        rep = self.verify(sol)
        timing["verify_s"] = time.perf_counter() - t0
        if rep.verified:
            return Attempt(start, sol, "solved", "optimal and verified", rep, timing)
        return Attempt(start, sol, "unverified", "solved, not verified: " + "; ".join(rep.reasons), rep, timing)

    def warm(self, p: np.ndarray, source: OCPSolution, start: str) -> Attempt:
        """Warm start (primal + dual) from a solution, on that solution's mesh (the sweep mesh
        in the continuation; a refined one when the sensitivity step starts from a refined point)."""
        return self._finish(start, self._warm_solve(self.transcription(source.mesh), p, source), {"kind": "warm"})

    def _warm_solve(self, tr: Collocation, p: np.ndarray, source: OCPSolution) -> OCPSolution:
        """A warm start (primal + dual) capped at ``warm_max_iter`` iterations."""
        return tr.solve(p, warm=source, max_iter=self.settings.warm_max_iter)

    def warm_in_steps(self, p: np.ndarray, source: OCPSolution, start: str, n: int) -> Attempt:
        """Continuation to ``p`` in ``n`` equal parameter steps from the source's own parameters,
        each step warm from the previous one (a warm start that fails over the whole step often
        converges over half of it: the active set changes between the two seats)."""
        tr = self.transcription(source.mesh)
        cur, spent, iters = source, 0.0, 0
        for k in range(1, n):
            step = self._warm_solve(tr, source.p + (p - source.p) * (k / n), cur)
            spent += step.solve_time
            iters += max(step.iterations, 0)
            if not step.success:
                status, reason = classify_unsolved(step)
                return Attempt(
                    start, None, status, f"step {k} of {n}: {reason}", timing={"kind": "warm", "solve_s": spent}
                )
            cur = step
        last = self._warm_solve(tr, p, cur)
        # the attempt's iterations and time are the whole continuation's (grid.csv `iterations`)
        att = self._finish(start, replace(last, iterations=last.iterations + iters), {"kind": "warm"})
        att.timing["solve_s"] += spent
        return att

    def cold_guess(self, p: np.ndarray, k: int):
        """Start ``k`` of the multistart set (see the module docstring)."""
        s = self.pb.settings
        if k == 0:
            return self.pb.guess(p)
        ms = self.settings.multistart
        rng = np.random.default_rng(ms.seed + k)
        tf0 = s.final_time_s if s.final_time_s is not None else 0.35
        tf = tf0 * (1.0 + ms.push_time_spread * rng.uniform(-1.0, 1.0))
        lo, hi = s.final_time_bounds_s
        tf = float(np.clip(tf, lo, hi))
        saved = s.final_time_s
        try:  # the guess is built for a fixed push time; a free-time problem guesses 0.35 s
            s.final_time_s = tf
            g = self.pb.guess(p)
        finally:
            s.final_time_s = saved
        X = g.X.copy()
        for i, j in enumerate(JOINTS):
            a = self.pb.actuators[j]
            frac = ms.activation_spread * rng.uniform(-1.0, 1.0)
            offset = frac * (a.upper_nm if frac >= 0 else -a.lower_nm)
            X[8 + i, 1:] = np.clip(X[8 + i, 1:] + offset, a.lower_nm, a.upper_nm)
        return replace(g, X=X)

    def cold(self, p: np.ndarray, k: int) -> Attempt:
        start = f"cold:{k}"
        try:
            guess = self.cold_guess(p, k)
        except InfeasibleScenario as exc:
            return Attempt(start, None, "failed", f"no initial guess: {exc}", timing={"kind": "cold"})
        sol = stabilised_cold_solve(self.tr, p, guess, [], max_iter=self.settings.cold_max_iter)
        return self._finish(start, sol, {"kind": "cold"})

    def refine(
        self, p: np.ndarray, sol: OCPSolution, report: VerificationReport | None = None
    ) -> tuple[OCPSolution, VerificationReport | None, float]:
        """Refine the mesh from ``sol`` (verified as ``report``, if given) as the predictive stage
        does (:func:`handrim.predictive.solve.refine_solution`, cold-start iteration limit)."""
        t0 = time.perf_counter()
        sol = replace(sol, p=p)
        cur, rep, _how = refine_solution(
            self.pb,
            self.pb.settings,
            self.verifier,
            sol,
            self.cold_options,
            transcription=self.transcription(sol.mesh),
            report=report,
        )
        return cur, rep, time.perf_counter() - t0  # rep None: a re-solve failed, cur is that solve

    # -------------------------------------------------------------------------- one point
    def solve_point(
        self,
        row: int,
        col: int,
        sources: list[tuple[str, OCPSolution]],
        multistart: bool = False,
        prior: PointResult | None = None,
    ) -> PointResult:
        """The point procedure of the module docstring at grid index ``(row, col)``.

        ``sources``: warm sources in order of preference (the first is used). ``prior``: a result
        already obtained at this seat (e.g. by the base job's line); the point then only adds its
        multistarts (if any) and keeps the prior result unless a verified start beats it.
        """
        x_cm, y_cm = self.settings.seat(row, col)
        t_start = time.perf_counter()
        p = self.params(x_cm, y_cm)
        rec = empty_record(row, col, x_cm, y_cm)
        timing: dict[str, Any] = {"attempts": []}
        try:
            self.pb.check_reach(p)
        except InfeasibleScenario as exc:
            rec.update(status="infeasible", reason=str(exc))
            timing["total_s"] = time.perf_counter() - t_start
            return PointResult(rec, timing=timing)
        if prior is not None and not multistart:
            return prior
        try:
            return self._solve_point(rec, p, sources, multistart, prior, timing, t_start)
        except Exception as exc:  # numerical breakdown: a visible data point, not a crashed job
            log.exception("seat %s: unexpected error", label(x_cm, y_cm))
            rec.update(status="error", reason=f"{type(exc).__name__}: {exc}")
            timing["total_s"] = time.perf_counter() - t_start
            return PointResult(rec, timing=timing)

    def _solve_point(self, rec, p, sources, multistart, prior, timing, t_start) -> PointResult:
        attempts: list[Attempt] = []
        name, src = sources[0] if sources else (None, None)
        if prior is None and src is not None:
            attempts.append(self.warm(p, src, f"warm:{name}"))
        warm_converged = any(a.solution is not None and a.solution.success for a in attempts)
        n_steps = self.settings.warm_substeps
        # halve the step before going cold (not when the source is at this very parameter, e.g. the
        # sensitivity's re-solve of a seat from its own solution: step 1 would repeat the failure)
        if attempts and not warm_converged and n_steps > 1 and not np.array_equal(src.p, p):
            attempts.append(self.warm_in_steps(p, src, f"warm:{name}/{n_steps}", n_steps))
            warm_converged = attempts[-1].solution is not None and attempts[-1].solution.success
        ks: list[int] = []
        if multistart:
            # at the base seat start 0 would repeat the base solve's own guess: use 1, 2, …
            first = 1 if prior is not None and prior.record["start"] == "cold:base" else 0
            ks = list(range(first, first + self.settings.multistart.starts))
        elif not warm_converged and prior is None and self.settings.cold_restart:
            ks = [0]  # warm start failed (or no warm source): cold restart
        cold_restart = bool(attempts) and not warm_converged and bool(ks)
        for k in ks:
            attempts.append(self.cold(p, k))
        timing["attempts"] = [{"start": a.start, **a.timing} for a in attempts]

        # the prior result (if any) competes as a start of its own, with its sweep-mesh objective
        pool = list(attempts)
        if prior is not None:
            pool.insert(0, Attempt(prior.record["start"], prior.source, prior.status, prior.record["reason"]))
        converged = [a for a in pool if a.solution is not None and a.solution.success]
        verified = [a for a in pool if a.status == "solved"]
        objs = [a.objective for a in converged]
        spread = (max(objs) - min(objs)) / max(abs(min(objs)), 1e-300) if len(objs) > 1 else (0.0 if objs else None)
        tol = self.settings.branch_tolerance
        flags = {
            "cold_restart": cold_restart or bool(prior is not None and prior.record["cold_restart"]),
            "multistart": multistart,
            "n_starts": len(attempts) + (int(prior.record["n_starts"]) if prior is not None else 0),
            "n_verified_starts": sum(a.status == "solved" for a in attempts)
            + (int(prior.record["n_verified_starts"]) if prior is not None else 0),
            "objective_spread_rel": spread,
            "branch_switch": bool(spread is not None and spread > tol),
        }
        # objectives within the branch tolerance count as equal: the earliest start wins (the
        # prior, then the warm start, then cold 0, 1, …) so that the continuation is kept
        best_conv = _first_best(converged, tol)
        best_ver = _first_best(verified, tol)

        def keep_prior() -> PointResult:
            out = copy.deepcopy(prior.record)
            out.update(flags)
            timing["total_s"] = time.perf_counter() - t_start
            return PointResult(
                out, source=prior.source, final=prior.final, timing={**prior.timing, "multistart": timing}
            )

        lower_unverified = (
            best_conv is not None
            and best_conv.status != "solved"
            and (best_ver is None or best_conv.objective < best_ver.objective - tol * abs(best_ver.objective))
        )
        accepted = final = rep = None
        refined = False
        status, reason = "failed", (attempts[0].reason if attempts else "no start available")
        if lower_unverified and self.settings.refine_unverified:
            sol_r, rep_r, t_ref = self.refine(p, best_conv.solution, best_conv.verification)
            timing["refine_s"] = t_ref
            on_mesh = f"on the {self.mesh.n_intervals}-interval sweep mesh: {best_conv.reason}"
            if rep_r is not None and rep_r.verified:
                accepted, final, rep, refined = best_conv, sol_r, rep_r, True
                status = "solved"
                reason = f"optimal and verified after mesh refinement to {sol_r.mesh.n_intervals} intervals ({on_mesh})"
            elif best_ver is None:
                accepted, final, rep = best_conv, (sol_r if rep_r is not None else best_conv.solution), rep_r
                status = "unverified"
                reason = (
                    f"not verified after mesh refinement to {sol_r.mesh.n_intervals} intervals: "
                    + "; ".join(rep_r.reasons)
                    if rep_r is not None
                    else f"{on_mesh}; refinement failed: IPOPT {sol_r.status}"
                )
                if rep is None:
                    rep = best_conv.verification
        if accepted is None and best_ver is not None:
            if prior is not None and best_ver is pool[0]:
                return keep_prior()
            accepted, final, rep, status, reason = (
                best_ver,
                best_ver.solution,
                best_ver.verification,
                "solved",
                best_ver.reason,
            )
        elif accepted is None and best_conv is not None:
            if prior is not None and best_conv is pool[0]:
                return keep_prior()
            accepted, final, rep = best_conv, best_conv.solution, best_conv.verification
            status, reason = "unverified", best_conv.reason
        if accepted is None:
            if prior is not None:
                return keep_prior()
            rec.update(status="failed", reason=reason, **flags)
            timing["total_s"] = time.perf_counter() - t_start
            return PointResult(rec, timing=timing)
        rec.update(
            status=status,
            reason=reason,
            verified=status == "solved",
            start=accepted.start + ("+refined" if refined else ""),
            refined=refined,
            mesh_intervals=final.mesh.n_intervals,
            iterations=int(accepted.solution.iterations),
            objective=float(final.objective),
            **flags,
        )
        rec.update(check_columns(final, rep))
        if status == "solved":
            rec.update(metrics_record(self.pb, final))
        timing["total_s"] = time.perf_counter() - t_start
        return PointResult(rec, source=accepted.solution, final=final if status == "solved" else None, timing=timing)

    # ---------------------------------------------------------------------------- a line
    def walk(
        self,
        points: Iterable[tuple[int, int]],
        sources: dict[tuple[float, float], tuple[str, OCPSolution]],
        multistart: Callable[[int, int], bool] = lambda i, j: False,
        priors: dict[tuple[int, int], PointResult] | None = None,
        progress: Callable[[PointResult], None] | None = None,
    ) -> list[PointResult]:
        """Solve ``points`` in order, each warm from the nearest seat solved so far.

        ``sources`` maps seat offsets (cm) to ``(label, solution)`` and grows as the walk
        proceeds; the nearest source (Euclidean distance in cm) is used, ties going to the most
        recently added one.
        """
        priors = priors or {}
        results = []
        for i, j in points:
            x, y = self.settings.seat(i, j)
            order = sorted(
                enumerate(sources.items()), key=lambda e: (round(math.hypot(e[1][0][0] - x, e[1][0][1] - y), 9), -e[0])
            )
            cands = [v for _n, (pos, v) in order if pos != (x, y)]
            res = self.solve_point(i, j, cands[:1], multistart(i, j), priors.get((i, j)))
            if res.source is not None:
                sources.pop((x, y), None)  # re-inserted last: the most recent source wins ties
                sources[(x, y)] = (label(x, y), res.source)
            results.append(res)
            if progress:
                progress(res)
        return results


def _first_best(attempts: list[Attempt], tol: float) -> Attempt | None:
    """The first attempt whose objective is within ``tol`` (relative) of the lowest one."""
    if not attempts:
        return None
    low = min(a.objective for a in attempts)
    return next(a for a in attempts if a.objective <= low + tol * abs(low))


def walk_order(n: int, centre: int) -> list[int]:
    """Indices ``centre, centre+1, …, n-1, centre-1, …, 0`` (outward from the centre, up first)."""
    return list(range(centre, n)) + list(range(centre - 1, -1, -1))
