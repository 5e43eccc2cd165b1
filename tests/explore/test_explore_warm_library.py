"""Warm starts of the explorer from the sweep's solutions (handrim.explore.session.load_warm_library).

A seat the sweep solved is answered by this explorer's own warm re-solve and verification,
started from the sweep's solution there; it must give the explorer's own answer (the same
problem solved from its optimum), and a sweep made for another problem must not be used.
"""

from __future__ import annotations

import argparse
import json

import pytest

from handrim.config import load_config
from handrim.explore.session import SeatExplorer, load_warm_library, seat_label
from handrim.explore.stage import make_explorer
from handrim.predictive.problem import P
from handrim.sweep.outputs import BASE_JSON, BASE_NPZ, GRID, row_files
from handrim.sweep.settings import SweepSettings
from handrim.sweep.store import MeshSpec, save_solutions

SEAT = (0.0, -5.0)  # the what-if seat of the browser test (refined in the fixture geometry)
GRID_SEAT = (0.0, -6.0)  # a seat of the config's sweep grid


@pytest.fixture(scope="module")
def answered(input_args):
    """An explorer without sweep starts and its answer at SEAT."""
    ns = argparse.ArgumentParser()
    from handrim.explore.stage import add_arguments

    add_arguments(ns)
    args = ns.parse_args(["--scenario", "neutral", "--no-sweep-starts", *input_args])
    config = load_config(args.config)
    ex = make_explorer(args, config, "wcB003")
    assert ex.warm_library == {}
    ans = ex.at_seat(*SEAT)
    assert ans.status == "solved", ans.reason
    return config, ex, ans


def test_a_seat_of_the_library_is_answered_from_it_with_the_same_numbers(answered):
    config, ex, ans = answered
    ex2 = SeatExplorer(ex.inputs, ex.settings, subject="wcB003", warm_library={SEAT: ans.final})
    again = ex2.at_seat(*SEAT)
    assert again.status == "solved", again.reason
    assert again.warm_from == f"warm from the sweep's seat {seat_label(*SEAT)}"
    assert again.push_time_s == pytest.approx(ans.push_time_s, abs=1e-7)
    assert again.peak_shoulder_torque_nm == pytest.approx(ans.peak_shoulder_torque_nm, abs=1e-4)
    # it starts at the optimum, on the mesh that verified: no refinement, a few iterations
    assert "refine_s" not in again.timing and again.mesh_intervals == ans.mesh_intervals
    assert again.source.iterations < ans.source.iterations


def _store(folder, ex: SeatExplorer, sol, time_weight: float, settings: SweepSettings):
    """A sweep folder as the sweep stage writes it, holding ``sol`` at GRID_SEAT."""
    i, j = list(settings.x_cm).index(GRID_SEAT[0]), list(settings.y_cm).index(GRID_SEAT[1])
    spec = MeshSpec.of(ex.base.solution.mesh)
    (folder / "base").mkdir(parents=True, exist_ok=True)
    (folder / "rows").mkdir(exist_ok=True)
    save_solutions(folder / BASE_NPZ, spec, {})
    save_solutions(folder / row_files(i)["npz"], spec, {f"{i},{j}": sol})
    doc = {"time_weight": time_weight, "x_cm": list(settings.x_cm), "y_cm": list(settings.y_cm)}
    (folder / BASE_JSON).write_text(json.dumps(doc), encoding="utf-8")
    (folder / GRID).write_text(
        f"row,col,x_cm,y_cm,status\n{i},{j},{GRID_SEAT[0]},{GRID_SEAT[1]},solved\n", encoding="utf-8"
    )


def test_the_library_is_read_only_from_a_sweep_of_the_same_problem(answered, tmp_path):
    config, ex, ans = answered
    settings = SweepSettings.from_config(config.get("sweep") or {})
    weight = float(ex.base.solution.p[P["time_weight"]])
    lib, why = load_warm_library(tmp_path / "missing", config, ex.base.solution)
    assert lib == {} and "no sweep results" in why
    _store(tmp_path / "same", ex, ans.final, weight, settings)
    lib, why = load_warm_library(tmp_path / "same", config, ex.base.solution)
    assert list(lib) == [GRID_SEAT] and "1 verified seats" in why
    assert lib[GRID_SEAT].X == pytest.approx(ans.final.X) and lib[GRID_SEAT].mesh == ans.final.mesh
    _store(tmp_path / "other", ex, ans.final, 2.0 * weight, settings)
    lib, why = load_warm_library(tmp_path / "other", config, ex.base.solution)
    assert lib == {} and "another base mesh or time weight" in why
