"""Snakemake wrapper of stage invdyn: the same function as `handrim validate-invdyn`."""

import logging
import sys
from pathlib import Path

from handrim.errors import HandrimError
from handrim.invdyn.settings import InvdynSettings
from handrim.invdyn.stage import run_invdyn_stage, summary_lines

sm = snakemake  # noqa: F821 (injected by Snakemake)
Path(sm.log[0]).parent.mkdir(parents=True, exist_ok=True)
logging.basicConfig(filename=sm.log[0], filemode="w", level=logging.INFO,
                    format="%(asctime)s %(levelname)s %(name)s: %(message)s")
try:
    stage = run_invdyn_stage(sm.params.push_dir, sm.input.bsip_2d, Path(sm.output.torques).parent, sm.input.bsip_3d,
                             sm.input.session, InvdynSettings.from_config(dict(sm.params.settings)),
                             sm.wildcards.subject)
except HandrimError as exc:
    logging.error("%s", exc)
    print(f"validate_invdyn: error: {exc}", file=sys.stderr)
    sys.exit(2)
for line in summary_lines(stage.result):
    logging.info("%s", line)
logging.info("stage invdyn finished in %.1f s", stage.seconds)
