"""The projection the identification sees, and the thesis finding on the lengths.

Finding (thesis §3.2): the identified segment lengths equal the mean projected lengths. Here:
with the default weights (1° ↔ 1 cm) they agree within 1 mm, and the angles-fixed limit of the
kinematic step is exactly the Gram-weighted mean, which differs from the plain mean only by the
covariance of cos q_e with the length fluctuations (below 0.5 mm here).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from handrim.bsip.kinematic import fit_lengths, gram_weighted_lengths, mean_projected_lengths
from handrim.bsip.projection import posture_with_lateral_offset
from handrim.bsip.settings import KinematicSettings
from handrim.models import Equivalent3D


def test_projected_angles_have_exact_derivatives(projection):
    _, run, data = projection
    h = data.t[1] - data.t[0]
    fd = np.gradient(data.q, h, axis=0)[3:-3]
    assert fd == pytest.approx(data.qd[3:-3], abs=2e-4 * np.abs(data.qd).max())
    fdd = np.gradient(data.qd, h, axis=0)[3:-3]
    assert fdd == pytest.approx(data.qdd[3:-3], abs=2e-4 * np.abs(data.qdd).max())
    # the torso is planar: its projected angle is the prescribed one, with the prescribed rates
    assert data.q[:, 0] == pytest.approx(run.q[:, 0], abs=1e-12)
    assert data.qdd[:, 0] == pytest.approx(run.qdd[:, 0], abs=1e-9)
    assert data.lengths["torso"] == pytest.approx(0.647, abs=1e-12)
    # projected lengths vary (Fig. 3.3) and never exceed the 3D lengths
    assert np.ptp(data.lengths["upper_arm"]) > 0.01 and data.lengths["upper_arm"].max() <= 0.301 + 1e-12
    assert np.ptp(data.lengths["forearm"]) > 0.004 and data.lengths["forearm"].max() <= 0.247 + 1e-12


def test_identified_lengths_equal_mean_projected_lengths_within_1mm(projection, chain):
    _, _, data = projection
    fit = fit_lengths(chain, data, KinematicSettings(), start=np.array([0.301, 0.247]))
    mean = mean_projected_lengths(data)
    assert fit.success and not fit.at_bound
    assert np.abs(fit.lengths - mean).max() < 1e-3, (fit.lengths, mean)
    assert mean == pytest.approx([0.2908, 0.2443], abs=2e-4)


def test_angles_fixed_limit_is_the_gram_weighted_mean(projection, chain):
    _, _, data = projection
    settings = dataclasses.replace(KinematicSettings(), position_scale_m=100.0)  # angles dominate
    fit = fit_lengths(chain, data, settings, start=np.array([0.301, 0.247]))
    gram = gram_weighted_lengths(data)
    assert fit.lengths == pytest.approx(gram, abs=2e-6)
    assert np.abs(gram - mean_projected_lengths(data)).max() < 5e-4


def test_posture_for_a_shifted_wheel_plane(bsip, session):
    base = Equivalent3D(bsip, session)
    target = base.lateral_offset_m + 0.02
    posture = posture_with_lateral_offset(base, target)
    P = np.array(base.kinematics_open(posture.vector()), dtype=float)
    assert np.hypot(P[0, 4], P[1, 4]) == pytest.approx(session.handrim_radius_m, abs=1e-12)
    assert P[2, 4] == pytest.approx(target, abs=1e-12)
    assert posture.torso == base.reference.torso
    shifted = Equivalent3D(bsip, session, initial_angles=posture)
    assert shifted.lateral_offset_m == pytest.approx(target, abs=1e-12)
    assert np.abs(shifted.initial.delta_deg).max() < 1e-9  # already on the closure
