"""Snakemake wrapper: predictive.pdf of one scenario (its family on the same axes)."""

import logging
from pathlib import Path

from handrim.predictive.report import write_scenario_report

sm = snakemake  # noqa: F821 (injected by Snakemake)
Path(sm.log[0]).parent.mkdir(parents=True, exist_ok=True)
logging.basicConfig(filename=sm.log[0], filemode="w", level=logging.INFO,
                    format="%(asctime)s %(levelname)s %(name)s: %(message)s")
write_scenario_report(sm.output.pdf, sm.wildcards.scenario, {k: Path(v) for k, v in sm.params.family.items()},
                      dict(sm.params.settings), sm.wildcards.subject,
                      reference=sm.input.reference[0] if len(sm.input.reference) else None,
                      input_files=list(sm.input.results) + list(sm.input.raw))
logging.info("wrote %s", sm.output.pdf)
