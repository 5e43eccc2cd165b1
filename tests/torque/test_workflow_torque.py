"""End to end: the Snakemake rule of stage torque in a temporary copy of the workflow."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest
from scratch_workflow import run_snakemake, scratch_copy

TARGET = "results/wcB003/torque/params.json"


def _snakemake(tmp: Path, *extra: str) -> subprocess.CompletedProcess:
    return run_snakemake(tmp, "--cores", "2", "--workflow-profile", "none", *extra, TARGET)


@pytest.mark.workflow
def test_snakemake_runs_stage_then_does_nothing(tmp_path):
    tmp = scratch_copy(tmp_path / "wf")

    first = _snakemake(tmp)
    assert first.returncode == 0, first.stderr[-4000:]
    out = tmp / "results" / "wcB003" / "torque"
    for name in ("params.json", "maximal_isokinetic.csv", "maximal_isometric.csv", "torque_fits.pdf"):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    data = json.loads((out / "params.json").read_text())
    assert data["subject"] == "wcB003" and data["synthetic_input"] is True
    assert (out / "torque_fits.pdf").read_bytes().startswith(b"%PDF")
    assert (tmp / "results" / "wcB003" / "logs" / "fit_torque.log").is_file()

    second = _snakemake(tmp)
    assert second.returncode == 0, second.stderr[-4000:]
    assert "Nothing to be done" in second.stdout + second.stderr
