"""Hardening: a sweep killed at random moments, torn and wrong chunks (issue 7).

A sweep with ``out=`` writes each finished chunk to a temporary file and renames it, so
a SIGKILL can leave only a torn ``.tmp``; a rerun must then finish with exactly the rows
of an uninterrupted run. A chunk file that was damaged or replaced afterwards must be
detected and recomputed, never silently reused.
"""

from __future__ import annotations

import hashlib
import io
import json
import multiprocessing as mp
import os
import re
import signal
import time
from pathlib import Path

import numpy as np
import polars as pl
import pytest

import dhp
from dhp import sweep
from dhp import units as u

CHUNK = 8
SIZES = u.cc_per_rev(np.array([2, 3, 4, 5, 5.5, 6, 8, 10, 12]))  # m³/rad
DESIGNS = sweep.grid(SIZES, [1, 2, 3])  # 219 designs
LONG = DESIGNS * 60  # 13 140 designs, 1 643 chunks: a few seconds of scoring here
SHORT = DESIGNS[:216]  # 27 full chunks


CHUNK_NAME = re.compile(r"chunk-\d{6}(-[0-9a-f]+)?\.parquet")


def _chunks(folder: Path) -> list[Path]:
    """The sweep's chunk files (``chunk-000123[-digest].parquet``), in index order."""
    return sorted(p for p in folder.glob("chunk-*.parquet") if CHUNK_NAME.fullmatch(p.name))


def _index(path: Path) -> int:
    return int(path.name.split("-")[1].split(".")[0])


# --- spawned sweeps (module-level so that 'spawn' can import them) ---------------------


def _long_sweep(out: str) -> None:
    sweep.run(LONG, out=out, chunk_size=CHUNK)


def _sweep_stalled_in_a_write(out: str, marker: str, stall_at: int) -> None:
    """Run the long sweep, but on the `stall_at`-th chunk leave its temporary file
    half-written and stop before the rename, as a kill inside the write would."""
    real = os.replace
    calls = [0]

    def replace(src, dst):  # type: ignore[no-untyped-def]
        if Path(dst).name.startswith("chunk-"):
            calls[0] += 1
        if calls[0] == stall_at and Path(dst).name.startswith("chunk-"):
            data = Path(src).read_bytes()
            Path(src).write_bytes(data[: len(data) // 2])
            Path(marker).write_text(str(dst))
            time.sleep(120)
        return real(src, dst)

    os.replace = replace  # type: ignore[assignment]
    _long_sweep(out)


@pytest.fixture(scope="module")
def long_reference() -> pl.DataFrame:
    return sweep.run(LONG, chunk_size=CHUNK)


def _kill_after(ctx, out: Path, delay: float) -> dict:  # type: ignore[no-untyped-def]
    """Start the long sweep, SIGKILL it `delay` s later; what the kill found."""
    before = len(_chunks(out)) if out.exists() else 0
    proc = ctx.Process(target=_long_sweep, args=(str(out),))
    proc.start()
    time.sleep(delay)
    at_kill = len(_chunks(out)) if out.exists() else 0
    os.kill(proc.pid, signal.SIGKILL)
    proc.join()
    tmps = list(out.glob("*.tmp")) if out.exists() else []
    return {
        "delay": round(delay, 3),
        "killed": proc.exitcode == -signal.SIGKILL,
        "chunks_before": before,
        "chunks_at_kill": at_kill,
        "chunks_after": len(_chunks(out)) if out.exists() else 0,
        "torn_tmp": len(tmps),
    }


@pytest.mark.slow
def test_random_sigkills_then_resume_give_the_uninterrupted_result(tmp_path, long_reference):
    """Seven SIGKILLs at seeded random moments (the first before the child can have
    written anything, the others spread over the sweep, more rounds if the machine is
    slow), then a resume: exactly the uninterrupted rows, nothing duplicated or lost."""
    out = tmp_path / "killed"
    rng = np.random.default_rng(7)
    ctx = mp.get_context("spawn")
    # Each kill's delay is drawn within its own band (s after the start), so the schedule
    # is random but is sure to cover the first moments and the sweep's body.
    bands = [(0.0, 0.5)] + [
        tuple(b)
        for b in rng.permutation(
            [(0.5, 1.5), (1.0, 2.5), (1.0, 2.5), (1.5, 3.0), (1.5, 3.0), (0.0, 3.0)]
        )
    ]
    log = [_kill_after(ctx, out, rng.uniform(*band)) for band in bands]
    # On a loaded machine start-up and the resume's reading of finished chunks take
    # longer: more kills, later and later, until three have landed mid-sweep.
    while sum(r["chunks_after"] > r["chunks_before"] for r in log) < 3 and len(log) < 14:
        log.append(_kill_after(ctx, out, rng.uniform(2.0, 4.0) * (1 + 0.25 * (len(log) - 6))))
    print("\n".join(map(str, log)))
    kills = [r for r in log if r["killed"]]
    assert len(kills) >= 5, log
    assert any(r["chunks_at_kill"] == 0 for r in kills), "no kill before the first chunk"
    mid = [r for r in kills if r["chunks_after"] > r["chunks_before"]]
    assert len(mid) >= 3, f"fewer than three kills landed mid-sweep: {log}"
    # A kill never leaves a torn chunk: every chunk file present reads back whole.
    for path in _chunks(out):
        assert pl.read_parquet(path).height in (2 * CHUNK, 2 * (len(LONG) % CHUNK)), path
    resumed = sweep.run(LONG, out=out, chunk_size=CHUNK)
    assert resumed.equals(long_reference)
    assert resumed["design_id"].n_unique() == len(LONG)
    assert not list(out.glob("*.tmp"))
    on_disk = pl.read_parquet(_chunks(out)).sort(["design_id", "cycle", "load_pressure_pa"])
    assert on_disk.equals(long_reference)  # no stray duplicate chunk files either


@pytest.mark.slow
def test_a_kill_inside_a_chunk_write_leaves_only_a_tmp_that_is_cleaned(tmp_path, long_reference):
    out, marker = tmp_path / "torn", tmp_path / "stalled"
    ctx = mp.get_context("spawn")
    proc = ctx.Process(target=_sweep_stalled_in_a_write, args=(str(out), str(marker), 40))
    proc.start()
    deadline = time.time() + 60
    while not marker.exists() and time.time() < deadline:
        time.sleep(0.01)
    assert marker.exists(), "the sweep never reached the stalled write"
    os.kill(proc.pid, signal.SIGKILL)
    proc.join()
    (tmp,) = out.glob("*.tmp")
    with pytest.raises(pl.exceptions.PolarsError):
        pl.read_parquet(tmp)  # really torn
    target = Path(marker.read_text())
    assert not target.exists() and len(_chunks(out)) == 39
    resumed = sweep.run(LONG, out=out, chunk_size=CHUNK)
    assert resumed.equals(long_reference)
    assert not list(out.glob("*.tmp")) and target.exists()


# --- damaged or replaced chunks, in this process -----------------------------------------


@pytest.fixture
def finished(tmp_path) -> tuple[Path, pl.DataFrame]:  # type: ignore[no-untyped-def]
    out = tmp_path / "sweep"
    return out, sweep.run(SHORT, out=out, chunk_size=CHUNK)


def _resume_recomputes(out: Path, full: pl.DataFrame, changed: set[int]) -> None:
    """Rerun: the full result, the chunks in `changed` rewritten, all others untouched."""
    n = len(SHORT) // CHUNK
    files = {_index(p): p for p in _chunks(out)}
    stamps = {i: p.stat().st_mtime_ns for i, p in files.items() if i not in changed and i < n}
    again = sweep.run(SHORT, out=out, chunk_size=CHUNK)
    assert again.equals(full)
    after = {_index(p): p for p in _chunks(out)}
    assert sorted(after) == list(range(n))
    assert all(after[i].stat().st_mtime_ns == t for i, t in stamps.items())
    on_disk = pl.read_parquet(list(after.values())).sort(["design_id", "cycle", "load_pressure_pa"])
    assert on_disk.equals(full)
    assert not list(out.glob("*.tmp"))


def _frame_bytes(frame: pl.DataFrame) -> bytes:
    buffer = io.BytesIO()
    frame.write_parquet(buffer)
    return buffer.getvalue()


def _replacements(last: pl.DataFrame, first: pl.DataFrame) -> dict[str, bytes]:
    return {
        "fewer rows": _frame_bytes(last.head(5)),
        "more rows": _frame_bytes(pl.concat([last, last])),
        "another schema": _frame_bytes(last.rename({"mean_eta_g": "eta"})),
        "a column dropped": _frame_bytes(last.drop("flow_resolution_m3s")),
        "a column of another type": _frame_bytes(
            last.with_columns(pl.col("commutations").cast(pl.Float64))
        ),
        "another chunk's rows": _frame_bytes(first),
        "changed values": _frame_bytes(last.with_columns(pl.col("useful_efficiency") * 0.5)),
        "empty parquet": _frame_bytes(last.head(0)),
    }


@pytest.mark.parametrize("how", ["half", "one byte short", "zero bytes", "flipped bytes"])
def test_a_damaged_last_chunk_is_recomputed(finished, how):
    out, full = finished
    last = _chunks(out)[-1]
    data = last.read_bytes()
    if how == "half":
        last.write_bytes(data[: len(data) // 2])
    elif how == "one byte short":
        last.write_bytes(data[:-1])
    elif how == "zero bytes":
        last.write_bytes(b"")
    else:  # bit rot in the middle of the file, same length
        rng = np.random.default_rng(3)
        buf = bytearray(data)
        for pos in rng.integers(len(data) // 4, 3 * len(data) // 4, size=3):
            buf[pos] ^= 0x5A
        last.write_bytes(bytes(buf))
    _resume_recomputes(out, full, {_index(last)})


@pytest.mark.parametrize(
    "how",
    [
        "fewer rows",
        "more rows",
        "another schema",
        "a column dropped",
        "a column of another type",
        "another chunk's rows",
        "changed values",
        "empty parquet",
    ],
)
def test_a_valid_parquet_of_the_wrong_content_is_recomputed(finished, how):
    out, full = finished
    files = _chunks(out)
    last = files[-1]
    data = _replacements(pl.read_parquet(last), pl.read_parquet(files[0]))[how]
    last.write_bytes(data)
    _resume_recomputes(out, full, {_index(last)})


def test_leftover_tmp_files_are_ignored_and_cleaned(finished):
    out, full = finished
    files = _chunks(out)
    # A torn .tmp where the chunk was lost, and a stale .tmp next to an intact chunk.
    lost = files[-1]
    lost_tmp = out / (lost.name + ".tmp")
    lost_tmp.write_bytes(lost.read_bytes()[:100])
    lost.unlink()
    stale_tmp = out / (files[3].name + ".tmp")
    stale_tmp.write_bytes(b"PAR1 garbage")
    _resume_recomputes(out, full, {_index(lost)})
    assert not lost_tmp.exists() and not stale_tmp.exists()


def test_stray_files_in_the_folder_do_not_break_a_resume(finished):
    out, full = finished
    (out / "chunk-notes.parquet").write_bytes(b"not ours")
    (out / "chunk-999999.parquet").write_bytes(_chunks(out)[0].read_bytes())
    (out / "README.txt").write_text("results of the sweep")
    _resume_recomputes(out, full, set())
    assert not (out / "chunk-999999.parquet").exists()  # a chunk index this sweep lacks
    assert (out / "README.txt").exists()


def test_an_unreadable_manifest(tmp_path, finished):
    """A kill during the very first write can leave an empty ``sweep.json`` (before any
    chunk exists): the rerun starts over. With chunks present an unreadable manifest is
    refused with a clear error, not a JSONDecodeError."""
    fresh = tmp_path / "fresh"
    fresh.mkdir()
    (fresh / "sweep.json").write_text("")
    assert sweep.run(SHORT, out=fresh, chunk_size=CHUNK).equals(finished[1])
    assert json.loads((fresh / "sweep.json").read_text())["chunks"] == len(SHORT) // CHUNK
    out, _ = finished
    (out / "sweep.json").write_text('{"fingerpr')
    with pytest.raises(dhp.InputError, match=r"sweep\.json.*cannot be read"):
        sweep.run(SHORT, out=out, chunk_size=CHUNK)


def test_a_folder_begun_by_dhp_before_0_3_is_refused_not_mixed(finished):
    """Chunks of dhp < 0.3 had their columns in kJ, MPa, L/min and cm³/rev. The inputs
    (and so the folder's fingerprint) are the same, but their rows are not this dhp's:
    the rerun refuses the folder, naming the chunk and what to do, and leaves it as it
    was (no chunk deleted, none recomputed into a mix of units)."""
    out, _ = finished
    files = _chunks(out)
    older = sweep.in_display_units(pl.read_parquet(files[2])).rename(
        {"load_pressure_mpa": "load_mpa", "total_displacement_cc": "total_cc"}
    )
    assert {"energy_in_kj", "load_mpa", "displacements_cc"} <= set(older.columns)
    data = _frame_bytes(older)
    files[2].unlink()
    # Named as dhp wrote it: the digest of its bytes.
    old = out / f"chunk-000002-{hashlib.sha256(data).hexdigest()[:16]}.parquet"
    old.write_bytes(data)
    before = sorted(p.name for p in out.iterdir())
    with pytest.raises(dhp.InputError) as info:
        sweep.run(SHORT, out=out, chunk_size=CHUNK)
    message = str(info.value)
    assert message.startswith(f"{old}: a chunk of dhp < 0.3")
    assert "energy_in_kj" in message and "use another folder" in message
    assert sorted(p.name for p in out.iterdir()) == before
