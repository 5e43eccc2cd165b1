"""Snakemake wrapper of the sweep's base step (base solve + the line through the base seat):
the same function as `handrim sweep base`."""

import logging
import sys
from pathlib import Path

from handrim.errors import HandrimError
from handrim.sweep.stage import run_base

sm = snakemake  # noqa: F821 (injected by Snakemake)
Path(sm.log[0]).parent.mkdir(parents=True, exist_ok=True)
logging.basicConfig(filename=sm.log[0], filemode="w", level=logging.INFO,
                    format="%(asctime)s %(levelname)s %(name)s: %(message)s")
paths = {"torque_params": Path(sm.input.torque), "bsip_2d": Path(sm.input.bsip), "bsip_3d": Path(sm.input.bsip3d),
         "session": Path(sm.input.session), "reference": None}
try:
    doc = run_base(paths, dict(sm.params.settings), Path(sm.params.sweep_dir))
except HandrimError as exc:
    logging.error("%s", exc)
    print(f"sweep_base: error: {exc}", file=sys.stderr)
    sys.exit(2)
logging.info("base %s; line: %s", doc["base_status"], ", ".join(f"{r['x_cm']:+g}:{r['status']}" for r in doc["records"]))
