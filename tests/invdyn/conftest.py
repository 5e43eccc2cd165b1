"""Shared fixtures of the invdyn tests (the pure, expensive objects are built once per session)."""

from __future__ import annotations

from pathlib import Path

import pytest

from handrim.models import read_bsip_3d, read_session
from handrim.reference.push import PushDesign, synthesize

ROOT = Path(__file__).resolve().parents[2]
SUBJECT = ROOT / "raw_data" / "wcB003"


@pytest.fixture(scope="session")
def bsip3d():
    return read_bsip_3d(SUBJECT / "bsip_3d.csv")


@pytest.fixture(scope="session")
def session():
    return read_session(SUBJECT / "session.yaml")


@pytest.fixture(scope="session")
def planar_push():
    """The reference push made planar: no camber, the arm in the sagittal plane, no noise."""
    return synthesize(PushDesign().planar())
