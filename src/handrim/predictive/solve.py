"""Solve one scenario end to end: pose, guess, refine the mesh, verify, check, summarise.

Outcome vocabulary (``ScenarioResult.status``):

``solved``             IPOPT succeeded (``Solve_Succeeded``) on the final mesh and every
                       verification check passed;
``unverified``         solved, not verified: IPOPT succeeded but a verification check failed (the
                       reason names it) — reported, never used as a solution;
``solved_acceptable``  IPOPT stopped at its looser "acceptable" level: verification is reported,
                       and the result is never verified;
``iteration_limit``    IPOPT's iteration limit was hit (``time_limit`` for a CPU/wall-time limit,
                       off by default so that a slower machine gives the same result);
``infeasible``         the scenario cannot be posed — the hand cannot reach the rim from this seat
                       at the start, or at the end of the arc for any torso angle — or IPOPT
                       detected local infeasibility;
``failed``             IPOPT stopped for another reason (its status is the reason);
``error``              an unexpected exception while solving (message kept).

Only ``solved`` results are plotted as solutions; every other status is reported as such, and
the stage still writes its files so the rest of the workflow runs.

Mesh refinement (:func:`handrim.ocp.mesh.refine`) splits intervals until each interval's
re-integration deviation is within the mesh tolerances of the angles *and* the speeds; then the
whole verification runs. When only whole-horizon checks fail, the intervals whose own error the
re-integration carries into the failing deviation are cut (:class:`HorizonAcceptance`, at most
twice); otherwise, and after that, the mesh tolerances are tightened (to the round's error over
the square of the worst ratio, 4–100×: the horizon deviation was measured to fall about as the
square root of the mesh tolerance) and refinement continues, within the mesh budget
(docs/method.md §8.2).
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from handrim.errors import MissingInputError
from handrim.ocp import Collocation, Mesh, RefinementResult, SolverOptions, Verifier, jit, refine
from handrim.ocp.collocation import OCPSolution, solver_outcome
from handrim.ocp.mesh import SplitRequest, split_counts, targeted_split_counts
from handrim.ocp.verify import VerificationReport, normalised_interval_errors
from handrim.predictive.inputs import ReferencePush
from handrim.predictive.problem import InfeasibleScenario, P, ProblemInputs, PushProblem
from handrim.predictive.settings import ScenarioSettings

log = logging.getLogger(__name__)

#: the checks of ``verified`` beside ``solver_status`` (tolerances: predictive.verification)
CHECKS = (
    "interval_angle_deviation_rad",
    "horizon_angle_deviation_rad",
    "horizon_speed_deviation_rad_s",
    "closure_position_m",
    "closure_velocity_m_s",
    "objective_quadrature_rel",
)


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
    verifier: Verifier | None = None  # built once, reused by resolve_at_seat

    @property
    def ok(self) -> bool:
        return self.status == "solved"


def initial_wheel_speed(settings: ScenarioSettings, reference: ReferencePush | None) -> tuple[float, str]:
    """The prescribed initial wheel speed (rad/s) and where it came from.

    ``reference`` needs the reference push: without it this is an error naming the missing input,
    never a default (write the number into the scenario's ``initial_wheel_speed`` to choose one)."""
    v = settings.initial_wheel_speed
    if v == "rest":
        return 0.0, "rest"
    if v == "reference":
        if reference is None:
            raise MissingInputError(
                f"scenario {settings.name}: initial_wheel_speed is 'reference' but no reference push is "
                "available (predictive.reference_push); give the speed in rad/s in the scenario instead"
            )
        return reference.initial_wheel_speed(), f"reference push ({reference.path.name})"
    return float(v), "config value"


def verification_tolerances(settings: ScenarioSettings) -> dict[str, float]:
    """The checks of ``verified`` and their tolerances (predictive.verification)."""
    v = settings.verification
    return {name: float(v[name]) for name in CHECKS}


def mesh_tolerances(settings: ScenarioSettings) -> dict[str, float]:
    """Per-interval re-integration tolerances of the mesh refinement, per state group."""
    m = settings.mesh
    return {"angle": float(m["tolerance_rad"]), "speed": float(m["speed_tolerance_rad_s"])}


class HorizonAcceptance:
    """``accept`` hook of the mesh refinement: full verification of a locally converged mesh (see
    the module docstring). When only whole-horizon checks fail, the intervals whose errors the
    re-integration carries into the failing deviation are cut (:meth:`horizon_split`, at most
    ``max_targeted`` times); otherwise, and after that, a tightening factor."""

    #: checks that a finer mesh can fix
    REFINABLE = (
        "interval_angle_deviation_rad",
        "horizon_angle_deviation_rad",
        "horizon_speed_deviation_rad_s",
        "objective_quadrature_rel",
    )
    #: the whole-horizon checks, which a targeted split addresses
    HORIZON = ("horizon_angle_deviation_rad", "horizon_speed_deviation_rad_s")

    def __init__(
        self,
        verifier: Verifier,
        tolerances: dict[str, float],
        max_split: int = 4,
        target: float = 0.5,
        max_targeted: int = 2,
    ):
        self.verifier = verifier
        self.tolerances = tolerances
        self.max_split = max_split
        self.target = target
        self.max_targeted = max_targeted
        self.targeted = 0  # targeted splits made so far
        self.last: tuple[OCPSolution, VerificationReport] | None = None

    def __call__(self, sol: OCPSolution) -> float | SplitRequest | None:
        rep = self.verifier.verify(sol, self.tolerances)
        self.last = (sol, rep)
        failing = [
            c
            for c in rep.checks
            if not c.passed and c.name in self.REFINABLE and isinstance(c.value, float) and math.isfinite(c.value)
        ]
        if rep.verified or not failing:
            return None
        if all(c.name in self.HORIZON for c in failing) and self.targeted < self.max_targeted:
            request = self.horizon_split(sol, rep)
            if request is not None:
                self.targeted += 1
                return request
        ratio = max(c.value / c.tolerance for c in failing)
        return float(min(max(ratio**2, 4.0), 100.0))

    def horizon_split(
        self, sol: OCPSolution, rep: VerificationReport, already: np.ndarray | None = None
    ) -> SplitRequest | None:
        """The intervals to cut so that the failing whole-horizon deviations of ``rep`` fall to
        ``target`` × their tolerance (:func:`handrim.ocp.verify.horizon_error_contributions`,
        :func:`handrim.ocp.mesh.targeted_split_counts`; ``already``: the pieces the tolerance rule
        cuts anyway); ``None`` when no horizon check failed or nothing more is to be cut."""
        if all(rep.check(n).passed for n in self.HORIZON if n in self.tolerances):
            return None
        shares = self.verifier.horizon_contributions(sol, rep, self.tolerances)
        parts = targeted_split_counts(shares, self.target, sol.mesh.degree, self.max_split, already)
        if not np.any(parts > (1 if already is None else already)):
            return None
        n = int(np.sum(parts > 1))
        return SplitRequest(parts, f"whole-horizon check failed: {n} interval(s) cut where its error starts")

    def report_for(self, sol: OCPSolution) -> VerificationReport:
        """The report of ``sol`` (reused when the hook verified exactly this solution)."""
        if self.last is not None and self.last[0] is sol:
            return self.last[1]
        return self.verifier.verify(sol, self.tolerances)


def refine_solution(
    pb: PushProblem,
    settings: ScenarioSettings,
    verifier: Verifier,
    sol: OCPSolution,
    options: SolverOptions,
    transcription: Collocation | None = None,
    report: VerificationReport | None = None,
) -> tuple[OCPSolution, VerificationReport | None, str]:
    """Refine the mesh from a converged solution (warm primal-dual at every round) as
    :func:`solve_scenario` does: split until every interval meets the mesh tolerances (angles and
    speeds), verify, cut where a failing horizon deviation starts, tighten the tolerances while a
    deviation check still fails; within the mesh budget
    of ``settings``. Returns ``(solution, its verification or None when a re-solve failed, how it
    ended)``. Used where a seat re-solved on a coarser mesh did not verify (sweep, explorer);
    ``report``: that verification of ``sol``, whose failing whole-horizon checks then already
    choose intervals to cut in the first round."""
    mesh_cfg = settings.mesh
    max_intervals, max_split = int(mesh_cfg["max_intervals"]), int(mesh_cfg["max_split"])
    accept = HorizonAcceptance(verifier, verification_tolerances(settings), max_split=max_split)
    errors = interval_error_estimate(verifier, settings)
    request = None
    if report is not None and transcription is not None:  # the tolerance rule's cuts count as made
        local = split_counts(errors(sol), 1.0, sol.mesh.degree, max_intervals, max_split)
        request = accept.horizon_split(sol, report, local)
    ref = refine(
        lambda mesh: Collocation(pb.ocp, mesh, options),
        sol.mesh,
        sol.p,
        sol,
        errors,
        tol=1.0,
        max_intervals=max_intervals,
        max_rounds=int(mesh_cfg["max_rounds"]),
        max_split=max_split,
        first_solve=lambda tr, p, guess: tr.solve(p, guess, warm_primal=True),
        accept=accept,
        start=(transcription, sol) if transcription is not None else None,
        first_split=request.parts if request is not None else None,
    )
    if not ref.solution.success:
        return sol, None, ref.reason
    return ref.solution, accept.report_for(ref.solution), ref.reason


def make_verifier(pb: PushProblem, settings: ScenarioSettings, degree: int | None = None) -> Verifier:
    v = settings.verification
    return Verifier(
        pb.ocp,
        settings.degree if degree is None else degree,
        rtol=float(v["rtol"]),
        atol=float(v["atol"]),
        method=str(v["method"]),
        jit=settings.solver["jit"],
        jit_cache_dir=settings.solver["jit_cache_dir"],
    )


def interval_error_estimate(verifier: Verifier, settings: ScenarioSettings):
    """Per-interval error as a multiple of the mesh tolerances (angles and speeds)."""
    tols = mesh_tolerances(settings)
    return lambda sol: normalised_interval_errors(verifier.interval_deviations(sol), tols)


def classify_unsolved(sol: OCPSolution) -> tuple[str, str]:
    """Status and reason of a solve that did not reach ``Solve_Succeeded``."""
    outcome = solver_outcome(sol.status)
    return outcome, f"IPOPT: {sol.status} ({sol.reason})"


def solve_scenario(
    inputs: ProblemInputs,
    settings: ScenarioSettings,
    reference: ReferencePush | None = None,
    problem: PushProblem | None = None,
) -> ScenarioResult:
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
    result = ScenarioResult(
        settings.name,
        settings,
        "error",
        "",
        problem=pb,
        initial_wheel_speed=omega0,
        initial_wheel_speed_source=source,
        timing=timing,
    )
    try:
        pb.check_reach(p)
        guess = pb.guess(p)
    except InfeasibleScenario as exc:
        result.status, result.reason = "infeasible", str(exc)
        return result

    mesh_cfg = settings.mesh
    solver = SolverOptions.from_dict(settings.solver)
    tolerances = verification_tolerances(settings)
    verifier = make_verifier(pb, settings)
    result.verifier = verifier
    acceptance = HorizonAcceptance(verifier, tolerances, max_split=int(mesh_cfg["max_split"]))
    t1 = time.perf_counter()
    jit_before = jit.STATS.compile_s
    factors = (
        [float(f) for f in (settings.time_weight_homotopy or [])]
        if settings.free_final_time and p[P["time_weight"]] > 0
        else []
    )
    ref = refine(
        lambda mesh: Collocation(pb.ocp, mesh, solver),
        Mesh.uniform(int(mesh_cfg["initial_intervals"]), settings.degree),
        p,
        guess,
        interval_error_estimate(verifier, settings),
        tol=1.0,
        max_intervals=int(mesh_cfg["max_intervals"]),
        max_rounds=int(mesh_cfg["max_rounds"]),
        max_split=int(mesh_cfg["max_split"]),
        first_solve=lambda tr, pp, g: stabilised_cold_solve(tr, pp, g, factors),
        accept=acceptance,
    )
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
        result.status, result.reason = classify_unsolved(sol)
        if result.status == "solved_acceptable":  # a solution to look at, never a verified one
            t2 = time.perf_counter()
            result.verification = verifier.verify(sol, tolerances)
            timing["verification_s"] = time.perf_counter() - t2
            result.reason = "IPOPT stopped at its acceptable (looser) tolerance: not verified; " + "; ".join(
                result.verification.reasons
            )
        return result
    rep = acceptance.report_for(sol)
    timing["verification_s"] = rep.time_s  # the re-integration that produced the report (often the hook's)
    result.verification = rep
    if settings.free_final_time and settings.time_weight_check_factor > 0 and p[P["time_weight"]] > 0:
        t3 = time.perf_counter()
        result.time_weight_check = time_weight_check(ref.transcription, sol, p, settings.time_weight_check_factor)
        timing["time_weight_check_s"] = time.perf_counter() - t3
    if rep.verified:
        result.status, result.reason = "solved", "optimal and verified"
        if not ref.converged:
            result.reason += f"; mesh: {ref.reason}"
    else:
        result.status = "unverified"
        result.reason = "solved, not verified: " + "; ".join(rep.reasons)
        if not ref.converged:
            result.reason += f"; mesh: {ref.reason}"
    return result


def stabilised_cold_solve(
    tr: Collocation,
    p: np.ndarray,
    guess,
    factors: list[float],
    stabilisation_index: int = P["velocity_stabilisation"],
    max_iter: int | None = None,
) -> OCPSolution:
    """Cold solve of the stabilised problem: first without the velocity stabilisation (σ = 0, the
    plain index-3 form, which converges from a cold start in a fraction of the iterations —
    measured 38–112 against 250–1000+ at grid seats), then warm (primal and dual) at σ = 1; a
    direct cold solve at σ = 1 if either step fails. ``factors``: the time-weight continuation of
    :func:`continuation_solve` for the first step (empty = a plain cold solve). Iterations and
    solve times of every step are summed into the returned solution. ``stabilisation_index``: σ's
    position in ``p`` (another problem with the same switch, e.g. :mod:`handrim.predictive.direct_torque`).
    ``max_iter``: IPOPT's iteration limit of every step (default: the transcription's)."""
    i = stabilisation_index
    plain = p.copy()
    plain[i] = 0.0
    first = continuation_solve(tr, plain, guess, factors) if factors else tr.solve(plain, guess, max_iter=max_iter)
    steps = [first]
    sol = first
    if first.success:
        tr.prepare_warm()
        sol = tr.solve(p, warm=first, max_iter=max_iter)
        steps.append(sol)
    if not sol.success:
        sol = continuation_solve(tr, p, guess, factors) if factors else tr.solve(p, guess, max_iter=max_iter)
        steps.append(sol)
    return replace(
        sol, iterations=sum(max(s.iterations, 0) for s in steps), solve_time=sum(s.solve_time for s in steps)
    )


def continuation_solve(
    tr: Collocation, p: np.ndarray, guess, factors: list[float], direct_iterations: int = 150
) -> OCPSolution:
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
            pf[P["time_weight"]] *= f
            if sol is None:
                sol = tr.solve(pf, guess)
            else:
                tr.prepare_warm()
                sol = tr.solve(pf, warm=sol)
            steps.append(sol)
            if not sol.success:
                break
        if not sol.success or sol.p[P["time_weight"]] != p[P["time_weight"]]:
            sol = tr.solve(p, guess)
            steps.append(sol)
    total_it = sum(max(st.iterations, 0) for st in steps)
    total_t = sum(st.solve_time for st in steps)
    return replace(sol, iterations=total_it, solve_time=total_t)


def time_weight_check(tr: Collocation, sol: OCPSolution, p: np.ndarray, factor: float) -> dict[str, Any]:
    """Re-solve (warm) with the final-time weight times ``factor``; report the push-time change."""
    p2 = p.copy()
    p2[P["time_weight"]] *= factor
    tr.prepare_warm()
    other = tr.solve(p2, warm=sol)
    dt = (other.tf - sol.tf) if other.success else math.nan
    return {
        "factor": factor,
        "weight": float(p[P["time_weight"]]),
        "weight_checked": float(p2[P["time_weight"]]),
        "status": other.status,
        "push_time_s": sol.tf,
        "push_time_at_factor_s": other.tf if other.success else None,
        "change_ms": 1e3 * dt if other.success else None,
        "below_1ms": bool(other.success and abs(dt) < 1e-3),
    }


def resolve_at_seat(
    result: ScenarioResult,
    seat_offset_m: tuple[float, float],
    warm_from: OCPSolution | None = None,
    transcription: Collocation | None = None,
) -> tuple[str, OCPSolution | None, VerificationReport | None, str]:
    """Re-solve a solved scenario at another seat offset on the same built NLP (the seat offset is
    an NLP parameter), warm-started from ``warm_from`` (default: the scenario's own solution), and
    verify it with the scenario's checks. ``transcription``: the same problem on ``warm_from``'s
    mesh when that is not the scenario's final mesh.

    Returns ``(status, solution, verification, reason)`` with the statuses of this module. This is
    the building block of seat sweeps: walk a grid from a solved seat, each solve warm from its
    neighbour (primal + dual), and verify each point independently.
    """
    if result.transcription is None or result.solution is None or not result.solution.success:
        return "error", None, None, "the base scenario has no solution to start from"
    pb = result.problem
    p = pb.parameters(seat_offset_m=seat_offset_m, time_weight=float(result.solution.p[P["time_weight"]]))
    try:
        pb.check_reach(p)
    except InfeasibleScenario as exc:
        return "infeasible", None, None, str(exc)
    tr = transcription or result.transcription
    tr.prepare_warm()
    sol = tr.solve(p, warm=warm_from or result.solution)
    if not sol.success:
        status, reason = classify_unsolved(sol)
        return status, sol, None, reason
    verifier = result.verifier
    if verifier is None or verifier.degree != sol.mesh.degree:  # CVODES set-up: ~0.1 s, once per scenario
        verifier = result.verifier = make_verifier(pb, result.settings, sol.mesh.degree)
    rep = verifier.verify(sol, verification_tolerances(result.settings))
    if rep.verified:
        return "solved", sol, rep, "optimal and verified"
    return "unverified", sol, rep, "solved, not verified: " + "; ".join(rep.reasons)
