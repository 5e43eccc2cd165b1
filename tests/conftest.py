"""Fixtures every test folder may use: the reference subject's raw BSIP and session files, parsed
once per session (the parsed objects are immutable)."""

from __future__ import annotations

from pathlib import Path

import pytest

from handrim.models import read_bsip_3d, read_session

#: the committed reference subject's raw-data folder
SUBJECT = Path(__file__).resolve().parents[1] / "raw_data" / "wcB003"


@pytest.fixture(scope="session")
def bsip():
    """Table B.1 3D BSIPs from ``raw_data/wcB003/bsip_3d.csv``."""
    return read_bsip_3d(SUBJECT / "bsip_3d.csv")


@pytest.fixture(scope="session")
def session():
    """Chair and ergometer session of ``raw_data/wcB003/session.yaml``."""
    return read_session(SUBJECT / "session.yaml")
