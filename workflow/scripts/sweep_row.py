"""Snakemake wrapper of one row of the seat grid: the same function as `handrim sweep row --row N`."""

import logging
import sys
from pathlib import Path

from handrim.errors import HandrimError
from handrim.sweep.stage import run_row

sm = snakemake  # noqa: F821 (injected by Snakemake)
Path(sm.log[0]).parent.mkdir(parents=True, exist_ok=True)
logging.basicConfig(filename=sm.log[0], filemode="w", level=logging.INFO,
                    format="%(asctime)s %(levelname)s %(name)s: %(message)s")
paths = {"torque_params": Path(sm.input.torque), "bsip_2d": Path(sm.input.bsip), "bsip_3d": Path(sm.input.bsip3d),
         "session": Path(sm.input.session), "reference": None}
sweep_dir = Path(sm.params.sweep_dir)
try:
    records = run_row(paths, dict(sm.params.settings), int(sm.wildcards.row), sweep_dir, sweep_dir)
except HandrimError as exc:
    logging.error("%s", exc)
    print(f"sweep_row: error: {exc}", file=sys.stderr)
    sys.exit(2)
logging.info("row %s: %s", sm.wildcards.row, ", ".join(f"{r['y_cm']:+g}:{r['status']}" for r in records))
