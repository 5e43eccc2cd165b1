"""Fixtures of the predictive tests (inputs as files, parsed inputs, the default config)."""

from __future__ import annotations

import os

import pytest

# unit tests run interpreted, also where they read workflow/config.yaml (jit: auto): no one-off
# JIT compile; tests/ocp/test_ocp_jit.py covers JIT
os.environ["HANDRIM_JIT"] = "false"

from handrim.torque.params import write_torque_params
from predictive_helpers import BSIP_2D, RAW, make_config, make_torque_params


@pytest.fixture(scope="session")
def torque_params():
    return make_torque_params()


@pytest.fixture(scope="session")
def input_files(tmp_path_factory) -> dict:
    d = tmp_path_factory.mktemp("inputs")
    write_torque_params(d / "params.json", make_torque_params())
    (d / "bsip_2d.csv").write_text(BSIP_2D, encoding="utf-8")
    return {"torque_params": d / "params.json", "bsip_2d": d / "bsip_2d.csv",
            "bsip_3d": RAW / "bsip_3d.csv", "session": RAW / "session.yaml", "reference": None}


@pytest.fixture(scope="session")
def problem_inputs(input_files):
    from handrim.predictive.stage import load_inputs

    return load_inputs(input_files)[0]


@pytest.fixture(scope="session")
def default_config() -> dict:
    return make_config()
