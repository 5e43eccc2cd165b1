"""Shared fixtures of the bsip tests: the reference subject's files, the open chain, quick
settings and one projection of the 3D run (built once per session: everything is pure)."""

from __future__ import annotations

import dataclasses

import pytest
from bsip_synthetic import SUBJECT

from handrim.bsip.chain import ArmChain
from handrim.bsip.projection import simulate_and_project
from handrim.bsip.settings import BsipSettings, SensitivitySettings, SimulationSettings, UncertaintySettings
from handrim.models import read_bsip_3d, read_session


@pytest.fixture(scope="session")
def bsip():
    return read_bsip_3d(SUBJECT / "bsip_3d.csv")


@pytest.fixture(scope="session")
def session():
    return read_session(SUBJECT / "session.yaml")


@pytest.fixture(scope="session")
def chain(bsip, session):
    return ArmChain(bsip, session)


@pytest.fixture(scope="session")
def quick_settings():
    """Default settings with a coarser grid, few replicates, no sensitivity study (tests only)."""
    s = BsipSettings()
    return dataclasses.replace(s, simulation=SimulationSettings(0.5, 0.01),
                               kinematic=dataclasses.replace(s.kinematic, weight_study_position_scales_m=[0.01]),
                               uncertainty=dataclasses.replace(UncertaintySettings(), bootstrap_replicates=20),
                               sensitivity=SensitivitySettings(enabled=False))


@pytest.fixture(scope="session")
def projection(bsip, session):
    """SPEC §5.1 passive run projected onto the sagittal plane (default 2 ms grid)."""
    return simulate_and_project(bsip, session, SimulationSettings())
