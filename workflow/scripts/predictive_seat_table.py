"""Snakemake wrapper: seat_table.csv and seat_table.pdf (Table 5.2 analogue)."""

import logging
from pathlib import Path

from handrim.predictive.report import write_seat_table

sm = snakemake  # noqa: F821 (injected by Snakemake)
Path(sm.log[0]).parent.mkdir(parents=True, exist_ok=True)
logging.basicConfig(filename=sm.log[0], filemode="w", level=logging.INFO,
                    format="%(asctime)s %(levelname)s %(name)s: %(message)s")
table = write_seat_table(sm.output.csv, sm.output.pdf, {k: Path(v) for k, v in sm.params.seats.items()},
                         dict(sm.params.settings), sm.wildcards.subject, input_files=list(sm.input.raw))
logging.info("seat table: %d rows", len(table))
