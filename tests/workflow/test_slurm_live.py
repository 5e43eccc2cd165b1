"""The workflow on a live single-node SLURM cluster (``.ci/slurm-up``), through the real profile
``workflow/profiles/slurm`` with the documented site variables (HANDRIM_SLURM_ACCOUNT,
HANDRIM_SLURM_PARTITION):

* the quick configuration finishes on the cluster; every non-local rule job is one SLURM job in
  ``sacct`` (COMPLETED, in the account and partition given), with the rule's ``runtime``,
  ``mem_mb`` and ``threads`` as its time limit, memory and CPUs; the results equal a local run's;
* an unknown account is refused before anything is submitted; per-site overrides
  (``--set-threads``, ``--set-resources``) and the ``squeue`` status command work;
* a fault survived: a predictive solve job cancelled mid-flight (``scancel``, both attempts of
  the profile's ``retries: 1``) fails the run, leaves no partial output, and a second invocation
  runs exactly the jobs that did not finish, ending with the uninterrupted run's results; the same
  for a local run interrupted with Ctrl-C (SIGINT to its process group) during the seat sweep.

Marked ``slurm`` and left out of the default ``pytest`` run (``addopts`` in pyproject.toml);
``.ci/run`` runs ``pytest -m slurm`` as its own step with HANDRIM_REQUIRE_SLURM=1, where a machine
that cannot run the cluster fails the step instead of skipping it. Every Snakemake run here has a
timeout: with SLURM, a hang is the failure mode.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scratch_workflow import ROOT, scratch_copy
from snakemake_log import RunLog, parse_log

pytestmark = pytest.mark.slurm

QUICK = Path(__file__).with_name("quick_config.yaml")
SUBJECT = "wcB003"
SLURM_UP, SLURM_DOWN = ROOT / ".ci" / "slurm-up", ROOT / ".ci" / "slurm-down"
#: exit status of .ci/slurm-up when this machine cannot run a cluster (not root, no packages)
CANNOT = 77
#: the solve rules: SLURM jobs under the profile (the plotting/gathering rules are localrules)
SOLVE_RULES = {
    "fit_torque",
    "identify_bsip",
    "validate_invdyn",
    "predictive_solve",
    "sweep_base",
    "sweep_row",
    "sweep_sensitivity",
}
#: a whole quick-config run, and a partial one, may take this long on a loaded 2-core machine
RUN_TIMEOUT_S, PARTIAL_TIMEOUT_S = 2400, 1500
#: cluster and local results agree to this relative tolerance (same code, same machine)
RTOL = 1e-6


def _required() -> bool:
    """CI (``.ci/run`` sets HANDRIM_REQUIRE_SLURM=1; CI=true also counts) must not skip."""
    return os.environ.get("HANDRIM_REQUIRE_SLURM") == "1" or os.environ.get("CI", "").lower() in ("1", "true", "yes")


def _cannot(reason: str):
    if _required():
        pytest.fail(f"the live-cluster tests must run here (HANDRIM_REQUIRE_SLURM/CI is set), but: {reason}")
    pytest.skip(reason)


# --- running things with a bound ---------------------------------------------------------------


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait(timeout=30)


def run_bounded(cmd: list[str], cwd: Path, log: Path, env: dict, timeout: float) -> tuple[int, str, float]:
    """Run ``cmd`` in its own process group, output to ``log``; kill the whole group and fail the
    test when it takes longer than ``timeout`` seconds. Returns (exit status, output, seconds)."""
    start = time.monotonic()
    with open(log, "w", encoding="utf-8") as out:
        proc = subprocess.Popen(
            cmd,
            cwd=cwd,
            stdout=out,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            env=env,
            start_new_session=True,
        )
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            _kill_group(proc)
            text = log.read_text(encoding="utf-8", errors="replace")
            pytest.fail(
                f"{' '.join(cmd[:6])} ... did not finish within {timeout:.0f} s (killed); last output:\n{text[-4000:]}"
            )
    return proc.returncode, log.read_text(encoding="utf-8", errors="replace"), time.monotonic() - start


def snakemake_cmd(wd: Path, *args: str) -> list[str]:
    return [
        sys.executable,
        "-m",
        "snakemake",
        "--snakefile",
        str(wd / "Snakefile"),
        "--directory",
        str(wd),
        "--configfile",
        str(QUICK),
        *args,
    ]


def profile_args(wd: Path) -> list[str]:
    return ["--workflow-profile", str(wd / "workflow" / "profiles" / "slurm")]


LOCAL_ARGS = ["--workflow-profile", "none", "--cores", "2"]


def sh(*cmd: str, timeout: float = 60) -> str:
    """A SLURM client command's output (fails the test on a non-zero exit)."""
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    assert run.returncode == 0, f"{' '.join(cmd)}: {run.stderr}"
    return run.stdout


# --- the cluster -------------------------------------------------------------------------------


@dataclass
class Cluster:
    env: dict  # os.environ plus HANDRIM_SLURM_ACCOUNT / HANDRIM_SLURM_PARTITION
    account: str
    partition: str
    up_seconds: float


@pytest.fixture(scope="session")
def cluster():
    """Start the cluster with .ci/slurm-up (installing the packages if missing); stop it with
    .ci/slurm-down at the end -- unless it was already up before this session (then it is left as
    it was found)."""
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:  # the profile's executor
        _cannot("the [slurm] extra (snakemake-executor-plugin-slurm) is not installed")
    if os.geteuid() != 0:
        _cannot("a SLURM cluster needs root (daemons, /etc/slurm, packages)")
    start = time.monotonic()
    up = subprocess.run([str(SLURM_UP)], capture_output=True, text=True, timeout=1800, stdin=subprocess.DEVNULL)
    seconds = time.monotonic() - start
    sys.stderr.write(up.stderr)
    if up.returncode == CANNOT:
        _cannot(up.stderr.strip().splitlines()[-1] if up.stderr.strip() else "slurm-up: cannot run a cluster")
    assert up.returncode == 0, f".ci/slurm-up failed:\n{up.stderr[-4000:]}"
    site = dict(line.split("=", 1) for line in up.stdout.split() if "=" in line)
    started_here = "already up" not in up.stderr
    print(f"\nSLURM cluster up in {seconds:.1f} s ({'started' if started_here else 'already running'})")
    try:
        yield Cluster(
            {**os.environ, **site, "OMP_NUM_THREADS": "1"},
            site["HANDRIM_SLURM_ACCOUNT"],
            site["HANDRIM_SLURM_PARTITION"],
            seconds,
        )
    finally:
        # a test that failed half-way may leave jobs behind: cancel this account's jobs, then stop
        subprocess.run(["scancel", "--account", site["HANDRIM_SLURM_ACCOUNT"]], capture_output=True, timeout=60)
        if started_here:
            down = subprocess.run([str(SLURM_DOWN)], capture_output=True, text=True, timeout=300)
            sys.stderr.write(down.stderr)
            assert down.returncode == 0, f".ci/slurm-down failed:\n{down.stderr}"


# --- what Snakemake's log says about a run (parse_log: tests/workflow/snakemake_log.py) --------


def planned_jobs(text: str) -> set[tuple]:
    """(rule, wildcards) of every job a dry run (``-n``) lists."""
    return {job.key for job in parse_log(text).jobs.values()}


def sacct_records(run_id: str) -> list[dict]:
    """One sacct record per SLURM job of a Snakemake run (the plugin names every job by the run ID)."""
    fields = ["JobIDRaw", "Comment", "State", "Timelimit", "ReqMem", "ReqCPUS", "AllocCPUS", "Account", "Partition"]
    out = sh("sacct", "-X", "-n", "-P", "--starttime", "now-1days", "--name", run_id, "-o", ",".join(fields))
    return [dict(zip(fields, line.split("|"))) for line in out.splitlines() if line.strip()]


def slurm_timelimit(minutes: int) -> str:
    """sacct's Timelimit text for a limit of ``minutes`` (``[D-]HH:MM:SS``)."""
    days, rest = divmod(int(minutes), 24 * 60)
    text = f"{rest // 60:02d}:{rest % 60:02d}:00"
    return f"{days}-{text}" if days else text


# --- comparing results -------------------------------------------------------------------------


def _numeric_leaves(obj, prefix=""):
    """(path, value) of every number or bool in a JSON tree, without wall-time and provenance."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            if k not in ("timing", "provenance"):
                yield from _numeric_leaves(v, f"{prefix}.{k}")
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _numeric_leaves(v, f"{prefix}[{i}]")
    elif isinstance(obj, (bool, int, float)) or obj is None:
        yield prefix, obj


def _close(a, b) -> bool:
    if isinstance(a, bool) or isinstance(b, bool) or a is None or b is None:
        return a == b
    return math.isclose(a, b, rel_tol=RTOL, abs_tol=1e-9)


#: summary.json fields that say what a solve found (compared exactly or within RTOL)
SUMMARY_FIELDS = ("status", "verified")
#: numeric trees compared within RTOL: (file, top-level key)
RESULT_TREES = [
    ("torque/params.json", "joints"),
    ("sweep/summary.json", "best"),
    ("sweep/summary.json", "grid"),
    ("sweep/summary.json", "status_counts"),
]
#: result tables compared column by column (numbers within RTOL of the column's scale)
TABLES = [
    "bsip/bsip_2d.csv",
    "invdyn/metrics.csv",
    "predictive/seat_table.csv",
    "sweep/grid.csv",
    "sweep/sensitivity.csv",
]
#: columns that describe the solver's path or wall time, not the result
_NOT_RESULT = re.compile(r"iteration|timing|elapsed|wall|_seconds$")


def result_differences(a: Path, b: Path, scenarios=("B", "neutral")) -> list[str]:
    """Differences between two runs' ``results/<subject>`` folders: predictive status, verified and
    every number of ``results`` (push time, peak torques, ...) and the trajectory; the fitted
    torque parameters; the sweep's grid and best seats; the result tables."""
    diffs = []
    for scenario in scenarios:
        sa = json.loads((a / "predictive" / scenario / "summary.json").read_text())
        sb = json.loads((b / "predictive" / scenario / "summary.json").read_text())
        diffs += [f"{scenario}: {k} {sa[k]!r} != {sb[k]!r}" for k in SUMMARY_FIELDS if sa[k] != sb[k]]
        la, lb = dict(_numeric_leaves(sa["results"])), dict(_numeric_leaves(sb["results"]))
        diffs += [f"{scenario}: results{p} {la[p]} != {lb.get(p)}" for p in la if not _close(la[p], lb.get(p))]
        diffs += _table_differences(
            a / "predictive" / scenario / "trajectory.csv", b / "predictive" / scenario / "trajectory.csv"
        )
    for name, key in RESULT_TREES:
        la = dict(_numeric_leaves(json.loads((a / name).read_text())[key]))
        lb = dict(_numeric_leaves(json.loads((b / name).read_text())[key]))
        assert len(la) > 0, (name, key)
        diffs += [f"{name}: {key}{p} {la[p]} != {lb.get(p)}" for p in la if not _close(la[p], lb.get(p))]
    for table in TABLES:
        diffs += _table_differences(a / table, b / table)
    return diffs


def _table_differences(pa: Path, pb: Path) -> list[str]:
    ta, tb = pd.read_csv(pa), pd.read_csv(pb)
    if list(ta.columns) != list(tb.columns) or len(ta) != len(tb):
        return [f"{pa.name}: shape/columns differ ({ta.shape} vs {tb.shape})"]
    diffs = []
    for col in ta.columns:
        if _NOT_RESULT.search(col):
            continue
        x, y = ta[col], tb[col]
        if pd.api.types.is_numeric_dtype(x) and pd.api.types.is_numeric_dtype(y) and not pd.api.types.is_bool_dtype(x):
            xa, ya = x.to_numpy(float), y.to_numpy(float)
            scale = np.nanmax(np.abs(xa)) if np.isfinite(xa).any() else 0.0
            ok = np.isclose(xa, ya, rtol=RTOL, atol=RTOL * scale + 1e-12, equal_nan=True)
            if not ok.all():
                i = int(np.argmin(ok))
                diffs.append(f"{pa.parent.name}/{pa.name}: {col}[{i}] {xa[i]} != {ya[i]}")
        elif not x.equals(y):
            diffs.append(f"{pa.parent.name}/{pa.name}: column {col} differs")
    return diffs


# --- the runs ----------------------------------------------------------------------------------


@dataclass
class Run:
    wd: Path  # the scratch copy the run happened in (later tests change it)
    results: Path  # a copy of results/<subject> right after the run
    log: RunLog
    seconds: float


def _snapshot(wd: Path, dest: Path) -> Path:
    shutil.copytree(wd / "results" / SUBJECT, dest)
    return dest


@pytest.fixture(scope="module")
def local_run(tmp_path_factory, cluster) -> Run:
    """The quick configuration run locally once (2 cores), the reference of the cluster run. (It
    waits for the cluster fixture only so that a machine without a cluster skips it too.)"""
    base = tmp_path_factory.mktemp("local")
    wd = scratch_copy(base / "wd")
    rc, text, seconds = run_bounded(
        snakemake_cmd(wd, *LOCAL_ARGS),
        wd,
        base / "snakemake.log",
        {**os.environ, "OMP_NUM_THREADS": "1"},
        RUN_TIMEOUT_S,
    )
    assert rc == 0, text[-5000:]
    print(f"\nquick config, local run (2 cores): {seconds:.0f} s")
    return Run(wd, _snapshot(wd, base / "results"), parse_log(text), seconds)


@pytest.fixture(scope="module")
def cluster_run(tmp_path_factory, cluster, local_run) -> Run:
    """The quick configuration through the SLURM profile (after the local run: they would share
    the 2 cores)."""
    base = tmp_path_factory.mktemp("cluster")
    wd = scratch_copy(base / "wd")
    rc, text, seconds = run_bounded(
        snakemake_cmd(wd, *profile_args(wd)), wd, base / "snakemake.log", cluster.env, RUN_TIMEOUT_S
    )
    assert rc == 0, text[-5000:]
    print(f"\nquick config on the SLURM cluster: {seconds:.0f} s (locally: {local_run.seconds:.0f} s)")
    return Run(wd, _snapshot(wd, base / "results"), parse_log(text), seconds)


# --- the tests ---------------------------------------------------------------------------------


def test_an_unknown_account_is_refused_before_anything_is_submitted(cluster, tmp_path):
    wd = scratch_copy(tmp_path / "wd")
    env = {**cluster.env, "HANDRIM_SLURM_ACCOUNT": "no_such_account"}
    rc, text, _ = run_bounded(snakemake_cmd(wd, *profile_args(wd)), wd, tmp_path / "snakemake.log", env, 600)
    assert rc != 0
    assert "The given account no_such_account appears to be invalid" in text, text[-3000:]
    assert "has been submitted with SLURM jobid" not in text
    assert sacct_records(parse_log(text).run_id) == []


def test_every_cluster_job_is_a_completed_slurm_job_with_the_rules_resources(cluster, cluster_run):
    log = cluster_run.log
    cluster_jobs = {jid: job for jid, job in log.jobs.items() if not job.local}
    assert SOLVE_RULES <= {job.rule for job in cluster_jobs.values()}
    assert {job.rule for job in log.jobs.values() if job.local} >= {"sweep_gather", "sweep_report"}
    # every cluster rule job went out in exactly one SLURM job
    submitted = [jid for members in log.slurm_ids.values() for jid in members]
    assert sorted(submitted) == sorted(cluster_jobs), (log.slurm_ids, sorted(cluster_jobs))
    records = {r["JobIDRaw"]: r for r in sacct_records(log.run_id)}
    assert set(records) == set(log.slurm_ids), "sacct has one record per submitted job, no more"
    for slurm_id, members in log.slurm_ids.items():
        rec, jobs = records[slurm_id], [cluster_jobs[m] for m in members]
        where = f"SLURM job {slurm_id} ({', '.join(f'{j.rule}{j.wildcards}' for j in jobs)}): {rec}"
        assert rec["State"] == "COMPLETED", where
        assert (rec["Account"], rec["Partition"]) == (cluster.account, cluster.partition), where
        if len(jobs) == 1 and jobs[0].group is None:
            job = jobs[0]
            assert rec["Comment"] == f"rule_{job.rule}_wildcards_{'_'.join(job.wildcards.values())}", where
        else:  # a group job (the sweep's rows, grouped by the profile)
            assert rec["Comment"].startswith(f"rule_{jobs[0].group}"), where
        # the rules' declared resources reached the scheduler (a group gets the largest of its members')
        runtime = max(int(j.resources["runtime"]) for j in jobs)
        mem_mb = max(int(j.resources["mem_mb"]) for j in jobs)
        threads = max(j.threads for j in jobs)
        assert rec["Timelimit"] == slurm_timelimit(runtime), where
        assert rec["ReqMem"] == f"{mem_mb}M", where
        assert int(rec["ReqCPUS"]) == threads and int(rec["AllocCPUS"]) == threads, where


def test_cluster_results_equal_the_local_run(cluster_run, local_run):
    summary = json.loads((cluster_run.results / "predictive" / "neutral" / "summary.json").read_text())
    assert summary["status"] == "solved" and summary["verified"] is True, summary["reason"]
    assert (cluster_run.results / "sweep" / "sweep.pdf").read_bytes()[:5] == b"%PDF-"
    diffs = result_differences(cluster_run.results, local_run.results)
    assert not diffs, "\n".join(diffs[:40])


def test_site_overrides_and_the_sacct_status_command_reach_the_scheduler(cluster, local_run, tmp_path):
    """A site's per-rule overrides (command line, or the profile's set-resources/set-threads) become
    the SLURM job's CPUs, memory and time limit; the plugin's own status command (sacct, which the
    profile replaces by squeue) also sees a job through; two threads do not change the fit."""
    wd = scratch_copy(tmp_path / "wd")
    target = f"results/{SUBJECT}/torque/params.json"
    rc, text, _ = run_bounded(
        snakemake_cmd(
            wd,
            *profile_args(wd),
            "--slurm-status-command",
            "sacct",
            "--set-threads",
            "fit_torque=2",
            "--set-resources",
            "fit_torque:mem_mb=1234",
            "fit_torque:runtime=7",
            "--",
            target,
        ),
        wd,
        tmp_path / "snakemake.log",
        cluster.env,
        PARTIAL_TIMEOUT_S,
    )
    assert rc == 0, text[-4000:]
    log = parse_log(text)
    [(slurm_id, _members)] = log.slurm_ids.items()
    [rec] = sacct_records(log.run_id)
    assert rec["JobIDRaw"] == slurm_id and rec["State"] == "COMPLETED", rec
    assert (rec["AllocCPUS"], rec["ReqMem"], rec["Timelimit"]) == ("2", "1234M", "00:07:00"), rec
    a = dict(_numeric_leaves(json.loads((wd / target).read_text())["joints"]))
    b = dict(_numeric_leaves(json.loads((local_run.results / "torque" / "params.json").read_text())["joints"]))
    assert a.keys() == b.keys() and all(_close(a[k], b[k]) for k in a)


# --- faults ------------------------------------------------------------------------------------


def _wait(what: str, condition, timeout: float, proc: subprocess.Popen, log: Path, poll: float = 0.5):
    """Poll ``condition()`` until it returns a true value (returned); fail if the run ends first
    or ``timeout`` seconds pass."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        if proc.poll() is not None:
            pytest.fail(
                f"the run ended (status {proc.returncode}) before {what}:\n{log.read_text(errors='replace')[-4000:]}"
            )
        time.sleep(poll)
    _kill_group(proc)
    pytest.fail(f"timed out after {timeout:.0f} s waiting for {what}:\n{log.read_text(errors='replace')[-4000:]}")


def _running_slurm_job(comment: str, exclude=()) -> str | None:
    """The id of a RUNNING job of ours whose comment is ``comment`` (not one of ``exclude``)."""
    out = sh("squeue", "-h", "-t", "RUNNING", "-o", "%i|%k")
    for line in out.splitlines():
        jobid, _, job_comment = line.partition("|")
        if job_comment.strip() == comment and jobid.strip() not in exclude:
            return jobid.strip()
    return None


def _state(slurm_id: str) -> str:
    return sh("sacct", "-X", "-n", "-P", "-j", slurm_id, "-o", "State").strip()


def _no_partial_output(folder: Path, names: list[str]) -> list[str]:
    """What is left of ``names`` in ``folder``: the files, or the atomic writers' temporaries."""
    left = [n for n in names if (folder / n).exists()]
    left += [p.name for p in folder.glob(".*")] if folder.is_dir() else []
    return left


def _dry_run(wd: Path, args: list[str], env: dict, log: Path) -> set[tuple]:
    rc, text, _ = run_bounded(snakemake_cmd(wd, "-n", *args), wd, log, env, 600)
    assert rc == 0, text[-3000:]
    return planned_jobs(text)


def test_a_cancelled_solve_job_fails_the_run_and_a_rerun_finishes_it(cluster, cluster_run, tmp_path):
    wd, env = cluster_run.wd, cluster.env
    pred = wd / "results" / SUBJECT / "predictive"
    for scenario in ("B", "neutral"):  # both solves again; B's will be cancelled
        for name in ("summary.json", "trajectory.csv"):
            (pred / scenario / name).unlink()
    solve_log = wd / "results" / SUBJECT / "logs" / "predictive_solve_B.log"
    solve_log.unlink()
    planned = _dry_run(wd, profile_args(wd), env, tmp_path / "dry_before.log")
    assert ("predictive_solve", (("scenario", "B"), ("subject", SUBJECT))) in planned

    log = tmp_path / "failed_run.log"
    comment = f"rule_predictive_solve_wildcards_{SUBJECT}_B"
    with open(log, "w", encoding="utf-8") as out:
        proc = subprocess.Popen(
            snakemake_cmd(wd, *profile_args(wd)),
            cwd=wd,
            stdout=out,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            env=env,
            start_new_session=True,
        )
        try:
            cancelled = []
            for attempt in (1, 2):  # the profile's `retries: 1` resubmits the job once
                # mid-flight: the SLURM job runs and the rule's script has started (it opened its log)
                job = _wait(
                    f"attempt {attempt} of B's solve to run",
                    lambda: solve_log.exists() and _running_slurm_job(comment, cancelled),
                    900,
                    proc,
                    log,
                )
                sh("scancel", job)
                cancelled.append(job)
                cancelled_now = lambda job=job: _state(job).startswith("CANCELLED")  # noqa: E731
                _wait(f"SLURM job {job} to be cancelled", cancelled_now, 60, proc, log)
                solve_log.unlink(missing_ok=True)  # so that the next attempt is recognised by its log
            proc.wait(timeout=PARTIAL_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            _kill_group(proc)
            pytest.fail(f"the run did not end after its job was cancelled:\n{log.read_text()[-4000:]}")
    text = log.read_text(errors="replace")
    assert proc.returncode != 0, text[-3000:]
    for job in cancelled:
        assert re.search(rf"SLURM-job '{job}' failed, SLURM status is: 'CANCELLED'", text), text[-3000:]
    assert "Error in rule predictive_solve" in text
    assert not _no_partial_output(pred / "B", ["summary.json", "trajectory.csv"]), list((pred / "B").iterdir())

    # a second invocation runs exactly what the failed run did not finish
    failed = parse_log(text)
    done = {failed.jobs[j].key for j in failed.finished if j in failed.jobs}
    todo = _dry_run(wd, profile_args(wd), env, tmp_path / "dry_after.log")
    assert todo == planned - done, (sorted(todo), sorted(planned - done))
    rc, text, _ = run_bounded(snakemake_cmd(wd, *profile_args(wd)), wd, tmp_path / "rerun.log", env, PARTIAL_TIMEOUT_S)
    assert rc == 0, text[-4000:]
    assert planned_jobs(text) == todo
    diffs = result_differences(wd / "results" / SUBJECT, cluster_run.results)
    assert not diffs, "\n".join(diffs[:40])


def test_ctrl_c_during_the_sweep_and_a_rerun_finishes_it(local_run, tmp_path):
    wd = local_run.wd
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    sweep = wd / "results" / SUBJECT / "sweep"
    rows = sweep / "rows"
    names = [p.name for p in rows.glob("row_00.*")]
    assert len(names) == 3, names
    # the sweep from its rows on (Snakemake does not remake a missing intermediate file, the row,
    # while the final outputs made from it are up to date): the base solve stays
    for path in [*rows.iterdir(), *(p for p in sweep.iterdir() if p.is_file())]:
        path.unlink()
    # interrupted while the sensitivity job re-solves the recommended seats (several seconds): the
    # quick grid's row job is a single warm solve and may finish before a signal reaches it
    sens_log = wd / "results" / SUBJECT / "logs" / "sweep_sensitivity.log"
    sens_log.unlink(missing_ok=True)
    sens_outputs = ["sensitivity.csv", "sensitivity.json", "sensitivity_timing.json"]
    sens_key = ("sweep_sensitivity", (("subject", SUBJECT),))
    planned = _dry_run(wd, LOCAL_ARGS, env, tmp_path / "dry_before.log")
    assert ("sweep_row", (("row", "00"), ("subject", SUBJECT))) in planned and sens_key in planned, planned

    log = tmp_path / "interrupted.log"
    with open(log, "w", encoding="utf-8") as out:
        proc = subprocess.Popen(
            snakemake_cmd(wd, *LOCAL_ARGS),
            cwd=wd,
            stdout=out,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            env=env,
            start_new_session=True,
        )
        try:
            # mid-sweep: the sensitivity job's script has started (it opened its log; its solves
            # follow after the problem is built)
            _wait("the sweep sensitivity job to start", sens_log.exists, 900, proc, log, poll=0.2)
            os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C in a terminal sends
            proc.wait(timeout=300)
        except subprocess.TimeoutExpired:
            _kill_group(proc)
            pytest.fail(f"Snakemake did not stop within 300 s of SIGINT:\n{log.read_text()[-4000:]}")
    text = log.read_text(errors="replace")
    assert proc.returncode != 0, text[-3000:]
    interrupted = parse_log(text)
    done = {interrupted.jobs[j].key for j in interrupted.finished if j in interrupted.jobs}
    assert sens_key not in done, "the sensitivity job finished before the interrupt: nothing was interrupted"
    # the interrupted job's outputs: absent, or (when its script had just written them, before
    # Snakemake recorded the job as finished) complete files that the rerun replaces; never a
    # half-written file or an atomic writer's temporary
    assert not list(sweep.glob(".*")) and not list(rows.glob(".*")), list(sweep.iterdir())
    for name in sens_outputs:
        if (sweep / name).exists():
            _ = pd.read_csv(sweep / name) if name.endswith(".csv") else json.loads((sweep / name).read_text())
    # the jobs that finished before the interrupt left complete outputs (the row's three files)
    assert sorted(p.name for p in rows.glob("row_00.*")) == sorted(names), list(rows.iterdir())

    todo = _dry_run(wd, LOCAL_ARGS, env, tmp_path / "dry_after.log")
    assert sens_key in todo
    assert todo == planned - done, (sorted(todo), sorted(planned - done))
    rc, text, _ = run_bounded(snakemake_cmd(wd, *LOCAL_ARGS), wd, tmp_path / "rerun.log", env, PARTIAL_TIMEOUT_S)
    assert rc == 0, text[-4000:]
    assert planned_jobs(text) == todo
    diffs = result_differences(wd / "results" / SUBJECT, local_run.results)
    assert not diffs, "\n".join(diffs[:40])
