"""Timing of the seat sweep (prints figures; never asserted by the tests).

Runs the sweep of the workflow config (default: the full 11 × 11 grid) in one process tree — the
base step, then the two spine halves and the row jobs in ``--processes`` worker processes
(default 2, this machine's cores; each row as soon as its spine half is done), then gather —
exactly the functions the Snakemake rules call, on the subject's upstream results, and prints:

* total wall time of the grid (base + rows + gather) and of each part; the sensitivity step and
  the PDF are timed separately (``--sensitivity``, ``--pdf``);
* the median warm-started point: IPOPT time of the warm start, and the whole point (warm start,
  verification, figures of merit);
* medians of the cold starts and of the verification, the number of warm/cold solves;
* the share of seats that verified (of all, and of those the arm can reach), how many needed a
  cold restart after a failed warm start, multistarts, branch switches, mesh refinements;
* the best seat per criterion.

    python benchmarks/sweep.py [--config workflow/config.yaml] [--processes 2] [--keep DIR]
                               [--sensitivity] [--pdf] [--grid 3x3] [--repeat 3]

``--repeat N`` runs the grid N times (the machine is shared: wall times vary by 20–40 % between
runs) and adds a table of each run's headline figures and their minimum, the least disturbed
run; the detailed report is the last run's. The IPOPT iterations of the accepted starts and the
mesh intervals of the accepted solutions, summed over the grid, do not depend on the machine's
load and are printed too.

JIT (``predictive.solver.jit``, which the sweep shares; override with ``--jit``): the base
scenario's per-interval functions are compiled (or loaded from the cache, ``--jit-cache``; an
empty folder measures a cold cache) before the grid is timed, and that one-off time is printed
on its own line; the jobs then load the libraries from the cache. (With ``--sensitivity`` the
modified torque parameters are new code, compiled inside the sensitivity step.)

Inputs: ``results/{subject}/torque/params.json`` and ``results/{subject}/bsip/bsip_2d.csv``
(run the torque and bsip stages first, e.g. ``snakemake --cores all results/wcB003/bsip/bsip_2d.csv``).
Times are wall-clock seconds on this (shared) machine. A Snakemake run adds one interpreter
start-up and NLP build per job (about 1–2 s each, 14 jobs on the default grid) and the rules'
scheduling; the in-process pool here pays the start-up once per worker.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import sys
import tempfile
import time
from pathlib import Path

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import machine  # noqa: E402  (benchmarks/machine.py, beside this script)
import pandas as pd  # noqa: E402

from handrim.config import load_config  # noqa: E402
from handrim.ocp import SolverOptions, jit  # noqa: E402
from handrim.ocp.structured import interval_functions  # noqa: E402
from handrim.predictive.problem import PushProblem  # noqa: E402
from handrim.predictive.solve import make_verifier  # noqa: E402
from handrim.predictive.stage import load_inputs  # noqa: E402
from handrim.sweep.continuation import base_scenario_settings  # noqa: E402
from handrim.sweep.settings import SweepSettings  # noqa: E402
from handrim.sweep.stage import GRID, SUMMARY, TIMING, input_paths, run_all  # noqa: E402


def precompile(paths, config) -> tuple[float, bool]:
    """Compile (or load) the sweep NLP's per-interval functions and the verification's DAE once, as
    the jobs will use them."""
    settings = SweepSettings.from_config(config["sweep"])
    scen = base_scenario_settings(config["predictive"], settings.base_scenario)
    opts = SolverOptions.from_dict({**(scen.solver or {}), **settings.solver})
    inputs, _ref = load_inputs(paths)
    pb = PushProblem(inputs, scen)
    before = jit.STATS.compile_s
    fns = interval_functions(pb.ocp, scen.degree, opts.jit, opts.jit_cache_dir)
    make_verifier(pb, pb.settings)  # and the verification's DAE
    return jit.STATS.compile_s - before, fns.compiled


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="workflow/config.yaml")
    ap.add_argument("--subject", default=None)
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--keep", default=None, help="write the sweep files here (default: a temporary folder)")
    ap.add_argument("--sensitivity", action="store_true", help="time the sensitivity step too")
    ap.add_argument("--pdf", action="store_true", help="time the PDF report too")
    ap.add_argument("--grid", default=None, help="NxM: a reduced grid around the base seat (2 cm steps)")
    ap.add_argument("--jit", choices=["auto", "true", "false"], default=None, help="override predictive.solver.jit")
    ap.add_argument("--jit-cache", default=None, help="JIT library folder (an empty one measures a cold cache)")
    ap.add_argument("--repeat", type=int, default=1, help="run the grid N times; print each run and the minimum")
    args = ap.parse_args(argv)
    machine_before = machine.snapshot()
    config = load_config(args.config)
    if args.jit is not None:
        config["predictive"].setdefault("solver", {})["jit"] = args.jit
    if args.jit_cache is not None:
        config["predictive"].setdefault("solver", {})["jit_cache_dir"] = args.jit_cache
    subject = args.subject or config["subjects"][0]
    paths = input_paths(config, subject)
    missing = [str(p) for p in paths.values() if p is not None and not Path(p).is_file()]
    if missing:
        print("missing inputs (run the torque and bsip stages first): " + ", ".join(missing), file=sys.stderr)
        return 2
    if args.grid:
        n, m = (int(v) for v in args.grid.lower().split("x"))
        config = copy.deepcopy(config)
        config["sweep"]["x_cm"] = {"start": -2 * (n // 2), "stop": 2 * (n - 1 - n // 2), "step": 2}
        config["sweep"]["y_cm"] = {"start": -2 * (m // 2), "stop": 2 * (m - 1 - m // 2), "step": 2}
    root = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="handrim_sweep_"))
    compile_s, compiled = precompile(paths, config)
    runs = []
    for k in range(max(args.repeat, 1)):
        out = root / f"run_{k + 1}" if args.repeat > 1 else root
        t0 = time.perf_counter()
        times = run_all(
            paths, config, subject, out, processes=args.processes, sensitivity=args.sensitivity, pdf=args.pdf
        )
        wall = time.perf_counter() - t0
        summary = json.loads((out / SUMMARY).read_text())
        timing = json.loads((out / TIMING).read_text())
        ts = timing["summary"]
        warm_points, by_mesh = [], {"sweep mesh": [], "refined": []}
        for block in [timing["base"]] + list(timing.get("spine", {}).values()) + list(timing["rows"].values()):
            for t in block.get("points", {}).values():
                att = t.get("attempts", [])
                if att and att[0].get("kind") == "warm" and "total_s" in t:
                    warm_points.append(t["total_s"])
                    by_mesh["refined" if "refine_s" in t else "sweep mesh"].append(t["total_s"])
        med_point = median(warm_points)
        grid_total = times["base_s"] + times["rows_s"] + times["gather_s"]
        runs.append(
            (
                grid_total,
                ts["median_warm_solve_s"],
                med_point,
                median(by_mesh["sweep mesh"]),
                median(by_mesh["refined"]),
                ts["median_verify_s"],
            )
        )
    grid = pd.read_csv(out / GRID)

    g = summary["grid"]
    print(
        f"sweep of {subject}: {len(g['x_cm'])} x {len(g['y_cm'])} = {g['points']} seats, "
        f"{args.processes} worker process(es); files in {out}"
    )
    sol_cfg = config["predictive"].get("solver", {})
    print(
        f"  JIT compile (one-off) {compile_s:7.1f} s   (jit {sol_cfg.get('jit')}: "
        f"{'compiled' if compiled else 'interpreted'}; cache {sol_cfg.get('jit_cache_dir') or jit.default_cache_dir()}; "
        "not in the times below)"
    )
    print(f"  grid total            {grid_total:7.1f} s   (target ≤ 30 s on 2 cores)")
    print(f"    base step           {times['base_s']:7.1f} s   (base solve with mesh refinement)")
    spine = ", ".join(f"{k} {v:.1f} s" for k, v in ts["spine_jobs_s"].items() if v)
    print(
        f"    spine + row jobs    {times['rows_s']:7.1f} s   (spine halves {spine}; sum of the row jobs "
        f"{sum(v or 0 for v in ts['row_jobs_s'].values()):.1f} s)"
    )
    print(f"    gather              {times['gather_s']:7.1f} s")
    if "sensitivity_s" in times:
        print(f"  sensitivity step      {times['sensitivity_s']:7.1f} s")
    if "report_s" in times:
        print(f"  PDF report            {times['report_s']:7.1f} s")
    print(f"  median warm start     {ts['median_warm_solve_s']:7.3f} s   (IPOPT, {ts['warm_solves']} warm solves)")
    print(
        f"  median warm point     {med_point:7.3f} s   (warm start + verification + figures of merit; target ≤ 0.35 s)"
    )
    print(
        "    of which "
        + "; ".join(f"{k}: {len(v)} points, median {median(v):.3f} s" for k, v in by_mesh.items())
        + " (refined: the re-solves and verifications of the mesh refinement added)"
    )
    print(
        f"  median cold start     {(ts['median_cold_solve_s'] or float('nan')):7.3f} s   ({ts['cold_solves']} cold solves)"
    )
    print(
        f"  median verification   {ts['median_verify_s']:7.3f} s   (target ≤ the median warm start, "
        f"{ts['median_warm_solve_s']:.3f} s)"
    )
    print(
        f"  verified              {summary['verified']} of {g['points']} ({100 * summary['verified_share']:.1f} %), "
        f"{100 * summary['verified_share_of_reachable']:.1f} % of the reachable seats; statuses {summary['status_counts']}"
    )
    print(
        f"  cold restarts         {summary['cold_restarts']} (warm start failed); multistart seats "
        f"{summary['multistart_points']}; branch switches {summary['branch_switches']}; "
        f"accepted from a cold start {summary['accepted_from_cold']}; refined {summary['refined']}"
    )
    for c, b in summary["best"].items():
        if b["x_cm"] is not None:
            print(f"  best {c:28s} x {b['x_cm']:+5.1f} y {b['y_cm']:+5.1f} cm  {b['value']:.4f}")
    print(f"  Pareto front          {len(summary['pareto_front'])} seat(s)")
    print(
        f"  IPOPT iterations      {int(grid['iterations'].sum())} in the accepted starts (grid.csv `iterations`); "
        f"mesh intervals of the accepted solutions {int(grid['mesh_intervals'].sum())} (machine-independent)"
    )
    if len(runs) > 1:
        print(f"  {len(runs)} runs:  grid total  warm start  warm point  sweep mesh   refined  verification")

        def row(label, r):
            return f"    {label:<10} {r[0]:7.1f} s" + "".join(f"   {v:7.3f} s" for v in r[1:])

        for k, r in enumerate(runs, 1):
            print(row(f"run {k}", r))
        print(row("minimum", [min(col) for col in zip(*runs)]))
    print(f"  wall time of the last run {wall:.1f} s; grid.csv: {out / GRID}")
    print(machine.describe(machine_before))
    return 0


def median(v):
    """The upper middle value (a point that was measured)."""
    v = sorted(v)
    return v[len(v) // 2] if v else float("nan")


if __name__ == "__main__":
    sys.exit(main())
