"""Snakemake wrapper of one row of the seat grid: the same function as `handrim sweep row --row N`."""

from pathlib import Path

from handrim.rulejob import rule_job, solve_inputs
from handrim.sweep.stage import run_row

sm = snakemake  # noqa: F821 (injected by Snakemake)
with rule_job(sm) as log:
    sweep_dir = Path(sm.params.sweep_dir)
    records = run_row(solve_inputs(sm), dict(sm.params.settings), int(sm.wildcards.row), sweep_dir, sweep_dir)
    log.info("row %s: %s", sm.wildcards.row, ", ".join(f"{r['y_cm']:+g}:{r['status']}" for r in records))
