"""Atomic result writers: a result file either appears complete or not at all.

Every stage writes through these helpers: the content goes to a temporary file in the target
directory and is renamed over the destination only when writing succeeded (``os.replace`` is
atomic on POSIX and Windows within one filesystem). A crash or an :class:`~handrim.errors.InputError`
half-way through therefore never leaves a truncated CSV/JSON/PDF that a later rule would trust.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _current_umask()


@contextlib.contextmanager
def atomic_path(dest: str | Path, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path next to ``dest``; rename it to ``dest`` on success.

    The temporary file keeps ``dest``'s suffix (matplotlib and pandas pick the format from it).
    On any exception the temporary file is removed and ``dest`` is left untouched.
    """
    dest = Path(dest)
    dest.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{dest.name}.", suffix=suffix or dest.suffix, dir=dest.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    # mkstemp creates 0600 files; results should get the usual permissions (0666 minus umask)
    os.chmod(tmp_path, 0o666 & ~_UMASK)
    try:
        yield tmp_path
        os.replace(tmp_path, dest)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


def write_text(dest: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8, ``\\n`` newlines) atomically."""
    with atomic_path(dest) as tmp:
        tmp.write_text(text, encoding="utf-8", newline="\n")
    return Path(dest)


def _jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays and non-finite floats into plain JSON values.

    NaN and ±inf become ``null``: JSON has no such numbers and a result file must stay
    readable by any JSON parser.
    """
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [_jsonable(v) for v in obj.tolist()]
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        value = float(obj)
        return value if math.isfinite(value) else None
    if isinstance(obj, Path):
        return obj.as_posix()
    return obj


def write_json(dest: str | Path, obj: Any) -> Path:
    """Write ``obj`` as indented JSON atomically (numpy values converted, key order kept)."""
    text = json.dumps(_jsonable(obj), indent=2, allow_nan=False) + "\n"
    return write_text(dest, text)


def write_csv(dest: str | Path, frame, **kwargs) -> Path:
    """Write a pandas DataFrame as CSV atomically.

    Floats are written with ``repr`` precision (pandas default) so that reading the file back
    gives bit-identical numbers; ``index=False`` unless asked otherwise.
    """
    kwargs.setdefault("index", False)
    kwargs.setdefault("lineterminator", "\n")
    with atomic_path(dest) as tmp:
        frame.to_csv(tmp, **kwargs)
    return Path(dest)
