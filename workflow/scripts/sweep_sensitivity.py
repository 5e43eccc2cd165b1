"""Snakemake wrapper: re-solves of the recommended seats at ±1 SE of the torque-generator
parameters (`handrim sweep sensitivity`)."""

import logging
from pathlib import Path

from handrim.sweep.sensitivity import run_sensitivity

sm = snakemake  # noqa: F821 (injected by Snakemake)
Path(sm.log[0]).parent.mkdir(parents=True, exist_ok=True)
logging.basicConfig(filename=sm.log[0], filemode="w", level=logging.INFO,
                    format="%(asctime)s %(levelname)s %(name)s: %(message)s")
paths = {"torque_params": Path(sm.input.torque), "bsip_2d": Path(sm.input.bsip), "bsip_3d": Path(sm.input.bsip3d),
         "session": Path(sm.input.session), "reference": None}
doc = run_sensitivity(paths, dict(sm.params.settings), Path(sm.params.sweep_dir))
logging.info("%d variants on %d seats", len(doc["variants"]), len(doc["candidates"]))
