"""Parameters of the tracked seabed vehicle (defaults: paper Table 1, reference
PARAMETERS.md, and the choices documented in doc/vehicle.md)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from .param_mapping import field_values
from .validation import ParameterError, finite, in_range, non_negative, positive, positive_int

DRAG_SOURCES = ("handbook", "cfd")


@dataclass(frozen=True)
class VehicleParams:
    """Vehicle geometry, inertia, drive and fluid constants, SI units.

    Body frame (REP-103): x forward, y left, z up, origin at the centre of the track
    contact plane (the track bottoms, midway between the tracks). ``cg_height`` and
    ``tow_point`` are measured from that origin.
    """

    mass: float = 32.0e3                  # kg in air (Table 1)
    wet_weight: float = 107.9e3           # N, 11 t in water (Table 1, PARAMETERS.md)
    length: float = 9.3                   # m (Table 1)
    width: float = 5.2                    # m (Table 1)
    height: float = 3.0                   # m (Table 1)
    track_width: float = 1.2              # b, m (PARAMETERS.md starting point)
    track_gauge: float = 4.0              # B, track centre distance, m (PARAMETERS.md)
    contact_length: float = 6.0           # m (PARAMETERS.md)
    sprocket_radius: float = 0.4          # r_s, m (PARAMETERS.md)
    elements_per_track: int = 40          # contact elements per track
    cg_height: float = 1.5                # m above the contact plane (mid-height of the box)
    yaw_inertia: float = 3.0275e5         # kg m^2, uniform 9.3 x 5.2 m box of 32 t
    added_mass_surge: float = 21.0e3      # kg, displaced water (32 t - 11 t), C_a = 1
    added_mass_sway: float = 21.0e3       # kg, same
    added_inertia_yaw: float = 1.9868e5   # kg m^2, yaw_inertia x 21/32
    drive_time_constant: float = 0.3      # s, sprocket first-order lag
    max_track_speed: float = 1.0          # m/s, |r_s omega| limit
    max_track_accel: float = 0.5          # m/s^2, rate limit of r_s omega
    tow_point: tuple[float, float, float] = (-4.65, 0.0, 1.5)  # m, body frame: rear face
    drag_source: str = "cfd"              # handbook | cfd: which fluid-resistance tables
    drag_table: str | None = None         # handbook grid, CSV path; None or '' = packaged
    cfd_drag_table: str | None = None     # cfd translation table; None or '' = shipped
    cfd_turning_table: str | None = None  # cfd turning table; None or '' = shipped
    water_density: float = 1025.0         # kg/m^3 (PARAMETERS.md)
    slip_speed_epsilon: float = 1.0e-3    # m/s, standstill threshold of the slip ratio
    resistance_speed_epsilon: float = 1.0e-2  # m/s, regularisation of compaction resistance

    def __post_init__(self) -> None:
        positive("vehicle.mass", self.mass)
        positive("vehicle.wet_weight", self.wet_weight)
        for name in ("length", "width", "height", "track_width", "track_gauge",
                     "contact_length", "sprocket_radius", "cg_height", "yaw_inertia",
                     "drive_time_constant", "max_track_speed", "max_track_accel",
                     "water_density", "slip_speed_epsilon", "resistance_speed_epsilon"):
            positive(f"vehicle.{name}", getattr(self, name))
        for name in ("added_mass_surge", "added_mass_sway", "added_inertia_yaw"):
            non_negative(f"vehicle.{name}", getattr(self, name))
        positive_int("vehicle.elements_per_track", self.elements_per_track)
        in_range("vehicle.elements_per_track", self.elements_per_track, 2, 10000)
        if self.track_gauge <= self.track_width:
            raise ParameterError(
                f"parameter 'vehicle.track_gauge' ({self.track_gauge}) must exceed "
                f"'vehicle.track_width' ({self.track_width}): the tracks would overlap"
            )
        if self.track_gauge + self.track_width > self.width * (1.0 + 1e-9):
            raise ParameterError(
                f"parameter 'vehicle.track_gauge' + 'vehicle.track_width' "
                f"({self.track_gauge + self.track_width}) exceeds 'vehicle.width' ({self.width})"
            )
        if self.contact_length > self.length:
            raise ParameterError(
                f"parameter 'vehicle.contact_length' ({self.contact_length}) exceeds "
                f"'vehicle.length' ({self.length})"
            )
        if self.cg_height > self.height:
            raise ParameterError(
                f"parameter 'vehicle.cg_height' ({self.cg_height}) exceeds "
                f"'vehicle.height' ({self.height})"
            )
        object.__setattr__(self, "tow_point", _point("vehicle.tow_point", self.tow_point))
        if self.drag_source not in DRAG_SOURCES:
            raise ParameterError(
                f"parameter 'vehicle.drag_source' must be one of {', '.join(DRAG_SOURCES)}, "
                f"got {self.drag_source!r}")
        for name in ("drag_table", "cfd_drag_table", "cfd_turning_table"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, str):
                raise ParameterError(
                    f"parameter 'vehicle.{name}' must be a file path or empty, got {value!r}")
            if value == "":
                object.__setattr__(self, name, None)
        unused = ("drag_table",) if self.drag_source == "cfd" else (
            "cfd_drag_table", "cfd_turning_table")
        for name in unused:
            if getattr(self, name) is not None:
                raise ParameterError(
                    f"parameter 'vehicle.{name}' is set but 'vehicle.drag_source' is "
                    f"{self.drag_source!r}, which does not read it")

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> VehicleParams:
        """Build from flat ({'mass': ..}), nested ({'vehicle': {'mass': ..}}) or dotted
        ('vehicle.mass') keys; unknown keys are rejected, naming them."""
        return cls(**field_values(cls, "vehicle", d))

    @property
    def inertia(self) -> tuple[float, float, float]:
        """Surge, sway and yaw inertia including added mass: (m11, m22, m33)."""
        return (self.mass + self.added_mass_surge, self.mass + self.added_mass_sway,
                self.yaw_inertia + self.added_inertia_yaw)


def _point(name: str, value: Any) -> tuple[float, float, float]:
    """Three finite numbers from a sequence (list, tuple or numpy array)."""
    try:
        items = [float(v) if hasattr(v, "dtype") else v for v in value]
    except TypeError:
        items = []
    if isinstance(value, (str, bytes)) or len(items) != 3:
        raise ParameterError(f"parameter '{name}' must be 3 numbers (x, y, z), got {value!r}")
    x, y, z = (finite(f"{name}[{i}]", v) for i, v in enumerate(items))
    return (x, y, z)
