"""The seat sweep's solves: continuation vs cold solve, infeasible seats, determinism, hand-over
files, sensitivity, on a 3 × 3 grid around the neutral seat (the small_sweep fixture)."""

from __future__ import annotations

import json
import math
import shutil
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
from upstream_fixtures import make_config

from handrim.ocp import Mesh
from handrim.predictive.solve import CHECKS
from handrim.predictive.stage import load_inputs
from handrim.sweep.continuation import (
    METRIC_COLUMNS,
    POINT_COLUMNS,
    STATUSES,
    Attempt,
    SeatSweep,
    base_scenario_settings,
    metrics_record,
    variable_scales,
)
from handrim.sweep.settings import SweepSettings
from handrim.sweep.stage import BASE_JSON, BASE_NPZ, GRID, row_files, run_row
from handrim.sweep.store import load_solutions, save_solutions


@pytest.fixture(scope="module")
def grid(small_sweep) -> pd.DataFrame:
    return pd.read_csv(small_sweep / GRID)


def _sweep(config, input_files, mesh, time_weight=1e9):
    inputs = load_inputs(input_files)[0]
    settings = SweepSettings.from_config(config["sweep"])
    return SeatSweep(
        inputs, base_scenario_settings(config["predictive"], settings.base_scenario), settings, mesh, time_weight
    )


def test_every_seat_has_a_record_and_the_reachable_ones_verify(grid, small_config):
    assert list(grid.columns) == POINT_COLUMNS
    assert len(grid) == 9 and sorted(zip(grid.row, grid.col)) == [(i, j) for i in range(3) for j in range(3)]
    assert set(grid.status) <= set(STATUSES)
    assert (grid.status == "solved").all(), grid[["x_cm", "y_cm", "status", "reason"]]
    assert grid.verified.all()
    base = grid[(grid.x_cm == 0) & (grid.y_cm == 0)].iloc[0]
    assert base.start == "cold:base"
    others = grid[~((grid.x_cm == 0) & (grid.y_cm == 0))]
    assert others.start.str.match(r"^(warm:x[+-]\d+,y[+-]\d+|cold:\d+)(\+refined)?$").all()
    assert grid[METRIC_COLUMNS].notna().all().all()
    # one column per verification check; `verified` is exactly "every check passed"
    tol = small_config["predictive"]["verification"]
    for name in CHECKS:
        assert (grid[name] <= tol[name]).all(), (name, grid[name].tolist())
    assert (grid.solver_status == "Solve_Succeeded").all()
    assert grid.failed_checks.fillna("").eq("").all()


def test_continuation_gives_the_same_optimum_as_a_cold_solve(small_sweep, small_config, input_files, grid):
    spec, _sols, _meta = load_solutions(small_sweep / BASE_NPZ)
    doc = json.loads((small_sweep / BASE_JSON).read_text())
    sweep = _sweep(small_config, input_files, spec.mesh(), doc["time_weight"])
    corner = grid[(grid.x_cm == 2) & (grid.y_cm == -4)].iloc[0]
    assert corner.start.startswith("warm:")  # reached by walking: from the base seat along x, then down y
    cold = sweep.cold(sweep.params(2.0, -4.0), 0)
    assert cold.status == "solved", cold.reason
    assert cold.objective == pytest.approx(corner.objective, rel=1e-6)
    metrics = metrics_record(sweep.pb, cold.solution)
    assert metrics["push_time_s"] == pytest.approx(corner.push_time_s, abs=1e-5)
    assert metrics["peak_shoulder_torque_nm"] == pytest.approx(corner.peak_shoulder_torque_nm, abs=0.05)


def test_a_failed_warm_start_is_continued_in_two_steps_before_a_cold_restart(
    small_sweep, small_config, input_files, grid, monkeypatch
):
    """A warm start that does not converge over the whole step (forced here) is carried to the seat
    in ``warm_substeps`` steps from the same source, each warm from the previous; the optimum is
    the continuation's, and no cold restart is needed. With ``warm_substeps: 1`` the cold restart
    follows instead."""
    spec, sols, _meta = load_solutions(small_sweep / BASE_NPZ)
    doc = json.loads((small_sweep / BASE_JSON).read_text())
    i0, j0 = doc["base_index"]
    sweep = _sweep(small_config, input_files, spec.mesh(), doc["time_weight"])
    assert sweep.settings.warm_substeps == 2  # the schema default
    corner = grid[(grid.x_cm == 2) & (grid.y_cm == -4)].iloc[0]
    source = [("x+0,y+0", sols[f"{i0},{j0}"])]
    full_step = []

    def failing_warm(p, src, start):
        full_step.append(start)
        return Attempt(start, None, "iteration_limit", "IPOPT: Maximum_Iterations_Exceeded (forced by the test)")

    monkeypatch.setattr(sweep, "warm", failing_warm)
    res = sweep.solve_point(int(corner.row), int(corner.col), source)
    assert full_step == ["warm:x+0,y+0"]
    assert res.status == "solved" and res.record["verified"], res.record["reason"]
    assert res.record["start"].startswith("warm:x+0,y+0/2") and not res.record["cold_restart"]
    assert [a["start"] for a in res.timing["attempts"]] == ["warm:x+0,y+0", "warm:x+0,y+0/2"]
    assert res.record["objective"] == pytest.approx(corner.objective, rel=1e-6)

    # a source at this very parameter (the sensitivity re-solves a seat from its own solution):
    # step 1 would repeat the failed warm start, so the cold restart follows at once
    full_step.clear()
    same = sweep.solve_point(i0, j0, source)
    assert full_step == ["warm:x+0,y+0"]
    assert [a["start"] for a in same.timing["attempts"]] == ["warm:x+0,y+0", "cold:0"], same.timing

    monkeypatch.setattr(sweep, "settings", replace(sweep.settings, warm_substeps=1))
    res1 = sweep.solve_point(int(corner.row), int(corner.col), source)
    assert res1.record["cold_restart"] and res1.record["start"].startswith("cold:0"), res1.record
    assert res1.record["objective"] == pytest.approx(corner.objective, rel=1e-6)


def test_an_unreachable_seat_is_an_infeasible_data_point(input_files):
    config = make_config({"x_cm": {"start": 0, "stop": 0, "step": 1}, "y_cm": {"start": 10, "stop": 10, "step": 1}})
    sweep = _sweep(config, input_files, Mesh.uniform(4, 3))
    res = sweep.solve_point(0, 0, [])
    assert res.status == "infeasible"
    assert "out of reach" in res.record["reason"]
    assert res.record["verified"] is False and res.source is None and res.final is None
    assert all(res.record[c] is None for c in METRIC_COLUMNS)
    assert res.record["n_starts"] == 0  # nothing was solved


def test_a_row_job_is_deterministic(small_sweep, small_config, input_files, tmp_path):
    shutil.copytree(small_sweep / "base", tmp_path / "base")  # the base step and the spine halves
    run_row(input_files, small_config, 0, tmp_path, tmp_path)
    f = row_files(0)["json"]
    assert (tmp_path / f).read_bytes() == (small_sweep / f).read_bytes()


def test_solutions_round_trip_exactly(small_sweep, tmp_path):
    spec, sols, meta = load_solutions(small_sweep / row_files(1)["npz"])
    assert sols and all(s.mesh == spec.mesh() or k.endswith("/final") for k, s in sols.items())
    save_solutions(tmp_path / "copy.npz", spec, sols, meta)
    spec2, sols2, meta2 = load_solutions(tmp_path / "copy.npz")
    assert spec2 == spec and meta2 == meta and sols2.keys() == sols.keys()
    for k in sols:
        a, b = sols[k], sols2[k]
        assert a.mesh == b.mesh and a.tf == b.tf and a.objective == b.objective
        for name in ("w", "lam_x", "lam_g", "X", "U", "Z", "p"):
            assert np.array_equal(getattr(a, name), getattr(b, name))


def test_variable_scales_follow_the_transcription_layout(input_files):
    sweep = _sweep(make_config(), input_files, Mesh.uniform(3, 3))
    tr, ocp = sweep.tr, sweep.pb.ocp
    n = tr.mesh.n_intervals * tr.mesh.degree
    packed_ones = tr._pack(np.ones((ocp.nx, n + 1)), np.ones((ocp.nu, n)), np.ones((ocp.nz, n)), 1.0)
    np.testing.assert_allclose(variable_scales(ocp, tr.mesh), 1.0 / packed_ones, rtol=1e-15)


def test_sensitivity_t0_cancels_and_strength_moves_the_push_time(small_sweep):
    t = pd.read_csv(small_sweep / "sensitivity.csv")
    doc = json.loads((small_sweep / "sensitivity.json").read_text())
    seats = {tuple(s) for s in doc["candidates"]}
    assert seats and {(int(r.row), int(r.col)) for r in t.itertuples()} == seats
    assert t.verified.all(), t[["variant", "x_cm", "y_cm", "status", "reason"]]
    base = t[t.variant == "baseline"].set_index(["row", "col"])
    for name in ("t0-1se", "t0+1se"):
        v = t[t.variant == name].set_index(["row", "col"])
        np.testing.assert_allclose(v.push_time_s, base.push_time_s, atol=1e-8)
        np.testing.assert_allclose(v.peak_shoulder_torque_nm, base.peak_shoulder_torque_nm, atol=1e-4)
    weak = t[t.variant == "strength-1se"].set_index(["row", "col"])
    strong = t[t.variant == "strength+1se"].set_index(["row", "col"])
    assert (strong.push_time_s < base.push_time_s).all() and (base.push_time_s < weak.push_time_s).all()
    for f in doc["findings"]:
        assert set(f["criteria"]) == {"push_time_s", "peak_shoulder_torque_nm"}
        if f["variant"].startswith("t0"):
            assert not any(c["moved"] for c in f["criteria"].values())


def test_multistart_and_branch_bookkeeping(grid):
    ms = grid[grid.multistart.astype(bool)]
    # stride 2 from the base seat (row 1, col 2): rows 1, columns 0 and 2
    assert sorted(zip(ms.x_cm, ms.y_cm)) == [(0.0, -4.0), (0.0, 0.0)]
    assert (ms.n_starts >= 2).all()
    spread = ms.objective_spread_rel.astype(float)
    assert (grid.branch_switch.astype(bool) == (grid.objective_spread_rel.astype(float) > 1e-6)).all()
    assert np.isfinite(spread).all()
    assert not math.isnan(float(grid.iterations.max()))


def test_warm_labelled_starts_were_true_warm_starts(small_sweep, grid):
    """A seat accepted from ``warm:…`` was solved with IPOPT's primal-dual warm start, i.e. the
    mesh rebuilt from the hand-over file compared equal to the source's (Mesh is idempotent)."""
    spec, base_sols, _meta = load_solutions(small_sweep / BASE_NPZ)
    assert all(s.mesh == spec.mesh() for s in base_sols.values())
    sols = {}
    for r in range(3):
        sols.update(load_solutions(small_sweep / row_files(r)["npz"])[1])
    warm = grid[grid.start.str.startswith("warm:") & ~grid.refined.astype(bool)]
    assert len(warm) > 0
    for rec in warm.itertuples():
        assert sols[f"{rec.row},{rec.col}"].warm_started, rec.start
