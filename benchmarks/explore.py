"""Timing of the seat explorer as a user sees it (prints figures; never asserted by the tests).

Starts ``handrim explore`` (a separate process, as a user would) on a free port of 127.0.0.1,
opens the page in headless Chromium (Debian's chromium + chromium-driver, via selenium), then
drags a slider to each seat of a fixed sequence and releases it, timing

* ``latency``  slider release → the page shows the new seat's numbers (browser clock: the
               request, the server's answer and the page update);
* ``figures``  slider release → the stick-figure animation and the map show the new seat;
* the server's own breakdown of that answer (shown on the page): ``solve`` (warm IPOPT re-solve
  of the one built NLP), ``verify`` (independent CVODES re-integration + reach check),
  ``refine`` (mesh refinement, only where the base mesh does not verify), ``server`` (total,
  including the figures of merit and the trajectory table); ``cpu`` (the server process's CPU
  time for the answer: about what it takes on an idle core, whatever the machine's load);

and the start-up (the base scenario's solve, once). Target (issue 15): latency ≤ 1 s for a
verified seat. Where ``results/{subject}/sweep`` matches the explorer's base problem, seats on the
sweep grid warm-start from the sweep's own solution there (summarised apart from the others); pass
``-- --no-sweep-starts`` to measure the explorer without them. Inputs default to the workflow's
results (run ``snakemake`` first); the map uses ``results/{subject}/sweep/grid.csv`` when it exists.

    python benchmarks/explore.py [--config workflow/config.yaml] [--subject wcB003] [--screenshot docs/explore.png]

Times are wall-clock seconds on this machine, which is shared: quote them with the load.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import machine  # benchmarks/machine.py, beside this script

from handrim.explore import browser as page

TARGET_S = 1.0
SLIDER = (-10.0, 10.0)
#: slider releases: (slider, value) in order; each gives the seat (dx, dy) reached so far
MOVES = [
    ("seat-dy", -1),
    ("seat-dy", -2),
    ("seat-dy", -4),
    ("seat-dy", -6),
    ("seat-dx", -2),
    ("seat-dx", -4),
    ("seat-dx", -6),
    ("seat-dy", -8),
    ("seat-dx", -10),
    ("seat-dy", -10),
    ("seat-dx", 0),
    ("seat-dy", -3),
    ("seat-dx", 3),
    ("seat-dy", 0),
    # off the sweep grid (odd cm): the warm start comes from a neighbouring grid seat or answer
    ("seat-dx", 5),
    ("seat-dy", -5),
    ("seat-dx", -3),
    ("seat-dy", -7),
    ("seat-dx", 1),
    ("seat-dy", -9),
    ("seat-dx", 3),
    ("seat-dy", 10),
]


def screenshot(drv, path: str, frame: int = 15) -> None:
    """A still of the page with the stick figure at animation frame ``frame``, as a small PNG."""
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    drv.execute_script(
        "window.scrollTo(0, 0); document.activeElement.blur();"
        "const p = document.querySelector('#stick-figure .js-plotly-plot');"
        f"Plotly.animate(p, ['{frame}'], {{frame: {{duration: 0}}, mode: 'immediate'}});"
    )
    ActionChains(drv).move_to_element(drv.find_element(By.TAG_NAME, "h2")).perform()  # no tooltip
    time.sleep(1.0)
    png = drv.get_screenshot_as_png()
    from io import BytesIO

    from PIL import Image

    Image.open(BytesIO(png)).convert("RGB").quantize(colors=128).save(path, optimize=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="workflow/config.yaml")
    ap.add_argument("--subject", default=None)
    ap.add_argument("--screenshot", default=None, help="save a PNG of the page at the seat (0, -3) cm")
    ap.add_argument("explore_args", nargs="*", help="extra arguments for handrim explore (after --)")
    args = ap.parse_args(argv)
    if page.find_browser() is None:
        print("no Chromium/chromedriver: apt-get install chromium chromium-driver", file=sys.stderr)
        return 1
    for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(v, "1")
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} cores")
    machine_before = machine.snapshot()
    port = page.free_port()
    log = Path(tempfile.mkdtemp(prefix="handrim-explore-bench-")) / "explore.log"
    cmd = ["--config", args.config, *(["--subject", args.subject] if args.subject else []), *args.explore_args]
    t0 = time.perf_counter()
    proc = page.start_explorer(cmd, port, log, sys.executable)
    url = f"http://127.0.0.1:{port}/"
    rows = []
    try:
        page.wait_http(url, proc, 600)
        startup = time.perf_counter() - t0
        with page.chromium() as drv:
            t1 = time.perf_counter()
            drv.get(url)
            page.wait_answer(drv, (0, 0), 60)
            first_page = time.perf_counter() - t1
            seat = [0.0, 0.0]
            for slider, value in MOVES:
                seat[0 if slider == "seat-dx" else 1] = float(value)
                page.drag(drv, slider, value, *SLIDER)
                t_release = page.release(drv)
                ans = page.wait_answer(drv, tuple(seat), 300)
                tm = ans["timing"]
                rows.append(
                    {
                        "seat": page.seat_text(*seat),
                        "status": ans["status"],
                        "latency": ans["seen"] - t_release,
                        "figures": ans["drawn_at"] - t_release,
                        "solve": tm.get("solve_s"),
                        "verify": tm.get("verify_s"),
                        "refine": tm.get("refine_s"),
                        "server": tm.get("total_s"),
                        "cpu": tm.get("cpu_s"),
                        "warm": ans["timing-text"].split("on the server (", 1)[-1][:-1],
                    }
                )
                if args.screenshot and seat == [0.0, -3.0]:
                    screenshot(drv, args.screenshot)
    finally:
        proc.terminate()
        proc.wait(timeout=30)
    print(log.read_text().strip())
    print(
        f"\nstart-up (process start → page served, base scenario solved once): {startup:.1f} s; "
        f"first page load {first_page:.2f} s\n"
    )
    fmt = lambda v: "     —" if v is None else f"{v:6.2f}"  # noqa: E731
    print(
        f"{'seat':>16} {'status':>10} {'latency':>8} {'figures':>8} {'solve':>6} {'verify':>6} {'refine':>6} "
        f"{'server':>6} {'cpu':>6}  warm start"
    )
    for r in rows:
        print(
            f"{r['seat']:>16} {r['status']:>10} {r['latency']:8.2f} {r['figures']:8.2f} {fmt(r['solve'])} {fmt(r['verify'])} "
            f"{fmt(r['refine'])} {fmt(r['server'])} {fmt(r['cpu'])}  {r['warm']}"
        )

    def own(r):  # a grid seat warm-started from the sweep's solution of that very seat
        return f"the sweep's seat {r['seat']}" in r["warm"]

    print()
    for what, group in (
        ("grid seats re-solved from the sweep's own solution there", [r for r in rows if own(r)]),
        ("other seats", [r for r in rows if not own(r)]),
    ):
        plain = [r for r in group if r["status"] == "solved" and r["refine"] is None]
        if not plain:
            continue
        lat = [r["latency"] for r in plain]
        print(
            f"{what}, verified without refinement ({len(plain)}): latency median {statistics.median(lat):.2f} s "
            f"(min {min(lat):.2f}, max {max(lat):.2f}); target ≤ {TARGET_S:.1f} s; "
            f"{sum(x <= TARGET_S for x in lat)} of {len(lat)} within it. Server median: solve "
            f"{statistics.median(r['solve'] for r in plain):.2f} s, verification "
            f"{statistics.median(r['verify'] for r in plain):.2f} s; CPU time per answer median "
            f"{statistics.median(r['cpu'] for r in plain):.2f} s"
        )
    refined = [r for r in rows if r["refine"] is not None]
    if refined:
        print(
            f"verified after mesh refinement ({len(refined)}): latency "
            + ", ".join(f"{r['seat']} {r['latency']:.2f} s" for r in refined)
        )
    other = [r for r in rows if r["status"] != "solved"]
    if other:
        print("not solved: " + ", ".join(f"{r['seat']} {r['status']} ({r['latency']:.2f} s)" for r in other))
    print(machine.describe(machine_before))
    return 0


if __name__ == "__main__":
    sys.exit(main())
