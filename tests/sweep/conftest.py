"""Fixtures of the sweep tests: upstream files and one small sweep (3 × 3 seats around neutral),
run once per session through the same functions as the Snakemake rules."""

from __future__ import annotations

import pytest

from sweep_helpers import SMALL_SWEEP, make_config, write_upstream


@pytest.fixture(scope="session")
def input_files(tmp_path_factory) -> dict:
    return write_upstream(tmp_path_factory.mktemp("sweep_inputs"))


@pytest.fixture(scope="session")
def small_config() -> dict:
    return make_config(SMALL_SWEEP)


@pytest.fixture(scope="session")
def small_sweep(tmp_path_factory, input_files, small_config):
    """Base step, the three row jobs, gather and sensitivity of the small grid; returns its folder."""
    from handrim.sweep.sensitivity import run_sensitivity
    from handrim.sweep.stage import run_base, run_gather, run_row

    out = tmp_path_factory.mktemp("small_sweep")
    run_base(input_files, small_config, out)
    for row in range(3):
        run_row(input_files, small_config, row, out, out)
    run_gather(small_config, "wcB003", out, [p for p in input_files.values() if p is not None])
    run_sensitivity(input_files, small_config, out)
    return out
