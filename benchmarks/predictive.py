"""Timing of the predictive stage (prints figures; never asserted by the tests).

For every scenario of the config: NLP size, IPOPT iterations, build time, solve times, verification
time, and the time of a warm-started re-solve after a 1 cm seat change (same NLP, the seat offset
is an NLP parameter; primal and dual warm start).

    python benchmarks/predictive.py [--config workflow/config.yaml] [--bsip results/wcB003/bsip/bsip_2d.csv]
                                    [--torque-params ...] [--scenario B ...] [--repeat 3]

Inputs default to the workflow's result files (run the torque and bsip stages first, or pass
``--bsip`` with an identified ``bsip_2d.csv``). Times are wall-clock seconds on this machine;
with ``--repeat N`` the minimum of N runs is shown (the machine is shared, the minimum is the
least disturbed figure). Threads are pinned to 1 (as in the workflow).

JIT (``predictive.solver.jit``, override with ``--jit``): before any solve is timed, each
scenario's per-interval functions are compiled (or loaded from the cache, ``--jit-cache``; pass an
empty folder to measure a cold cache), and that one-off time is the ``compile`` column — the solve
columns never include it.

Columns
-------
jit         whether the per-interval functions ran compiled
compile     one-off JIT compile of this scenario's functions, the verification's DAE included (0 when cached or
            shared with an earlier scenario)
build       problem assembly (symbolic model, actuators, OCP) + NLP transcription of the final mesh
            with warm caches: with JIT the cached libraries are loaded by key, without the NLP cache
            (handrim.ocp.jit.cached_library; a new process pays about 0.02 s more to load them),
            without JIT the NLP cache is deserialised (handrim.ocp.nlp_cache); the first build of a
            problem on a machine derives the functions: about 1 s more
cold@N0     cold solve from the kinematic guess on the initial mesh (what the stage does first)
cold@Nf     cold solve from the kinematic guess directly on the final (refined) mesh (σ = 0, then warm σ = 1)
refine      all solves of the mesh-refinement sequence (each round warm from the previous)
verify      independent CVODES re-integration, per interval and over the horizon, every check
warm 1cm    warm re-solve after moving the seat 1 cm forward (final mesh, primal + dual)
stage       the stage's whole in-process solve pipeline (build, refine, verify, checks)
"""

from __future__ import annotations

import argparse
import os
import sys
import time

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")


import machine  # noqa: E402  (benchmarks/machine.py, beside this script)

from handrim.config import load_config  # noqa: E402
from handrim.ocp import Collocation, jit  # noqa: E402
from handrim.ocp.collocation import SolverOptions  # noqa: E402
from handrim.ocp.structured import interval_functions  # noqa: E402
from handrim.predictive.problem import P, PushProblem  # noqa: E402
from handrim.predictive.settings import resolve_scenario  # noqa: E402
from handrim.predictive.solve import (  # noqa: E402
    initial_wheel_speed,
    make_verifier,
    solve_scenario,
    stabilised_cold_solve,
    verification_tolerances,
)
from handrim.predictive.stage import default_paths, load_inputs  # noqa: E402


def precompile(inputs, reference, settings) -> tuple[float, bool]:
    """JIT-compile (or load from the cache) the scenario's per-interval functions; (seconds, compiled)."""
    opts = SolverOptions.from_dict(settings.solver)
    pb = PushProblem(inputs, settings)
    pb.set_initial_wheel_speed(initial_wheel_speed(pb.settings, reference)[0])
    before = jit.STATS.compile_s
    fns = interval_functions(pb.ocp, settings.degree, opts.jit, opts.jit_cache_dir)
    make_verifier(pb, pb.settings)  # the verification's DAE, compiled (or loaded) like the NLP's functions
    return jit.STATS.compile_s - before, fns.compiled


def bench(inputs, reference, pconf, name):
    settings = resolve_scenario(pconf, name)
    compile_s, compiled = precompile(inputs, reference, settings)
    t0 = time.perf_counter()
    res = solve_scenario(inputs, settings, reference)
    stage = time.perf_counter() - t0
    row = {
        "scenario": name,
        "status": res.status,
        "stage": stage,
        "compile": compile_s,
        "jit": "yes" if compiled else "no",
    }
    if res.solution is None or not res.solution.success:
        return row
    sol = res.solution
    p = sol.p
    # fresh build of problem + final-mesh NLP (what a new process pays)
    t0 = time.perf_counter()
    pb = PushProblem(inputs, resolve_scenario(pconf, name))
    pb.set_initial_wheel_speed(initial_wheel_speed(pb.settings, reference)[0])
    tr = Collocation(pb.ocp, sol.mesh, SolverOptions.from_dict(settings.solver))
    row["build"] = time.perf_counter() - t0
    row["nlp"] = f"{tr.n_variables}x{tr.n_constraints}"
    row["N"] = f"{res.refinement.history[0].n_intervals}->{sol.mesh.n_intervals}"
    h0 = res.refinement.history[0]
    row["cold0"] = h0.solve_time_s
    row["it0"] = h0.ipopt_iterations
    guess = pb.guess(p)
    cold = stabilised_cold_solve(tr, p, guess, [])
    row["coldf"] = cold.solve_time
    row["itf"] = cold.iterations if cold.success else f"{cold.iterations}({cold.status[:12]})"
    row["refine"] = sum(h.solve_time_s for h in res.refinement.history)
    row["it_all"] = sum(h.ipopt_iterations for h in res.refinement.history)
    ver = res.verifier or make_verifier(pb, pb.settings, sol.mesh.degree)
    t0 = time.perf_counter()
    ver.forget()  # the refinement's last interval re-integration is kept for its solution: time it afresh
    rep = ver.verify(sol, verification_tolerances(pb.settings))
    row["verify"] = time.perf_counter() - t0
    row["verified"] = rep.verified
    tr.prepare_warm()
    p2 = p.copy()
    p2[P["seat_dx"]] += 0.01
    warm = tr.solve(p2, warm=sol)
    row["warm"] = warm.solve_time
    row["itw"] = warm.iterations if warm.success else f"{warm.iterations}({warm.status[:12]})"
    row["dtf_ms"] = 1e3 * (warm.tf - sol.tf) if warm.success else float("nan")
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="workflow/config.yaml")
    ap.add_argument("--subject", default=None)
    ap.add_argument("--bsip", default=None)
    ap.add_argument("--torque-params", default=None)
    ap.add_argument("--scenario", nargs="*", default=None)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--jit", choices=["auto", "true", "false"], default=None, help="override predictive.solver.jit")
    ap.add_argument("--jit-cache", default=None, help="JIT library folder (an empty one measures a cold cache)")
    args = ap.parse_args(argv)
    machine_before = machine.snapshot()
    config = load_config(args.config)
    if args.jit is not None:
        config["predictive"].setdefault("solver", {})["jit"] = args.jit
    if args.jit_cache is not None:
        config["predictive"].setdefault("solver", {})["jit_cache_dir"] = args.jit_cache
    subject = args.subject or config["subjects"][0]
    paths = default_paths(config, subject)
    if args.bsip:
        paths["bsip_2d"] = args.bsip
    if args.torque_params:
        paths["torque_params"] = args.torque_params
    t0 = time.perf_counter()
    inputs, reference = load_inputs(paths)
    t_inputs = time.perf_counter() - t0
    pconf = config["predictive"]
    names = args.scenario or list(pconf["scenarios"])
    cols = [
        "scenario",
        "status",
        "verified",
        "N",
        "nlp",
        "jit",
        "compile",
        "build",
        "cold0",
        "it0",
        "coldf",
        "itf",
        "refine",
        "it_all",
        "verify",
        "warm",
        "itw",
        "dtf_ms",
        "stage",
    ]
    rows = []
    for name in names:
        best = None
        for _ in range(max(1, args.repeat)):
            r = bench(inputs, reference, pconf, name)
            if best is None:
                best = r
            else:
                for k, v in r.items():
                    if isinstance(v, float) and k not in ("dtf_ms", "compile") and isinstance(best.get(k), float):
                        best[k] = min(best[k], v)
        rows.append(best)
        print(f"  done {name}: {best['status']}", file=sys.stderr, flush=True)

    def fmt(v):
        if isinstance(v, float):
            return f"{v:.3f}"
        return str(v)

    widths = {c: max(len(c), *(len(fmt(r.get(c, ""))) for r in rows)) for c in cols}
    print(f"inputs read in {t_inputs:.2f} s; times in s (min of {args.repeat}); IPOPT iterations as it*")
    print("  ".join(c.rjust(widths[c]) for c in cols))
    for r in rows:
        print("  ".join(fmt(r.get(c, "")).rjust(widths[c]) for c in cols))
    total = sum(r["stage"] for r in rows)
    print(
        f"sum of in-process stage pipelines: {total:.1f} s (one core; the workflow runs the scenarios as "
        "separate jobs on all cores and adds interpreter start-up and the PDF reports)"
    )
    # the what-if targets (issue: animations, explorer, a what-if in under a second), 2-core machine
    b = next((r for r in rows if r["scenario"] == "B"), None)
    if b is not None and "build" in b:
        print(
            f"targets: B build (warm caches) {b['build']:.2f} s (≤ 0.2 s); B stage {b['stage']:.2f} s (≤ 0.6 s "
            f"warm-cache); verification {b['verify']:.2f} s vs warm re-solve {b['warm']:.2f} s (≤ the solve)"
        )
    ok = [r for r in rows if "verify" in r and "warm" in r]
    if ok:
        worst = max(r["verify"] / r["warm"] for r in ok)
        ratios = ", ".join(f"{r['scenario']} {r['verify'] / r['warm']:.1f}x" for r in ok)
        print(f"verification / warm re-solve: {ratios} (worst {worst:.1f}x; target ≤ 1x)")
    st = jit.STATS
    mode = config["predictive"].get("solver", {}).get("jit")
    print(
        f"JIT ({mode}; cache {config['predictive'].get('solver', {}).get('jit_cache_dir') or jit.default_cache_dir()}): "
        f"one-off compile {st.compile_s:.1f} s for {st.compiled} function(s), {st.cache_hits} cache hit(s), "
        f"{st.fallbacks} fallback(s); not included in any solve column"
    )
    print(machine.describe(machine_before))
    return 0


if __name__ == "__main__":
    sys.exit(main())
