"""Snakemake wrapper of stage torque: the same function as `handrim fit-torque`."""

import logging
import sys
from pathlib import Path

from handrim.errors import HandrimError
from handrim.torque.settings import TorqueSettings
from handrim.torque.stage import run_torque_stage, summary_lines

sm = snakemake  # noqa: F821 (injected by Snakemake)
Path(sm.log[0]).parent.mkdir(parents=True, exist_ok=True)
logging.basicConfig(filename=sm.log[0], filemode="w", level=logging.INFO,
                    format="%(asctime)s %(levelname)s %(name)s: %(message)s")
try:
    result = run_torque_stage(sm.params.biodex_dir, Path(sm.output.params).parent, sm.params.literature_dir,
                              TorqueSettings.from_config(dict(sm.params.settings)), sm.wildcards.subject)
except HandrimError as exc:
    logging.error("%s", exc)
    print(f"fit_torque: error: {exc}", file=sys.stderr)
    sys.exit(2)
for line in summary_lines(result):
    logging.info("%s", line)
logging.info("stage torque finished in %.1f s", result.seconds)
