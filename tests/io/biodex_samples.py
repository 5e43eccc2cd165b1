"""Small hand-made Biodex exports for the reader tests (built in code, mutated per test)."""

from __future__ import annotations

COLUMNS = ["Set", "Rep", "mSec", "TORQUE", "POSITION", "POS_ANAT", "VELOCITY"]


def _rows_isometric(n_sets=2, samples=6):
    rows = []
    for s in range(1, n_sets + 1):
        ms = 0
        for rep, sign in ((1, 1.0), (2, -1.0)):
            for i in range(samples):
                level = [0.0, 20.0, 40.0, 41.0, 39.5, 5.0][i % 6]
                rows.append([s, rep, ms, sign * level, 100.0 - 10 * s, 10.0 * s, 0.0])
                ms += 10
    return rows


def _rows_isokinetic(speeds=(30.0, 60.0)):
    rows = []
    for s, v in enumerate(speeds, start=1):
        ms = 0
        for rep in (1, 2):
            for direction in (1.0, -1.0):
                for i in range(5):
                    vel = direction * v * (0.5 if i in (0, 4) else 1.0)
                    rows.append([s, rep, ms, 30.0 + i, 0.0, 10.0 * i, vel])
                    ms += 10
    return rows


def render(meta: list[tuple[str, str]], rows: list[list[float]], layout: str = "csv", prefix: str | None = None,
           columns: list[str] = COLUMNS) -> str:
    if prefix is None:
        prefix = "# " if layout != "text" else ""
    lines = [f"{prefix}{k}: {v}" for k, v in meta]
    sep = {"csv": ",", "tab": "\t", "text": "   "}[layout]
    lines.append(sep.join(columns))
    for r in rows:
        lines.append(sep.join(f"{x:g}" if isinstance(x, float) else str(x) for x in r))
    return "\n".join(lines) + "\n"


def isometric_meta(units="N-m", joint="Shoulder"):
    return [("Subject", "test01"), ("Joint", joint), ("Side", "Right"), ("Pattern", "Flex/Ext"),
            ("Mode", "Isometric"), ("Set positions (deg)", "10, 20"), ("Torque units", units),
            ("Sample rate (Hz)", "100")]


def isokinetic_meta(units="N-m", group="Flexor", joint="Elbow"):
    return [("Subject", "test01"), ("Joint", joint), ("Mode", "Isokinetic"), ("Muscle group", group),
            ("Set velocities (deg/s)", "30, 60"), ("Torque units", units)]


def isometric_text(layout="csv", units="N-m", **kw):
    return render(isometric_meta(units), _rows_isometric(), layout, **kw)


def isokinetic_text(layout="csv", units="N-m", group="Flexor", **kw):
    return render(isokinetic_meta(units, group), _rows_isokinetic(), layout, **kw)
