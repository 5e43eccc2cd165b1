"""Shared fixtures for the model tests (built once per session: the models are pure)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from handrim.models import ClosedChain2D, Equivalent3D, read_bsip_3d, read_session

ROOT = Path(__file__).resolve().parents[2]
SUBJECT = ROOT / "raw_data" / "wcB003"


@pytest.fixture(scope="session")
def bsip():
    return read_bsip_3d(SUBJECT / "bsip_3d.csv")


@pytest.fixture(scope="session")
def session():
    return read_session(SUBJECT / "session.yaml")


@pytest.fixture(scope="session")
def chain():
    return ClosedChain2D()


@pytest.fixture(scope="session")
def eq3d(bsip, session):
    return Equivalent3D(bsip, session, camber=0.0)


@pytest.fixture(scope="session")
def passive_run(eq3d):
    """SPEC §5.1 prescribed-motion run, 0.5 s, 2 ms output grid."""
    return eq3d.simulate_prescribed(np.linspace(0.0, 0.5, 251))
