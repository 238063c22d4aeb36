"""The ``dhp sweep`` command: a TOML configuration's designs scored over its cycles, with
an estimate of the time first and progress while it runs, ranked, the best verified by
simulation; an interrupted sweep says the command that resumes it. The rest of the
command line (its parser, the shared argument readers, the exit statuses) is
:mod:`dhp.cli`.
"""

from __future__ import annotations

import argparse
import shlex
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

import polars as pl
from tqdm import tqdm

from dhp import units as u
from dhp._dhp import InputError
from dhp.cli.common import check_output_folder, read_drive, read_fixed_unit
from dhp.sweep import config as sweep_config

if TYPE_CHECKING:
    from dhp.drives import Drive
    from dhp.pump.unit import FixedUnit


#: Progress starts after this many seconds (short runs stay quiet).
PROGRESS_DELAY = 3.0


class Progress:
    """Progress of a long run on a stream (stderr) as a :mod:`tqdm` bar: on a terminal
    only (nothing when the stream is not one, or when `disable`), and nothing for the
    first `delay` seconds.

    Call it with (done, of) as :func:`dhp.sweep.run` calls its `progress`; :meth:`start`
    begins the bar (time counts from there), :meth:`close` ends it. `command` starts the
    line (``dhp sweep``), `what` names the items counted (``designs``).
    """

    def __init__(
        self,
        command: str,
        what: str,
        stream: TextIO | None = None,
        *,
        delay: float | None = None,
        disable: bool | None = None,
    ) -> None:
        self.command = command
        self.what = what
        self.stream = sys.stderr if stream is None else stream
        self.delay = PROGRESS_DELAY if delay is None else delay
        self.disable = disable  # None: tqdm's rule, a bar on a terminal only
        self.bar: tqdm[Any] | None = None

    def start(self, total: int | None = None) -> None:
        """Begin a bar of `total` items (time, for the delay and the rate, from now)."""
        self._open(total)

    def _open(self, total: int | None) -> tqdm[Any]:
        self.close()
        self.bar = tqdm(
            total=total,
            desc=self.command,
            unit=f" {self.what}",
            file=self.stream,
            delay=self.delay,
            disable=self.disable,
            dynamic_ncols=True,
        )
        return self.bar

    def __call__(self, done: int, of: int) -> None:
        """Report `done` of `of` items."""
        bar = self.bar if self.bar is not None else self._open(of)
        if bar.total != of:
            bar.total = of
        bar.update(done - bar.n)

    def close(self) -> None:
        """End the bar, if any (its last state stays on the terminal)."""
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _duration(seconds: float) -> str:
    """``0.4 s``, ``12 s``, ``3.5 min``, ``2.1 h``."""
    if seconds != seconds or seconds == float("inf"):
        return "unknown time"
    if seconds < 10:
        return f"{seconds:.1f} s"
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"


#: Designs per task and per Parquet chunk of ``dhp sweep`` (``--chunk-size``).
CHUNK_SIZE = 20_000

#: Designs timed to estimate a sweep's duration.
SAMPLE_DESIGNS = 200


def estimate_seconds(
    designs: Sequence[tuple[float, ...]],
    score: Callable[[Sequence[tuple[float, ...]]], object],
    clock: Callable[[], float] = time.perf_counter,
) -> tuple[float, int]:
    """How long `score` (a sweep over some designs) will take over all `designs`:
    scored once on one design to warm up, then timed on the first
    min(:data:`SAMPLE_DESIGNS`, n) and extrapolated. Returns (seconds, designs timed)."""
    k = min(SAMPLE_DESIGNS, len(designs))
    if k == 0:
        return 0.0, 0
    score(designs[:1])
    started = clock()
    score(designs[:k])
    return (clock() - started) / k * len(designs), k


class Interrupted(KeyboardInterrupt):
    """Ctrl-C, with what the user can do about it (the message after ``interrupted``)."""


def _resume_command(args: argparse.Namespace) -> str:
    """The command that resumes an interrupted ``dhp sweep`` (the same inputs and chunk
    size: the finished chunks are matched to them)."""
    words = ["dhp", "sweep", str(args.config), "--out", str(args.out)]
    if args.chunk_size != CHUNK_SIZE:
        words += ["--chunk-size", str(args.chunk_size)]
    if args.dask:
        words += ["--dask", str(args.dask)]
    if args.verify:
        words += ["--verify", str(args.verify)]
    if args.quiet:
        words.append("--quiet")
    return shlex.join(words)


def cmd_sweep(args: argparse.Namespace) -> int:
    """``dhp sweep``: score the designs of a TOML configuration, optionally verify the best."""
    config = sweep_config.read_sweep(args.config)
    out = check_output_folder(args.out)
    if args.chunk_size < 1:
        raise InputError(f"--chunk-size: at least 1 design per chunk, got {args.chunk_size}")
    if args.verify < 0:
        raise InputError(f"--verify: a number of designs >= 0, got {args.verify}")
    family = []
    for name in config.family:
        try:
            family.append(read_fixed_unit(name))
        except InputError as exc:
            raise InputError(f"{config.source}: [pump] family: {exc}") from None
    wired: list[Drive] = []
    for name in config.drives:
        try:
            drive = read_drive(name)
            if config.drive_sizes is None:
                wired.append(drive)
            else:
                from dhp.drives import scaled

                wired += [scaled(drive, size) for size in config.drive_sizes]
        except InputError as exc:
            raise InputError(f"{config.source}: [drive] drives: {exc}") from None
    cycles = [spec.load() for spec in config.cycles]
    names = [c.name for c in cycles]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise InputError(
            f"{config.source}: [[cycles]]: two cycles are named {', '.join(twice)}; the mix "
            "tells cycles by name (rename a file)"
        )
    progress = Progress("dhp sweep", "designs", disable=True if args.quiet else None)
    try:
        return _sweep(args, config, out, cycles, family, wired, progress)
    except KeyboardInterrupt:
        progress.close()
        raise Interrupted(
            f"the finished chunks are kept in {out}; resume with: {_resume_command(args)}"
        ) from None
    finally:
        progress.close()


def _sweep(
    args: argparse.Namespace,
    config: sweep_config.SweepConfig,
    out: Path,
    cycles: list[Any],
    family: list[FixedUnit],
    wired: list[Drive],
    progress: Progress,
) -> int:
    """The work of ``dhp sweep`` once its inputs are read: size, announce, score, mix,
    rank, verify."""
    from dhp import sweep
    from dhp.plant.simulation import simulate
    from dhp.pump import DigitalPump

    designs, load_pressures = config.designs, config.load_pressures
    lo, hi = config.speed_range
    if config.flow_percentile is not None:
        designs = sweep.sized(
            designs,
            cycles,
            config.flow_percentile,
            load_pressures=load_pressures,
            family=family,
            speed_range=(lo, hi),
        )
    total = len(designs)
    scores_per_design = sum(1 if c.has_pressures else len(load_pressures) for c in cycles)
    loads_label = (
        f"{len(load_pressures)} loads"
        if any(not c.has_pressures for c in cycles)
        else "their own pressures"
    )
    label = (
        f"cycle '{cycles[0].name}'"
        if len(cycles) == 1
        else f"{len(cycles)} cycles ({', '.join(c.name for c in cycles)})"
    )

    def score(some: Sequence[tuple[float, ...]]) -> object:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the run itself warns, once
            return sweep.run(
                some,
                cycles,
                load_pressures,
                family=family,
                speed_range=(lo, hi),
                control=config.control,
                optimum_penalty=config.optimum_penalty,
                drives=wired or None,
            )

    if not args.quiet:
        seconds, timed = estimate_seconds(designs, score)
        where = "" if args.dask is None else " (timed here; a cluster shares the work)"
        reused = f"; finished chunks in {out} are reused" if any(out.glob("chunk-*")) else ""
        sized = (
            ""
            if config.flow_percentile is None
            else f", sized to {config.flow_percentile:g} % of the cycles' flow"
        )
        print(
            f"dhp sweep: {total:,} designs × {loads_label} on {label}{sized} "
            f"({total * scores_per_design:,} "
            f"scores): about {_duration(seconds)} (timed on {timed} designs){where}{reused}",
            file=sys.stderr,
            flush=True,
        )
    progress.start(total)
    frame = sweep.run(
        designs,
        cycles,
        load_pressures,
        family=family,
        speed_range=(lo, hi),
        out=out,
        progress=None if args.quiet else progress,
        executor=args.dask,
        chunk_size=args.chunk_size,
        control=config.control,
        optimum_penalty=config.optimum_penalty,
        drives=wired or None,
    )
    progress.close()
    table = frame
    if len(cycles) > 1:
        # A machine's mix: the designs ranked on the weighted cycles together.
        weights = {c.name: s.weight for c, s in zip(cycles, config.cycles, strict=True)}
        table = sweep.mix(frame, weights)
        # A file for people: in kJ, MPa, L/min and cm³/rev (the chunks beside it are SI).
        sweep.in_display_units(table).with_columns(
            pl.col("displacements_cc").list.eval(pl.element().cast(pl.String)).list.join(" + ")
        ).write_csv(out / "mix.csv")
    else:
        table = frame.filter(pl.col("cycle") == cycles[0].name)
    at = pl.col("load_pressure_pa")
    loads = table["load_pressure_pa"].unique(maintain_order=True).to_list()
    first_load = load_pressures[0] if load_pressures[0] in loads else loads[0]
    first = table.filter(at.is_null() if first_load is None else at == first_load)
    # With drives, from the wire: the useful energy per electrical energy.
    key = "useful_wire_efficiency" if wired else "useful_efficiency"
    ranked = first.filter(pl.col("covers_cycle")).sort(key, descending=True)
    mixed = "" if len(cycles) == 1 else f", ranked on their mix ({out / 'mix.csv'})"
    print(f"{total} designs × {loads_label} on {label}; results in {out}{mixed}")
    if ranked.height == 0:
        print(
            "No design serves every demand exactly (each has unserved time, 'unserved_s'); "
            "the best by useful efficiency are shown anyway."
        )
        ranked = first.sort(key, descending=True)
    with pl.Config(
        tbl_rows=12, tbl_width_chars=160, tbl_hide_dataframe_shape=True, float_precision=3
    ):
        shown = ranked.select(
            "displacements_m3_rad",
            *[c for c in ("drive", "useful_wire_efficiency") if c in ranked.columns],
            "load_pressure_pa",
            "useful_efficiency",
            "mean_eta_g",
            "energy_in_j",
            "flow_resolution_m3s",
            "commutations",
            *[c for c in ("switching_gap_j",) if c in ranked.columns],
        ).head(10)
        print(sweep.in_display_units(shown))
    if args.verify:
        rows = []
        for r in ranked.head(args.verify).iter_rows(named=True):
            design = r["displacements_m3_rad"]
            units = [sweep.family_unit(family, x) for x in design]
            # Verified on the first cycle (with its own pressures when it has them).
            cycle = cycles[0]
            load = None if cycle.has_pressures else load_pressures[0]
            drive = next((d for d in wired if d.name == r.get("drive")), None)
            result = simulate(DigitalPump(units, (lo, hi), drive=drive), cycle, load)
            base = frame.filter(
                (pl.col("design_id") == r["design_id"]) & (pl.col("cycle") == cycle.name)
            )
            if drive is not None:
                base = base.filter(pl.col("drive") == drive.name)
            base = base.filter(at.is_null() if load is None else at == load)
            rows.append(
                {
                    "displacements_cc": " + ".join(f"{u.to_cc_per_rev(x):g}" for x in design),
                    "cycle": cycle.name,
                    "quasi_static_useful": base["useful_efficiency"][0],
                    "dynamic_useful": result.summary.useful_efficiency,
                    "dynamic_mean_eta_g": result.summary.mean_eta_g,
                    **(
                        {}
                        if drive is None
                        else {
                            "drive": drive.name,
                            "quasi_static_useful_wire": base["useful_wire_efficiency"][0],
                            "dynamic_useful_wire": result.summary.energy_useful
                            / result.summary.energy_electrical,
                        }
                    ),
                }
            )
        verified = pl.DataFrame(rows)
        verified.write_csv(out / "verify.csv")
        print(verified)
    return 0
