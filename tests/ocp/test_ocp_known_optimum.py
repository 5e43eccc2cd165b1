"""The LGR transcription recovers an analytically known optimum.

Problem: a wheel of inertia I driven by a torque τ whose rate u = τ̇ is the control,
written in implicit form (the angular acceleration α is an algebraic variable with I·α − τ = 0,
as the closed chain's accelerations are), rest to rest through an angle D:

    min ∫ u² dt   s.t.  θ̇ = ω, ω̇ = α, τ̇ = u, I α = τ, θ(0)=ω(0)=τ(0)=0, θ(T)=D, ω(T)=τ(T)=0.

The optimum is the quintic θ = D (10 s³ − 15 s⁴ + 6 s⁵), s = t/T, with cost 720 I² D² / T⁵;
with a final-time cost w·T and T free the optimal time is T* = (3600 I² D² / w)^(1/6).
"""

import casadi as ca
import numpy as np
import pytest

from handrim.ocp import OCP, Collocation, Mesh, Verifier, refine
from handrim.ocp.mesh import split_counts

INERTIA, ANGLE, T_FIX, W_TIME = 2.0, 1.5, 0.4, 50.0


def wheel_ocp(free_time: bool = False, weight: float = W_TIME) -> OCP:
    ocp = OCP(["theta", "omega", "tau"], ["u"], ["alpha"], ["inertia"])
    omega, tau = ocp["omega"], ocp["tau"]
    inertia, alpha, u = ocp["inertia"], ocp["alpha"], ocp["u"]
    ocp.set_dynamics(ca.vertcat(omega, alpha, u), alg=inertia * alpha - tau, alg_scale=10.0)
    ocp.set_objective(u ** 2, weight * ocp.tf if free_time else 0, scale=1e3)
    ocp.bound("theta", initial=0.0, final=ANGLE)
    ocp.bound("omega", initial=0.0, final=0.0)
    ocp.bound("tau", initial=0.0, final=0.0)
    if free_time:
        ocp.set_final_time(0.05, 5.0)
    else:
        ocp.set_final_time(T_FIX)
    for name, s in (("tau", 100.0), ("u", 1e3), ("omega", 5.0), ("alpha", 50.0)):
        ocp.scale(name, s)
    ocp.set_verification(ca.vertcat(omega, tau / inertia, u), z=tau / inertia, monitored=["theta"])
    return ocp


def exact_theta(t, T):
    s = t / T
    return ANGLE * (10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5)


def test_fixed_time_radau5_is_exact():
    """Degree 5 represents the quintic exactly: states and cost to 1e-9."""
    ocp = wheel_ocp()
    sol = Collocation(ocp, Mesh.uniform(4, 5)).solve([INERTIA])
    assert sol.success, sol.reason
    j_exact = 720 * INERTIA ** 2 * ANGLE ** 2 / T_FIX ** 5
    assert abs(sol.objective - j_exact) / j_exact < 1e-9
    assert np.max(np.abs(sol.X[0] - exact_theta(sol.t, T_FIX))) < 1e-9


@pytest.mark.parametrize("n, tol", [(40, 1e-6)])
def test_fixed_time_radau3_converges(n, tol):
    """The default degree 3 recovers the optimum to 1e-6 rad and the cost to 1e-9 relative."""
    ocp = wheel_ocp()
    sol = Collocation(ocp, Mesh.uniform(n, 3)).solve([INERTIA])
    assert sol.success
    j_exact = 720 * INERTIA ** 2 * ANGLE ** 2 / T_FIX ** 5
    assert abs(sol.objective - j_exact) / j_exact < 1e-9
    assert np.max(np.abs(sol.X[0] - exact_theta(sol.t, T_FIX))) < tol
    # interpolation between nodes is accurate as well
    t = np.linspace(0, T_FIX, 101)
    assert np.max(np.abs(sol.x_at(t)[0] - exact_theta(t, T_FIX))) < tol


def test_free_final_time_and_warm_start():
    ocp = wheel_ocp(free_time=True)
    tr = Collocation(ocp, Mesh.uniform(10, 5))
    sol = tr.solve([INERTIA])
    t_exact = (3600 * INERTIA ** 2 * ANGLE ** 2 / W_TIME) ** (1 / 6)
    assert sol.success
    assert abs(sol.tf - t_exact) / t_exact < 1e-6
    # parameter change, warm start (primal + dual) on the same NLP
    tr.prepare_warm()
    inertia2 = INERTIA * 1.01
    sol2 = tr.solve([inertia2], warm=sol)
    t_exact2 = (3600 * inertia2 ** 2 * ANGLE ** 2 / W_TIME) ** (1 / 6)
    assert sol2.success and sol2.warm_started
    assert abs(sol2.tf - t_exact2) / t_exact2 < 1e-6
    assert sol2.iterations <= sol.iterations


def test_verification_and_refinement():
    ocp = wheel_ocp()
    verifier = Verifier(ocp, 3)
    result = refine(lambda m: Collocation(ocp, m), Mesh.uniform(4, 3), [INERTIA], None,
                    verifier.interval_errors, tol=1e-7, max_intervals=400, max_rounds=6)
    assert result.converged, result.reason
    errors = [r.max_error for r in result.history]
    assert all(b < a for a, b in zip(errors, errors[1:]))  # every round improves
    report = verifier.verify(result.solution, deviation_tol=1e-6)
    assert report.verified, report.reasons
    assert report.max_interval_deviation <= 1e-7
    # the re-integrated cost agrees with the NLP cost
    assert abs(report.objective_interval_quadrature - report.objective_nlp) / report.objective_nlp < 1e-6
    assert abs(report.objective_horizon_quadrature - report.objective_nlp) / report.objective_nlp < 1e-6


def test_failure_is_a_value():
    """An infeasible problem returns a solution object with status and reason, never raises."""
    ocp = wheel_ocp()
    ocp.bound("u", -10.0, 10.0)  # far too weak to move the wheel through D in T
    sol = Collocation(ocp, Mesh.uniform(10, 3)).solve([INERTIA])
    assert not sol.success
    assert sol.status != "Solve_Succeeded" and sol.reason
    report = Verifier(ocp, 3).verify(sol)
    assert not report.verified and report.reasons[0].startswith("solver status")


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
