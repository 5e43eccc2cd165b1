"""Snakemake wrapper of one half of the sweep's spine (the base seat's column on one side of the
base row): the same function as `handrim sweep spine --side down|up`."""

from pathlib import Path

from handrim.rulejob import rule_job, solve_inputs
from handrim.sweep.stage import run_spine

sm = snakemake  # noqa: F821 (injected by Snakemake)
with rule_job(sm) as log:
    sweep_dir = Path(sm.params.sweep_dir)
    records = run_spine(solve_inputs(sm), dict(sm.params.settings), sm.wildcards.side, sweep_dir, sweep_dir)
    log.info("spine %s: %s", sm.wildcards.side, ", ".join(f"{r['x_cm']:+g}:{r['status']}" for r in records))
