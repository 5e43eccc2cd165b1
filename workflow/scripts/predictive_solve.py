"""Snakemake wrapper of stage predictive (one scenario): the same function as `handrim solve`."""

import logging
import sys
from pathlib import Path

from handrim.errors import HandrimError
from handrim.predictive.stage import run_scenario

sm = snakemake  # noqa: F821 (injected by Snakemake)
Path(sm.log[0]).parent.mkdir(parents=True, exist_ok=True)
logging.basicConfig(filename=sm.log[0], filemode="w", level=logging.INFO,
                    format="%(asctime)s %(levelname)s %(name)s: %(message)s")
paths = {"torque_params": Path(sm.input.torque), "bsip_2d": Path(sm.input.bsip), "bsip_3d": Path(sm.input.bsip3d),
         "session": Path(sm.input.session),
         "reference": Path(sm.input.reference[0]) if len(sm.input.reference) else None}
try:
    result, summary = run_scenario(paths, dict(sm.params.settings), sm.wildcards.scenario,
                                   Path(sm.output.summary).parent, sm.wildcards.subject)
except HandrimError as exc:
    logging.error("%s", exc)
    print(f"predictive_solve: error: {exc}", file=sys.stderr)
    sys.exit(2)
logging.info("scenario %s: %s (%s)", sm.wildcards.scenario, summary["status"], summary["reason"])
