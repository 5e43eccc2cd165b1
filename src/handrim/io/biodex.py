"""Reader of Biodex dynamometer exports (one file per test), strict about every malformation.

Format (GitHub issue 2, §2; modelled on the Biodex Advantage raw export):

* Metadata lines ``Key: value`` before the column header, each optionally prefixed by ``# ``.
  Keys are case-insensitive: ``Subject``, ``Joint`` (Shoulder | Elbow), ``Side``, ``Pattern``,
  ``Mode`` (Isometric | Isokinetic), ``Muscle group`` (Flexor | Extensor; isokinetic only),
  ``Set positions (deg)`` (isometric: comma list, one angle per set), ``Set velocities (deg/s)``
  (isokinetic: comma list, one speed per set), ``Torque units`` (N-m | ft-lbs),
  ``Sample rate (Hz)`` (100 when absent, SPEC §2.1). Other keys are kept in
  :attr:`BiodexExport.metadata` and otherwise ignored (real exports carry dates, operator
  names, …); ``#`` lines without a colon are comments.
* The column header ``Set Rep mSec TORQUE POSITION POS_ANAT VELOCITY`` (any order, any case),
  separated by commas, tabs or runs of whitespace; the data rows use the same separator.
* One row per sample. TORQUE and VELOCITY are positive in the flexion direction; POS_ANAT is the
  anatomical joint angle in degrees (the angle the pipeline uses); POSITION is the
  dynamometer's own angle (kept, not used).

Isometric exports: set = angle, rep 1 = flexor effort, rep 2 = extensor effort. Isokinetic
exports: set = velocity, each rep one concentric + eccentric cycle of the named muscle group.
Files are classified by their metadata, never by their names. Torques in ft-lbs are converted
to N·m (1 ft·lbf = 1.3558179483 N·m).

Every malformation raises :class:`~handrim.errors.InputError` naming the file, the line where
known, and the problem; nothing is skipped silently (blank lines carry no data and are the
only lines passed over).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from handrim.errors import InputError

FT_LBF_TO_NM = 1.3558179483
DEFAULT_SAMPLE_RATE_HZ = 100.0

COLUMNS = ("Set", "Rep", "mSec", "TORQUE", "POSITION", "POS_ANAT", "VELOCITY")
_COLUMN_BY_LOWER = {c.lower(): c for c in COLUMNS}

JOINTS = ("shoulder", "elbow")
MODES = ("isometric", "isokinetic")
MUSCLE_GROUPS = ("flexor", "extensor")

_KEYS = {
    "subject": "subject",
    "joint": "joint",
    "side": "side",
    "pattern": "pattern",
    "mode": "mode",
    "muscle group": "muscle_group",
    "set positions (deg)": "set_positions",
    "set velocities (deg/s)": "set_velocities",
    "torque units": "torque_units",
    "sample rate (hz)": "sample_rate",
}
_UNITS = {
    "n-m": "N-m", "nm": "N-m", "n·m": "N-m", "n.m": "N-m", "n m": "N-m", "newton-meters": "N-m",
    "newton-metres": "N-m",
    "ft-lbs": "ft-lbs", "ft-lb": "ft-lbs", "ft-lbf": "ft-lbs", "ft·lbf": "ft-lbs", "ft·lb": "ft-lbs",
    "ftlbs": "ft-lbs", "ft lbs": "ft-lbs", "foot-pounds": "ft-lbs",
}
_MUSCLE_GROUPS = {"flexor": "flexor", "flexors": "flexor", "extensor": "extensor", "extensors": "extensor"}

_META_RE = re.compile(r"^\s*(?:#\s*)?([^:#][^:]*?)\s*:\s*(.*?)\s*$")


@dataclass(frozen=True)
class ExportKind:
    """Classification of an export from its metadata: joint, mode and (isokinetic) muscle group."""

    joint: str
    mode: str
    muscle_group: str | None = None

    @property
    def label(self) -> str:
        return " ".join(p for p in (self.joint, self.mode, self.muscle_group) if p)


#: The six exports every subject folder must hold (SPEC §2.1).
REQUIRED_KINDS = tuple(
    ExportKind(joint, mode, group)
    for joint in JOINTS
    for mode, group in (("isometric", None), ("isokinetic", "flexor"), ("isokinetic", "extensor"))
)


@dataclass
class BiodexExport:
    """One parsed export; torque in N·m whatever the file's unit, angles in deg, time in s.

    Per-sample arrays share one index; :attr:`line` holds each sample's 1-based line number in
    the file so that later processing can point at the offending rows.
    """

    path: Path
    kind: ExportKind
    set_values: tuple[float, ...]
    torque_units: str
    sample_rate_hz: float
    layout: str
    metadata: dict[str, str]
    header_line: int
    set: np.ndarray
    rep: np.ndarray
    time_s: np.ndarray
    torque_nm: np.ndarray
    position_deg: np.ndarray
    pos_anat_deg: np.ndarray
    velocity_deg_s: np.ndarray
    line: np.ndarray
    subject: str | None = None
    side: str | None = None
    pattern: str | None = None
    extra: dict[str, str] = field(default_factory=dict)

    @property
    def joint(self) -> str:
        return self.kind.joint

    @property
    def mode(self) -> str:
        return self.kind.mode

    @property
    def muscle_group(self) -> str | None:
        return self.kind.muscle_group

    @property
    def n_samples(self) -> int:
        return int(self.set.size)

    def set_numbers(self) -> list[int]:
        return sorted(int(s) for s in np.unique(self.set))

    def set_value(self, set_number: int) -> float:
        """Declared angle (deg) or velocity (deg/s) of a set (1-based)."""
        return self.set_values[set_number - 1]

    def rep_numbers(self, set_number: int) -> list[int]:
        return sorted(int(r) for r in np.unique(self.rep[self.set == set_number]))

    def mask(self, set_number: int, rep: int | None = None) -> np.ndarray:
        m = self.set == set_number
        if rep is not None:
            m &= self.rep == rep
        return m

    def first_line(self, set_number: int, rep: int | None = None) -> int | None:
        idx = np.flatnonzero(self.mask(set_number, rep))
        return int(self.line[idx[0]]) if idx.size else None


# ------------------------------------------------------------------------------------------
def _decode(path: Path, raw: bytes) -> str:
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        try:
            return raw.decode("cp1252")  # Windows exports
        except UnicodeDecodeError as exc:
            raise InputError(path, f"not a text file ({exc.reason})") from None


def _split(line: str, layout: str) -> list[str]:
    if layout == "comma":
        return [f.strip() for f in line.split(",")]
    if layout == "tab":
        return [f.strip() for f in line.split("\t")]
    return line.split()


def _parse_list(path: Path, line_no: int, key: str, value: str) -> tuple[float, ...]:
    parts = [p.strip() for p in value.split(",")]
    if not value.strip() or any(not p for p in parts):
        raise InputError(path, f"'{key}' must be a comma-separated list of numbers, got {value!r}", line_no)
    values = []
    for p in parts:
        try:
            v = float(p)
        except ValueError:
            raise InputError(path, f"'{key}': {p!r} is not a number", line_no) from None
        if not math.isfinite(v):
            raise InputError(path, f"'{key}': {p!r} is not a finite number", line_no)
        values.append(v)
    return tuple(values)


def _header_columns(path: Path, line_no: int, text: str) -> tuple[str, list[str]]:
    stripped = text.strip()
    if "," in stripped:
        layout = "comma"
    elif "\t" in stripped and all(tok and tok == tok.strip() for tok in stripped.split("\t")):
        layout = "tab"  # strict tab-separated values; tabs mixed with spaces = aligned text
    else:
        layout = "whitespace"
    tokens = _split(text.strip(), layout)
    names: list[str] = []
    unknown = []
    for tok in tokens:
        name = _COLUMN_BY_LOWER.get(tok.lower())
        if name is None:
            unknown.append(tok)
        else:
            names.append(name)
    if unknown and not names:
        raise InputError(path, "expected the column header 'Set Rep mSec TORQUE POSITION POS_ANAT "
                               f"VELOCITY' after the metadata, found {text.strip()[:80]!r}", line_no)
    if unknown:
        raise InputError(path, "unknown column(s) " + ", ".join(repr(u) for u in unknown)
                         + f" (expected {' '.join(COLUMNS)})", line_no)
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise InputError(path, "duplicate column(s) " + ", ".join(duplicates), line_no)
    missing = [c for c in COLUMNS if c not in names]
    if missing:
        raise InputError(path, "missing column(s) " + ", ".join(missing), line_no)
    return layout, names


def read_biodex_export(path: str | Path) -> BiodexExport:
    """Parse one Biodex export (CSV, tab-separated or whitespace text) and validate it."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InputError(path, f"cannot read file ({exc.strerror or exc})") from None
    text = _decode(path, raw)
    if not text.strip():
        raise InputError(path, "empty file")
    lines = text.splitlines()

    # -- metadata and column header ------------------------------------------------------
    meta: dict[str, tuple[str, int]] = {}
    extra: dict[str, str] = {}
    metadata: dict[str, str] = {}
    header_idx = None
    for idx, line in enumerate(lines):
        stripped = line.strip()
        if not stripped:
            continue
        m = _META_RE.match(line)
        if m:
            key_raw, value = m.group(1), m.group(2)
            key = " ".join(key_raw.lower().split())
            if key in metadata:
                raise InputError(path, f"metadata key '{key_raw}' given twice", idx + 1)
            metadata[key] = value
            if key in _KEYS:
                meta[_KEYS[key]] = (value, idx + 1)
            else:
                extra[key_raw] = value
            continue
        if stripped.startswith("#"):
            continue  # a comment line
        header_idx = idx
        break
    if header_idx is None:
        raise InputError(path, "no column header 'Set Rep mSec TORQUE POSITION POS_ANAT VELOCITY' "
                               "found after the metadata")
    header_line = header_idx + 1
    layout, names = _header_columns(path, header_line, lines[header_idx])

    # -- metadata values -------------------------------------------------------------------
    def value_of(name: str) -> tuple[str, int] | None:
        return meta.get(name)

    joint_v = value_of("joint")
    if joint_v is None:
        raise InputError(path, "missing metadata 'Joint' (Shoulder or Elbow) before the column header")
    joint = joint_v[0].strip().lower()
    if joint not in JOINTS:
        raise InputError(path, f"unknown joint {joint_v[0]!r} (expected Shoulder or Elbow)", joint_v[1])

    mode_v = value_of("mode")
    if mode_v is None:
        raise InputError(path, "missing metadata 'Mode' (Isometric or Isokinetic) before the column header")
    mode = mode_v[0].strip().lower()
    if mode not in MODES:
        raise InputError(path, f"unknown mode {mode_v[0]!r} (expected Isometric or Isokinetic)", mode_v[1])

    group = None
    group_v = value_of("muscle_group")
    if mode == "isokinetic":
        if group_v is None:
            raise InputError(path, "missing metadata 'Muscle group' (Flexor or Extensor), required for "
                                   "isokinetic tests")
        group = _MUSCLE_GROUPS.get(group_v[0].strip().lower())
        if group is None:
            raise InputError(path, f"unknown muscle group {group_v[0]!r} (expected Flexor or Extensor)",
                             group_v[1])

    list_key, list_label = (("set_positions", "Set positions (deg)") if mode == "isometric"
                            else ("set_velocities", "Set velocities (deg/s)"))
    list_v = value_of(list_key)
    if list_v is None:
        raise InputError(path, f"missing metadata '{list_label}' (one value per set), required for "
                               f"{mode} tests")
    set_values = _parse_list(path, list_v[1], list_label, list_v[0])
    if mode == "isokinetic" and any(v <= 0 for v in set_values):
        raise InputError(path, f"'{list_label}' must list positive speeds, got {list_v[0]!r}", list_v[1])

    units_v = value_of("torque_units")
    if units_v is None:
        raise InputError(path, "missing metadata 'Torque units' (N-m or ft-lbs): the unit is never assumed")
    units = _UNITS.get(" ".join(units_v[0].strip().lower().split()))
    if units is None:
        raise InputError(path, f"unknown torque units {units_v[0]!r} (expected N-m or ft-lbs)", units_v[1])

    rate = DEFAULT_SAMPLE_RATE_HZ
    rate_v = value_of("sample_rate")
    if rate_v is not None:
        try:
            rate = float(rate_v[0])
        except ValueError:
            raise InputError(path, f"'Sample rate (Hz)': {rate_v[0]!r} is not a number", rate_v[1]) from None
        if not (math.isfinite(rate) and rate > 0):
            raise InputError(path, f"'Sample rate (Hz)' must be a positive number, got {rate_v[0]!r}",
                             rate_v[1])

    # -- data rows -------------------------------------------------------------------------
    ncol = len(names)
    data_idx = [i for i in range(header_idx + 1, len(lines)) if lines[i].strip()]
    if not data_idx:
        raise InputError(path, "no data rows after the column header", header_line)
    last = data_idx[-1]
    values = np.empty((len(data_idx), ncol))
    line_numbers = np.empty(len(data_idx), dtype=int)
    for row, i in enumerate(data_idx):
        fields = _split(lines[i].strip(), layout)
        if len(fields) != ncol:
            if i == last and len(fields) < ncol:
                raise InputError(path, f"truncated last line: {len(fields)} of {ncol} fields", i + 1)
            raise InputError(path, f"expected {ncol} fields ({' '.join(names)}), found {len(fields)}", i + 1)
        for col, f in enumerate(fields):
            try:
                v = float(f)
            except ValueError:
                raise InputError(path, f"non-numeric value {f!r} in column {names[col]}", i + 1) from None
            if not math.isfinite(v):
                raise InputError(path, f"non-finite value {f!r} in column {names[col]}", i + 1)
            values[row, col] = v
        line_numbers[row] = i + 1
    col = {name: values[:, j] for j, name in enumerate(names)}

    for name in ("Set", "Rep"):
        bad = np.flatnonzero((col[name] != np.round(col[name])) | (col[name] < 1))
        if bad.size:
            raise InputError(path, f"column {name} must hold positive integers, found {col[name][bad[0]]:g}",
                             int(line_numbers[bad[0]]))
    sets = col["Set"].astype(int)
    reps = col["Rep"].astype(int)
    time_s = col["mSec"] / 1000.0

    # sets declared vs present
    present = sorted(set(sets.tolist()))
    n_declared = len(set_values)
    if present != list(range(1, n_declared + 1)):
        raise InputError(path, f"data contain {len(present)} set(s) (numbers {_brief(present)}) but "
                               f"'{list_label}' declares {n_declared} (sets 1..{n_declared})", list_v[1])

    # time must increase within each set
    for s in present:
        idx = np.flatnonzero(sets == s)
        dt = np.diff(col["mSec"][idx])
        bad = np.flatnonzero(dt <= 0)
        if bad.size:
            j = idx[bad[0] + 1]
            prev = col["mSec"][idx[bad[0]]]
            what = "goes backwards" if dt[bad[0]] < 0 else "does not advance"
            raise InputError(path, f"time {what} within set {s} ({col['mSec'][j]:g} ms after {prev:g} ms)",
                             int(line_numbers[j]))

    # reps
    for s in present:
        rep_set = sorted(set(reps[sets == s].tolist()))
        if mode == "isometric" and rep_set != [1, 2]:
            raise InputError(path, f"isometric set {s} has rep(s) {_brief(rep_set)}; expected rep 1 (flexor "
                                   "effort) and rep 2 (extensor effort)",
                             int(line_numbers[np.flatnonzero(sets == s)[0]]))

    factor = FT_LBF_TO_NM if units == "ft-lbs" else 1.0
    subject = meta.get("subject", (None,))[0]
    return BiodexExport(
        path=path,
        kind=ExportKind(joint, mode, group),
        set_values=set_values,
        torque_units=units,
        sample_rate_hz=rate,
        layout=layout,
        metadata=metadata,
        header_line=header_line,
        set=sets,
        rep=reps,
        time_s=time_s,
        torque_nm=col["TORQUE"] * factor,
        position_deg=col["POSITION"],
        pos_anat_deg=col["POS_ANAT"],
        velocity_deg_s=col["VELOCITY"],
        line=line_numbers,
        subject=None if subject is None else subject.strip() or None,
        side=meta.get("side", (None,))[0],
        pattern=meta.get("pattern", (None,))[0],
        extra=extra,
    )


def _brief(values: list[int]) -> str:
    if len(values) > 8:
        return ", ".join(map(str, values[:8])) + ", …"
    return ", ".join(map(str, values)) or "none"


def export_files(folder: str | Path) -> list[Path]:
    """The files of a subject's Biodex folder that are read as exports: every regular file whose
    name does not start with a dot (hidden files such as ``.DS_Store``), sorted by name."""
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(folder, "Biodex folder not found")
    return sorted(p for p in folder.iterdir() if p.is_file() and not p.name.startswith("."))


def read_biodex_folder(folder: str | Path,
                       required: tuple[ExportKind, ...] = REQUIRED_KINDS) -> dict[ExportKind, BiodexExport]:
    """Read every export of a subject folder and classify them by metadata.

    Each of the ``required`` kinds (default: shoulder and elbow × isometric, isokinetic flexor,
    isokinetic extensor) must be present exactly once; files whose ``Subject`` metadata disagree
    are rejected. Every file in the folder must parse; none is skipped.
    """
    folder = Path(folder)
    files = export_files(folder)
    if not files:
        raise InputError(folder, "Biodex folder holds no export files")
    found: dict[ExportKind, BiodexExport] = {}
    for f in files:
        export = read_biodex_export(f)
        if export.kind in found:
            raise InputError(f, f"a second {export.kind.label} export (the first is "
                                f"{found[export.kind].path.name}); keep one file per test")
        found[export.kind] = export
    subjects = {e.subject for e in found.values() if e.subject}
    if len(subjects) > 1:
        listing = ", ".join(f"{e.path.name}: {e.subject}" for e in found.values() if e.subject)
        raise InputError(folder, f"exports of different subjects in one folder ({listing})")
    missing = [k for k in required if k not in found]
    if missing:
        have = ", ".join(k.label for k in found) or "none"
        raise InputError(folder, "missing export(s) for " + "; ".join(k.label for k in missing)
                         + f" (files are classified by their Joint/Mode/Muscle group metadata; found: {have})")
    return found
