"""Snakemake wrapper of stage bsip: the same function as `handrim identify-bsip`."""

import logging
import sys
from pathlib import Path

from handrim.bsip.settings import BsipSettings
from handrim.bsip.stage import run_bsip_stage, summary_lines
from handrim.errors import HandrimError

sm = snakemake  # noqa: F821 (injected by Snakemake)
Path(sm.log[0]).parent.mkdir(parents=True, exist_ok=True)
logging.basicConfig(filename=sm.log[0], filemode="w", level=logging.INFO,
                    format="%(asctime)s %(levelname)s %(name)s: %(message)s")
try:
    result = run_bsip_stage(sm.input.bsip, Path(sm.output.bsip_2d).parent, sm.input.session,
                            BsipSettings.from_config(dict(sm.params.settings)), sm.wildcards.subject)
except HandrimError as exc:
    logging.error("%s", exc)
    print(f"identify_bsip: error: {exc}", file=sys.stderr)
    sys.exit(2)
for line in summary_lines(result):
    logging.info("%s", line)
logging.info("stage bsip finished in %.1f s", result.seconds)
