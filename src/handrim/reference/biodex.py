"""Synthetic Biodex exports of the reference subject wcB003 (SPEC §0, §2.1).

The generator plays the dynamometer and the athlete. Its "truth" is the published set of
curves: Table A.1's Yeadon torque–velocity functions (the maximal curve of each joint action),
Table A.2's torque–angle polynomials (erratum E1 applied) and Table 5.1's isometric maxima
(:mod:`handrim.torque.published`). On top of that it adds what real trials show:

Isometric test (one export per joint; set = angle, rep 1 flexor, rep 2 extensor):
  each effort rests, ramps up smoothly (0.6–0.9 s), holds a ~2–2.4 s plateau that droops by
  2–5 % (fatigue) and wobbles by ~1 % (physiological tremor), and ramps down; the plateau level
  at angle θ is ``M · P(θ) · f`` with M the Table 5.1 maximum, P the Table A.2 polynomial and f
  an angle-to-angle effort variation of a few per cent, except at the angle where P is highest,
  whose level is exactly M (the thesis normalised by the measured maximum, so that point lies
  above the published polynomial wherever the polynomial's peak is below 1). The arm yields a
  little on the lever (0.02°/N·m) and the anatomical angle carries 0.05° noise.

Isokinetic test (one export per joint and muscle group; set = velocity, 2 reps):
  each rep is a full concentric then eccentric sweep over the range of motion (shoulder −50…110°,
  which covers the isometric angles; elbow 0…135°). The lever accelerates with raised-cosine
  ramps (2500°/s², at least 50 ms), overshoots by 3 % at ≥ 180°/s, pauses 60 ms at each end.
  Torque = effort · activation · T_A1(ω) · τA(θ)/max τA + noise, with the effort drawn per
  phase and rep between 0.88 and 0.985 (nobody is maximal every time), activation rising from
  a pre-tension at the start of each set, τA the Table A.2 polynomial normalised to 1 over the
  range of motion, sensor noise 0.4 N·m and velocity noise 0.8°/s.

The six exports mix the layouts (CSV with ``# `` metadata, tab-separated, whitespace Biodex
Advantage text) and the torque units (N-m and ft-lbs), so the real reader exercises every path.
Numbers are written with fixed decimals; the random generator is seeded per file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from handrim.io.atomic import write_text
from handrim.io.biodex import FT_LBF_TO_NM
from handrim.reference import REFERENCE_SUBJECT, fmt, write_synthetic_marker
from handrim.torque.functions import torque_angle_polynomial, yeadon_torque_velocity
from handrim.torque.published import (
    ISOKINETIC_VELOCITIES_DEG_S,
    ISOMETRIC_ANGLES_DEG,
    ISOMETRIC_MAXIMA,
    TABLE_A1,
    TABLE_A2,
    YEADON_K,
    YEADON_TMAX_RATIO,
)

DEG = math.pi / 180.0
SEED = 20180430
SAMPLE_RATE_HZ = 100.0
DT = 1.0 / SAMPLE_RATE_HZ
ROM_DEG = {"shoulder": (-50.0, 110.0), "elbow": (0.0, 135.0)}
#: dynamometer angle = a·anatomical + b (the Biodex's own zero and direction)
DYNAMOMETER_MAP = {"shoulder": (-1.0, 90.0), "elbow": (1.0, 5.0)}
LEVER_ACCELERATION_DEG_S2 = 2500.0
COMPLIANCE_DEG_PER_NM = 0.02
TORQUE_NOISE_NM = 0.4
ISOMETRIC_TORQUE_NOISE_NM = 0.25
VELOCITY_NOISE_DEG_S = 0.8
EFFORT_RANGE = (0.88, 0.985)


@dataclass(frozen=True)
class ExportSpec:
    joint: str
    mode: str
    group: str | None
    filename: str
    layout: str  # "csv" | "tab" | "text"
    units: str  # "N-m" | "ft-lbs"


EXPORTS = (
    ExportSpec("shoulder", "isometric", None, f"{REFERENCE_SUBJECT}_shoulder_isometric.csv", "csv", "N-m"),
    ExportSpec("shoulder", "isokinetic", "flexor", f"{REFERENCE_SUBJECT}_shoulder_isokinetic_flexor.txt",
               "text", "ft-lbs"),
    ExportSpec("shoulder", "isokinetic", "extensor", f"{REFERENCE_SUBJECT}_shoulder_isokinetic_extensor.csv",
               "csv", "N-m"),
    ExportSpec("elbow", "isometric", None, f"{REFERENCE_SUBJECT}_elbow_isometric.tsv", "tab", "ft-lbs"),
    ExportSpec("elbow", "isokinetic", "flexor", f"{REFERENCE_SUBJECT}_elbow_isokinetic_flexor.txt",
               "text", "N-m"),
    ExportSpec("elbow", "isokinetic", "extensor", f"{REFERENCE_SUBJECT}_elbow_isokinetic_extensor.csv",
               "csv", "ft-lbs"),
)


# ------------------------------------------------------------------------------------------
# the "true" curves
# ------------------------------------------------------------------------------------------
def true_torque_velocity(joint: str, action: str, omega_rad_s):
    """Generating maximal curve (Table A.1) in N·m at ω (rad/s, concentric-positive)."""
    p = TABLE_A1[(joint, action)]
    return yeadon_torque_velocity(omega_rad_s, p["T0_nm"], p["wmax_deg_s"] * DEG, p["wc_deg_s"] * DEG,
                                  p["amin"], p["wr_deg_s"] * DEG, p["w1_deg_s"] * DEG,
                                  k=YEADON_K, tmax_ratio=YEADON_TMAX_RATIO)


def true_torque_angle(joint: str, action: str, theta_rad):
    """Generating normalised torque–angle curve (Table A.2 with E1), θ in rad."""
    return torque_angle_polynomial(theta_rad, TABLE_A2[(joint, action)]["coefficients"])


def _isokinetic_shape(joint: str, action: str):
    """τA over the range of motion, normalised to 1 at its maximum there (floored at 0.05)."""
    lo, hi = ROM_DEG[joint]
    grid = np.linspace(lo, hi, 1601) * DEG
    peak = float(np.max(true_torque_angle(joint, action, grid)))
    return lambda theta: np.maximum(true_torque_angle(joint, action, theta) / peak, 0.05)


def _sign(action: str) -> float:
    return 1.0 if action == "flexor" else -1.0


def _smooth_noise(rng: np.random.Generator, n: int, width: int) -> np.ndarray:
    """Unit-variance low-pass noise (moving average of white noise)."""
    white = rng.standard_normal(n + width)
    kernel = np.ones(width) / width
    out = np.convolve(white, kernel, mode="valid")[:n]
    return out / max(float(np.std(out)), 1e-12)


# ------------------------------------------------------------------------------------------
# isometric trials
# ------------------------------------------------------------------------------------------
def isometric_levels(joint: str, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Plateau level (N·m, positive) of each action at each test angle (see module docstring)."""
    angles = np.asarray(ISOMETRIC_ANGLES_DEG[joint]) * DEG
    levels = {}
    for action in ("flexor", "extensor"):
        maximum = ISOMETRIC_MAXIMA[(joint, action)]
        shape = np.asarray(true_torque_angle(joint, action, angles))
        variation = np.clip(1.0 + 0.03 * rng.standard_normal(angles.size), 0.93, 1.07)
        level = np.minimum(maximum * shape * variation, 0.98 * maximum)
        level[int(np.argmax(shape))] = maximum
        levels[action] = level
    return levels


def _effort_envelope(rng: np.random.Generator, t: np.ndarray) -> np.ndarray:
    """Ramp up, drooping plateau with tremor, ramp down; t in s from the start of the effort."""
    onset = rng.uniform(0.3, 0.6)
    rise = rng.uniform(0.6, 0.9)
    hold = rng.uniform(2.0, 2.4)
    fall = rng.uniform(0.5, 0.7)
    droop = rng.uniform(0.02, 0.05)
    freq = rng.uniform(0.8, 1.6)
    phase = rng.uniform(0.0, 2 * math.pi)
    t1, t2, t3 = onset + rise, onset + rise + hold, onset + rise + hold + fall
    plateau_end = 1.0 - droop
    env = np.zeros_like(t)
    m = (t >= onset) & (t < t1)
    env[m] = 0.5 * (1.0 - np.cos(math.pi * (t[m] - onset) / rise))
    m = (t >= t1) & (t < t2)
    env[m] = 1.0 - droop * (t[m] - t1) / hold + 0.01 * np.sin(2 * math.pi * freq * (t[m] - t1) + phase) \
        * np.sin(math.pi * (t[m] - t1) / hold)
    m = (t >= t2) & (t < t3)
    env[m] = plateau_end * 0.5 * (1.0 + np.cos(math.pi * (t[m] - t2) / fall))
    return env


def isometric_export(joint: str, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """All samples of one joint's isometric test (torque N·m, angles deg, time ms)."""
    angles = ISOMETRIC_ANGLES_DEG[joint]
    levels = isometric_levels(joint, rng)
    a, b = DYNAMOMETER_MAP[joint]
    rows = {k: [] for k in ("set", "rep", "ms", "torque", "position", "pos_anat", "velocity")}
    n_rep = int(round(5.0 * SAMPLE_RATE_HZ))
    for s, angle in enumerate(angles, start=1):
        for rep, action in ((1, "flexor"), (2, "extensor")):
            t_local = np.arange(n_rep) * DT
            env = _effort_envelope(rng, t_local)
            tremor = 0.004 * _smooth_noise(rng, n_rep, 5)
            torque_true = _sign(action) * levels[action][s - 1] * (env + tremor * (env > 0.05))
            passive_offset = 0.3 * rng.standard_normal()  # limb weight / strap pre-load at rest
            torque = torque_true + passive_offset + ISOMETRIC_TORQUE_NOISE_NM * rng.standard_normal(n_rep)
            pos_clean = angle + COMPLIANCE_DEG_PER_NM * torque_true
            pos = pos_clean + 0.05 * rng.standard_normal(n_rep)
            vel = np.gradient(pos_clean, DT) + 0.3 * rng.standard_normal(n_rep)
            ms = (np.arange(n_rep) + (rep - 1) * n_rep) * 10
            rows["set"].append(np.full(n_rep, s))
            rows["rep"].append(np.full(n_rep, rep))
            rows["ms"].append(ms)
            rows["torque"].append(torque)
            rows["position"].append(a * pos + b)
            rows["pos_anat"].append(pos)
            rows["velocity"].append(vel)
    return {k: np.concatenate(v) for k, v in rows.items()}


# ------------------------------------------------------------------------------------------
# isokinetic trials
# ------------------------------------------------------------------------------------------
def _sweep_velocity(rng: np.random.Generator, speed: float, distance: float) -> np.ndarray:
    """Speed profile (deg/s, ≥ 0) of one sweep over ``distance`` degrees, sampled at DT."""
    ta = max(0.05, speed / LEVER_ACCELERATION_DEG_S2)
    cruise = (distance - speed * ta) / speed
    if cruise <= 0:
        raise ValueError("range of motion too short for this speed")
    total = 2 * ta + cruise
    t = np.arange(int(math.floor(total / DT)) + 1) * DT
    v = np.full_like(t, speed)
    up = t < ta
    v[up] = speed * 0.5 * (1 - np.cos(math.pi * t[up] / ta))
    down = t > ta + cruise
    v[down] = speed * 0.5 * (1 + np.cos(math.pi * np.minimum(t[down] - ta - cruise, ta) / ta))
    if speed >= 180.0:  # the lever's controller overshoots as it catches the limb
        c = (t >= ta) & (t <= ta + cruise)
        tc = t[c] - ta
        v[c] += speed * 0.03 * np.exp(-tc / 0.04) * np.sin(2 * math.pi * 12.0 * tc + rng.uniform(-0.3, 0.3))
    return np.maximum(v, 0.0)


def isokinetic_export(joint: str, group: str, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """All samples of one joint and muscle group's isokinetic test."""
    lo, hi = ROM_DEG[joint]
    shape = _isokinetic_shape(joint, group)
    sign = _sign(group)
    conc_dir = sign  # the flexor group shortens in flexion (+), the extensor group in extension (−)
    a, b = DYNAMOMETER_MAP[joint]
    rows = {k: [] for k in ("set", "rep", "ms", "torque", "position", "pos_anat", "velocity")}
    pause = np.zeros(int(round(0.06 * SAMPLE_RATE_HZ)))
    for s, speed in enumerate(ISOKINETIC_VELOCITIES_DEG_S, start=1):
        v_parts, rep_parts, effort_parts = [], [], []
        lead = np.zeros(int(round(0.3 * SAMPLE_RATE_HZ)))
        v_parts.append(lead)
        rep_parts.append(np.full(lead.size, 1))
        effort_parts.append(np.full(lead.size, rng.uniform(*EFFORT_RANGE)))
        for rep in (1, 2):
            for direction in (conc_dir, -conc_dir):
                sweep = direction * _sweep_velocity(rng, speed, hi - lo)
                effort = rng.uniform(*EFFORT_RANGE)
                for part in (sweep, pause):
                    v_parts.append(part)
                    rep_parts.append(np.full(part.size, rep))
                    effort_parts.append(np.full(part.size, effort))
        tail = np.zeros(int(round(0.3 * SAMPLE_RATE_HZ)))
        v_parts.append(tail)
        rep_parts.append(np.full(tail.size, 2))
        effort_parts.append(np.full(tail.size, effort_parts[-1][-1]))
        velocity = np.concatenate(v_parts)
        reps = np.concatenate(rep_parts)
        effort = _smooth_effort(np.concatenate(effort_parts))
        n = velocity.size
        start = lo if conc_dir > 0 else hi
        pos = start + np.concatenate([[0.0], np.cumsum(0.5 * (velocity[1:] + velocity[:-1]) * DT)])
        t = np.arange(n) * DT
        activation = 1.0 - 0.7 * np.exp(-t / 0.12)  # from a pre-tension at the start of the set
        activation[-tail.size:] *= np.exp(-np.arange(tail.size) * DT / 0.08)  # relaxing at the end
        omega_action = sign * velocity * DEG
        torque_true = sign * effort * activation * true_torque_velocity(joint, group, omega_action) \
            * shape(pos * DEG) * (1.0 + 0.008 * _smooth_noise(rng, n, 7))
        torque = torque_true + TORQUE_NOISE_NM * rng.standard_normal(n)
        pos_meas = pos + COMPLIANCE_DEG_PER_NM * 0.25 * torque_true + 0.05 * rng.standard_normal(n)
        vel_meas = velocity + VELOCITY_NOISE_DEG_S * rng.standard_normal(n)
        rows["set"].append(np.full(n, s))
        rows["rep"].append(reps)
        rows["ms"].append(np.arange(n) * 10)
        rows["torque"].append(torque)
        rows["position"].append(a * pos_meas + b)
        rows["pos_anat"].append(pos_meas)
        rows["velocity"].append(vel_meas)
    return {k: np.concatenate(v) for k, v in rows.items()}


def _smooth_effort(effort: np.ndarray) -> np.ndarray:
    """Effort changes between phases over ~0.1 s rather than in one sample."""
    width = 11
    padded = np.concatenate([np.full(width // 2, effort[0]), effort, np.full(width // 2, effort[-1])])
    return np.convolve(padded, np.ones(width) / width, mode="valid")


# ------------------------------------------------------------------------------------------
# writing
# ------------------------------------------------------------------------------------------
def _metadata(spec: ExportSpec) -> list[tuple[str, str]]:
    meta = [
        ("Subject", REFERENCE_SUBJECT),
        ("Joint", spec.joint.capitalize()),
        ("Side", "Right"),
        ("Pattern", "Flexion/Extension"),
        ("Mode", spec.mode.capitalize()),
    ]
    if spec.mode == "isometric":
        meta.append(("Set positions (deg)", ", ".join(fmt(a, 0) for a in ISOMETRIC_ANGLES_DEG[spec.joint])))
    else:
        meta.append(("Muscle group", spec.group.capitalize()))
        meta.append(("Set velocities (deg/s)", ", ".join(fmt(v, 0) for v in ISOKINETIC_VELOCITIES_DEG_S)))
    meta += [
        ("Torque units", spec.units),
        ("Sample rate (Hz)", fmt(SAMPLE_RATE_HZ, 0)),
        ("Source", "SYNTHETIC reference data generated by handrim (not a measurement); see raw_data/README.md"),
    ]
    return meta


_WIDTHS = (4, 5, 8, 10, 10, 10, 10)
_HEADER = ("Set", "Rep", "mSec", "TORQUE", "POSITION", "POS_ANAT", "VELOCITY")


def render_export(spec: ExportSpec, data: dict[str, np.ndarray]) -> str:
    """Text of one export in the spec's layout and units."""
    factor = 1.0 / FT_LBF_TO_NM if spec.units == "ft-lbs" else 1.0
    columns = [
        [str(int(v)) for v in data["set"]],
        [str(int(v)) for v in data["rep"]],
        [str(int(v)) for v in data["ms"]],
        [fmt(v * factor, 2) for v in data["torque"]],
        [fmt(v, 1) for v in data["position"]],
        [fmt(v, 2) for v in data["pos_anat"]],
        [fmt(v, 1) for v in data["velocity"]],
    ]
    meta = _metadata(spec)
    out: list[str] = []
    if spec.layout == "text":
        out += [f"{k}: {v}" for k, v in meta]
        out.append("")
        out.append("".join(h.rjust(w) for h, w in zip(_HEADER, _WIDTHS)))
        for row in zip(*columns):
            out.append("".join(c.rjust(w) for c, w in zip(row, _WIDTHS)))
    else:
        sep = "," if spec.layout == "csv" else "\t"
        out += [f"# {k}: {v}" for k, v in meta]
        out.append(sep.join(_HEADER))
        for row in zip(*columns):
            out.append(sep.join(row))
    return "\n".join(out) + "\n"


def build_exports() -> dict[str, str]:
    """File name → text of the six exports (deterministic)."""
    texts = {}
    for index, spec in enumerate(EXPORTS):
        rng = np.random.default_rng([SEED, index])
        if spec.mode == "isometric":
            data = isometric_export(spec.joint, rng)
        else:
            data = isokinetic_export(spec.joint, spec.group, rng)
        texts[spec.filename] = render_export(spec, data)
    return texts


def generate(raw_dir: str | Path) -> list[Path]:
    """Write ``raw_dir/wcB003/biodex/*`` and the subject's SYNTHETIC marker; return the paths."""
    subject_dir = Path(raw_dir) / REFERENCE_SUBJECT
    written = [write_synthetic_marker(subject_dir)]
    for name, text in build_exports().items():
        written.append(write_text(subject_dir / "biodex" / name, text))
    return written
