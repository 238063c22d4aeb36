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
    efficiencies the ratios of the summed energies, ``mean_eta_g`` the time-weighted
    mean, ``covers_cycle`` true where every cycle is covered, ``flow_max_lpm`` the
    smallest and ``flow_min_lpm``/``flow_resolution_lpm`` the largest over the cycles.
    Flow-only cycles are mixed load by load, with the cycles that give their own
    pressures (``load_mpa`` null) in every load's mix. Rows are named ``cycle = "mix"``.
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
    loads = weighted.filter(pl.col("load_mpa").is_not_null())["load_mpa"].unique().sort()
    parts = []
    own = weighted.filter(pl.col("load_mpa").is_null())
    for load in loads.to_list() or [None]:
        at = weighted.filter(pl.col("load_mpa") == load) if load is not None else own
        if load is not None:
            at = pl.concat([at, own]).with_columns(load_mpa=pl.lit(load, dtype=pl.Float64))
        parts.append(at)
    design = ["design_id", "n_units", "displacements_cc", "total_cc"]
    wired = "drive" in frame.columns
    if wired:
        design += ["drive", "drive_rated_kw"]
    w = pl.col("w")
    electrical = (
        [
            (w * pl.col("energy_electrical_kj")).sum().alias("energy_electrical_kj"),
            (w * pl.col("energy_drive_loss_kj")).sum().alias("energy_drive_loss_kj"),
        ]
        if wired
        else []
    )
    rows = (
        pl.concat(parts)
        .group_by([*design, "load_mpa"], maintain_order=True)
        .agg(
            *electrical,
            duration_s=(w * pl.col("duration_s")).sum(),
            energy_in_kj=(w * pl.col("energy_in_kj")).sum(),
            energy_useful_kj=(w * pl.col("energy_useful_kj")).sum(),
            energy_out_kj=(w * pl.col("cycle_efficiency") * pl.col("energy_in_kj")).sum(),
            energy_metering_kj=(w * pl.col("energy_metering_kj")).sum(),
            energy_relief_kj=(w * pl.col("energy_relief_kj")).sum(),
            eta_time=(w * pl.col("duration_s") * pl.col("mean_eta_g")).sum(),
            unserved_s=(w * pl.col("unserved_s")).sum(),
            extrapolated_s=(w * pl.col("extrapolated_s")).sum(),
            covers_cycle=pl.col("covers_cycle").all(),
            commutations=(w * pl.col("commutations")).sum(),
            flow_min_lpm=pl.col("flow_min_lpm").max(),
            flow_max_lpm=pl.col("flow_max_lpm").min(),
            flow_resolution_lpm=pl.col("flow_resolution_lpm").max(),
        )
        .with_columns(
            cycle=pl.lit(MIX),
            useful_efficiency=pl.col("energy_useful_kj") / pl.col("energy_in_kj"),
            cycle_efficiency=pl.col("energy_out_kj") / pl.col("energy_in_kj"),
            mean_eta_g=pl.col("eta_time") / pl.col("duration_s"),
        )
    )
    if wired:
        rows = rows.with_columns(
            wire_to_oil_efficiency=pl.col("energy_out_kj") / pl.col("energy_electrical_kj"),
            useful_wire_efficiency=pl.col("energy_useful_kj") / pl.col("energy_electrical_kj"),
        )
    return rows.select(
        [c for c in frame.columns if c in rows.columns]
        + [c for c in rows.columns if c not in frame.columns and c not in ("eta_time",)]
    ).sort(["design_id", "load_mpa"], nulls_last=True, maintain_order=True)
