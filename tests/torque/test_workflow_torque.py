"""End to end: the Snakemake rule of stage torque in a temporary copy of the workflow."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TARGET = "results/wcB003/torque/params.json"


def _snakemake(tmp: Path, *extra: str) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(tmp / "Snakefile"), "--directory", str(tmp),
           "--cores", "2", "--workflow-profile", "none", *extra, TARGET]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600)


@pytest.mark.workflow
def test_snakemake_runs_stage_then_does_nothing(tmp_path):
    tmp = tmp_path / "wf"
    tmp.mkdir()
    shutil.copy(ROOT / "Snakefile", tmp / "Snakefile")
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info", ".snakemake", "results")
    for folder in ("workflow", "src", "raw_data"):
        shutil.copytree(ROOT / folder, tmp / folder, ignore=ignore)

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
