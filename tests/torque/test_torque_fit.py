"""The fitting methods on data that have nothing to do with the reference generator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from handrim.torque.fit import fit_passive, fit_torque_angle, fit_torque_velocity, initial_t0
from handrim.torque.functions import yamaguchi_passive_torque, yeadon_torque_velocity
from handrim.torque.settings import TorqueVelocitySettings

DEG = math.pi / 180
OMEGA = np.array([-350, -290, -230, -170, -110, -60, -20, 20, 60, 110, 170, 230, 290, 350]) * DEG
TRUE = dict(T0=60.0, wmax=1200 * DEG, wc=300 * DEG, amin=0.8, wr=50 * DEG, w1=-20 * DEG)


def test_exact_points_recovered_without_weighting():
    torque = yeadon_torque_velocity(OMEGA, **TRUE)
    fit = fit_torque_velocity(OMEGA, torque, TorqueVelocitySettings(), weighted=False)
    grid = np.linspace(-350, 350, 141) * DEG
    assert np.max(np.abs(fit(grid) - yeadon_torque_velocity(grid, **TRUE))) < 0.05
    assert fit.r2 == pytest.approx(1.0, abs=1e-6)
    assert fit.values["Tmax"] == pytest.approx(1.4 * fit.values["T0"])


def test_weighting_pushes_points_below_and_reports_bounds():
    rng = np.random.default_rng(7)
    torque = yeadon_torque_velocity(OMEGA, **TRUE) * (1 + 0.04 * rng.standard_normal(OMEGA.size))
    settings = TorqueVelocitySettings()
    weighted = fit_torque_velocity(OMEGA, torque, settings, weighted=True)
    plain = fit_torque_velocity(OMEGA, torque, settings, weighted=False)
    assert weighted.share_below > plain.share_below
    assert weighted.share_below >= 0.5
    assert np.all(weighted(OMEGA) >= plain(OMEGA) - 1.0)
    for name in weighted.at_bound:
        assert weighted.stderr[name] is None
    for name in set(("T0", "wmax", "wc", "amin", "wr", "w1")) - set(weighted.at_bound):
        assert weighted.stderr[name] is not None and weighted.stderr[name] > 0


def test_bounds_are_respected():
    torque = yeadon_torque_velocity(OMEGA, **{**TRUE, "wmax": 3000 * DEG})
    fit = fit_torque_velocity(OMEGA, torque, TorqueVelocitySettings(), weighted=False)
    assert fit.values["wmax"] <= 2000 * DEG + 1e-9
    assert "wmax" in fit.at_bound and fit.stderr["wmax"] is None


def test_initial_t0_interpolates_at_zero():
    assert initial_t0(np.array([-1.0, 1.0, 2.0]), np.array([10.0, 6.0, 1.0])) == pytest.approx(8.0)


def test_polynomial_fit_exact_and_stderr():
    theta = np.linspace(-0.5, 1.5, 9)
    coef = [-0.3, 0.5, 0.7]
    fit = fit_torque_angle(theta, np.polyval(coef, theta), 2)
    assert fit.coefficients == pytest.approx(coef)
    assert fit.r2 == pytest.approx(1.0)
    with pytest.raises(ValueError):
        fit_torque_angle(theta[:3], theta[:3], 4)


def test_passive_fit_recovers_parameters():
    theta = np.linspace(-0.3, 2.9, 25)
    p = dict(theta1=-0.3, theta2=2.5, k1=2.0, k2=2.5, k3=1.0, k4=3.0)
    torque = yamaguchi_passive_torque(theta, 0.0, **p)
    fit = fit_passive(theta, 0.0, torque, p["theta1"], p["theta2"], 0.1)
    for k in ("k1", "k2", "k3", "k4"):
        assert fit.values[k] == pytest.approx(p[k], rel=1e-4)
    assert fit.fixed == ["theta1", "theta2", "c"]
