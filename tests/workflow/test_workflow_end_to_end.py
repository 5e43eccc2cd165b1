"""The whole Snakefile, end to end, on the quick configuration (``quick_config.yaml``).

One run in a scratch copy of the repository (Snakefile, workflow/, src/, raw_data/) is shared by
the tests of this module: every stage's outputs exist and say what they should; a second run has
nothing to do; ``snakemake --report`` lists every stage; a second clean run in another folder gives
byte-identical numeric results (CSV, and JSON without its wall-time ``timing`` blocks).
"""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path

import pandas as pd
import pytest
from scratch_workflow import run_snakemake, scratch_copy

QUICK = Path(__file__).with_name("quick_config.yaml")
SUBJECT = "wcB003"
#: every stage's report category (the ``category`` of its rules' report() outputs)
CATEGORIES = ("Torque generators", "Body-segment parameters", "Inverse dynamics", "Predictive simulation",
              "Seat sweep")

pytestmark = pytest.mark.workflow


def snakemake(cwd: Path, *args: str, timeout: int = 900) -> subprocess.CompletedProcess:
    return run_snakemake(cwd, "--workflow-profile", "none", "--configfile", str(QUICK), *args,
                         env={"OMP_NUM_THREADS": "1"}, timeout=timeout)


def run_pipeline(cwd: Path) -> subprocess.CompletedProcess:
    run = snakemake(cwd, "--cores", "2")
    assert run.returncode == 0, run.stderr[-5000:]
    return run


@pytest.fixture(scope="module")
def pipeline(tmp_path_factory) -> Path:
    wd = scratch_copy(tmp_path_factory.mktemp("pipeline"))
    run_pipeline(wd)
    return wd


def results(wd: Path, *parts: str) -> Path:
    return wd / "results" / SUBJECT / Path(*parts)


def test_every_stage_writes_its_results(pipeline):
    params = json.loads(results(pipeline, "torque", "params.json").read_text())
    assert params["synthetic_input"] is True
    assert {"shoulder", "elbow", "wrist", "torso"} <= set(params["joints"])

    bsip = pd.read_csv(results(pipeline, "bsip", "bsip_2d.csv")).set_index("segment")
    assert set(bsip.index) == {"upper_arm", "forearm"}
    # the identified lengths are the mean projected lengths of the 3D run (thesis finding, SPEC §5.2)
    assert bsip.loc["upper_arm", "length_m"] == pytest.approx(0.291, abs=0.003)
    assert bsip.loc["forearm", "length_m"] == pytest.approx(0.244, abs=0.003)

    metrics = pd.read_csv(results(pipeline, "invdyn", "metrics.csv"))
    assert len(metrics) >= 4 and (metrics.filter(like="rmsd").to_numpy() >= 0).all()

    for scenario in ("B", "neutral"):
        summary = json.loads(results(pipeline, "predictive", scenario, "summary.json").read_text())
        assert summary["status"] == "solved" and summary["verified"] is True, summary["reason"]
        trajectory = pd.read_csv(results(pipeline, "predictive", scenario, "trajectory.csv"))
        assert len(trajectory) > 10 and trajectory.notna().all().all()
    assert results(pipeline, "predictive", "seat_table.csv").is_file()

    grid = pd.read_csv(results(pipeline, "sweep", "grid.csv"))
    assert len(grid) == 2 and set(grid["status"]) <= {"solved", "infeasible", "failed", "unverified"}

    for pdf in ("torque/torque_fits.pdf", "bsip/bsip_identification.pdf", "invdyn/invdyn_validation.pdf",
                "predictive/B/predictive.pdf", "predictive/neutral/predictive.pdf", "predictive/seat_table.pdf",
                "sweep/sweep.pdf"):
        assert results(pipeline, pdf).read_bytes()[:5] == b"%PDF-", pdf


def test_second_run_has_nothing_to_do(pipeline):
    run = snakemake(pipeline, "--cores", "2")
    assert run.returncode == 0, run.stderr[-3000:]
    assert "Nothing to be done" in run.stdout + run.stderr


def test_editing_a_stage_parameter_reruns_only_what_depends_on_it(pipeline, tmp_path):
    edit = tmp_path / "edit.yaml"
    edit.write_text("invdyn:\n  torque_cutoff_hz: 6.0\n")
    run = snakemake(pipeline, "-n", "--cores", "2", "--configfile", str(QUICK), str(edit))
    assert run.returncode == 0, run.stderr[-3000:]
    out = run.stdout + run.stderr
    jobs = set(re.findall(r"^rule (\w+):", out, re.M))
    assert "validate_invdyn" in jobs
    assert not {"fit_torque", "identify_bsip", "sweep_row", "sweep_base"} & jobs, jobs


def test_report_lists_every_stage(pipeline):
    report = pipeline / "results" / "report.html"
    run = snakemake(pipeline, "--report", str(report), timeout=300)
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
        assert f"results/{SUBJECT}/{path}" in listed, path
    assert "Seat sweep" in html and "handrim" in html  # the front page (workflow/report/workflow.rst)


def _without_timing(obj):
    if isinstance(obj, dict):
        return {k: _without_timing(v) for k, v in obj.items() if k != "timing"}
    if isinstance(obj, list):
        return [_without_timing(v) for v in obj]
    return obj


def test_two_clean_runs_give_identical_numeric_results(pipeline, tmp_path):
    other = scratch_copy(tmp_path / "again")
    run_pipeline(other)
    first = pipeline / "results"
    files = sorted(p.relative_to(first) for p in first.rglob("*")
                   if p.suffix in (".csv", ".json") and "timing" not in p.name)
    assert len(files) > 20
    for rel in files:
        a, b = first / rel, other / "results" / rel
        assert b.is_file(), rel
        if rel.suffix == ".csv":
            assert a.read_bytes() == b.read_bytes(), rel
        else:
            assert _without_timing(json.loads(a.read_text())) == _without_timing(json.loads(b.read_text())), rel


def test_malformed_export_stops_the_workflow_naming_file_and_line(tmp_path):
    wd = scratch_copy(tmp_path / "bad")
    export = sorted((wd / "raw_data" / SUBJECT / "biodex").glob("*isometric*"))[0]
    lines = export.read_text().splitlines(keepends=True)
    data_line = len(lines) - 5  # a sample row near the end
    fields = lines[data_line].replace(",", " ").replace("\t", " ").split()
    lines[data_line] = lines[data_line].replace(fields[3], "abc", 1)  # the TORQUE value
    export.write_text("".join(lines))
    run = snakemake(wd, "--cores", "1", f"results/{SUBJECT}/torque/params.json")
    assert run.returncode != 0
    message = run.stderr + run.stdout
    assert f"{export.name}:{data_line + 1}:" in message, message[-3000:]
    assert not results(wd, "torque").exists() or not any(results(wd, "torque").glob("*.json"))
