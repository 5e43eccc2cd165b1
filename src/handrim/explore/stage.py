"""``handrim explore --subject S``: the interactive seat explorer on http://127.0.0.1:PORT/.

Reads what ``handrim solve`` reads (``results/{S}/torque/params.json``,
``results/{S}/bsip/bsip_2d.csv``, ``raw_data/{S}/bsip_3d.csv``, ``raw_data/{S}/session.yaml``,
optionally the reference push) and the sweep's ``results/{S}/sweep/grid.csv`` for the map (the
page says so when it is missing). At start it solves the base scenario — by default the sweep's
``sweep.base_scenario`` — once, which builds the NLP; every slider release is then a warm
re-solve of that NLP plus verification (:mod:`handrim.explore.session`). The page is served by
Dash (``pip install -e ".[explore]"``) on the loopback interface only; Ctrl-C stops it.
"""

from __future__ import annotations

import argparse
import logging
import os
import time
from pathlib import Path

from handrim.config import load_config
from handrim.errors import ConfigError, HandrimError

log = logging.getLogger(__name__)

HOST = "127.0.0.1"
EXTRA_HINT = 'handrim explore needs the optional "explore" extra: pip install -e ".[explore]"'


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--subject", default=None, help="subject (default: the config's first subject)")
    parser.add_argument("--config", default="workflow/config.yaml", help="workflow config (default: %(default)s)")
    parser.add_argument(
        "--schema", default=None, help="config schema (default: schemas/config.schema.yaml beside the config)"
    )
    parser.add_argument(
        "--scenario",
        default=None,
        help="base scenario, a max_effort scenario of the config (default: sweep.base_scenario)",
    )
    parser.add_argument(
        "--torque-params", default=None, help="params.json (default: results/{subject}/torque/params.json)"
    )
    parser.add_argument(
        "--bsip", default=None, help="identified bsip_2d.csv (default: results/{subject}/bsip/bsip_2d.csv)"
    )
    parser.add_argument("--bsip3d", default=None, help="bsip_3d.csv (default: raw_data/{subject}/bsip_3d.csv)")
    parser.add_argument("--session", default=None, help="session.yaml (default: raw_data/{subject}/session.yaml)")
    parser.add_argument("--reference", default=None, help="reference push table (default: predictive.reference_push)")
    parser.add_argument(
        "--grid", default=None, help="sweep grid.csv for the map (default: results/{subject}/sweep/grid.csv)"
    )
    parser.add_argument(
        "--no-sweep-starts",
        dest="sweep_starts",
        action="store_false",
        help="do not warm-start from the sweep's solutions (beside --grid's grid.csv) even where they match",
    )
    parser.add_argument("--port", type=int, default=8050, help="port on 127.0.0.1 (default: %(default)s)")


def _import_dash():
    try:
        import dash  # noqa: F401
        import plotly  # noqa: F401
    except ModuleNotFoundError as exc:
        raise HandrimError(f"{EXTRA_HINT} ({exc.name} is not installed)") from None


def slider_ranges(config: dict, base_cm: tuple[float, float]) -> dict:
    """Slider ranges (cm) and marks: the sweep grid of the config, widened to the base seat."""
    from handrim.sweep.settings import SweepSettings

    sw = SweepSettings.from_config(config.get("sweep") or {})
    xs, ys = list(sw.x_cm), list(sw.y_cm)
    return {
        "x_range": (min(xs + [base_cm[0]]), max(xs + [base_cm[0]])),
        "y_range": (min(ys + [base_cm[1]]), max(ys + [base_cm[1]])),
        "marks_x": xs,
        "marks_y": ys,
    }


def make_explorer(args: argparse.Namespace, config: dict, subject: str):
    from handrim.explore.session import SeatExplorer
    from handrim.predictive.settings import resolve_scenario
    from handrim.predictive.stage import default_paths, load_inputs

    sweep_base = (config.get("sweep") or {}).get("base_scenario") or "neutral"
    name = args.scenario or sweep_base
    pconf = config["predictive"]
    if name not in (pconf.get("scenarios") or {}):
        raise ConfigError(
            f"unknown predictive scenario {name!r}; configured: {', '.join(pconf.get('scenarios') or {})}"
        )
    paths = default_paths(config, subject)
    for key, value in (
        ("torque_params", args.torque_params),
        ("bsip_2d", args.bsip),
        ("bsip_3d", args.bsip3d),
        ("session", args.session),
        ("reference", args.reference),
    ):
        if value:
            paths[key] = Path(value)
    inputs, reference = load_inputs(paths)
    settings = resolve_scenario({**pconf, "time_weight_check_factor": 0.0}, name)  # the check is the stage's report
    explorer = SeatExplorer(inputs, settings, reference, subject=subject)
    if getattr(args, "sweep_starts", True) and name == sweep_base:
        from handrim.explore.session import load_warm_library

        grid = getattr(args, "grid", None)
        sweep_dir = Path(grid).parent if grid else Path(config["results_dir"]) / subject / "sweep"
        explorer.warm_library, explorer.warm_library_note = load_warm_library(sweep_dir, config, explorer.base.solution)
    return explorer


def main(args: argparse.Namespace) -> int:
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    _import_dash()
    from handrim.explore.app import build_app
    from handrim.explore.session import load_grid

    config = load_config(args.config, args.schema)
    subject = args.subject or config["subjects"][0]
    grid_path = Path(args.grid) if args.grid else Path(config["results_dir"]) / subject / "sweep" / "grid.csv"
    grid = load_grid(grid_path)
    print(f"handrim explore: solving the base scenario for {subject} (once) …", flush=True)
    t0 = time.perf_counter()
    explorer = make_explorer(args, config, subject)
    app = build_app(explorer, grid, str(grid_path), **slider_ranges(config, explorer.base_seat_cm))
    print(f"handrim explore: warm starts from the sweep: {explorer.warm_library_note}", flush=True)
    print(
        f"handrim explore: base {explorer.label} solved and verified in {time.perf_counter() - t0:.1f} s; "
        "sweep map " + (f"from {grid_path}" if grid is not None else f"not available ({grid_path} not found)"),
        flush=True,
    )
    print(f"handrim explore: open http://{HOST}:{args.port}/  (Ctrl-C to stop)", flush=True)
    logging.getLogger("werkzeug").setLevel(logging.WARNING)  # no line per request
    app.run(host=HOST, port=args.port, debug=False)
    return 0
