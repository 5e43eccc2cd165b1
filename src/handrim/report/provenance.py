"""Provenance of a result: which code, which settings and which input bytes produced it.

Every PDF starts with a provenance page and every machine-readable result may embed the same
dictionary, so a number in a report can be traced back to its inputs.

Synthetic inputs are marked by a file named ``SYNTHETIC`` in a folder of ``raw_data/`` (the
reference subject ``wcB003`` and the literature stand-ins carry one). Everything below such a
folder is treated as synthesised data; a real lab's folder simply has no marker.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import json
import platform
import subprocess
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import handrim

SYNTHETIC_MARKER = "SYNTHETIC"


def sha256_file(path: str | Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def expand_inputs(paths: Iterable[str | Path]) -> list[Path]:
    """Files named by ``paths``; directories are expanded to their files (sorted, recursive)."""
    files: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            files.extend(sorted(q for q in p.rglob("*") if q.is_file()))
        elif p.exists():
            files.append(p)
    return files


def is_synthetic(paths: Iterable[str | Path]) -> bool:
    """True when any input lies below a folder that holds a ``SYNTHETIC`` marker file."""
    for p in map(Path, paths):
        for folder in [p, *p.resolve().parents] if p.is_dir() else p.resolve().parents:
            if (folder / SYNTHETIC_MARKER).is_file():
                return True
    return False


def config_hash(settings: Any) -> str:
    """Short SHA-256 of the canonical JSON form of the settings that drove a stage."""
    canonical = json.dumps(settings, sort_keys=True, default=str, separators=(",", ":"))
    return hashlib.sha256(canonical.encode()).hexdigest()[:16]


def git_commit(cwd: str | Path | None = None) -> str:
    """The checkout's commit (``+dirty`` when the tree has uncommitted changes), or ``unknown``."""
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=cwd, capture_output=True, text=True, timeout=10, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=cwd,
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()
        return head + ("+dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


@dataclass
class Provenance:
    """What produced a result. ``inputs`` maps file path → SHA-256."""

    stage: str
    subject: str
    synthetic_input: bool
    package_version: str
    git_commit: str
    config_hash: str
    inputs: dict[str, str] = field(default_factory=dict)
    software: dict[str, str] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _software_versions() -> dict[str, str]:
    # the installed distributions' metadata, not an import: importing lmfit or casadi only to read
    # a version string cost a report job up to 3.5 s
    versions = {"python": platform.python_version()}
    for name in ("numpy", "scipy", "pandas", "matplotlib", "lmfit", "casadi"):
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:  # optional at this stage
            continue
    return versions


def collect(stage: str, subject: str, inputs: Iterable[str | Path], settings: Any = None) -> Provenance:
    """Gather provenance for a stage run from its input files and settings."""
    inputs = list(inputs)
    files = expand_inputs(inputs)
    return Provenance(
        stage=stage,
        subject=subject,
        synthetic_input=is_synthetic(inputs),
        package_version=handrim.__version__,
        git_commit=git_commit(Path(__file__).parent),
        config_hash=config_hash(settings),
        inputs={f.as_posix(): sha256_file(f) for f in files},
        software=_software_versions(),
    )
