"""What a Snakemake log says about a run: the rule jobs (``rule``/``localrule`` blocks and the
members of group jobs), the SLURM job each went out as, and the jobs reported finished.

Used by the live-cluster tests (tests/workflow/test_slurm_live.py) and tested on its own with
log fragments from real runs (tests/workflow/test_snakemake_log.py), so a parser slip shows up in
the default suite and not as a flaky cluster test.
"""

from __future__ import annotations

import re
from collections import deque
from dataclasses import dataclass, field


@dataclass
class RuleJob:
    rule: str
    jobid: str
    local: bool
    wildcards: dict = field(default_factory=dict)
    resources: dict = field(default_factory=dict)
    threads: int = 1
    group: str | None = None

    @property
    def key(self) -> tuple[str, tuple]:
        return self.rule, tuple(sorted(self.wildcards.items()))


@dataclass
class RunLog:
    text: str
    jobs: dict[str, RuleJob]  # by Snakemake jobid
    slurm_ids: dict[str, list[str]]  # SLURM job id -> the Snakemake jobids it ran
    finished: set[str]  # Snakemake jobids reported finished
    run_id: str | None


def _kv(text: str) -> dict:
    return dict(item.split("=", 1) for item in (s.strip() for s in text.split(",")) if "=" in item)


def parse_log(text: str) -> RunLog:
    """Parse a Snakemake log (see the module docstring).

    Snakemake prints the blocks of one scheduling round first and their submission lines after,
    so a group job's block and plain jobs' blocks can precede any of the submissions. A group's
    submission names the group by a UUID the header does not print; groups are submitted in the
    order their blocks were printed, so they are kept in a queue of pending groups, and a plain
    job's submission (a numeric jobid) leaves that queue alone.
    """
    jobs: dict[str, RuleJob] = {}
    slurm_ids: dict[str, list[str]] = {}
    pending_groups: deque[tuple[str, list[str]]] = deque()  # (group name, member jobids)
    current = None
    for line in text.splitlines():
        if m := re.search(r"Group job (\w+) \(jobs in", line):
            pending_groups.append((m.group(1), []))
            current = None
        elif m := re.match(r"^(\s*)(local)?rule (\w+):$", line):
            indented = bool(m.group(1))  # a group's members are indented under its header
            group = pending_groups[-1][0] if indented and pending_groups else None
            current = RuleJob(rule=m.group(3), jobid="", local=bool(m.group(2)), group=group)
        elif current and (m := re.match(r"^\s+(jobid|wildcards|resources|threads): (.*)$", line)):
            key, value = m.groups()
            if key == "jobid":
                current.jobid = value.strip()
                jobs[current.jobid] = current
                if current.group:
                    pending_groups[-1][1].append(current.jobid)
            elif key == "wildcards":
                current.wildcards = _kv(value)
            elif key == "resources":
                current.resources = _kv(value)
            else:
                current.threads = int(value)
        elif m := re.search(r"Job (\S+) has been submitted with SLURM jobid (\d+)", line):
            snake_id, slurm_id = m.groups()
            if snake_id.isdigit():
                members = [snake_id]
            elif pending_groups:
                members = pending_groups.popleft()[1]
            else:
                raise ValueError(f"group job {snake_id} submitted, but no group block was printed before it")
            slurm_ids.setdefault(slurm_id, []).extend(members)
            current = None
        elif re.match(r"^\S", line):  # a block's lines are indented; anything else ends it
            current = None
    finished = set(re.findall(r"Finished jobid: (\S+) \(Rule", text))
    run_id = m.group(1) if (m := re.search(r"SLURM run ID: (\S+)", text)) else None
    return RunLog(text, jobs, slurm_ids, finished, run_id)
