"""The Snakemake-log parser of the live-cluster tests, on two real logs of the quick
configuration on the CI cluster: in one, the seat-sweep group job is submitted before the plain
``sweep_row_credible`` job of the same scheduling round; in the other, after it (the order in
which the live test's parser once lost the group's member, a flaky cluster failure)."""

from __future__ import annotations

from pathlib import Path

import pytest
from snakemake_log import parse_log

LOGS = Path(__file__).with_name("logs")


@pytest.mark.parametrize(
    "name, group_slurm_id, plain_slurm_id",
    [
        ("slurm_group_job_submitted_first.log", "247", "248"),
        ("slurm_group_and_plain_job_in_one_round.log", "265", "264"),
    ],
)
def test_every_cluster_job_is_found_in_exactly_one_submission(name, group_slurm_id, plain_slurm_id):
    log = parse_log((LOGS / name).read_text(encoding="utf-8"))
    cluster_jobs = {jid for jid, job in log.jobs.items() if not job.local}
    submitted = [jid for members in log.slurm_ids.values() for jid in members]
    assert sorted(submitted) == sorted(cluster_jobs)
    assert len(cluster_jobs) == 12 and len(log.slurm_ids) == 12
    # the group's one member, and the plain job printed after it in the same round
    assert log.slurm_ids[group_slurm_id] == ["13"]
    assert log.jobs["13"].rule == "sweep_row" and log.jobs["13"].group == "sweep_rows"
    assert log.slurm_ids[plain_slurm_id] == ["16"]
    assert log.jobs["16"].rule == "sweep_row_credible" and log.jobs["16"].group is None
    assert log.jobs["13"].wildcards == {"subject": "wcB003", "row": "00"}
    assert log.jobs["13"].resources["slurm_partition"] == "handrim_ci"
    assert log.finished >= cluster_jobs
    assert log.run_id is not None


def test_a_group_submission_without_its_block_is_an_error():
    text = "Job 893d6e01-737c-59ab-9001-4bf472969295 has been submitted with SLURM jobid 7 (log: x).\n"
    with pytest.raises(ValueError, match="no group block"):
        parse_log(text)
