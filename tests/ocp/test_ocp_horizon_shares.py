"""Which intervals a failing whole-horizon check asks to cut (docs/method.md §8.2).

The whole-horizon re-integration carries each interval's own error through the later dynamics.
``horizon_error_contributions`` splits the measured deviation into per-interval shares,
``targeted_split_counts`` picks the fewest cuts that bring the shares below a target, and
``HorizonAcceptance`` uses them before it tightens the tolerance. Checked here on the formula's
own recursion and on an unstable wheel (negative stiffness) whose mesh has one long interval.
"""

import casadi as ca
import numpy as np
import pytest

from handrim.ocp import OCP, Collocation, Mesh, Verifier, refine
from handrim.ocp.mesh import SplitRequest, targeted_split_counts
from handrim.ocp.verify import horizon_error_contributions, normalised_interval_errors
from handrim.predictive.solve import HorizonAcceptance

INERTIA, ANGLE, T_FIX, STIFFNESS = 2.0, 1.5, 0.4, 200.0
HORIZON = {"horizon_angle_deviation_rad": 1e-6, "horizon_speed_deviation_rad_s": 1e-5}


# ------------------------------------------------------------------------------ the formula
def _carried(growth: float, own: np.ndarray) -> np.ndarray:
    """e_k = a e_{k−1} + δ_k, the first-order recursion the shares assume (one component)."""
    e, out = 0.0, []
    for d in own:
        e = growth * e + d
        out.append(e)
    return np.array(out)[None, :]


@pytest.mark.parametrize("growth", [1.5, 1.0, 0.5])
def test_shares_follow_the_recursion_they_assume(growth):
    """Errors of one sign (nothing cancels): interval k's share is δ_k times its largest later
    gain, a^(N−1−k) when errors grow and 1 when they decay, and the prediction is the measurement."""
    own = np.array([1.0, 0.0, 2.0, 0.5, 0.0, 0.25])
    shares = horizon_error_contributions(own[None, :], _carried(growth, own))
    n = own.size
    gain = np.array([max(growth**j for j in range(n - k)) for k in range(n)])
    assert shares == pytest.approx(own * gain, rel=1e-12)


def test_shares_are_scaled_to_the_measured_deviation_when_errors_cancel():
    """δ = +1, −1, +1, −1 with no growth: the horizon deviation never exceeds 1 while the triangle
    inequality predicts 4, so each interval's share is 1/4."""
    own = np.array([1.0, -1.0, 1.0, -1.0])
    shares = horizon_error_contributions(own[None, :], _carried(1.0, own))
    assert shares == pytest.approx(np.full(4, 0.25), rel=1e-12)
    assert horizon_error_contributions(np.zeros((2, 3)), np.zeros((2, 3))) == pytest.approx(np.zeros(3))


def test_fewest_cuts_reach_the_target():
    # one dominant share: cut it once (0.9 / 2⁴ + 0.1 ≤ 0.5)
    assert targeted_split_counts(np.array([0.9, 0.05, 0.05]), 0.5, 3).tolist() == [2, 1, 1]
    # already under the target, or nothing finite to aim at: nothing cut
    assert targeted_split_counts(np.array([0.2, 0.2]), 0.5, 3).tolist() == [1, 1]
    assert targeted_split_counts(np.array([np.inf, 0.2]), 0.5, 3).tolist() == [1, 1]
    # a very large share is cut into more pieces: 8 / 3⁴ ≤ 0.5 / 4
    assert targeted_split_counts(np.array([8.0, 0.1]), 0.5, 3, max_split=4).tolist() == [3, 2]
    # cuts the tolerance rule makes anyway count: 0.9 / 2⁴ + 0.1 ≤ 0.5 already
    assert targeted_split_counts(np.array([0.9, 0.05, 0.05]), 0.5, 3, already=np.array([2, 1, 1])).tolist() == [2, 1, 1]


# ------------------------------------------------------------------- an unstable wheel
def unstable_wheel_ocp() -> OCP:
    """The wheel of tests/ocp/test_ocp_known_optimum.py with a negative stiffness k θ (an
    inverted pendulum's linearisation, time constant sqrt(I/k) = 0.1 s over a 0.4 s push): an
    error made early grows about e^4-fold by the end."""
    ocp = OCP(["theta", "omega", "tau"], ["u"], ["alpha"], ["inertia"])
    theta, omega, tau = ocp["theta"], ocp["omega"], ocp["tau"]
    inertia, alpha, u = ocp["inertia"], ocp["alpha"], ocp["u"]
    ocp.set_dynamics(ca.vertcat(omega, alpha, u), alg=inertia * alpha - tau - STIFFNESS * theta, alg_scale=10.0)
    ocp.set_objective(u**2, 0, scale=1e3)
    ocp.bound("theta", initial=0.0, final=ANGLE)
    ocp.bound("omega", initial=0.0, final=0.0)
    ocp.bound("tau", initial=0.0, final=0.0)
    ocp.set_final_time(T_FIX)
    for name, s in (("tau", 100.0), ("u", 1e3), ("omega", 5.0), ("alpha", 50.0)):
        ocp.scale(name, s)
    accel = (tau + STIFFNESS * theta) / inertia
    ocp.set_verification(
        ca.vertcat(omega, accel, u), z=accel, groups={"angle": (["theta"], "rad"), "speed": (["omega"], "rad_s")}
    )
    return ocp


def _long_interval(stretch: float):
    """24 intervals, the fourth ``stretch`` times as long as the others."""
    ocp = unstable_wheel_ocp()
    fractions = [1.0] * 24
    fractions[3] = stretch
    tr = Collocation(ocp, Mesh(tuple(fractions), 3))
    sol = tr.solve([INERTIA])
    assert sol.success, sol.reason
    return ocp, tr, sol, Verifier(ocp, 3, rtol=1e-12, atol=1e-12)


@pytest.fixture(scope="module")
def long_interval_solution():
    return _long_interval(6.0)


def test_the_shares_point_at_the_interval_whose_error_the_dynamics_carry(long_interval_solution):
    """The long interval holds nearly all of the horizon deviation; cutting it lowers the worst
    horizon deviation more than tenfold (measured: 1.65e-2 → 1.33e-3 rad/s), cutting the interval
    with the smallest share changes it by less than 1 %."""
    ocp, _tr, sol, verifier = long_interval_solution
    rep = verifier.verify(sol, HORIZON)
    shares = verifier.horizon_contributions(sol, rep, HORIZON)
    order = np.argsort(-shares)
    assert order[0] == 3 and shares[3] > 100 * np.delete(shares, 3).max()

    def worst(s):
        r = verifier.verify(s, HORIZON)
        return max(r.quantities[k] / t for k, t in HORIZON.items())

    before = worst(sol)
    after = {}
    for which, k in (("largest", order[0]), ("smallest", order[-1])):
        parts = np.ones(sol.mesh.n_intervals, dtype=int)
        parts[k] = 2
        s2 = Collocation(ocp, sol.mesh.split(parts)).solve([INERTIA])
        assert s2.success
        after[which] = worst(s2)
    assert after["largest"] < before / 10
    assert after["smallest"] == pytest.approx(before, rel=1e-2)


def _refine_with(ocp, tr, sol, verifier, max_targeted, first_split=None, horizon_scale=1.0):
    tolerances = {"interval_angle_deviation_rad": 1e-3, **{k: v * horizon_scale for k, v in HORIZON.items()}}
    accept = HorizonAcceptance(verifier, tolerances, max_targeted=max_targeted)
    result = refine(
        lambda m: Collocation(ocp, m),
        sol.mesh,
        [INERTIA],
        sol,
        lambda s: normalised_interval_errors(verifier.interval_deviations(s), {"angle": 1e-3}),
        tol=1.0,
        max_intervals=2000,
        max_rounds=12,
        accept=accept,
        start=(tr, sol),
        first_split=first_split,
    )
    assert result.converged, result.reason
    assert accept.report_for(result.solution).verified
    return result


def test_a_failing_horizon_check_cuts_where_its_error_starts_before_tightening():
    """A loose local tolerance, horizon checks failing by 3× (angle) and 6× (speed), the error
    made in the long interval: the targeted cuts reach a verified mesh of 25 intervals, tightening
    the tolerance alone one of 33. (Not a law: with the interval 4× as long and the checks 3×
    stricter, measured 50 against 34 — the shares are a first-order estimate, the verification
    decides; on the push problem's seat grid they save rounds, docs/method.md §8.2.)"""
    ocp, tr, sol, verifier = _long_interval(3.0)
    targeted = _refine_with(ocp, tr, sol, verifier, max_targeted=20, horizon_scale=30.0)
    tightened = _refine_with(ocp, tr, sol, verifier, max_targeted=0, horizon_scale=30.0)
    assert any("interval(s) cut where its error starts" in r.note for r in targeted.history)
    assert not any("interval(s) cut" in r.note for r in tightened.history)
    assert targeted.solution.mesh.n_intervals < tightened.solution.mesh.n_intervals  # measured 25 < 33
    # the same optimum either way (both verified to the horizon tolerances)
    assert targeted.solution.objective == pytest.approx(tightened.solution.objective, rel=1e-4)


def test_a_split_request_of_the_caller_is_made_in_the_first_round(long_interval_solution):
    """``first_split`` cuts the start solution's intervals without asking ``accept`` about it."""
    ocp, tr, sol, verifier = long_interval_solution
    parts = np.ones(sol.mesh.n_intervals, dtype=int)
    parts[3] = 4
    result = _refine_with(ocp, tr, sol, verifier, max_targeted=20, first_split=parts)
    assert result.history[0].note.startswith("whole-solution check of the start: 1 interval(s) cut")
    assert result.history[1].n_intervals >= sol.mesh.n_intervals + 3
    with pytest.raises(ValueError, match="first_split has 2 entries"):
        _refine_with(ocp, tr, sol, verifier, max_targeted=0, first_split=np.array([1, 2]))


def test_a_split_request_that_cuts_nothing_is_an_error(long_interval_solution):
    ocp, tr, sol, verifier = long_interval_solution
    with pytest.raises(ValueError, match="cuts no interval"):
        refine(
            lambda m: Collocation(ocp, m),
            sol.mesh,
            [INERTIA],
            sol,
            lambda s: np.zeros(s.mesh.n_intervals),
            tol=1.0,
            max_intervals=100,
            max_rounds=3,
            accept=lambda s: SplitRequest(np.ones(s.mesh.n_intervals, dtype=int)),
            start=(tr, sol),
        )


def test_refine_ipopt_applies_to_the_refinement_re_solve_only():
    """``refine_ipopt`` goes on top of ``warm_ipopt`` for the re-solve after a refinement, and
    nowhere else (the sweep undoes its seat-change warm-start algorithm there)."""
    from handrim.ocp import SolverOptions

    opts = SolverOptions(
        warm_mu_strategy="adaptive",
        warm_ipopt={"mehrotra_algorithm": "yes", "mumps_pivot_order": 6},
        refine_ipopt={"mehrotra_algorithm": "no", "mu_strategy": "monotone"},
        refine_mu_init=1e-8,
    )
    cold, warm, again = opts.ipopt(False), opts.ipopt(True), opts.ipopt("refine")
    assert "mehrotra_algorithm" not in cold and "warm_start_init_point" not in cold
    assert warm["mehrotra_algorithm"] == "yes" and warm["mu_strategy"] == "adaptive"
    assert again["mehrotra_algorithm"] == "no" and again["mu_strategy"] == "monotone"
    assert again["mumps_pivot_order"] == 6 and again["mu_init"] == 1e-8
