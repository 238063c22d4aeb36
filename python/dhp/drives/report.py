"""What ingestion did with drive data: :class:`DriveReport` (ranges, fit, extrapolation).

A leaf module: it imports nothing from dhp but the leaf :mod:`dhp._lib.report` (the
layout both ingestion reports share), so :mod:`dhp.drives.drive` can name the type
without importing the reader.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from dhp._lib.report import RPM_PER_RAD_S, describe

__all__ = ["DriveReport"]


@dataclass(frozen=True)
class DriveReport:
    """What ingestion did with a drive's data: ranges, fit quality, extrapolation.

    SI units: speeds in rad/s, torques in N·m, powers in W.
    """

    source: str
    points: int
    given: tuple[str, ...]  # the columns (or "standard points") the losses came from
    speed_data: tuple[float, float]  # rad/s
    torque_data: tuple[float, float]  # N·m
    speed_grid: tuple[float, float]
    torque_grid: tuple[float, float]
    loss_extrapolated: float  # share of grid nodes outside the data
    loss_residual_max: float  # W, largest |fit − data| at the data points
    loss_residual_rms: float  # W
    torque_limit: str  # where the torque limit came from
    inertia: str  # where the inertia came from
    merged_duplicates: int = 0
    clipped_nodes: int = 0  # fitted loss nodes slightly below zero, set to zero
    notes: tuple[str, ...] = field(default_factory=tuple)

    def describe(self) -> str:
        """A few lines for a human."""
        rpm = RPM_PER_RAD_S
        head = f"{self.source}: drive, {self.points} points (losses from {', '.join(self.given)})"
        rows = [
            (
                "data",
                f"speed {self.speed_data[0] * rpm:.0f}–{self.speed_data[1] * rpm:.0f} rpm, "
                f"torque {self.torque_data[0]:.3g}–{self.torque_data[1]:.3g} N·m",
            ),
            (
                "fit",
                f"loss residual max {self.loss_residual_max:.3g} W, "
                f"rms {self.loss_residual_rms:.3g} W",
            ),
            ("grid", f"{100 * self.loss_extrapolated:.0f} % of loss nodes extrapolated"),
            ("limit", f"torque limit from {self.torque_limit}; inertia from {self.inertia}"),
        ]
        return describe(head, rows, self.notes)
