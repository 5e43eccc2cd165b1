"""On-disk cache of a transcription's per-interval functions and exact derivatives.

Deriving the interval Jacobian and the Hessian of the Lagrangian symbolically is most of the cost
of building a collocation NLP (about 1.2 s of a 1.4 s build for the push problem), and every
process — each Snakemake job, each ``handrim solve`` — used to pay it again. The derived CasADi
functions are stored serialised (``Function.serialize``), keyed by a SHA-256 of everything they
depend on: the serialised dynamics and boundary functions of the :class:`~handrim.ocp.problem.OCP`
(which carry the model, the actuators, the cost and the constraints, parameter values included),
every scale, the collocation degree, whether the final time is free, and the CasADi version.
A deserialised function performs the same operations in the same order: results are identical
with or without the cache. With JIT on and all eight libraries already in the JIT cache, a build
does not read this cache at all (:func:`handrim.ocp.structured.interval_functions` loads the
libraries by the same keys; deserialising the functions was 0.06 s of a 0.19 s build).

Files are written to a temporary name and renamed (safe for concurrent jobs). The folder is
``$HANDRIM_NLP_CACHE`` if set, else ``nlp/`` beside the JIT cache (``~/.cache/handrim/nlp``);
``HANDRIM_NLP_CACHE=off`` disables it. A cache that cannot be read or written is skipped with a
log line, never an error.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import tempfile
from pathlib import Path

import casadi as ca
import numpy as np

log = logging.getLogger(__name__)

#: bump when the layout of the stored functions changes
FORMAT = 1


def cache_dir() -> Path | None:
    env = os.environ.get("HANDRIM_NLP_CACHE")
    if env is not None and env.strip().lower() in ("off", "false", "0", "no"):
        return None
    if env:
        return Path(env).expanduser()
    from handrim.ocp.jit import default_cache_dir

    return default_cache_dir().parent / "nlp"


def _digest(parts, arrays) -> str:
    h = hashlib.sha256()
    for part in parts:
        h.update(str(part).encode())
        h.update(b"\0")
    for arr in arrays:
        h.update(np.asarray(arr, dtype=float).tobytes())
        h.update(b"\0")
    return h.hexdigest()


def part_keys(ocp, degree: int) -> dict[str, str]:
    """SHA-256 of what each group of interval functions depends on: ``interval`` (the
    collocation rows, their derivatives and the running cost: the dynamics function and every
    variable and row scale) and ``boundary`` (the boundary rows and the Mayer term)."""
    fun = ocp.functions()
    common = (f"format {FORMAT}", f"casadi {ca.__version__}", f"free {ocp.free_final_time}")
    _plb, _pub, pscale = ocp.path_bounds()
    _blb, _bub, bscale = ocp.boundary_bounds()
    scalars = [ocp.objective_scale, ocp.tf_scale]
    return {
        "interval": _digest(
            (*common, f"degree {degree}", fun["dynamics"].serialize()),
            (ocp.x_scale, ocp.u_scale, ocp.z_scale, ocp.alg_scale, pscale, scalars),
        ),
        "boundary": _digest((*common, fun["boundary"].serialize()), (ocp.x_scale, bscale, scalars)),
    }


def problem_key(ocp, degree: int) -> str:
    """SHA-256 of everything the interval functions of ``ocp`` at ``degree`` depend on."""
    k = part_keys(ocp, degree)
    return hashlib.sha256((k["interval"] + k["boundary"]).encode()).hexdigest()


def load(key: str) -> tuple[dict[str, ca.Function], tuple[int, ...]] | None:
    folder = cache_dir()
    if folder is None:
        return None
    path = folder / f"{key}.json"
    if not path.is_file():
        return None
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        return ({n: ca.Function.deserialize(v) for n, v in doc["functions"].items()}, tuple(doc["sizes"]))
    except (OSError, ValueError, KeyError, RuntimeError) as exc:
        log.warning("NLP cache entry %s unreadable (%s): deriving the functions again", path, exc)
        return None


def store(key: str, functions: dict[str, ca.Function], sizes: tuple[int, ...]) -> None:
    folder = cache_dir()
    if folder is None:
        return
    try:
        folder.mkdir(parents=True, exist_ok=True)
        doc = {"format": FORMAT, "functions": {n: f.serialize() for n, f in functions.items()}, "sizes": list(sizes)}
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{key[:12]}.", suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            json.dump(doc, handle)
        os.replace(tmp, folder / f"{key}.json")
    except OSError as exc:
        log.warning("NLP cache folder %s not writable (%s): continuing without it", folder, exc)
