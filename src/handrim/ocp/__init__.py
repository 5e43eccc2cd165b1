"""Reusable direct-collocation machinery: problem statement, LGR transcription, mesh
refinement and independent verification (CasADi SX + IPOPT with exact Hessians).

Thread variables are pinned to 1 unless the caller set them, so that MUMPS (inside IPOPT) and
BLAS give bit-identical results from run to run.
"""

import os as _os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")

from handrim.ocp import jit, nlp_cache  # noqa: E402
from handrim.ocp.collocation import Collocation, Guess, OCPSolution, SolverOptions, TranscriptionCache  # noqa: E402
from handrim.ocp.mesh import Mesh, MeshRound, RefinementResult, refine  # noqa: E402
from handrim.ocp.problem import OCP  # noqa: E402
from handrim.ocp.verify import VerificationReport, Verifier  # noqa: E402

__all__ = [
    "OCP",
    "Collocation",
    "Guess",
    "OCPSolution",
    "SolverOptions",
    "TranscriptionCache",
    "Mesh",
    "MeshRound",
    "RefinementResult",
    "refine",
    "Verifier",
    "VerificationReport",
    "jit",
    "nlp_cache",
]
