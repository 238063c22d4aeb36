"""What ingestion did with a data file: :class:`MapReport` (ranges, fit, extrapolation).

A leaf module: it imports nothing from dhp but the leaf :mod:`dhp._lib.report` (the
layout both ingestion reports share), so :mod:`dhp.pump.unit` can name the type without
importing the reader.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from dhp._lib.report import RPM_PER_RAD_S, describe

__all__ = ["MapReport"]

_M3S_PER_LPM = 1e-3 / 60.0  # dhp.units.M3S_PER_LPM, without importing dhp


@dataclass(frozen=True)
class MapReport:
    """What ingestion did with a data file: ranges, fit quality, extrapolation.

    SI units: speeds in rad/s, pressures in Pa, flows in m³/s, torques in N·m,
    displacement in m³/rad (the maximum for a variable unit).
    """

    source: str
    kind: str  # "fixed" or "variable"
    displacement: float  # m³/rad (max displacement for a variable unit)
    points: int
    flow_points: int
    torque_points: int
    speed_data: tuple[float, float]  # rad/s
    pressure_data: tuple[float, float]  # Pa
    fraction_data: tuple[float, float] | None
    speed_grid: tuple[float, float]
    pressure_grid: tuple[float, float]
    fraction_grid: tuple[float, float] | None
    leakage_extrapolated: float  # share of grid nodes outside the data
    torque_extrapolated: float
    flow_residual_max: float  # m³/s, largest |fit − data| at the data points
    flow_residual_rms: float
    torque_residual_max: float  # N·m
    torque_residual_rms: float
    merged_duplicates: int = 0
    clipped_nodes: int = 0  # fitted loss nodes slightly below zero, set to zero
    notes: tuple[str, ...] = field(default_factory=tuple)

    def describe(self) -> str:
        """A few lines for a human."""
        rpm = RPM_PER_RAD_S
        head = (
            f"{self.source}: {self.kind} unit, {self.points} points "
            f"({self.flow_points} flow, {self.torque_points} torque)"
        )
        rows = [
            (
                "data",
                f"speed {self.speed_data[0] * rpm:.0f}–{self.speed_data[1] * rpm:.0f} rpm, "
                f"pressure {self.pressure_data[0] / 1e5:.1f}–"
                f"{self.pressure_data[1] / 1e5:.1f} bar",
            ),
            (
                "fit",
                f"flow residual max {self.flow_residual_max / _M3S_PER_LPM:.3g} L/min, "
                f"torque residual max {self.torque_residual_max:.3g} N·m",
            ),
            (
                "grid",
                f"{100 * self.leakage_extrapolated:.0f} % of leakage nodes and "
                f"{100 * self.torque_extrapolated:.0f} % of torque nodes extrapolated",
            ),
        ]
        return describe(head, rows, self.notes)
