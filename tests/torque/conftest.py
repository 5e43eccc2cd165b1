"""Shared fixtures of the torque tests: one analysis of the committed reference subject."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
RAW = ROOT / "raw_data"


@pytest.fixture(scope="session")
def reference_analysis():
    from handrim.torque.stage import analyse

    return analyse(RAW / "wcB003" / "biodex", RAW / "literature")
