"""Snakemake wrapper: sweep.pdf and sweep_maps.png (`handrim sweep report`)."""

import logging
from pathlib import Path

from handrim.sweep.report import write_report

sm = snakemake  # noqa: F821 (injected by Snakemake)
Path(sm.log[0]).parent.mkdir(parents=True, exist_ok=True)
logging.basicConfig(filename=sm.log[0], filemode="w", level=logging.INFO,
                    format="%(asctime)s %(levelname)s %(name)s: %(message)s")
write_report(dict(sm.params.settings), sm.wildcards.subject, Path(sm.params.sweep_dir), [Path(p) for p in sm.input.upstream])
logging.info("wrote %s", sm.output.pdf)
