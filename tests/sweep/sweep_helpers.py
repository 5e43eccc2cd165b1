"""Helpers of the sweep tests: upstream files as the torque and bsip stages would write them, and
small configs (a uniquely named module, importable from the tests).

Fixture data: the thesis's published tables (``handrim.torque.published``) with made-up standard
errors, and its Table 3.2 arm BSIPs — the way finished upstream stages would deliver them.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path

import yaml

from handrim.config import validate_config
from handrim.torque import published
from handrim.torque.params import (
    GenericTorqueVelocity,
    JointAction,
    PassiveTorque,
    TorqueAngle,
    TorqueParams,
    YeadonTorqueVelocity,
    write_torque_params,
)

DEG = math.pi / 180
ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
RAW = ROOT / "raw_data" / "wcB003"
BSIP_2D = ("segment,length_m,com_m,mass_kg,inertia_kgm2\n"
           "upper_arm,0.291,0.141,2.65,0.00253\n"
           "forearm,0.244,0.133,1.26,0.00301\n")

#: the predictive mesh of the small sweep: coarser than the workflow's (the verification criterion
#: is unchanged, 1e-4 rad), which keeps the fixture's base solve at a few seconds
SMALL_MESH = {"initial_intervals": 12, "tolerance_rad": 5e-5}
#: a 3 × 3 grid around the neutral seat (the base seat is the grid's top-centre point)
SMALL_SWEEP = {
    "x_cm": {"start": -2, "stop": 2, "step": 2},
    "y_cm": {"start": -4, "stop": 0, "step": 2},
    "multistart": {"stride": 2, "starts": 1},
    "sensitivity": {"radius": 0, "variants": ["t0", "strength"]},
}


def make_torque_params() -> TorqueParams:
    joints: dict = {}
    for joint in ("shoulder", "elbow"):
        joints[joint] = {}
        for action in ("flexor", "extensor"):
            a1 = published.TABLE_A1[(joint, action)]
            tv = YeadonTorqueVelocity(T0=a1["T0_nm"], wmax=a1["wmax_deg_s"] * DEG, wc=a1["wc_deg_s"] * DEG,
                                      amin=a1["amin"], wr=a1["wr_deg_s"] * DEG, w1=a1["w1_deg_s"] * DEG,
                                      stderr={"T0": 0.03 * a1["T0_nm"], "amin": None})
            iso = published.ISOMETRIC_MAXIMA[(joint, action)]
            ta = TorqueAngle(published.TABLE_A2[(joint, action)]["coefficients"], iso)
            joints[joint][action] = JointAction(joint, action, iso, torque_velocity=tv, torque_angle=ta)
    wrist_ta = TorqueAngle(published.TABLE_A2[("wrist", "flexor")]["coefficients"], 40.0)
    wrist_tv = GenericTorqueVelocity(wmax=30.0, gamma=4.0, tau_r=1.4, S=2.0)
    torso_tv = GenericTorqueVelocity(wmax=9.0, gamma=4.0, tau_r=1.4, S=2.0)
    joints["wrist"] = {a: JointAction("wrist", a, 40.0, torque_velocity_generic=wrist_tv, torque_angle=wrist_ta)
                       for a in ("flexor", "extensor")}
    joints["torso"] = {a: JointAction("torso", a, published.ISOMETRIC_MAXIMA[("torso", a)],
                                      torque_velocity_generic=torso_tv) for a in ("flexor", "extensor")}
    passive = {j: PassiveTorque(c=published.PASSIVE_DAMPING, **{
        ("theta1" if k == "theta1_rad" else "theta2" if k == "theta2_rad" else k): v
        for k, v in published.TABLE_4_1[j].items()}) for j in ("shoulder", "elbow", "wrist")}
    return TorqueParams("fixture", True, joints, passive)


def write_upstream(folder: Path) -> dict[str, Path | None]:
    """params.json and bsip_2d.csv in ``folder``; the raw BSIP and session files of wcB003."""
    folder.mkdir(parents=True, exist_ok=True)
    write_torque_params(folder / "params.json", make_torque_params())
    (folder / "bsip_2d.csv").write_text(BSIP_2D, encoding="utf-8")
    return {"torque_params": folder / "params.json", "bsip_2d": folder / "bsip_2d.csv",
            "bsip_3d": RAW / "bsip_3d.csv", "session": RAW / "session.yaml", "reference": None}


def make_config(sweep: dict | None = None, **predictive) -> dict:
    """A validated workflow config: ``sweep`` and ``predictive`` sections + schema defaults."""
    schema = yaml.safe_load(SCHEMA.read_text(encoding="utf-8"))
    conf = {"subjects": ["wcB003"], "predictive": copy.deepcopy(predictive), "sweep": copy.deepcopy(sweep or {})}
    return validate_config(conf, schema)
