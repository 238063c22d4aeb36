"""Sweep memory over many chunks: does anything grow without bound?

1. One long sweep written to a Parquet folder in small chunks; the process RSS (VmRSS in
   /proc/self/status) is sampled after every chunk through the ``progress`` callback.
   ``sweep.run`` keeps every finished chunk's frame (it returns them all), so RSS should
   grow by about one chunk frame per chunk and by nothing else: the script fits RSS
   against chunks written and compares the slope with a chunk frame's size (polars'
   ``estimated_size`` of a chunk read back from its file).
2. Repeated ``sweep.run`` calls in one process (each to a fresh folder, its result
   dropped): RSS after each call must level off; the slope over the later calls is fitted.

    nice -n 10 python benches/sweep_memory.py [--designs 240000] [--chunk-size 500]
        [--repeats 30] [--repeat-designs 10000]
"""

from __future__ import annotations

import argparse
import gc
import itertools
import tempfile
import time
from pathlib import Path

import numpy as np
import polars as pl

from dhp import cycles, sweep
from dhp import units as u

try:
    from _common import machine
except ImportError:
    from benches._common import machine

MB = 1024 * 1024


def status_kb(field: str) -> int:
    """A field of /proc/self/status in kB (VmRSS: resident now, VmHWM: the peak)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    raise RuntimeError(f"no {field} in /proc/self/status")


def rss_mb() -> float:
    return status_kb("VmRSS") / 1024


def random_designs(count: int, seed: int) -> list[tuple[float, ...]]:
    """Random designs of 1 to 4 units from 61 sizes in 1–16 cm³/rev (as benches/sweep.py)."""
    rng = np.random.default_rng(seed)
    sizes = np.round(np.linspace(1.0, 16.0, 61), 2)
    return [
        tuple(u.cc_per_rev(np.sort(rng.choice(sizes, n))))
        for n, _ in zip(itertools.cycle([1, 2, 3, 4]), range(count), strict=False)
    ]


def slope(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Least-squares slope of y against x, and its standard error."""
    a = np.vstack([x, np.ones_like(x)]).T
    coef, residual, *_ = np.linalg.lstsq(a, y, rcond=None)
    dof = max(len(x) - 2, 1)
    sigma2 = float(residual[0]) / dof if residual.size else 0.0
    se = np.sqrt(sigma2 / np.sum((x - x.mean()) ** 2))
    return float(coef[0]), float(se)


def long_sweep(designs: int, chunk_size: int) -> None:
    work = random_designs(designs, seed=11)
    loads = [u.mpa(10), u.mpa(20)]
    samples: list[tuple[int, float, float]] = []  # (chunks written, seconds, RSS MB)
    start = time.perf_counter()

    def progress(done: int, total: int) -> None:
        samples.append((len(samples) + 1, time.perf_counter() - start, rss_mb()))

    before = rss_mb()
    with tempfile.TemporaryDirectory() as tmp:
        frame = sweep.run(
            work,
            cycles.paper(),
            loads,
            out=Path(tmp) / "sweep",
            chunk_size=chunk_size,
            progress=progress,
        )
        paths = sorted((Path(tmp) / "sweep").glob("chunk-*.parquet"))
        files = len(paths)
        # What sweep.run keeps per chunk: one chunk's frame (as read back from its file).
        kept = np.mean([pl.read_parquet(p).estimated_size() for p in paths[:: max(files // 50, 1)]])
    elapsed = time.perf_counter() - start
    chunks = np.array([s[0] for s in samples], dtype=float)
    rss = np.array([s[2] for s in samples])
    retained = kept / MB
    print(
        f"\n1. one sweep: {designs:,} designs × 2 loads in {len(samples)} chunks of "
        f"{chunk_size} ({files} files, {frame.height:,} rows) in {elapsed:.0f} s"
    )
    print(f"   RSS before {before:.0f} MB; after each share of the chunks:")
    print("   chunks written   time s   RSS MB")
    for q in (0.01, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0):
        k = max(round(q * len(samples)) - 1, 0)
        print(f"   {samples[k][0]:>14}   {samples[k][1]:>6.0f}   {samples[k][2]:>6.1f}")
    half = len(samples) // 2
    for label, sl in (("all chunks", slice(None)), ("second half", slice(half, None))):
        b, se = slope(chunks[sl], rss[sl])
        print(
            f"   fitted growth, {label}: {b * 1024:.1f} ± {se * 1024:.1f} kB per chunk "
            f"(a kept chunk frame: {retained * 1024:.1f} kB; "
            f"excess {(b - retained) * 1024:+.1f} kB per chunk)"
        )
    print(f"   peak RSS (VmHWM) {status_kb('VmHWM') / 1024:.0f} MB, after return {rss_mb():.0f} MB")
    del frame
    gc.collect()


def repeated_sweeps(repeats: int, designs: int, chunk_size: int) -> None:
    work = random_designs(designs, seed=12)
    loads = [u.mpa(10), u.mpa(20)]
    rss = []
    start = time.perf_counter()
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            frame = sweep.run(
                work, cycles.paper(), loads, out=Path(tmp) / "sweep", chunk_size=chunk_size
            )
        del frame
        gc.collect()
        rss.append(rss_mb())
    elapsed = time.perf_counter() - start
    chunks_per_run = -(-designs // chunk_size)
    print(
        f"\n2. {repeats} sweeps of {designs:,} designs ({chunks_per_run} chunks each, result "
        f"dropped) in {elapsed:.0f} s; RSS after each run, MB:"
    )
    print("   " + " ".join(f"{r:.0f}" for r in rss))
    third = len(rss) // 3
    x = np.arange(len(rss), dtype=float)
    b, se = slope(x[third:], np.array(rss[third:]))
    print(
        f"   fitted growth over runs {third + 1}–{len(rss)}: {b * 1024:.1f} ± {se * 1024:.1f} kB "
        f"per run ({b * 1024 / chunks_per_run:.2f} kB per chunk)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=240_000)
    parser.add_argument("--chunk-size", type=int, default=500)
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--repeat-designs", type=int, default=10_000)
    args = parser.parse_args()
    print(f"machine: {machine()}")
    long_sweep(args.designs, args.chunk_size)
    repeated_sweeps(args.repeats, args.repeat_designs, args.chunk_size)


if __name__ == "__main__":
    main()
