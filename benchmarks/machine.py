"""What the shared machine was doing while a benchmark ran (printed beside its wall times).

Wall times on this 2-core virtual machine move by 20-40 % within an hour and by about 20 % from one
day to the next with the same code, mostly through other guests sharing the host's caches and
memory. :func:`snapshot` before and :func:`describe` after a run print the load average, the CPU
time the hypervisor took from this guest ("steal", from /proc/stat) and the run's CPU share, so a
reader can tell a busy run from a quiet one.
"""

from __future__ import annotations

import os
from pathlib import Path


def _cpu_ticks() -> tuple[int, ...] | None:
    """The "cpu" line of /proc/stat (None where there is none)."""
    stat = Path("/proc/stat")
    if not stat.is_file():
        return None
    fields = stat.read_text().split("\n", 1)[0].split()
    return tuple(int(v) for v in fields[1:9]) if fields and fields[0] == "cpu" else None


def snapshot() -> tuple[int, ...] | None:
    """The CPU counters to pass to :func:`describe` after the run."""
    return _cpu_ticks()


def describe(before: tuple[int, ...] | None) -> str:
    """One line: load average now, and between ``before`` and now the machine's busy and stolen
    shares of all cores' time."""
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    text = f"machine: load average {load} on {os.cpu_count()} cores"
    after = _cpu_ticks()
    if before is not None and after is not None:
        d = [a - b for a, b in zip(after, before)]
        total = sum(d)
        if total > 0:
            idle = d[3] + d[4]  # idle + iowait
            text += f"; during the run busy {100 * (total - idle) / total:.0f} %, stolen {100 * d[7] / total:.1f} %"
    return text
