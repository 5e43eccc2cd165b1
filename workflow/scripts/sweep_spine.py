"""Snakemake wrapper of one half of the sweep's spine (the base seat's column on one side of the
base row): the same function as `handrim sweep spine --side down|up`."""

import logging
import sys
from pathlib import Path

from handrim.errors import HandrimError
from handrim.sweep.stage import run_spine

sm = snakemake  # noqa: F821 (injected by Snakemake)
Path(sm.log[0]).parent.mkdir(parents=True, exist_ok=True)
logging.basicConfig(filename=sm.log[0], filemode="w", level=logging.INFO,
                    format="%(asctime)s %(levelname)s %(name)s: %(message)s")
paths = {"torque_params": Path(sm.input.torque), "bsip_2d": Path(sm.input.bsip), "bsip_3d": Path(sm.input.bsip3d),
         "session": Path(sm.input.session), "reference": None}
sweep_dir = Path(sm.params.sweep_dir)
try:
    records = run_spine(paths, dict(sm.params.settings), sm.wildcards.side, sweep_dir, sweep_dir)
except HandrimError as exc:
    logging.error("%s", exc)
    print(f"sweep_spine: error: {exc}", file=sys.stderr)
    sys.exit(2)
logging.info("spine %s: %s", sm.wildcards.side, ", ".join(f"{r['x_cm']:+g}:{r['status']}" for r in records))
