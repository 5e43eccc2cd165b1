"""The validate_invdyn rule inside Snakemake (only this rule: the identified BSIPs come from the
fixture), run in a scratch directory with the repository's Snakefile and config."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
BSIP_2D = Path(__file__).parent / "data" / "bsip_2d.csv"
OUTPUTS = ("torques.csv", "metrics.csv", "push_window.json", "push_2d.csv", "invdyn_validation.pdf")


@pytest.mark.workflow
def test_rule_builds_the_stage_outputs(tmp_path):
    shutil.copytree(ROOT / "raw_data" / "wcB003", tmp_path / "raw_data" / "wcB003")
    (tmp_path / "workflow").mkdir()
    shutil.copy(ROOT / "workflow" / "config.yaml", tmp_path / "workflow" / "config.yaml")
    bsip = tmp_path / "results" / "wcB003" / "bsip" / "bsip_2d.csv"
    bsip.parent.mkdir(parents=True)
    shutil.copy(BSIP_2D, bsip)
    later = time.time() + 5
    os.utime(bsip, (later, later))  # newer than every raw input: nothing upstream to redo
    cmd = [sys.executable, "-m", "snakemake", "results/wcB003/invdyn/push_2d.csv", "--snakefile",
           str(ROOT / "Snakefile"), "--directory", str(tmp_path), "--cores", "1", "--workflow-profile", "none",
           "--allowed-rules", "validate_invdyn"]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    out = tmp_path / "results" / "wcB003" / "invdyn"
    assert all((out / name).is_file() for name in OUTPUTS)
    assert "stage invdyn finished" in (tmp_path / "results" / "wcB003" / "logs" / "validate_invdyn.log").read_text()
    assert pd.read_csv(out / "push_2d.csv").time_s.iloc[0] == 0.0
