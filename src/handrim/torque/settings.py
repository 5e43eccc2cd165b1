"""Settings of the torque stage (the ``torque:`` section of ``workflow/config.yaml``).

The defaults here equal the defaults in ``workflow/schemas/config.schema.yaml`` (a test checks
it), so ``handrim fit-torque`` without ``--config`` and the workflow with an empty ``torque:``
section do the same thing. Velocities in the config are in deg/s (the unit of the thesis's
tables); the fitting code converts them to rad/s.
"""

from __future__ import annotations

import copy
from dataclasses import asdict, dataclass, field
from typing import Any

from handrim.errors import ConfigError


def _default_bounds() -> dict[str, list[float]]:
    # SPEC §2.3: the upper limits are those implied by Table A.1 (several published fits sit on
    # them); the lower limits keep ωmax above the fastest test speed and the shape parameters
    # away from degenerate values. amin ≥ 0.5 follows biorbd's documented range.
    return {"wmax_deg_s": [400.0, 2000.0], "wc_deg_s": [30.0, 750.0], "amin": [0.5, 0.99],
            "wr_deg_s": [10.0, 90.0], "w1_deg_s": [-90.0, 90.0]}


def _default_degrees() -> dict[str, dict[str, int]]:
    # SPEC §2.4: quartic for the shoulder flexor, quadratic otherwise.
    return {"shoulder": {"flexor": 4, "extensor": 2}, "elbow": {"flexor": 2, "extensor": 2}}


@dataclass(frozen=True)
class TorqueVelocitySettings:
    above_curve_weight: float = 10.0
    k: float = 4.3
    tmax_ratio: float = 1.4
    t0_bounds_relative: list[float] = field(default_factory=lambda: [0.5, 2.0])
    bounds: dict[str, list[float]] = field(default_factory=_default_bounds)


@dataclass(frozen=True)
class PassiveSettings:
    damping_nm_s_rad: float = 0.1
    elbow_breakpoints_rad: list[float] = field(default_factory=lambda: [-0.198, 2.79])


@dataclass(frozen=True)
class TorqueSettings:
    """Validated settings of the torque stage; see the schema for every key's meaning."""

    isokinetic_window_fraction: float = 0.70
    isometric_plateau_fraction: float = 0.90
    torque_velocity: TorqueVelocitySettings = field(default_factory=TorqueVelocitySettings)
    polynomial_degree: dict[str, dict[str, int]] = field(default_factory=_default_degrees)
    passive: PassiveSettings = field(default_factory=PassiveSettings)
    #: joint → {wmax_rad_s, gamma, tau_r, S} overriding raw_data/literature/torque_velocity_generic.csv
    generic_torque_velocity: dict[str, dict[str, float] | None] = field(
        default_factory=lambda: {"torso": None, "wrist": None})

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_config(cls, section: dict[str, Any] | None) -> "TorqueSettings":
        """Build from the (schema-validated) ``torque`` config section; missing keys → defaults."""
        section = copy.deepcopy(section or {})
        try:
            tv = section.pop("torque_velocity", {}) or {}
            bounds = _default_bounds()
            bounds.update(tv.pop("bounds", {}) or {})
            tv_settings = TorqueVelocitySettings(bounds=bounds, **tv)
            passive = PassiveSettings(**(section.pop("passive", {}) or {}))
            degrees = _default_degrees()
            for joint, actions in (section.pop("polynomial_degree", {}) or {}).items():
                degrees.setdefault(joint, {}).update(actions)
            generic = {"torso": None, "wrist": None}
            generic.update(section.pop("generic_torque_velocity", {}) or {})
            settings = cls(torque_velocity=tv_settings, passive=passive, polynomial_degree=degrees,
                           generic_torque_velocity=generic, **section)
        except TypeError as exc:
            raise ConfigError(f"torque settings: {exc}") from None
        for name, (lo, hi) in settings.torque_velocity.bounds.items():
            if not lo < hi:
                raise ConfigError(f"torque.torque_velocity.bounds.{name}: lower bound must be below upper")
        if settings.torque_velocity.tmax_ratio <= 1.0:
            raise ConfigError("torque.torque_velocity.tmax_ratio must exceed 1")
        return settings
