"""Solve one scenario end to end: pose, guess, refine the mesh, verify, check, summarise.

Outcome vocabulary (``ScenarioResult.status``):

``solved``      IPOPT succeeded on the final mesh and the solution passed verification;
``unverified``  IPOPT succeeded but the re-integration check failed (reason given);
``failed``      IPOPT did not converge (its status is the reason);
``infeasible``  the scenario cannot be posed — the hand cannot reach the rim from this seat at
                the start, or at the end of the arc for any torso angle;
``error``       an unexpected exception while solving (message kept).

Only ``solved`` results are plotted as solutions; every other status is reported as such, and
the stage still writes its files so the rest of the workflow runs.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from handrim.ocp import Collocation, Mesh, RefinementResult, SolverOptions, Verifier, jit, refine
from handrim.ocp.collocation import OCPSolution
from handrim.ocp.verify import VerificationReport
from handrim.predictive.inputs import ReferencePush
from handrim.predictive.problem import InfeasibleScenario, ProblemInputs, PushProblem
from handrim.predictive.settings import ScenarioSettings

log = logging.getLogger(__name__)


@dataclass
class ScenarioResult:
    name: str
    settings: ScenarioSettings
    status: str
    reason: str
    problem: PushProblem | None = None
    solution: OCPSolution | None = None
    verification: VerificationReport | None = None
    refinement: RefinementResult | None = None
    initial_wheel_speed: float | None = None
    initial_wheel_speed_source: str = ""
    time_weight_check: dict[str, Any] | None = None
    timing: dict[str, float] = field(default_factory=dict)
    transcription: Collocation | None = None
    verifier: Verifier | None = None            # built once, reused by resolve_at_seat

    @property
    def ok(self) -> bool:
        return self.status == "solved"


def initial_wheel_speed(settings: ScenarioSettings, reference: ReferencePush | None) -> tuple[float, str]:
    """The prescribed initial wheel speed (rad/s) and where it came from."""
    v = settings.initial_wheel_speed
    if v == "rest":
        return 0.0, "rest"
    if v == "reference":
        if reference is not None:
            return reference.initial_wheel_speed(), f"reference push ({reference.path.name})"
        return settings.fallback_wheel_speed_rad_s, (
            "reference push not available: fallback_wheel_speed_rad_s of the config (SPEC §6 value)")
    return float(v), "config value"


def solve_scenario(inputs: ProblemInputs, settings: ScenarioSettings,
                   reference: ReferencePush | None = None, problem: PushProblem | None = None) -> ScenarioResult:
    """Pose and solve ``settings`` (see the module docstring for the outcomes)."""
    timing: dict[str, float] = {}
    t0 = time.perf_counter()
    try:
        pb = problem or PushProblem(inputs, settings)
    except InfeasibleScenario as exc:
        return ScenarioResult(settings.name, settings, "infeasible", str(exc), timing=timing)
    settings = pb.settings
    omega0, source = initial_wheel_speed(settings, reference)
    pb.set_initial_wheel_speed(omega0)
    p = pb.parameters()
    timing["problem_build_s"] = time.perf_counter() - t0
    result = ScenarioResult(settings.name, settings, "error", "", problem=pb, initial_wheel_speed=omega0,
                            initial_wheel_speed_source=source, timing=timing)
    try:
        pb.check_reach(p)
        guess = pb.guess(p)
    except InfeasibleScenario as exc:
        result.status, result.reason = "infeasible", str(exc)
        return result

    mesh_cfg = settings.mesh
    solver = SolverOptions.from_dict(settings.solver)
    ver_cfg = settings.verification
    verifier = Verifier(pb.ocp, settings.degree, rtol=float(ver_cfg.get("rtol", 1e-12)),
                        atol=float(ver_cfg.get("atol", 1e-12)))
    result.verifier = verifier
    t1 = time.perf_counter()
    jit_before = jit.STATS.compile_s
    factors = [float(f) for f in (settings.time_weight_homotopy or [])] if settings.free_final_time and p[2] > 0 else []
    ref = refine(lambda mesh: Collocation(pb.ocp, mesh, solver),
                 Mesh.uniform(int(mesh_cfg.get("initial_intervals", 20)), settings.degree), p, guess,
                 verifier.interval_errors, tol=float(mesh_cfg.get("tolerance_rad", 1e-5)),
                 max_intervals=int(mesh_cfg.get("max_intervals", 160)),
                 max_rounds=int(mesh_cfg.get("max_rounds", 4)), max_split=int(mesh_cfg.get("max_split", 4)),
                 first_solve=(lambda tr, pp, g: continuation_solve(tr, pp, g, factors)) if factors else None)
    timing["refinement_total_s"] = time.perf_counter() - t1
    timing["jit_compile_s"] = jit.STATS.compile_s - jit_before  # one-off (0 when cached or off)
    timing["build_s"] = sum(r.build_time_s for r in ref.history)
    timing["solve_s"] = sum(r.solve_time_s for r in ref.history)
    timing["final_mesh_build_s"] = ref.history[-1].build_time_s
    timing["final_mesh_solve_s"] = ref.history[-1].solve_time_s
    result.refinement = ref
    result.solution = sol = ref.solution
    result.transcription = ref.transcription
    if not sol.success:
        result.status = "failed"
        result.reason = f"IPOPT: {sol.status} ({sol.reason})"
        return result
    t2 = time.perf_counter()
    rep = verifier.verify(sol, deviation_tol=float(ver_cfg.get("deviation_tol_rad", 1e-4)),
                          drift_tol=float(ver_cfg.get("drift_tol_m", 1e-8)))
    timing["verification_s"] = time.perf_counter() - t2
    result.verification = rep
    if settings.free_final_time and settings.time_weight_check_factor > 0 and p[2] > 0:
        t3 = time.perf_counter()
        result.time_weight_check = time_weight_check(ref.transcription, sol, p, settings.time_weight_check_factor)
        timing["time_weight_check_s"] = time.perf_counter() - t3
    if rep.verified:
        result.status, result.reason = "solved", "optimal and verified"
        if not ref.converged:
            result.reason += f"; mesh: {ref.reason}"
    else:
        result.status = "unverified"
        result.reason = "; ".join(rep.reasons)
    return result


def continuation_solve(tr: Collocation, p: np.ndarray, guess, factors: list[float],
                       direct_iterations: int = 150) -> OCPSolution:
    """First solve of a minimum-time problem: a direct cold solve capped at ``direct_iterations``;
    if that does not converge, a continuation in the final-time weight — cold with the weight
    scaled by ``factors[0]``, warm through the remaining factors up to the full weight (same
    NLP: the weight is a parameter).

    A dominant minimum-time cost leaves the controls nearly undetermined, which makes some cold
    starts slow and erratic (measured: up to 600+ iterations); most converge directly in well
    under 150, and the continuation is reliable for the rest (at most ~230 iterations measured).
    Iterations and solve times of every attempt are summed into the returned solution.
    """
    steps: list[OCPSolution] = [tr.solve(p, guess, max_iter=direct_iterations)]
    sol = steps[0]
    if not sol.success:
        sol = None
        for f in list(factors) + [1.0]:
            pf = p.copy()
            pf[2] *= f
            if sol is None:
                sol = tr.solve(pf, guess)
            else:
                tr.prepare_warm()
                sol = tr.solve(pf, warm=sol)
            steps.append(sol)
            if not sol.success:
                break
        if not sol.success or sol.p[2] != p[2]:
            sol = tr.solve(p, guess)
            steps.append(sol)
    total_it = sum(max(st.iterations, 0) for st in steps)
    total_t = sum(st.solve_time for st in steps)
    return replace(sol, iterations=total_it, solve_time=total_t)


def time_weight_check(tr: Collocation, sol: OCPSolution, p: np.ndarray, factor: float) -> dict[str, Any]:
    """Re-solve (warm) with the final-time weight times ``factor``; report the push-time change."""
    p2 = p.copy()
    p2[2] *= factor
    tr.prepare_warm()
    other = tr.solve(p2, warm=sol)
    dt = (other.tf - sol.tf) if other.success else math.nan
    return {"factor": factor, "weight": float(p[2]), "weight_checked": float(p2[2]),
            "status": other.status, "push_time_s": sol.tf,
            "push_time_at_factor_s": other.tf if other.success else None,
            "change_ms": 1e3 * dt if other.success else None,
            "below_1ms": bool(other.success and abs(dt) < 1e-3)}


def resolve_at_seat(result: ScenarioResult, seat_offset_m: tuple[float, float], warm_from: OCPSolution | None = None,
                    verify: bool = True) -> tuple[str, OCPSolution | None, VerificationReport | None, str]:
    """Re-solve a solved scenario at another seat offset on the same built NLP (the seat offset is
    an NLP parameter), warm-started from ``warm_from`` (default: the scenario's own solution).

    Returns ``(status, solution, verification, reason)`` with the statuses of this module. This is
    the building block of seat sweeps: walk a grid from a solved seat, each solve warm from its
    neighbour (primal + dual), and verify each point independently.
    """
    if result.transcription is None or result.solution is None or not result.solution.success:
        return "error", None, None, "the base scenario has no solution to start from"
    pb = result.problem
    p = pb.parameters(seat_offset_m=seat_offset_m, time_weight=float(result.solution.p[2]))
    try:
        pb.check_reach(p)
    except InfeasibleScenario as exc:
        return "infeasible", None, None, str(exc)
    tr = result.transcription
    tr.prepare_warm()
    sol = tr.solve(p, warm=warm_from or result.solution)
    if not sol.success:
        return "failed", sol, None, f"IPOPT: {sol.status} ({sol.reason})"
    if not verify:
        return "solved", sol, None, "optimal (not verified)"
    ver_cfg = result.settings.verification
    verifier = result.verifier
    if verifier is None or verifier.degree != sol.mesh.degree:  # CVODES set-up: ~0.1 s, once per scenario
        verifier = result.verifier = Verifier(pb.ocp, sol.mesh.degree, rtol=float(ver_cfg.get("rtol", 1e-12)),
                                              atol=float(ver_cfg.get("atol", 1e-12)))
    rep = verifier.verify(sol, deviation_tol=float(ver_cfg.get("deviation_tol_rad", 1e-4)),
                          drift_tol=float(ver_cfg.get("drift_tol_m", 1e-8)))
    if rep.verified:
        return "solved", sol, rep, "optimal and verified"
    return "unverified", sol, rep, "; ".join(rep.reasons)
