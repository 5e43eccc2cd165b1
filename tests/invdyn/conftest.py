"""Shared fixtures of the invdyn tests (the pure, expensive objects are built once per session)."""

from __future__ import annotations

import pytest

from handrim.reference.push import PushDesign, synthesize


@pytest.fixture(scope="session")
def planar_push():
    """The reference push made planar: no camber, the arm in the sagittal plane, no noise."""
    return synthesize(PushDesign().planar())
