"""Snakemake wrapper: re-solves of the recommended seats at ±1 SE of the torque-generator
parameters (`handrim sweep sensitivity`)."""

from pathlib import Path

from handrim.rulejob import rule_job, solve_inputs
from handrim.sweep.sensitivity import run_sensitivity

sm = snakemake  # noqa: F821 (injected by Snakemake)
with rule_job(sm) as log:
    doc = run_sensitivity(solve_inputs(sm), dict(sm.params.settings), Path(sm.params.sweep_dir))
    log.info("%d variants on %d seats", len(doc["variants"]), len(doc["candidates"]))
