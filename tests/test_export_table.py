"""The controller as a table (issue 18): ``dhp.export.table`` and ``dhp export table``.

The C header is compiled with the system's compiler into a program that answers random
demands; its answers are compared with the engine's (``best_many(fallback=True)``, the
controller's command without hysteresis):

- the combination agrees except where the demand's cell straddles a change of
  combination (its four corners disagree), or, rarely, where a boundary bulges between
  two pressure lines inside a cell whose corners agree (the pressure axis is uniform);
  both counts are asserted small;
- the speed, where the combination agrees and the cell does not straddle, is within
  the table's stated error (measured at the cell centres when it was built) and
  delivers the engine's flow within the stated flow error, each with 25 % headroom
  (random points are not cell centres);
- the C program and the Python reference lookup agree exactly (same rule, same
  doubles).

The Structured Text is parsed by blark (a lark grammar of IEC 61131-3 as TwinCAT reads
it, from PyPI) on a small table — blark takes about 20 s even for that — and checked
structurally on the full one: one FUNCTION_BLOCK ... END_FUNCTION_BLOCK, balanced VAR
blocks and control statements, every array's bounds matching its data.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import textwrap
from pathlib import Path

import numpy as np
import polars as pl
import pytest

import dhp
from dhp import catalog, cli, export, sweep
from dhp import units as u
from dhp.export.lookup import BAD_INPUT, FLOW_ABOVE, PRESSURE_ABOVE, PRESSURE_BELOW

CC = shutil.which("cc")
N_DEMANDS = 20_000


@pytest.fixture(scope="module")
def pump() -> dhp.DigitalPump:
    return dhp.DigitalPump([catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")])


@pytest.fixture(scope="module")
def table(pump: dhp.DigitalPump) -> export.ControllerTable:
    return export.table(pump)


@pytest.fixture(scope="module")
def demands(table: export.ControllerTable) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(18)
    return (
        rng.uniform(0.0, table.flow[-1], N_DEMANDS),
        rng.uniform(table.pressure[0], table.pressure[-1], N_DEMANDS),
    )


PROGRAM = textwrap.dedent(
    """\
    #include <stdio.h>
    #include <stdlib.h>
    #include "dhp_table.h"
    /* Reads lines "q p current" (m^3/s, Pa, mask); prints "combination speed status flags". */
    int main(void) {
        double q, p;
        unsigned long current;
        while (scanf("%lf %lf %lu", &q, &p, &current) == 3) {
            uint32_t c; double s; uint8_t st;
            int flags = dhp_table_lookup(q, p, (uint32_t)current, &c, &s, &st);
            printf("%u %.17g %u %d\\n", (unsigned)c, s, (unsigned)st, flags);
        }
        return 0;
    }
    """
)


def _compiled(tmp_path: Path, table: export.ControllerTable) -> Path:
    if CC is None:
        pytest.skip("no C compiler (cc) on this machine: the C header cannot be compiled")
    export.write(table, tmp_path, "c")
    (tmp_path / "main.c").write_text(PROGRAM)
    exe = tmp_path / "lookup"
    subprocess.run(
        [CC, "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-o", str(exe),
         str(tmp_path / "main.c")],
        check=True,
        capture_output=True,
        text=True,
    )  # fmt: skip
    return exe


def _run_c(exe: Path, q: np.ndarray, p: np.ndarray, current: np.ndarray) -> np.ndarray:
    text = "\n".join(
        f"{float(a)!r} {float(b)!r} {int(c)}" for a, b, c in zip(q, p, current, strict=True)
    )
    out = subprocess.run([str(exe)], input=text, capture_output=True, text=True, check=True)
    return np.loadtxt(out.stdout.splitlines(), ndmin=2)


def test_compiled_c_agrees_with_the_engine(tmp_path, pump, table, demands):
    q, p = demands
    exe = _compiled(tmp_path, table)
    c = _run_c(exe, q, p, np.zeros(q.size))
    comb, speed = c[:, 0].astype(np.uint32), c[:, 1]
    # The C program is the reference lookup, bit for bit.
    ref = table.lookup(q, p)
    np.testing.assert_array_equal(comb, ref.combination)
    np.testing.assert_array_equal(speed, ref.speed)
    np.testing.assert_array_equal(c[:, 2], ref.status)
    assert (c[:, 3] == 0).all()

    m = export.grid.measure(pump, table, q, p)
    differ = m["engine_combination"] != comb
    straddling = m["straddling"]
    in_straddling = int((differ & straddling).sum())
    elsewhere = int((differ & ~straddling).sum())
    # Where a cell's corners disagree the nearest node decides: about 1 % of demands.
    assert in_straddling <= 0.02 * N_DEMANDS, in_straddling
    # A boundary between two pressure lines inside an agreeing cell: a handful.
    assert elsewhere <= 0.001 * N_DEMANDS, elsewhere
    assert table.straddling == int(table.straddling_cells().sum())
    assert table.straddling <= 0.1 * table.straddling_cells().size

    clean = ~differ & ~straddling
    speed_error = np.abs(speed - m["engine_speed"])[clean]
    assert speed_error.max() <= 1.25 * table.speed_error
    assert table.speed_error <= u.rpm(3.0)  # the stated error itself: a few rpm
    flow_error = np.abs(m["table_flow"] - m["engine_flow"])[clean]
    assert flow_error.max() <= 1.25 * table.flow_error
    assert table.flow_error <= u.lpm(0.05)
    # Where the combination differs, the other combination still delivers the demand.
    agree = ~differ
    assert np.abs(m["table_flow"] - m["engine_flow"])[agree].max() <= u.lpm(0.1)
    served = differ & (m["engine_flow"] > 0)
    assert np.abs(m["table_flow"] - m["engine_flow"])[served].max() <= u.lpm(0.1)


def test_outside_the_grid_and_bad_input_are_flagged(tmp_path, table):
    exe = _compiled(tmp_path, table)
    top_q, top_p = table.flow[-1], table.pressure[-1]
    q = np.array([2 * top_q, u.lpm(10), u.lpm(10), float("nan"), -1e-4, 0.0, u.lpm(10)])
    p = np.array([1e7, top_p * 2, -5.0, 1e7, 1e7, 1e7, float("nan")])
    c = _run_c(exe, q, p, np.zeros(q.size))
    ref = table.lookup(q, p)
    np.testing.assert_array_equal(c[:, 3], ref.flags)
    assert list(ref.flags) == [
        FLOW_ABOVE,
        PRESSURE_ABOVE,
        BAD_INPUT,  # a negative pressure reads as 0 (inside the axis from 0)
        BAD_INPUT,
        BAD_INPUT,
        0,
        BAD_INPUT,
    ]
    # Above the grid the top edge's command (every unit, highest speed).
    assert c[0, 0] == 7 and c[0, 1] == pytest.approx(table.speed_range[1])
    # Zero, negative and NaN demands are standby.
    assert (c[3:6, 0] == 0).all() and np.allclose(c[3:6, 1], table.standby_speed)
    inner = export.table(
        dhp.DigitalPump([catalog.load("azpw-4")]), pressure_range=(u.mpa(5), u.mpa(15))
    )
    assert inner.lookup(u.lpm(3), u.mpa(1)).flags[0] == PRESSURE_BELOW


def test_the_margin_band_keeps_the_running_combination(tmp_path, pump, table):
    exe = _compiled(tmp_path, table)
    j, i = np.nonzero(table.alt_combination)
    assert i.size > 0
    pick = np.random.default_rng(1).choice(i.size, 200, replace=False)
    q, p = table.flow[i[pick]], table.pressure[j[pick]]
    alt = table.alt_combination[j[pick], i[pick]]
    kept = _run_c(exe, q, p, alt)
    assert (kept[:, 0] == alt).all()
    np.testing.assert_allclose(kept[:, 1], table.alt_speed[j[pick], i[pick]])
    free = _run_c(exe, q, p, np.zeros(q.size))
    np.testing.assert_array_equal(free[:, 0], table.combination[j[pick], i[pick]])
    # The kept combination serves the demand within the margin of the best power.
    for k in range(0, 200, 20):
        bits = [b for b in range(3) if int(alt[k]) >> b & 1]
        stay = pump.evaluate(bits, kept[k, 1], p[k])
        best = pump.best(q[k], p[k])
        assert stay.flow == pytest.approx(q[k], rel=2e-3, abs=u.lpm(0.02))
        assert best.power_in >= (1 - table.switch_margin) * stay.power_in * (1 - 2e-3)


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_csv_and_parquet_round_trip(tmp_path, table, fmt):
    written = export.write(table, tmp_path, fmt)
    assert {w.suffix for w in written} == {f".{fmt}", ".json"}
    back = export.read_table(tmp_path / f"dhp_table.{fmt}")
    for name in (
        "flow",
        "pressure",
        "combination",
        "speed",
        "status",
        "delivered",
        "power_in",
        "alt_combination",
        "alt_speed",
    ):
        np.testing.assert_array_equal(getattr(back, name), getattr(table, name), err_msg=name)
    assert (back.speed_error, back.straddling) == (table.speed_error, table.straddling)
    rows = pl.read_csv(written[0]) if fmt == "csv" else pl.read_parquet(written[0])
    assert rows.height == table.flow.size * table.pressure.size
    assert rows["combination"].dtype.is_integer()  # a category, never a float
    np.testing.assert_allclose(rows["flow_lpm"], rows["flow_m3s"] / u.M3S_PER_LPM)


def _structure(text: str, table: export.ControllerTable) -> None:
    """The documented structural check of the Structured Text."""
    code = re.sub(r"\(\*.*?\*\)", "", text, flags=re.S)
    assert len(re.findall(r"^FUNCTION_BLOCK \w+$", code, flags=re.M)) == 1
    assert len(re.findall(r"^END_FUNCTION_BLOCK$", code, flags=re.M)) == 1
    assert code.strip().endswith("END_FUNCTION_BLOCK")
    opened = len(re.findall(r"^VAR(_INPUT|_OUTPUT| CONSTANT)?\s*$", code, flags=re.M))
    assert opened == 4 == code.count("END_VAR")
    for word in ("IF", "WHILE"):
        opened = len(re.findall(rf"\b{word}\b", code))
        assert opened > 0 and opened == len(re.findall(rf"\bEND_{word};", code)), word
    n = table.flow.size * table.pressure.size
    sizes = {"FLOW_AXIS": table.flow.size, "PRESSURE_AXIS": table.pressure.size}
    for name in ("COMB", "SPEED_NODE", "STATUS_NODE", "ALT_COMB", "ALT_SPEED"):
        sizes[name] = n
    for name, size in sizes.items():
        match = re.search(rf"\b{name} : ARRAY\[0\.\.(\d+)\] OF \w+ := \[(.*?)\];", code, re.S)
        assert match, name
        assert int(match.group(1)) == size - 1, name
        assert len(match.group(2).split(",")) == size, name


def test_structured_text_structure_on_the_full_table(tmp_path, table):
    (path,) = export.write(table, tmp_path, "st", prefix="Pump3")
    text = path.read_text()
    assert "FUNCTION_BLOCK FB_Pump3" in text
    _structure(text, table)


def test_structured_text_parses():
    blark = pytest.importorskip("blark", reason="blark (IEC 61131-3 parser) not installed")
    small = export.table(
        dhp.DigitalPump([catalog.load("azpw-4"), catalog.load("azpw-8")]),
        pressure_points=2,
        flow_points=5,
        flow_resolution=u.lpm(1),
    )
    text = export.structured_text.render(small)
    _structure(text, small)
    assert blark.parse_source_code(text).exception is None
    broken = text.replace("k := COMB[n];", "k := COMB[n;", 1)
    assert blark.parse_source_code(broken).exception is not None


def test_a_twelve_unit_table_builds_in_seconds():
    gear = [catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")]
    units = [sweep.family_unit(gear, u.cc_per_rev(d)) for d in np.geomspace(1, 20, 12)]
    pump = dhp.DigitalPump(units)
    import time

    started = time.perf_counter()
    big = export.table(pump, pressure_points=6, flow_resolution=u.lpm(0.1))
    elapsed = time.perf_counter() - started
    assert elapsed < 60, elapsed
    assert big.combination.max() < 1 << 12 and big.straddling >= 0
    q = np.linspace(0, big.flow[-1], 500)
    assert (big.lookup(q, u.mpa(10)).flags == 0).all()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"flow_points": 2}, "flow_points: grid too coarse"),
        ({"pressure_points": 1}, "pressure_points: grid too coarse"),
        ({"flow_resolution": u.lpm(5)}, "flow_resolution: grid too coarse"),
        ({"flow_resolution": 1e-20}, "flow_resolution: grid too fine"),
        ({"max_nodes": 100}, "grid too fine"),
        ({"control": {"switch_margin": 1.5}}, "switch_margin"),
        ({"pressure_range": (2e7, 1e7)}, "pressure_range"),
        ({"flow_range": (1e-5, 1e-4)}, "flow_range"),
        ({"formats": "xls"}, "format: 'xls'"),
        ({"prefix": "9lives"}, "prefix"),
    ],
)
def test_bad_settings_are_named(tmp_path, pump, kwargs, match):
    with pytest.raises(dhp.InputError, match=re.escape(match)):
        if "control" in kwargs:  # a settings object is checked when made: made here
            kwargs = {**kwargs, "control": dhp.ControlSettings(**kwargs["control"])}
        export.table(pump, tmp_path / "out", **kwargs)


def test_bad_pumps_and_folders_are_named(tmp_path, pump):
    vdp = dhp.VariableDisplacementPump(catalog.load("a10vo-28"))
    with pytest.raises(dhp.InputError, match="needs a DigitalPump"):
        export.table(vdp)  # type: ignore[arg-type]
    afile = tmp_path / "file"
    afile.write_text("x")
    with pytest.raises(dhp.InputError, match="is a file, not a folder"):
        export.table(pump, afile)


def test_cli_writes_every_format(tmp_path, capsys):
    out = tmp_path / "t"
    code = cli.main(
        ["export", "table", "--units", "azpw-4", "azpw-8", "--out", str(out), "--format",
         "csv", "parquet", "c", "st", "--pressure-points", "6", "--prefix", "p2"]
    )  # fmt: skip
    assert code == 0
    assert sorted(f.name for f in out.iterdir()) == [
        "p2.csv",
        "p2.h",
        "p2.json",
        "p2.parquet",
        "p2.st",
    ]
    said = capsys.readouterr().out
    assert "straddle" in said and "rpm" in said


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--flow-points", "2"], "flow_points: grid too coarse"),
        (["--flow-resolution", "1e-20m3s"], "grid too fine"),
        (["--units", "nope"], "'nope' is neither a catalog unit"),
        (["--units", "a10vo-28"], "variable-displacement unit"),
        (["--prefix", "a-b"], "prefix"),
    ],
)
def test_cli_errors_are_one_line(tmp_path, capsys, args, message):
    code = cli.main(["export", "table", "--out", str(tmp_path / "x"), *args])
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("dhp export: "), err
    assert message in err


def test_cli_out_that_is_a_file(tmp_path, capsys):
    afile = tmp_path / "f"
    afile.write_text("x")
    assert cli.main(["export", "table", "--out", str(afile)]) == 2
    assert capsys.readouterr().err.strip() == f"dhp export: --out {afile}: is a file, not a folder"


def test_cli_unknown_format_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        cli.main(["export", "table", "--out", str(tmp_path), "--format", "xls"])
    assert stop.value.code == 2
    assert "invalid choice: 'xls'" in capsys.readouterr().err
