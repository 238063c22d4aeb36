"""A machine's mix of cycles: a sweep's rows weighed into one row per design and load
(:func:`dhp.sweep.mix`, re-exported there)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import polars as pl

from dhp import _dhp

__all__ = ["MIX", "mix"]

#: The name of the rows :func:`mix` adds.
MIX = "mix"


def mix(frame: pl.DataFrame, weights: Mapping[str, float]) -> pl.DataFrame:
    """One row per design (and load) for a machine's mix of cycles: a working day of so
    much grading and so much trenching.

    `weights` maps each cycle's name in `frame` (a :func:`run` result) to how many times
    it runs in the mix (repetitions; hours of it divided by its duration serve as well):
    any positive number, each cycle of the frame named once. The mix's energies,
    unserved, extrapolated and commutations are the weighted sums (J per mix), its
    efficiencies the ratios of the summed energies (the delivered one the core's
    ``energy_out_j``), ``mean_eta_g`` the time-weighted mean, ``covers_cycle`` true
    where every cycle is covered, ``flow_max_m3s`` the smallest and
    ``flow_min_m3s``/``flow_resolution_m3s`` the largest over the cycles. Flow-only
    cycles are mixed load by load, with the cycles that give their own pressures
    (``load_pressure_pa`` null) in every load's mix. Rows are named ``cycle = "mix"``;
    the columns are the frame's (SI).
    """
    names = list(dict.fromkeys(frame["cycle"].to_list()))
    unknown = sorted(set(weights) - set(names))
    missing = [n for n in names if n not in weights]
    if unknown or missing:
        raise _dhp.InputError(
            f"weights: one weight per cycle of the sweep ({', '.join(names)}); "
            + (f"no such cycle: {', '.join(unknown)}; " if unknown else "")
            + (f"no weight for: {', '.join(missing)}" if missing else "")
        )
    for name, given in weights.items():
        if (
            isinstance(given, bool)
            or not isinstance(given, (int, float))
            or not (np.isfinite(given) and given > 0)
        ):
            raise _dhp.InputError(f"weights[{name!r}]: a positive number, got {given!r}")
    weighted = frame.with_columns(
        w=pl.col("cycle").replace_strict({k: float(v) for k, v in weights.items()})
    )
    load = "load_pressure_pa"
    loads = weighted.filter(pl.col(load).is_not_null())[load].unique().sort()
    parts = []
    own = weighted.filter(pl.col(load).is_null())
    for value in loads.to_list() or [None]:
        at = weighted.filter(pl.col(load) == value) if value is not None else own
        if value is not None:
            at = pl.concat([at, own]).with_columns(pl.lit(value, dtype=pl.Float64).alias(load))
        parts.append(at)
    design = ["design_id", "n_units", "displacements_m3_rad", "total_displacement_m3_rad"]
    wired = "drive" in frame.columns
    if wired:
        design += ["drive", "drive_rated_w"]
    w = pl.col("w")
    summed = [
        "energy_in_j",
        "energy_useful_j",
        "energy_out_j",
        "energy_metering_j",
        "energy_relief_j",
        *(["energy_electrical_j", "energy_drive_loss_j"] if wired else []),
        "unserved_s",
        "extrapolated_s",
        "commutations",
    ]
    rows = (
        pl.concat(parts)
        .group_by([*design, load], maintain_order=True)
        .agg(
            *[(w * pl.col(c)).sum().alias(c) for c in summed],
            duration_s=(w * pl.col("duration_s")).sum(),
            eta_time=(w * pl.col("duration_s") * pl.col("mean_eta_g")).sum(),
            covers_cycle=pl.col("covers_cycle").all(),
            flow_min_m3s=pl.col("flow_min_m3s").max(),
            flow_max_m3s=pl.col("flow_max_m3s").min(),
            flow_resolution_m3s=pl.col("flow_resolution_m3s").max(),
        )
        .with_columns(
            cycle=pl.lit(MIX),
            useful_efficiency=pl.col("energy_useful_j") / pl.col("energy_in_j"),
            cycle_efficiency=pl.col("energy_out_j") / pl.col("energy_in_j"),
            mean_eta_g=pl.col("eta_time") / pl.col("duration_s"),
        )
    )
    if wired:
        rows = rows.with_columns(
            wire_to_oil_efficiency=pl.col("energy_out_j") / pl.col("energy_electrical_j"),
            useful_wire_efficiency=pl.col("energy_useful_j") / pl.col("energy_electrical_j"),
        )
    return rows.select([c for c in frame.columns if c in rows.columns]).sort(
        ["design_id", load], nulls_last=True, maintain_order=True
    )
