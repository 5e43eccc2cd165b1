"""The ``sweep:`` config section as a dataclass, and the grid it defines.

Every key is described, with its default, in ``workflow/schemas/config.schema.yaml`` — the one
place a default is written: :func:`SweepSettings.from_config` validates the section against it
(:func:`handrim.config.validated_section`), so a partial dict, e.g. in a test, gets the
workflow's defaults.

Grid. Offsets are given in cm (the config's unit) and kept in cm in every file; the NLP gets
metres. ``x`` values are the **rows** (one Snakemake job each, wildcard ``row`` = index into
``x_cm``), ``y`` values the **columns** a row job walks. Offsets are rounded to 1e-9 cm so that a
step such as 0.1 cm does not produce 0.30000000000000004 in a file.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from handrim.config import validated_section
from handrim.errors import ConfigError


def axis_values(spec: dict[str, float], name: str) -> list[float]:
    """``start, start + step, …`` up to ``stop`` (included within 1e-9 of a step), in cm."""
    start, stop, step = float(spec["start"]), float(spec["stop"]), float(spec["step"])
    if step <= 0:
        raise ConfigError(f"sweep.{name}.step must be positive")
    if stop < start:
        raise ConfigError(f"sweep.{name}: stop ({stop}) is below start ({start})")
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    return [round(start + i * step, 9) + 0.0 for i in range(n)]


@dataclass(frozen=True)
class MultistartSettings:
    stride: int
    starts: int
    seed: int
    push_time_spread: float
    activation_spread: float


@dataclass(frozen=True)
class SensitivitySettings:
    enabled: bool
    criteria: tuple[str, ...]
    radius: int
    variants: tuple[str, ...]


@dataclass(frozen=True)
class SweepSettings:
    enabled: bool
    base_scenario: str
    formulation: str  # the formulation family of this sweep's solves
    formulations: tuple[str, ...]  # the families the workflow sweeps
    x_cm: tuple[float, ...]
    y_cm: tuple[float, ...]
    solver: dict[str, Any]
    warm_max_iter: int
    warm_substeps: int
    cold_restart: bool
    cold_max_iter: int
    refine_unverified: bool
    branch_tolerance: float
    multistart: MultistartSettings
    criteria: dict[str, str]
    sensitivity: SensitivitySettings
    resources: dict[str, int]
    raw: dict[str, Any] = field(default_factory=dict, compare=False)

    @classmethod
    def from_config(cls, section: dict[str, Any] | None) -> SweepSettings:
        s = validated_section("sweep", section)
        ms = s["multistart"]
        sens = s["sensitivity"]
        criteria = {str(k): str(v) for k, v in s["criteria"].items()}
        for k, v in criteria.items():
            if v not in ("min", "max"):
                raise ConfigError(f"sweep.criteria.{k}: {v!r} is neither min nor max")
        unknown = [c for c in sens["criteria"] if c not in criteria]
        if unknown:
            raise ConfigError(f"sweep.sensitivity.criteria: {', '.join(unknown)} not among sweep.criteria")
        return cls(
            enabled=bool(s["enabled"]),
            base_scenario=str(s["base_scenario"]),
            formulation=str(s["formulation"]),
            formulations=tuple(str(f) for f in s["formulations"]),
            x_cm=tuple(axis_values(s["x_cm"], "x_cm")),
            y_cm=tuple(axis_values(s["y_cm"], "y_cm")),
            solver=dict(s["solver"] or {}),
            warm_max_iter=int(s["warm_max_iter"]),
            warm_substeps=int(s["warm_substeps"]),
            cold_restart=bool(s["cold_restart"]),
            cold_max_iter=int(s["cold_max_iter"]),
            refine_unverified=bool(s["refine_unverified"]),
            branch_tolerance=float(s["branch_tolerance"]),
            multistart=MultistartSettings(
                int(ms["stride"]),
                int(ms["starts"]),
                int(ms["seed"]),
                float(ms["push_time_spread"]),
                float(ms["activation_spread"]),
            ),
            criteria=criteria,
            sensitivity=SensitivitySettings(
                bool(sens["enabled"]), tuple(sens["criteria"]), int(sens["radius"]), tuple(sens["variants"])
            ),
            resources={k: int(v) for k, v in s["resources"].items()},
            raw=s,
        )

    # ------------------------------------------------------------------------------ grid
    @property
    def n_rows(self) -> int:
        return len(self.x_cm)

    @property
    def n_cols(self) -> int:
        return len(self.y_cm)

    def seat(self, row: int, col: int) -> tuple[float, float]:
        return self.x_cm[row], self.y_cm[col]

    def nearest_index(self, x_cm: float, y_cm: float) -> tuple[int, int]:
        """Grid indices nearest to an offset (ties to the lower index)."""
        i = int(np.argmin([abs(v - x_cm) for v in self.x_cm]))
        j = int(np.argmin([abs(v - y_cm) for v in self.y_cm]))
        return i, j

    def is_multistart(self, row: int, col: int, base: tuple[int, int]) -> bool:
        st = self.multistart.stride
        return st > 0 and (row - base[0]) % st == 0 and (col - base[1]) % st == 0

    def to_dict(self) -> dict[str, Any]:
        return copy.deepcopy(self.raw)


def label(x_cm: float, y_cm: float) -> str:
    """Seat label used in ``start`` values and logs, e.g. ``x+2,y-10``."""
    return f"x{_signed(x_cm)},y{_signed(y_cm)}"


def _signed(v: float) -> str:
    text = f"{v:+.6g}"
    return "+0" if text in ("-0", "+0") else text


def spine_rows(settings: SweepSettings, i0: int, side: str) -> list[int]:
    """Rows whose spine seat a spine job solves, in walking order (outward from the base row)."""
    if side == "up":
        return list(range(i0 + 1, settings.n_rows))
    if side == "down":
        return list(range(i0 - 1, -1, -1))
    raise ConfigError(f"spine side must be up or down, not {side!r}")


def side_of_row(row: int, i0: int) -> str | None:
    """Which spine job (down or up) solves row ``row``'s spine seat; None for the base row."""
    return None if row == i0 else ("up" if row > i0 else "down")
