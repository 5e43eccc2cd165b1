"""Snakemake wrapper: grid.csv, summary.json and timing.json from the row files (`handrim sweep gather`)."""

import logging
from pathlib import Path

from handrim.sweep.stage import run_gather

sm = snakemake  # noqa: F821 (injected by Snakemake)
Path(sm.log[0]).parent.mkdir(parents=True, exist_ok=True)
logging.basicConfig(filename=sm.log[0], filemode="w", level=logging.INFO,
                    format="%(asctime)s %(levelname)s %(name)s: %(message)s")
grid = run_gather(dict(sm.params.settings), sm.wildcards.subject, Path(sm.params.sweep_dir),
                  [Path(p) for p in sm.input.upstream])
logging.info("%d seats, %d verified", len(grid), int(grid["verified"].sum()))
