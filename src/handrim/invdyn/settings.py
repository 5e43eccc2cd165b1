"""Typed settings of the invdyn stage (the ``invdyn:`` section of the workflow config).

Every field has the default that the config schema (``workflow/schemas/config.schema.yaml``)
documents; :meth:`InvdynSettings.from_config` takes the validated section (or ``None`` for the
defaults) and rejects unknown keys, so a hand-run command and a workflow run agree.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Any

from handrim.errors import ConfigError

__all__ = ["InvdynSettings"]


@dataclass(frozen=True)
class InvdynSettings:
    """Settings of the inverse-dynamics validation (see the schema for each key's meaning)."""

    threshold_n: float = 15.0
    filter_order: int = 4
    torque_cutoff_hz: float = 8.0
    kinematics_cutoff_hz: float | None = 8.0
    force_cutoff_hz: float | None = 20.0
    hand_moment: bool = True
    push_2d_rate_hz: float | None = None

    def __post_init__(self) -> None:
        if self.threshold_n <= 0:
            raise ConfigError(f"invdyn.threshold_n must be > 0, got {self.threshold_n}")
        if self.filter_order < 2 or self.filter_order % 2:
            raise ConfigError(f"invdyn.filter_order must be an even number >= 2, got {self.filter_order}")
        for name in ("torque_cutoff_hz", "kinematics_cutoff_hz", "force_cutoff_hz", "push_2d_rate_hz"):
            value = getattr(self, name)
            if value is not None and value <= 0:
                raise ConfigError(f"invdyn.{name} must be > 0, got {value}")

    @classmethod
    def from_config(cls, section: dict[str, Any] | None) -> InvdynSettings:
        section = dict(section or {})
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(section) - known)
        if unknown:
            raise ConfigError(f"unknown invdyn setting(s): {', '.join(unknown)}")
        return cls(**section)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)
