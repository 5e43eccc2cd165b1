"""The LGR transcription recovers an analytically known optimum.

Problem: a wheel of inertia I driven by a torque τ whose rate u = τ̇ is the control,
written in implicit form (the angular acceleration α is an algebraic variable with I·α − τ = 0,
as the closed chain's accelerations are), rest to rest through an angle D:

    min ∫ u² dt   s.t.  θ̇ = ω, ω̇ = α, τ̇ = u, I α = τ, θ(0)=ω(0)=τ(0)=0, θ(T)=D, ω(T)=τ(T)=0.

The optimum is the quintic θ = D (10 s³ − 15 s⁴ + 6 s⁵), s = t/T, with cost 720 I² D² / T⁵;
with a final-time cost w·T and T free the optimal time is T* = (3600 I² D² / w)^(1/6).
"""

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from handrim.ocp import OCP, Collocation, Mesh, SolverOptions, TranscriptionCache, Verifier, refine
from handrim.ocp.mesh import split_counts

INERTIA, ANGLE, T_FIX, W_TIME = 2.0, 1.5, 0.4, 50.0


def wheel_ocp(free_time: bool = False, weight: float = W_TIME) -> OCP:
    ocp = OCP(["theta", "omega", "tau"], ["u"], ["alpha"], ["inertia"])
    omega, tau = ocp["omega"], ocp["tau"]
    inertia, alpha, u = ocp["inertia"], ocp["alpha"], ocp["u"]
    ocp.set_dynamics(ca.vertcat(omega, alpha, u), alg=inertia * alpha - tau, alg_scale=10.0)
    ocp.set_objective(u**2, weight * ocp.tf if free_time else 0, scale=1e3)
    ocp.bound("theta", initial=0.0, final=ANGLE)
    ocp.bound("omega", initial=0.0, final=0.0)
    ocp.bound("tau", initial=0.0, final=0.0)
    if free_time:
        ocp.set_final_time(0.05, 5.0)
    else:
        ocp.set_final_time(T_FIX)
    for name, s in (("tau", 100.0), ("u", 1e3), ("omega", 5.0), ("alpha", 50.0)):
        ocp.scale(name, s)
    ocp.set_verification(
        ca.vertcat(omega, tau / inertia, u),
        z=tau / inertia,
        groups={"angle": (["theta"], "rad"), "speed": (["omega"], "rad_s")},
    )
    return ocp


def exact_theta(t, T):
    s = t / T
    return ANGLE * (10 * s**3 - 15 * s**4 + 6 * s**5)


def test_fixed_time_radau5_is_exact():
    """Degree 5 represents the quintic exactly: states and cost to 1e-9."""
    ocp = wheel_ocp()
    sol = Collocation(ocp, Mesh.uniform(4, 5)).solve([INERTIA])
    assert sol.success, sol.reason
    j_exact = 720 * INERTIA**2 * ANGLE**2 / T_FIX**5
    assert abs(sol.objective - j_exact) / j_exact < 1e-9
    assert np.max(np.abs(sol.X[0] - exact_theta(sol.t, T_FIX))) < 1e-9


@pytest.mark.parametrize("n, tol", [(40, 1e-6)])
def test_fixed_time_radau3_converges(n, tol):
    """The default degree 3 recovers the optimum to 1e-6 rad and the cost to 1e-9 relative."""
    ocp = wheel_ocp()
    sol = Collocation(ocp, Mesh.uniform(n, 3)).solve([INERTIA])
    assert sol.success
    j_exact = 720 * INERTIA**2 * ANGLE**2 / T_FIX**5
    assert abs(sol.objective - j_exact) / j_exact < 1e-9
    assert np.max(np.abs(sol.X[0] - exact_theta(sol.t, T_FIX))) < tol
    # interpolation between nodes is accurate as well
    t = np.linspace(0, T_FIX, 101)
    assert np.max(np.abs(sol.x_at(t)[0] - exact_theta(t, T_FIX))) < tol


def test_free_final_time_and_warm_start():
    ocp = wheel_ocp(free_time=True)
    tr = Collocation(ocp, Mesh.uniform(10, 5))
    sol = tr.solve([INERTIA])
    t_exact = (3600 * INERTIA**2 * ANGLE**2 / W_TIME) ** (1 / 6)
    assert sol.success
    assert abs(sol.tf - t_exact) / t_exact < 1e-6
    # parameter change, warm start (primal + dual) on the same NLP
    tr.prepare_warm()
    inertia2 = INERTIA * 1.01
    sol2 = tr.solve([inertia2], warm=sol)
    t_exact2 = (3600 * inertia2**2 * ANGLE**2 / W_TIME) ** (1 / 6)
    assert sol2.success and sol2.warm_started
    assert abs(sol2.tf - t_exact2) / t_exact2 < 1e-6
    assert sol2.iterations <= sol.iterations


def test_the_transcription_cache_builds_each_mesh_once_and_warm_starts_across_meshes():
    ocp = wheel_ocp(free_time=True)
    base = Collocation(ocp, Mesh.uniform(6, 5))
    cache = TranscriptionCache(ocp, SolverOptions(), known=[base])
    assert cache(Mesh.uniform(6, 5)) is base  # an equal mesh finds the known NLP
    finer = cache(Mesh.uniform(8, 5))
    assert cache(Mesh.uniform(8, 5)) is finer and len(cache) == 2
    sol = finer.solve([INERTIA])
    # the warm start of a changed parameter from that solution runs on the NLP of its mesh
    inertia2 = INERTIA * 1.01
    sol2 = cache(sol.mesh).solve([inertia2], warm=sol)
    t_exact2 = (3600 * inertia2**2 * ANGLE**2 / W_TIME) ** (1 / 6)
    assert sol2.success and sol2.warm_started and sol2.mesh == sol.mesh
    assert abs(sol2.tf - t_exact2) / t_exact2 < 1e-6


TOLERANCES = {
    "interval_angle_deviation_rad": 1e-6,
    "horizon_angle_deviation_rad": 1e-6,
    "horizon_speed_deviation_rad_s": 1e-5,
    "objective_quadrature_rel": 1e-6,
}


def test_verification_and_refinement():
    """Refinement on the re-integration error converges, every round improves, and the refined
    solution of the known-optimum problem passes every check (values far below tolerance)."""
    ocp = wheel_ocp()
    verifier = Verifier(ocp, 3, rtol=1e-12, atol=1e-12)
    result = refine(
        lambda m: Collocation(ocp, m),
        Mesh.uniform(4, 3),
        [INERTIA],
        None,
        lambda sol: verifier.interval_deviations(sol)["angle"],
        tol=1e-7,
        max_intervals=400,
        max_rounds=6,
    )
    assert result.converged, result.reason
    errors = [r.max_error for r in result.history]
    assert all(b < a for a, b in zip(errors, errors[1:]))  # every round improves
    report = verifier.verify(result.solution, TOLERANCES)
    assert report.verified, report.reasons
    assert [c.name for c in report.checks] == ["solver_status", *TOLERANCES]
    assert all(c.passed for c in report.checks)
    assert report.quantities["interval_angle_deviation_rad"] <= 1e-7
    # the re-integrated cost agrees with the NLP cost, and the re-integration with the exact optimum
    assert abs(report.objective_interval_quadrature - report.objective_nlp) / report.objective_nlp < 1e-6
    assert abs(report.objective_horizon_quadrature - report.objective_nlp) / report.objective_nlp < 1e-6
    t = result.solution.t
    assert np.max(np.abs(report.horizon_states[0] - exact_theta(t, T_FIX))) < 1e-6


def test_an_unknown_check_name_is_an_error():
    ocp = wheel_ocp()
    sol = Collocation(ocp, Mesh.uniform(6, 3)).solve([INERTIA])
    with pytest.raises(KeyError, match="horizon_angle_deviaton_rad"):
        Verifier(ocp, 3, rtol=1e-10, atol=1e-10).verify(sol, {"horizon_angle_deviaton_rad": 1e-4})


class _FailingIntegrator:
    """Stands in for the Adams integrator: every call fails as CVODES does on a stiff stretch."""

    def name(self):
        return "failing"

    def map(self, n):
        return self

    def __call__(self, **kwargs):
        raise RuntimeError("CVODES: the corrector convergence failed repeatedly")


def test_adams_and_bdf_agree_and_a_failed_adams_call_is_repeated_with_bdf():
    """The two CVODES methods measure the same deviations (to 1e-5 relative: each integrates
    at 1e-12, far below the checks; measured difference 1.2e-6 on the horizon angle);
    an Adams call that fails is repeated with BDF and counted, and the verdict is BDF's."""
    ocp = wheel_ocp()
    mesh = Mesh.uniform(8, 3)
    sol = Collocation(ocp, mesh).solve([INERTIA])
    adams = Verifier(ocp, 3, rtol=1e-12, atol=1e-12, method="adams")
    bdf = Verifier(ocp, 3, rtol=1e-12, atol=1e-12, method="bdf")
    ra, rb = adams.verify(sol, TOLERANCES), bdf.verify(sol, TOLERANCES)
    assert ra.extra["integrator"] == {"method": "adams", "fallbacks": 0}
    assert rb.extra["integrator"] == {"method": "bdf", "fallbacks": 0}
    for name, value in rb.quantities.items():
        assert ra.quantities[name] == pytest.approx(value, rel=1e-5, abs=1e-9), name
    assert [c.passed for c in ra.checks] == [c.passed for c in rb.checks]
    adams.integrator = _FailingIntegrator()
    rf = adams.verify(sol, TOLERANCES)
    # one mapped per-interval call and one call per interval of the horizon, each repeated
    assert rf.extra["integrator"] == {"method": "adams", "fallbacks": 1 + mesh.n_intervals}
    for name, value in rb.quantities.items():
        assert rf.quantities[name] == pytest.approx(value, rel=1e-12, abs=1e-15), name
    with pytest.raises(ValueError, match="use 'adams' or 'bdf'"):
        Verifier(ocp, 3, rtol=1e-12, atol=1e-12, method="rk4")


@pytest.mark.parametrize("method", ["adams", "bdf"])
def test_the_chained_horizon_reintegration_is_the_interval_loop(method):
    """The whole-horizon re-integration in one chained call gives the interval-by-interval loop's
    states and cost quadrature bit for bit (the loop stays as the fallback of a failed call)."""
    ocp = wheel_ocp(free_time=True)
    sol = Collocation(ocp, Mesh((0.1, 0.3, 0.2, 0.25, 0.15), 3)).solve([INERTIA])
    v = Verifier(ocp, 3, rtol=1e-12, atol=1e-12, method=method)
    XF, quad, failure = v._horizon(sol)
    XF_loop, quad_loop, failure_loop = v._horizon_by_interval(sol)
    assert failure is None and failure_loop is None
    assert np.array_equal(XF, XF_loop) and quad == quad_loop
    assert np.all(np.isfinite(XF)) and quad > 0


def test_accept_hook_tightens_until_the_whole_solution_passes():
    """A whole-solution check stricter than the local tolerance makes refinement go on."""
    ocp = wheel_ocp()
    verifier = Verifier(ocp, 3, rtol=1e-12, atol=1e-12)
    calls = []

    def accept(sol):
        rep = verifier.verify(sol, {"horizon_angle_deviation_rad": 1e-8})
        calls.append(rep.quantities["horizon_angle_deviation_rad"])
        return None if rep.verified else 10.0

    result = refine(
        lambda m: Collocation(ocp, m),
        Mesh.uniform(4, 3),
        [INERTIA],
        None,
        lambda sol: verifier.interval_deviations(sol)["angle"],
        tol=1e-5,
        max_intervals=400,
        max_rounds=10,
        accept=accept,
    )
    assert result.converged, result.reason
    assert len(calls) >= 2 and calls[-1] <= 1e-8 < calls[0]
    assert result.tolerance < 1e-5
    assert any("whole-solution check failed: tolerance = this round's error" in r.note for r in result.history)


def test_failure_is_a_value():
    """An infeasible problem returns a solution object with status and reason, never raises."""
    ocp = wheel_ocp()
    ocp.bound("u", -10.0, 10.0)  # far too weak to move the wheel through D in T
    sol = Collocation(ocp, Mesh.uniform(10, 3)).solve([INERTIA])
    assert not sol.success
    assert sol.status != "Solve_Succeeded" and sol.reason
    report = Verifier(ocp, 3, rtol=1e-10, atol=1e-10).verify(sol, TOLERANCES)
    assert not report.verified and report.failed_checks[0] == "solver_status"


def test_acceptable_level_and_limits_are_not_success():
    """IPOPT's acceptable level and its iteration limit are outcomes of their own, not a success."""
    from handrim.ocp.collocation import solver_outcome

    ocp = wheel_ocp(free_time=True)
    mesh = Mesh.uniform(10, 3)
    # an unreachable tolerance and a lax acceptable level: IPOPT stops at the acceptable level
    acc = Collocation(
        ocp,
        mesh,
        {
            "tol": 1e-30,
            "acceptable_tol": 1e6,
            "acceptable_iter": 1,
            "acceptable_constr_viol_tol": 1e6,
            "acceptable_dual_inf_tol": 1e10,
            "acceptable_compl_inf_tol": 1e6,
        },
    ).solve([INERTIA])
    assert acc.status == "Solved_To_Acceptable_Level" and not acc.success
    assert solver_outcome(acc.status) == "solved_acceptable"
    report = Verifier(ocp, 3, rtol=1e-10, atol=1e-10).verify(acc, TOLERANCES)
    assert not report.verified and "solver_status" in report.failed_checks
    lim = Collocation(ocp, mesh, {"max_iter": 2}).solve([INERTIA])
    assert lim.status == "Maximum_Iterations_Exceeded" and not lim.success
    assert solver_outcome(lim.status) == "iteration_limit"
    assert solver_outcome("Maximum_WallTime_Exceeded") == "time_limit"
    assert solver_outcome("Infeasible_Problem_Detected") == "infeasible"
    assert solver_outcome("Restoration_Failed") == "failed"


def test_split_counts_respects_budget():
    errors = np.array([1e-3, 1e-9, 1e-5, 1e-9])
    parts = split_counts(errors, 1e-6, degree=3, max_intervals=100)
    assert parts.tolist() == [4, 1, 2, 1]
    parts = split_counts(errors, 1e-6, degree=3, max_intervals=6)
    assert parts.sum() == 6 and parts[0] == 3  # the worst interval gets the budget first
    assert split_counts(errors, 1e-6, 3, max_intervals=4).tolist() == [1, 1, 1, 1]


def test_mesh_basics():
    m = Mesh.uniform(3, 3).split([1, 2, 1])
    assert m.n_intervals == 4
    np.testing.assert_allclose(m.breakpoints, [0, 1 / 3, 0.5, 2 / 3, 1])
    assert m.node_positions().size == 1 + 4 * 3
    with pytest.raises(ValueError):
        Mesh((0.5, -0.5))


@pytest.mark.parametrize("free_time", [False, True])
def test_structured_assembly_matches_whole_graph(free_time):
    """The per-interval derivative assembly gives IPOPT exactly what differentiating the whole
    SX graph gives: same iterations, same optimum."""
    ocp = wheel_ocp(free_time=free_time)
    ocp.add_path("rate_limit", ocp["u"] * ocp["omega"], -1e9, 1e9, scale=1e3)  # exercises path rows
    mesh = Mesh((0.1, 0.3, 0.2, 0.25, 0.15), 3)
    a = Collocation(ocp, mesh, backend="structured").solve([INERTIA])
    b = Collocation(ocp, mesh, backend="sx").solve([INERTIA])
    assert a.success and b.success
    assert a.iterations == b.iterations
    np.testing.assert_allclose(a.w, b.w, rtol=1e-9, atol=1e-10)
    assert a.objective == pytest.approx(b.objective, rel=1e-12)


def constrained_wheel_ocp(free_time: bool) -> OCP:
    """The wheel problem with a speed bound (touched at the speed peak when the time is fixed) and
    a torque path constraint (an active arc when the time is fixed; inactive when it is free)."""
    ocp = wheel_ocp(free_time=free_time)
    ocp.bound("omega", ub=6.5)
    ocp.add_path("torque_limit", ocp["tau"], -90.0, 90.0, scale=100.0)
    return ocp


@pytest.mark.parametrize("free_time", [False, True])
def test_multipliers_are_carried_onto_a_refined_mesh(free_time):
    """``interpolated_duals``: the identity on the same mesh; on the mesh with every interval
    halved, the multipliers IPOPT finds there — to 1e-6 when nothing is active (smooth densities:
    a wrong interval-length or quadrature factor would be off by 50–100 %), and for the
    collocation and algebraic rows to 2 % with an active arc and a touch point (whose point
    multiplier no density interpolates). The re-solve from them (``warm_primal``) reaches the fine
    mesh's own optimum (1e-9) in fewer iterations than from the primal point alone."""
    ocp = constrained_wheel_ocp(free_time)
    coarse = Collocation(ocp, Mesh.uniform(16, 3)).solve([INERTIA])
    assert coarse.success
    lam_x, lam_g = Collocation(ocp, coarse.mesh).interpolated_duals(coarse)
    np.testing.assert_allclose(lam_x, coarse.lam_x, rtol=1e-9, atol=1e-9 * np.abs(coarse.lam_x).max())
    np.testing.assert_allclose(lam_g, coarse.lam_g, rtol=1e-9, atol=1e-9 * np.abs(coarse.lam_g).max())

    opts = SolverOptions(refine_mu_init=1e-8, refine_bound_push=1e-8)
    tr = Collocation(ocp, coarse.mesh.split([2] * 16), opts)
    fine = tr.solve([INERTIA])
    lam_x, lam_g = tr.interpolated_duals(coarse)
    n, m = tr.mesh.n_intervals * 3, tr.rows_per_point
    rows, rows_fine = lam_g[: n * m].reshape(n, m), fine.lam_g[: n * m].reshape(n, m)
    nx = ocp.nx

    def rel(a, b):
        return np.linalg.norm(a - b) / np.linalg.norm(b)

    if free_time:
        assert rel(lam_g, fine.lam_g) < 1e-6 and rel(lam_x, fine.lam_x) < 1e-6
    else:
        assert rel(rows[:, :nx], rows_fine[:, :nx]) < 0.02  # defects
        assert rel(rows[:, nx : nx + 1], rows_fine[:, nx : nx + 1]) < 0.02  # I·α − τ = 0
    carried = tr.solve([INERTIA], coarse, warm_primal=True)
    zero = replace(coarse, lam_x=np.zeros_like(coarse.lam_x), lam_g=np.zeros_like(coarse.lam_g))
    assert tr.interpolated_duals(zero) is None  # nothing to carry: the primal-only start
    primal_only = tr.solve([INERTIA], zero, warm_primal=True)
    for sol in (carried, primal_only):
        assert sol.success and sol.warm_started
        assert abs(sol.objective - fine.objective) <= 1e-9 * abs(fine.objective)
    assert carried.iterations < primal_only.iterations, (carried.iterations, primal_only.iterations)


def test_a_failed_start_from_carried_multipliers_falls_back_to_the_primal_point(monkeypatch):
    """When the start from carried multipliers fails (here: its solver stopped after one
    iteration), the primal point alone is solved; iterations and times of both are in the result."""
    ocp = constrained_wheel_ocp(False)
    coarse = Collocation(ocp, Mesh.uniform(16, 3)).solve([INERTIA])
    tr = Collocation(ocp, coarse.mesh.split([2] * 16))
    zero = replace(coarse, lam_x=0 * coarse.lam_x, lam_g=0 * coarse.lam_g)
    reference = tr.solve([INERTIA], zero, warm_primal=True)
    assert reference.success
    solver, run = tr._solver, tr._run
    monkeypatch.setattr(tr, "_solver", lambda warm, max_iter=None: solver(warm, 1 if warm == "refine" else max_iter))
    times = []

    def timed_run(*args, **kwargs):
        out = run(*args, **kwargs)
        times.append(out.solve_time)
        return out

    monkeypatch.setattr(tr, "_run", timed_run)
    sol = tr.solve([INERTIA], coarse, warm_primal=True)
    assert sol.success and sol.warm_started
    assert sol.objective == reference.objective
    # (times compared with each other only within this solve: wall times vary with the load)
    assert sol.iterations == reference.iterations + 1 and len(times) == 2 and sol.solve_time == sum(times)


def test_the_kept_interval_reintegration_follows_the_solution_values():
    """The mesh refinement estimates a solution's interval errors and then verifies it: the second
    call reuses the first re-integration — the same report as a fresh verifier's — while a
    solution with other values (controls changed by 0.1 %) is re-integrated."""
    ocp = wheel_ocp()
    sol = Collocation(ocp, Mesh.uniform(8, 3)).solve([INERTIA])
    ver = Verifier(ocp, 3, rtol=1e-12, atol=1e-12)
    first = ver.interval_deviations(sol)
    rep = ver.verify(sol, TOLERANCES)
    fresh = Verifier(ocp, 3, rtol=1e-12, atol=1e-12).verify(sol, TOLERANCES)
    assert rep.quantities == fresh.quantities
    for group, dev in first.items():
        np.testing.assert_array_equal(rep.interval_deviations[group], dev)
    other = ver.interval_deviations(replace(sol, U=sol.U * 1.001))
    assert not np.array_equal(other["angle"], first["angle"])
    ver.forget()
    np.testing.assert_array_equal(ver.interval_deviations(sol)["angle"], first["angle"])
