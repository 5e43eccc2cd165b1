"""Helpers of the predictive tests: torque parameters, identified BSIPs and configs as the upstream
stages would deliver them (a uniquely named module, importable from the tests; pytest's
``conftest`` is not a module to import from).

The values are the thesis's published tables (the torque package's ``published`` module) and
SPEC §2.6 literature defaults — used here as *fixture data*, the way a finished torque or bsip
stage would deliver them; the predictive stage itself only ever reads files.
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
)

DEG = math.pi / 180
ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
RAW = ROOT / "raw_data" / "wcB003"
#: identified arm BSIPs as the bsip stage would write them (fixture values: the thesis's Table 3.2)
BSIP_2D = ("segment,length_m,com_m,mass_kg,inertia_kgm2,length_m_stderr,com_m_stderr,mass_kg_stderr,inertia_kgm2_stderr\n"
           "upper_arm,0.291,0.141,2.65,0.00253,0.001,0.001,0.01,0.0001\n"
           "forearm,0.244,0.133,1.26,0.00301,0.001,0.001,0.01,0.0001\n")


def make_torque_params() -> TorqueParams:
    joints: dict = {}
    for joint in ("shoulder", "elbow"):
        joints[joint] = {}
        for action in ("flexor", "extensor"):
            a1 = published.TABLE_A1[(joint, action)]
            tv = YeadonTorqueVelocity(T0=a1["T0_nm"], wmax=a1["wmax_deg_s"] * DEG, wc=a1["wc_deg_s"] * DEG,
                                      amin=a1["amin"], wr=a1["wr_deg_s"] * DEG, w1=a1["w1_deg_s"] * DEG)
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


def make_config(**predictive) -> dict:
    """A validated workflow config whose ``predictive`` section is ``predictive`` + schema defaults."""
    schema = yaml.safe_load(SCHEMA.read_text(encoding="utf-8"))
    conf = {"subjects": ["wcB003"], "predictive": copy.deepcopy(predictive)}
    return validate_config(conf, schema)
