"""Scoring designs over cycles: :func:`run`, and its execution (chunks of designs
written to a folder as they finish, resumed on a rerun, on all cores or on Dask).
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import re
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl

from dhp import _dhp
from dhp._dhp import ControlSettings, LoadSensing
from dhp._lib.checks import cycle_core, optional_real
from dhp._lib.extrapolation import ExtrapolationWarning
from dhp._lib.settings import control_settings, load_sensing_settings, reject_unknown
from dhp.cycles import Cycle, paper
from dhp.drives import Drive
from dhp.pump.digital import DEFAULT_SPEED_RANGE, DEFAULT_STANDBY_SPEED
from dhp.pump.unit import FixedUnit
from dhp.sweep.designs import Design, checked_design, family_units

__all__ = ["run"]


def cycle_list(cycles: Sequence[Cycle] | Cycle | None) -> list[Cycle]:
    """The cycles to score over: the paper's by default."""
    if cycles is None:
        return [paper()]
    listed: list[object] = [cycles] if isinstance(cycles, Cycle) else list(cycles)
    for k, c in enumerate(listed):
        if not isinstance(c, Cycle):
            raise _dhp.InputError(f"cycles[{k}]: a dhp.cycles.Cycle, got {type(c).__name__}")
    if not listed:
        raise _dhp.InputError("cycles: at least one cycle")
    return [c for c in listed if isinstance(c, Cycle)]


def load_list(load_pressures: Sequence[float]) -> list[float]:
    """The load pressures, Pa, each a positive number."""
    try:
        loads = [float(p) for p in load_pressures]
    except (TypeError, ValueError):
        raise _dhp.InputError(
            f"load_pressures: a sequence of pressures in Pa, got {load_pressures!r}"
        ) from None
    bad = [p for p in loads if not (np.isfinite(p) and p > 0)]
    if not loads or bad:
        raise _dhp.InputError(
            f"load_pressures: one or more positive pressures in Pa, got {load_pressures!r}"
        )
    return loads


@dataclass(frozen=True)
class _Scoring:
    """What every chunk of a sweep is scored with (pickles for Dask workers)."""

    family: Sequence[FixedUnit]
    cycles: Sequence[Cycle]
    load_pressures: Sequence[float]
    speed_range: tuple[float, float]
    control: ControlSettings = field(default_factory=ControlSettings)
    optimum_penalty: float | None = None
    drives: Sequence[Drive] = ()
    load_sensing: LoadSensing | None = None


def _fingerprint(designs: Sequence[Design], scoring: _Scoring, chunk_size: int) -> str:
    s = scoring
    h = hashlib.sha256()
    # The defaults leave older digests as they were.
    default = ControlSettings()
    if s.control.policy != default.policy:
        h.update(repr(s.control.policy).encode())
    if s.control.switch_margin != default.switch_margin:
        h.update(f"margin {s.control.switch_margin!r}".encode())
    if s.control.control_period != default.control_period:
        h.update(f"period {s.control.control_period!r}".encode())
    if s.load_sensing is not None:
        h.update(repr(s.load_sensing).encode())
    if s.optimum_penalty is not None:
        h.update(f"optimum {s.optimum_penalty!r}".encode())
    for drive in s.drives:
        h.update(drive.name.encode() + drive.loss_table.tobytes())
        h.update(np.asarray([*drive.limit_speeds, *drive.limit_torques, drive.inertia]).tobytes())
    h.update(np.asarray([d for design in designs for d in (*design, -1.0)]).tobytes())
    for c in s.cycles:
        h.update(c.times.tobytes() + c.flows.tobytes() + c.interpolation.encode())
        h.update(b"no pressures" if c.pressures is None else c.pressures.tobytes())
    h.update(np.asarray([*s.load_pressures, *s.speed_range, chunk_size]).tobytes())
    for unit in s.family:
        h.update(np.asarray([unit.displacement]).tobytes())
        h.update(unit.leakage_table.tobytes() + unit.torque_loss_table.tobytes())
    return h.hexdigest()[:16]


def _cycle_loads(cycle: Cycle, load_pressures: Sequence[float]) -> list[float | None]:
    """The loads a cycle is scored at: each load pressure for a flow-only cycle, its own
    pressures (the load-sensing load, ``None``) for a cycle that gives them."""
    return [None] if cycle.has_pressures else list(load_pressures)


def _score_chunk(scoring: _Scoring, designs: Sequence[Design], first_id: int) -> pl.DataFrame:
    s = scoring
    frames = []
    lo, hi = s.speed_range
    for cycle in s.cycles:
        loads = _cycle_loads(cycle, s.load_pressures)
        raw = _dhp.sweep(
            [u._core for u in s.family],
            [list(d) for d in designs],
            lo,
            hi,
            DEFAULT_STANDBY_SPEED,
            cycle_core(cycle),
            [float(p) for p in loads if p is not None],
            control=s.control,
            optimum_penalty=s.optimum_penalty,
            drives=[d._core for d in s.drives] or None,
            load_sensing=s.load_sensing if cycle.has_pressures else None,
        )
        # Rows: design-major, then drive (one, an ideal source, without drives), then load.
        n, m = len(designs), len(loads) * max(len(s.drives), 1)
        ids = np.repeat(np.arange(first_id, first_id + n), m)
        useful, delivered = raw["useful_efficiency"], raw["cycle_efficiency"]
        frames.append(
            pl.DataFrame(
                {
                    "design_id": ids,
                    "n_units": np.repeat([len(d) for d in designs], m).astype(np.int32),
                    "displacements_m3_rad": [list(d) for d in designs for _ in range(m)],
                    "total_displacement_m3_rad": np.repeat([sum(d) for d in designs], m),
                    "cycle": [cycle.name] * (n * m),
                    **_drive_columns(s.drives, n, len(loads), raw),
                    "load_pressure_pa": pl.Series(
                        list(loads) * (n * max(len(s.drives), 1)), dtype=pl.Float64
                    ),
                    "duration_s": np.full(n * m, cycle.duration),
                    "useful_efficiency": useful,
                    "cycle_efficiency": delivered,
                    "mean_eta_g": raw["mean_eta_g"],
                    "energy_in_j": raw["energy_in"],
                    "energy_useful_j": raw["energy_useful"],
                    "energy_out_j": raw["energy_out"],
                    "energy_metering_j": raw["energy_metering"],
                    "energy_relief_j": raw["energy_relief"],
                    "unserved_s": raw["unserved_time"],
                    "extrapolated_s": raw["extrapolated_time"],
                    "covers_cycle": raw["unserved_time"] == 0.0,
                    "commutations": raw["commutations"].astype(np.int32),
                    "flow_min_m3s": raw["flow_min"],
                    "flow_max_m3s": raw["flow_max"],
                    "flow_resolution_m3s": raw["flow_resolution"],
                    **_optimum_columns(raw, s.optimum_penalty),
                },
                schema_overrides={
                    "displacements_m3_rad": pl.List(pl.Float64),
                    "cycle": pl.String,
                },
            )
        )
    return pl.concat(frames)


def _drive_columns(
    drives: Sequence[Drive], n: int, loads: int, raw: dict[str, np.ndarray]
) -> dict[str, object]:
    """The drive each row ran on and what it drew (none without drives)."""
    if not drives:
        return {}
    per_design = [d.name for d in drives for _ in range(loads)]
    rated = [d.rated_power for d in drives for _ in range(loads)]
    electrical = raw["energy_electrical"]
    return {
        "drive": per_design * n,
        "drive_rated_w": pl.Series(rated * n, dtype=pl.Float64),
        "energy_electrical_j": electrical,
        "energy_drive_loss_j": raw["energy_drive_loss"],
        "wire_to_oil_efficiency": np.divide(
            raw["energy_out"], electrical, out=np.zeros_like(electrical), where=electrical > 0
        ),
        "useful_wire_efficiency": np.divide(
            raw["energy_useful"], electrical, out=np.zeros_like(electrical), where=electrical > 0
        ),
        # The drive's duty (dhp.Summary's drive_* figures): against its rating.
        "drive_torque_rms_nm": raw["drive_torque_rms"],
        "drive_torque_thermal_nm": raw["drive_torque_thermal"],
        "drive_torque_peak_nm": raw["drive_torque_peak"],
        "drive_peak_to_limit": raw["drive_peak_to_limit"],
        "drive_time_above_rated_s": raw["drive_time_above_rated"],
    }


def _optimum_columns(
    raw: dict[str, np.ndarray], optimum_penalty: float | None
) -> dict[str, np.ndarray]:
    """Each design's own optimum (at the penalty per commutation) and its gap to it: the
    cost energy + penalty · commutations above the optimum's, J, in the energy the
    optimum minimises (what a drive draws; the shaft energy without one)."""
    if optimum_penalty is None:
        return {}
    own = raw["energy_electrical"] + optimum_penalty * raw["commutations"]
    return {
        "optimal_energy_j": raw["optimal_energy_in"],
        "optimal_commutations": raw["optimal_commutations"].astype(np.int32),
        "switching_gap_j": own - raw["optimal_cost"],
    }


def run(
    designs: Sequence[Design],
    cycles: Sequence[Cycle] | Cycle | None = None,
    load_pressures: Sequence[float] = (10e6, 20e6),
    *,
    family: Sequence[FixedUnit] | FixedUnit | None = None,
    speed_range: tuple[float, float] = DEFAULT_SPEED_RANGE,
    out: str | Path | None = None,
    chunk_size: int = 20_000,
    executor: Any = None,
    progress: Callable[[int, int], None] | None = None,
    control: ControlSettings | None = None,
    optimum_penalty: float | None = None,
    drives: Sequence[Drive] | None = None,
    load_sensing: LoadSensing | None = None,
    **deprecated: Any,
) -> pl.DataFrame:
    """Score `designs` (tuples of displacements, m³/rad) over `cycles` at `load_pressures` (Pa).

    With `drives` (:class:`dhp.drives.Drive`, e.g. a family of sizes from
    :func:`dhp.drives.scaled`), every design is scored on each drive, the controller
    minimising electrical power within the drive's torque limit: rows gain ``drive``,
    ``drive_rated_w``, ``energy_electrical_j``, ``energy_drive_loss_j``,
    ``wire_to_oil_efficiency`` and ``useful_wire_efficiency`` (useful hydraulic energy
    per electrical energy) and the drive's duty (``drive_torque_rms_nm``,
    ``drive_torque_thermal_nm``, ``drive_torque_peak_nm``, ``drive_peak_to_limit``,
    ``drive_time_above_rated_s``: :class:`dhp.Summary`'s ``drive_*`` figures), so a
    sweep chooses the motor size with the units (a drive too small for a design shows
    as ``unserved_s``: torque-limited time, and as thermal torque above its rating).

    `control` is the controller's settings (:class:`dhp.ControlSettings`: its period,
    switching margin and policy — greedy by default, ``min_dwell`` or ``cost_aware``; a
    plan belongs to one design and is refused), so a design that only looks good with a
    policy's help shows it; the keywords ``policy``, ``switch_margin`` and
    ``control_period`` still work for this release, with a :class:`DeprecationWarning`.
    With `optimum_penalty` (J per commutation) each design's own optimal schedule
    (:func:`dhp.schedule`) is found too: ``optimal_energy_j``, ``optimal_commutations``
    and ``switching_gap_j``, how much the policy's energy + penalty · commutations lies
    above the optimum's (a design that only looks good with perfect switching shows a
    large gap).

    A cycle with pressures is scored once, on its own pressures (``load_pressure_pa`` null),
    against the load-sensing load of `load_sensing` (a :class:`dhp.LoadSensing`; default
    the core's); `load_pressures` apply to the flow-only cycles. With `out` (a folder),
    each chunk of `chunk_size` designs is written as a Parquet file when it finishes;
    rerunning with the same inputs resumes. Returns all rows, ordered by design, cycle and load.

    `executor`: None runs the chunks here (each on all cores); a Dask
    ``distributed.Client`` (or the string ``"local"`` for a two-worker LocalCluster on
    this machine) spreads them over its workers. Units, cycles and designs pickle, so
    process and remote workers receive them; results are written here as they return,
    so resuming works the same way.
    """
    designs = [checked_design(k, d) for k, d in enumerate(designs)]
    cycles = cycle_list(cycles)
    members = family_units(family)
    load_pressures = load_list(load_pressures)
    control = control_settings(control, deprecated, "dhp.sweep.run")
    sensing = load_sensing_settings(load_sensing, deprecated, "dhp.sweep.run", names=())
    reject_unknown(deprecated, "run")
    optimum_penalty = optional_real(optimum_penalty, "optimum_penalty")
    given = [] if drives is None else list(drives)
    for i, drive in enumerate(given):
        if not isinstance(drive, Drive):
            raise _dhp.InputError(f"drives[{i}]: a dhp.drives.Drive, got {type(drive).__name__}")
    scoring = _Scoring(
        members,
        cycles,
        load_pressures,
        speed_range,
        control,
        optimum_penalty,
        tuple(given),
        sensing,
    )
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1:
        raise _dhp.InputError(f"chunk_size: must be >= 1, got {chunk_size}")
    chunks = [designs[i : i + chunk_size] for i in range(0, len(designs), chunk_size)]
    folder = None if out is None else Path(out)
    done: dict[int, pl.DataFrame] = {}
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
        fingerprint = _fingerprint(designs, scoring, chunk_size)
        manifest = folder / "sweep.json"
        previous = None
        if manifest.exists():
            try:
                previous = json.loads(manifest.read_text())["fingerprint"]
            except (ValueError, KeyError, TypeError) as exc:
                if any(folder.glob("chunk-*.parquet")):
                    raise _dhp.InputError(
                        f"{manifest}: cannot be read ({exc}); the chunks beside it cannot be "
                        "matched to these inputs: use another folder"
                    ) from exc
                # Torn by a kill before any chunk was written (older dhp): start afresh.
        if previous is None:
            _write_atomically(
                manifest,
                json.dumps(
                    {"fingerprint": fingerprint, "chunks": len(chunks), "designs": len(designs)}
                ).encode(),
            )
        elif previous != fingerprint:
            raise _dhp.InputError(
                f"{folder}: holds a different sweep (inputs changed); use another folder"
            )
        for stale in folder.glob("*.tmp"):
            stale.unlink()
        schema = _score_chunk(scoring, [], 0).schema
        for path in sorted(folder.glob("chunk-*.parquet")):
            name = _CHUNK_NAME.fullmatch(path.name)
            if name is None:
                continue  # not a chunk file of a sweep
            index, digest = int(name.group(1)), name.group(2)
            try:
                if index >= len(chunks) or index in done:
                    raise ValueError("no such chunk, or a second file for it")
                data = path.read_bytes()
                # The digest in the name is checked before the bytes reach the Parquet
                # reader: damaged files are refused without being parsed.
                if digest is not None and hashlib.sha256(data).hexdigest()[:16] != digest:
                    raise ValueError("contents do not match the digest in the name")
                frame = pl.read_parquet(io.BytesIO(data))
                older = _OLDER_COLUMNS <= set(frame.columns)
                keys = _chunk_keys(
                    index * chunk_size,
                    len(chunks[index]),
                    cycles,
                    load_pressures,
                    max(len(given), 1),
                )
                if not older and (
                    frame.schema != schema or not frame.select(keys.columns).equals(keys)
                ):
                    raise ValueError("not the rows of this chunk")
            except (Exception, pl.exceptions.PanicException):
                path.unlink()  # a torn, damaged or foreign chunk: recompute it
                continue
            if older:
                raise _dhp.InputError(
                    f"{path}: a chunk of dhp < 0.3, whose columns are in kJ, MPa, L/min and "
                    f"cm³/rev ({', '.join(sorted(_OLDER_COLUMNS))}); this dhp writes SI "
                    "(energy_in_j, load_pressure_pa, ...) and does not mix the two: finish "
                    "the sweep with the dhp that began it, or use another folder"
                )
            done[index] = frame

    finished_designs = sum(len(chunks[i]) for i in done)

    def finished(index: int, frame: pl.DataFrame) -> None:
        nonlocal finished_designs
        if folder is not None:
            buffer = io.BytesIO()
            frame.write_parquet(buffer)
            data = buffer.getvalue()
            digest = hashlib.sha256(data).hexdigest()[:16]
            _write_atomically(folder / f"chunk-{index:06d}-{digest}.parquet", data)
        done[index] = frame
        finished_designs += len(chunks[index])
        if progress is not None:
            progress(finished_designs, len(designs))

    todo = [i for i in range(len(chunks)) if i not in done]
    if executor is None:
        for index in todo:
            finished(
                index,
                _score_chunk(scoring, chunks[index], index * chunk_size),
            )
    else:
        with _dask_client(executor) as client:
            from distributed import as_completed

            shared = client.scatter(scoring, broadcast=True)
            futures = {
                client.submit(_score_chunk, shared, chunks[i], i * chunk_size, pure=False): i
                for i in todo
            }
            for future in as_completed(futures):
                finished(futures[future], future.result())
    if not done:
        return _score_chunk(scoring, [], 0)
    # Stable: a design's drives stay in the order given.
    frame = pl.concat([done[i] for i in sorted(done)]).sort(
        ["design_id", "cycle", "load_pressure_pa"], nulls_last=True, maintain_order=True
    )
    extrapolated = frame.filter(pl.col("extrapolated_s") > 0)
    if extrapolated.height:
        warnings.warn(
            f"dhp.sweep.run: {extrapolated.height} of {frame.height} rows relied on loss maps "
            "beyond their data (column 'extrapolated_s')",
            ExtrapolationWarning,
            stacklevel=2,
        )
    return frame


#: Columns every chunk written before 0.3 has (kJ, MPa, cm³/rev): such a folder is refused.
_OLDER_COLUMNS = frozenset({"displacements_cc", "energy_in_kj", "load_mpa"})

_CHUNK_NAME = re.compile(r"chunk-(\d+)(?:-([0-9a-f]{16}))?\.parquet")


def _write_atomically(path: Path, data: bytes) -> None:
    """Write to a temporary file and rename it: a kill leaves the old file or the new
    one, never a torn one (only a stray ``.tmp``, removed by the next run)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _chunk_keys(
    first_id: int,
    n: int,
    cycles: Sequence[Cycle],
    load_pressures: Sequence[float],
    drives: int = 1,
) -> pl.DataFrame:
    """design_id, cycle and load_pressure_pa of a chunk's rows, in the order it writes
    them (each design on each of `drives` drives)."""
    ids: list[int] = []
    names: list[str] = []
    pressures: list[float | None] = []
    for c in cycles:
        loads = _cycle_loads(c, load_pressures)
        ids += np.repeat(np.arange(first_id, first_id + n), drives * len(loads)).tolist()
        names += [c.name] * (n * drives * len(loads))
        pressures += loads * (n * drives)
    return pl.DataFrame(
        {"design_id": ids, "cycle": names, "load_pressure_pa": pressures},
        schema={"design_id": pl.Int64, "cycle": pl.String, "load_pressure_pa": pl.Float64},
    )


class _dask_client:
    """A context giving a distributed Client: the one passed, or a LocalCluster of two
    single-threaded worker processes for ``"local"`` (closed afterwards)."""

    def __init__(self, executor: Any) -> None:
        self.executor = executor
        self.owned: list[Any] = []

    def __enter__(self) -> Any:
        try:
            from distributed import Client, LocalCluster
        except ImportError as exc:
            raise _dhp.InputError(
                "executor: Dask sweeps need the 'distributed' package "
                "(pip install 'dask[distributed]')"
            ) from exc
        if isinstance(self.executor, str):
            if self.executor == "local":
                cluster = LocalCluster(
                    n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
                )
                self.owned.append(cluster)
                client = Client(cluster)
            else:
                client = Client(self.executor)
            self.owned.insert(0, client)
            return client
        return self.executor

    def __exit__(self, *exc: object) -> None:
        for thing in self.owned:
            thing.close()
