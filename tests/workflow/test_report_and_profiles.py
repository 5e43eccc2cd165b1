"""The workflow as a whole: the SLURM profile builds the job graph (dry run), and
``snakemake --report`` builds a browsable report listing every stage after a run on a quick
config — both in a scratch copy of the repository (Snakefile, workflow/, src/, raw_data/), so that
no run here can collide with another Snakemake run in the checkout."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
#: every stage's report category (the ``category`` of its rules' report() outputs)
CATEGORIES = ("Torque generators", "bsip", "invdyn", "Predictive simulation", "Seat sweep")


def _scratch_copy(dest: Path) -> Path:
    for name in ("Snakefile", "workflow", "src", "raw_data"):
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", ".snakemake"))
        else:
            shutil.copy(src, dest / name)
    return dest


def _snakemake(cwd: Path, *args: str, env: dict | None = None, timeout: int = 600) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(cwd / "Snakefile"), "--directory", str(cwd), *args]
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, **(env or {})})


def _job_counts(text: str) -> dict[str, int]:
    block = text.split("Job stats:")[-1]
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)$", block, re.M)}


@pytest.mark.workflow
def test_slurm_profile_dry_run_builds_the_job_graph(tmp_path):
    pytest.importorskip("snakemake_executor_plugin_slurm", reason="the [slurm] extra is not installed")
    wd = _scratch_copy(tmp_path)
    with open(wd / "Snakefile", "a", encoding="utf-8") as handle:  # the scratch copy reports its local rules
        handle.write('\nimport sys\nprint("LOCALRULES:", *sorted(workflow._localrules), file=sys.stderr)\n')
    run = _snakemake(wd, "-n", "--workflow-profile", str(wd / "workflow" / "profiles" / "slurm"),
                     env={"HANDRIM_SLURM_ACCOUNT": "test_account", "HANDRIM_SLURM_PARTITION": "test_partition"},
                     timeout=300)
    out = run.stdout + run.stderr
    assert run.returncode == 0, out[-3000:]
    jobs = _job_counts(out)
    n_rows = len(range(-10, 11, 2))  # the default grid: 11 values of x, one row job each
    assert jobs.get("sweep_row") == n_rows
    for rule in ("fit_torque", "identify_bsip", "validate_invdyn", "predictive_solve", "sweep_base", "sweep_gather",
                 "sweep_sensitivity", "sweep_report", "all"):
        assert jobs.get(rule, 0) >= 1, (rule, jobs)
    assert "slurm_account=test_account" in out and "slurm_partition=test_partition" in out
    # the cheap gathering/plotting rules stay on the submit host; the solves are cluster jobs
    local = set(re.search(r"^LOCALRULES:(.*)$", out, re.M).group(1).split())
    assert {"sweep_gather", "sweep_report"} <= local
    assert not {"sweep_base", "sweep_row", "sweep_sensitivity"} & local


QUICK = {
    "bsip": {"uncertainty": {"bootstrap_replicates": 10}, "sensitivity": {"enabled": False}},
    "predictive": {"scenarios": {"neutral": {"kind": "max_effort", "label": "Neutral", "seat_offset_cm": [0, 0],
                                             "thesis_case": "Neutral"}},
                   "seat_table_scenarios": ["neutral"], "time_weight_check_factor": 0},
    "sweep": {"x_cm": {"start": 0, "stop": 0, "step": 2}, "y_cm": {"start": -2, "stop": 0, "step": 2},
              "multistart": {"stride": 0}, "sensitivity": {"radius": 0, "variants": ["t0"]}},
}


@pytest.mark.workflow
def test_report_builds_and_lists_every_stage(tmp_path):
    wd = _scratch_copy(tmp_path)
    cfg_path = wd / "workflow" / "config.yaml"
    config = yaml.safe_load(cfg_path.read_text(encoding="utf-8"))
    for section, values in QUICK.items():
        merged = dict(config.get(section) or {})
        for k, v in values.items():
            merged[k] = {**merged[k], **v} if isinstance(v, dict) and isinstance(merged.get(k), dict) and k != "scenarios" else v
        config[section] = merged
    cfg_path.write_text(yaml.safe_dump(config, sort_keys=False), encoding="utf-8")

    run = _snakemake(wd, "--cores", "2", "--workflow-profile", "none")
    assert run.returncode == 0, run.stderr[-4000:]
    sweep = wd / "results" / "wcB003" / "sweep"
    assert (sweep / "sweep.pdf").is_file() and (sweep / "grid.csv").is_file()

    report = wd / "results" / "report.html"
    run = _snakemake(wd, "--report", str(report), "--workflow-profile", "none", timeout=300)
    assert run.returncode == 0, run.stderr[-4000:]
    html = report.read_text(encoding="utf-8")
    match = re.search(r"var categories = (\{.*?\});\s*</script>", html, re.S)
    assert match, "no category index in the report"
    categories = json.loads(match.group(1))
    assert set(CATEGORIES) <= set(categories), sorted(categories)
    listed = {f for cat in categories.values() for files in cat.values() for f in files}
    for path in ("torque/torque_fits.pdf", "bsip/bsip_identification.pdf", "invdyn/invdyn_validation.pdf",
                 "predictive/neutral/predictive.pdf", "predictive/seat_table.pdf", "sweep/sweep.pdf",
                 "sweep/sweep_maps.png", "sweep/grid.csv"):
        assert f"results/wcB003/{path}" in listed, path
    assert "Seat sweep" in html and "handrim" in html  # the front page (workflow/report/workflow.rst) rendered
