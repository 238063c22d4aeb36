"""Corrupted data files, maps and cycles (issue 7, "files that are empty, truncated,
of the wrong encoding, or have extra columns").

Every test starts from a valid file (a shipped-style map table from :mod:`dhp.synth`, a
cycle table like ``tests/test_plant.py`` writes) and corrupts it. The property: reading
it either succeeds with a sane result (every number finite, efficiencies within bounds,
a cycle whose time increases) or raises one of dhp's own errors (``MapError`` for maps,
``InputError`` for cycles, both ``DhpError``) whose message names the file, and the row
and column when the fault sits in one cell. Never a bare polars, ``UnicodeDecodeError``,
``IndexError`` or ``KeyError``.

What is accepted (decided here, documented in ``docs/reliability.md``): a UTF-8 byte-order
mark, CRLF line endings, blank lines at the end, reordered columns and the ignored text
columns of maps, and (issue 14, ``tests/test_files_dialects.py``) ``;``-separated files.
What is refused with a clear error: UTF-16, Latin-1 (non-UTF-8) bytes, unknown and
duplicated columns, blank lines inside the table (the row is named), missing,
non-finite, negative or non-numeric cells (row and column named), a torn last row.
"""

from __future__ import annotations

import io
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import polars as pl
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dhp
from dhp import cycles, maps, synth

# 100 examples per property keeps the file at a few seconds; a deeper search:
# DHP_FILE_EXAMPLES=5000 python -m pytest tests/test_files_corrupted.py
EXAMPLES = settings(
    max_examples=int(os.environ.get("DHP_FILE_EXAMPLES", "100")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

# --- the valid files ---------------------------------------------------------------

MAP_FRAME = synth.table(synth.UNITS["azpw-4"])  # 102 rows, displacement in the file
MAP_CSV = MAP_FRAME.write_csv().encode()
CYCLE_FRAME = cycles.paper().frame()  # t_s, flow_lpm: 13 points
CYCLE_CSV = CYCLE_FRAME.write_csv().encode()


def _parquet(frame: pl.DataFrame) -> bytes:
    buffer = io.BytesIO()
    frame.write_parquet(buffer)
    return buffer.getvalue()


MAP_PARQUET = _parquet(MAP_FRAME)
CYCLE_PARQUET = _parquet(CYCLE_FRAME)


# --- the property ------------------------------------------------------------------


def _sane_unit(unit: dhp.FixedUnit | dhp.VariableUnit) -> None:
    """Finite tables and efficiencies within bounds over the data's range."""
    assert np.isfinite(unit.leakage_table).all()
    assert np.isfinite(unit.torque_loss_table).all()
    report = unit.report
    assert np.isfinite([*report.speed_data, *report.pressure_data]).all()
    assert np.isfinite([report.flow_residual_max, report.torque_residual_max]).all()
    assert report.displacement > 0 and np.isfinite(report.displacement)
    lo, hi = report.speed_data
    omega = np.linspace(max(lo, 1e-3), max(hi, 2e-3), 9)[:, None]
    dp = np.linspace(max(report.pressure_data[0], 1e3), max(report.pressure_data[1], 2e3), 9)
    if isinstance(unit, dhp.VariableUnit):
        ev, em, eg = unit.efficiency(omega, dp, 0.7)
    else:
        ev, em, eg = unit.efficiency(omega, dp)
    for eta in (ev, em, eg):
        assert np.isfinite(eta).all()
    # With pressure on the unit, mechanical efficiency is strictly positive; delivered
    # flow can be zero (a leaky unit at low speed), so η_v and η_g may reach 0.
    assert ((em > 0) & (em <= 1)).all()
    assert ((ev >= 0) & (ev <= 1)).all()
    np.testing.assert_allclose(eg, ev * em, rtol=1e-12, atol=1e-15)


def _sane_cycle(cycle: cycles.Cycle) -> None:
    assert cycle.times.size >= 2 and cycle.times.size == cycle.flows.size
    assert np.isfinite(cycle.times).all() and np.isfinite(cycle.flows).all()
    assert (np.diff(cycle.times) > 0).all() and (cycle.times >= 0).all()
    assert (cycle.flows >= 0).all() and cycle.duration > 0
    assert np.isfinite(cycle.demand(np.linspace(0, cycle.times[-1], 7))).all()


def _read_map(path: Path) -> dhp.FixedUnit | dhp.VariableUnit:
    return maps.read(path)


def _read_cycle(path: Path) -> cycles.Cycle:
    return cycles.read(path)


READERS: dict[str, tuple[Callable[[Path], object], Callable[[object], None], type]] = {
    "map": (_read_map, _sane_unit, dhp.MapError),  # type: ignore[dict-item]
    "cycle": (_read_cycle, _sane_cycle, dhp.InputError),  # type: ignore[dict-item]
}


def _outcome(kind: str, data: bytes, suffix: str = ".csv") -> object:
    """Read `data` as a `kind` file: the sane result, or the dhp error (checked to name
    the file). Anything else propagates and fails the test."""
    read, sane, error = READERS[kind]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"corrupt{suffix}"
        path.write_bytes(data)
        try:
            result = read(path)
        except dhp.DhpError as exc:
            assert isinstance(exc, error), f"{type(exc).__name__} from a {kind} file: {exc}"
            assert str(path) in str(exc), f"the message does not name the file: {exc}"
            return exc
    sane(result)
    return result


# --- byte-level corruptions ----------------------------------------------------------


@st.composite
def _byte_corruption(draw: st.DrawFn, valid: bytes) -> bytes:
    """1–3 of: truncation, replaced / inserted / deleted bytes, CRLF or CR line ends,
    blank lines, a trailing partial line, another encoding, stray non-ASCII text."""
    data = valid
    for op in draw(
        st.lists(
            st.sampled_from(
                [
                    "truncate",
                    "replace",
                    "insert",
                    "delete",
                    "crlf",
                    "cr",
                    "blank",
                    "partial",
                    "encoding",
                    "unicode",
                ]
            ),
            min_size=1,
            max_size=3,
        )
    ):
        n = len(data)
        if op == "truncate":
            data = data[: draw(st.integers(0, n))]
        elif op == "replace" and n:
            buf = bytearray(data)
            for pos, byte in draw(
                st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, 255)), max_size=8)
            ):
                buf[pos] = byte
            data = bytes(buf)
        elif op == "insert":
            pos = draw(st.integers(0, n))
            data = data[:pos] + draw(st.binary(min_size=1, max_size=8)) + data[pos:]
        elif op == "delete" and n:
            pos = draw(st.integers(0, n - 1))
            data = data[:pos] + data[pos + draw(st.integers(1, 16)) :]
        elif op == "crlf":
            data = data.replace(b"\n", b"\r\n")
        elif op == "cr":
            data = data.replace(b"\n", b"\r")
        elif op == "blank":
            lines = data.split(b"\n")
            for pos in sorted(draw(st.lists(st.integers(0, len(lines)), max_size=4)), reverse=True):
                lines.insert(pos, draw(st.sampled_from([b"", b"  ", b"\r", b",,"])))
            data = b"\n".join(lines)
        elif op == "partial":
            lines = [line for line in data.split(b"\n") if line]
            if lines:
                line = draw(st.sampled_from(lines))
                data = data + line[: draw(st.integers(1, len(line)))]
        elif op == "encoding":
            text = data.decode("utf-8", errors="replace")
            codec = draw(st.sampled_from(["utf-16", "utf-16-le", "utf-16-be", "utf-8-sig"]))
            if draw(st.booleans()):
                pos = draw(st.integers(0, len(text)))
                text = text[:pos] + draw(st.sampled_from("éµ°ü±")) + text[pos:]
                codec = draw(st.sampled_from([codec, "latin-1", "cp1252"]))
            data = text.encode(codec, errors="replace")
        elif op == "unicode":
            pos = draw(st.integers(0, n))
            data = data[:pos] + draw(st.text(min_size=1, max_size=4)).encode() + data[pos:]
    return data


@EXAMPLES
@given(data=_byte_corruption(MAP_CSV))
def test_corrupted_map_csv_bytes(data):
    _outcome("map", data)


@EXAMPLES
@given(data=_byte_corruption(CYCLE_CSV))
def test_corrupted_cycle_csv_bytes(data):
    _outcome("cycle", data)


def _footer_start(data: bytes) -> int:
    """Offset of a Parquet file's metadata (the footer: schema, row groups, offsets)."""
    return len(data) - 8 - int.from_bytes(data[-8:-4], "little")


@st.composite
def _parquet_corruption(draw: st.DrawFn, valid: bytes) -> bytes:
    """Truncation anywhere, and replaced bytes in the footer (metadata and magic).

    Not the data pages: a damaged page header can make polars' reader allocate
    exabytes and abort the whole process (about 1 in 1000 random byte edits to these
    files, polars 2.2; upstream pola-rs/polars#15342), which no Python code can catch.
    The sweep's own chunks are protected from that by a digest checked before parsing;
    user Parquet files are not (docs/reliability.md).
    """
    data = bytearray(valid)
    if draw(st.booleans()):
        data = data[: draw(st.integers(0, len(data)))]
    elif draw(st.booleans()):
        lo = _footer_start(valid)
        for pos, byte in draw(
            st.lists(
                st.tuples(st.integers(lo, len(valid) - 1), st.integers(0, 255)),
                min_size=1,
                max_size=6,
            )
        ):
            data[pos] = byte
    return bytes(data)


@EXAMPLES
@given(data=_parquet_corruption(MAP_PARQUET))
def test_corrupted_map_parquet_bytes(data):
    _outcome("map", data, ".parquet")


@EXAMPLES
@given(data=_parquet_corruption(CYCLE_PARQUET))
def test_corrupted_cycle_parquet_bytes(data):
    _outcome("cycle", data, ".parquet")


# --- table-level corruptions ----------------------------------------------------------

# Cells no reader may accept in a required numeric column (for cycles also the flow).
BAD_CELLS = ["NaN", "nan", "inf", "-inf", "1e400", "-1.5", "abc", "true", "1.5.2"]
ANY_CELL = st.one_of(
    st.sampled_from([*BAD_CELLS, "", " ", "0", "-0", "1e-300", "1e300", '"', "#", "+3", "0x10"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.text(max_size=6),
)
EXTRA_NAMES = st.one_of(
    st.sampled_from(["colour", "extra", "Unnamed: 0", "", "speed", "flow", "eta_v", "comment"]),
    st.text(min_size=1, max_size=8),
)


def _rows(frame: pl.DataFrame) -> tuple[list[str], list[list[str]]]:
    text = frame.write_csv().splitlines()
    return text[0].split(","), [line.split(",") for line in text[1:]]


def _csv(header: list[str], rows: list[list[str]]) -> bytes:
    return ("\n".join(",".join(r) for r in [header, *rows]) + "\n").encode()


@st.composite
def _table_corruption(draw: st.DrawFn, frame: pl.DataFrame) -> bytes:
    """1–3 of: an extra column, reordered, duplicated or dropped columns, odd cells."""
    header, rows = _rows(frame)
    for op in draw(
        st.lists(
            st.sampled_from(["extra", "reorder", "duplicate", "drop", "cell"]),
            min_size=1,
            max_size=3,
        )
    ):
        width = len(header)
        if op == "extra":
            header = [*header, draw(EXTRA_NAMES)]
            rows = [[*r, draw(ANY_CELL) if draw(st.booleans()) else "1"] for r in rows]
        elif op == "reorder":
            order = draw(st.permutations(range(width)))
            header = [header[i] for i in order]
            rows = [[r[i] if i < len(r) else "" for i in order] for r in rows]
        elif op == "duplicate" and width:
            i = draw(st.integers(0, width - 1))
            header = [*header, header[i]]
            rows = [[*r, r[i] if i < len(r) else ""] for r in rows]
        elif op == "drop" and width > 1:
            i = draw(st.integers(0, width - 1))
            header = header[:i] + header[i + 1 :]
            rows = [r[:i] + r[i + 1 :] for r in rows]
        elif op == "cell" and rows and width:
            for _ in range(draw(st.integers(1, 4))):
                r, c = draw(st.integers(0, len(rows) - 1)), draw(st.integers(0, width - 1))
                if c < len(rows[r]):
                    rows[r][c] = draw(ANY_CELL)
    return _csv(header, rows)


@EXAMPLES
@given(data=_table_corruption(MAP_FRAME))
def test_corrupted_map_tables(data):
    _outcome("map", data)


@EXAMPLES
@given(data=_table_corruption(CYCLE_FRAME))
def test_corrupted_cycle_tables(data):
    _outcome("cycle", data)


@EXAMPLES
@given(
    kind=st.sampled_from(["map", "cycle"]),
    row=st.integers(0, 200),
    column=st.integers(0, 10),
    value=st.sampled_from(BAD_CELLS),
)
def test_one_bad_cell_is_named_by_row_and_column(kind, row, column, value):
    """NaN, ±inf, negative or text in one cell: refused, naming that row and column (for
    a cycle, the constructor's ``times[i]`` / ``flows[i]`` also names the point)."""
    header, rows = _rows(MAP_FRAME if kind == "map" else CYCLE_FRAME)
    row, column = row % len(rows), column % len(header)
    rows[row][column] = value
    exc = _outcome(kind, _csv(header, rows))
    assert isinstance(exc, dhp.DhpError), f"accepted {value!r} at row {row + 1}"
    message = str(exc)
    assert f"row {row + 1}" in message or f"[{row}]" in message, message
    if "row" in message:
        assert f"column '{header[column]}'" in message, message


def _frame_op(draw: st.DrawFn, frame: pl.DataFrame, op: str) -> pl.DataFrame:
    name = draw(st.sampled_from(frame.columns)) if frame.width else None
    if op == "extra":
        value = draw(st.sampled_from([pl.lit(1.0), pl.lit("x"), pl.lit(None)]))
        return frame.with_columns(value.alias(draw(EXTRA_NAMES)))
    if name is None:
        return frame
    if op == "drop":
        return frame.drop(name)
    if op == "reorder":
        return frame.select(draw(st.permutations(frame.columns)))
    if op == "dtype":
        dtype = draw(
            st.sampled_from([pl.String, pl.Boolean, pl.Float32, pl.Int8, pl.UInt8, pl.Categorical])
        )
        column = pl.col(name).cast(pl.String) if dtype == pl.Categorical else pl.col(name)
        frame = frame.with_columns(column.cast(dtype, strict=False))
        if draw(st.booleans()):
            frame = frame.with_columns(pl.concat_list(name).alias(name))
        return frame
    if op == "cell" and frame.height:
        row = draw(st.integers(0, frame.height - 1))
        value = draw(st.sampled_from([float("nan"), float("inf"), -1.0, None, 1e300]))
        return frame.with_columns(
            pl.when(pl.int_range(pl.len()) == row)
            .then(pl.lit(value, dtype=pl.Float64))
            .otherwise(pl.col(name).cast(pl.Float64, strict=False))
            .alias(name)
        )
    return frame


@st.composite
def _parquet_table_corruption(draw: st.DrawFn, frame: pl.DataFrame) -> bytes:
    """A valid Parquet file with wrong content: extra, dropped or reordered columns,
    columns of another type (text, boolean, narrow integers, categorical, lists),
    non-finite, negative or missing cells."""
    for op in draw(
        st.lists(st.sampled_from(["extra", "drop", "reorder", "dtype", "cell"]), max_size=3)
    ):
        try:
            frame = _frame_op(draw, frame, op)
        except pl.exceptions.PolarsError:
            pass  # this op does not apply to the frame as corrupted so far (test side)
    return _parquet(frame)


@EXAMPLES
@given(data=_parquet_table_corruption(MAP_FRAME))
def test_wrong_content_map_parquet(data):
    _outcome("map", data, ".parquet")


@EXAMPLES
@given(data=_parquet_table_corruption(CYCLE_FRAME))
def test_wrong_content_cycle_parquet(data):
    _outcome("cycle", data, ".parquet")


# --- deterministic cases, one per class ------------------------------------------------


def _write(tmp_path: Path, data: bytes, name: str = "unit.csv") -> Path:
    path = tmp_path / name
    path.write_bytes(data)
    return path


def _same_unit(a, b) -> None:  # type: ignore[no-untyped-def]
    np.testing.assert_array_equal(a.leakage_table, b.leakage_table)
    np.testing.assert_array_equal(a.torque_loss_table, b.torque_loss_table)


def test_accepted_variants_read_to_the_same_map(tmp_path):
    """A UTF-8 BOM, CRLF, trailing blank lines, reordered columns and an ignored text
    column change nothing."""
    reference = maps.read(_write(tmp_path, MAP_CSV))
    header, rows = _rows(MAP_FRAME)
    order = [3, 0, 4, 2, 1]
    variants = {
        "bom.csv": b"\xef\xbb\xbf" + MAP_CSV,
        "crlf.csv": MAP_CSV.replace(b"\n", b"\r\n"),
        "trailing.csv": MAP_CSV + b"\n\n\n",
        "trailing_crlf.csv": MAP_CSV.replace(b"\n", b"\r\n") + b"\r\n",
        "reordered.csv": _csv([header[i] for i in order], [[r[i] for i in order] for r in rows]),
        "comment.csv": _csv([*header, "comment"], [[*r, "digitised"] for r in rows]),
        "no_final_newline.csv": MAP_CSV.rstrip(b"\n"),
        # Issue 14: a ';'-separated file (refused as "unknown column" before) is read.
        "semicolons.csv": MAP_CSV.replace(b",", b";"),
    }
    for name, data in variants.items():
        unit = maps.read(_write(tmp_path, data, name))
        _same_unit(unit, reference)
    parquet = tmp_path / "reordered.parquet"
    MAP_FRAME.select(MAP_FRAME.columns[::-1]).write_parquet(parquet)
    _same_unit(maps.read(parquet), reference)


def test_accepted_variants_read_to_the_same_cycle(tmp_path):
    reference = cycles.read(_write(tmp_path, CYCLE_CSV, "c.csv"))
    variants = {
        "bom.csv": b"\xef\xbb\xbf" + CYCLE_CSV,
        "crlf.csv": CYCLE_CSV.replace(b"\n", b"\r\n"),
        "trailing.csv": CYCLE_CSV + b"\n\n",
        "reordered.csv": CYCLE_FRAME.select("flow_lpm", "t_s").write_csv().encode(),
        "spaces.csv": CYCLE_CSV.replace(b",", b" , "),
    }
    for name, data in variants.items():
        c = cycles.read(_write(tmp_path, data, name))
        np.testing.assert_array_equal(c.times, reference.times)
        np.testing.assert_array_equal(c.flows, reference.flows)


MAP_CASES = {
    "empty": (b"", r"the file is empty"),
    "blank": (b"\n\n", r"cannot be read as CSV|no rows"),
    "header only": (MAP_CSV.split(b"\n")[0] + b"\n", r"no rows"),
    "truncated header": (MAP_CSV[:20], r"no rows|column"),
    "truncated mid-row": (MAP_CSV[: MAP_CSV.index(b"\n", 2000) + 8], r"row \d+, column '\w+'"),
    "torn last row": (MAP_CSV + b"2100,250.0,1", r"row 103, column 'displacement_cc_rev'"),
    "interior blank line": (MAP_CSV.replace(b"\n", b"\n\n", 5), r"row 1, column 'speed_rpm'"),
    "utf-16": (MAP_CSV.decode().encode("utf-16"), r"UTF-16"),
    "utf-16-le": (MAP_CSV.decode().encode("utf-16-le"), r"UTF-16"),
    "latin-1 cell": (MAP_CSV.replace(b"\n400,", b"\n4\xe900,", 1), r"UTF-8"),
    "latin-1 header": (MAP_CSV.replace(b"torque_nm", b"torque_n\xb5m"), r"column 'torque_n"),
    "extra column": (
        _csv([*_rows(MAP_FRAME)[0], "colour"], [[*r, "red"] for r in _rows(MAP_FRAME)[1]]),
        r"column 'colour'.*unknown column",
    ),
    "duplicated column": (
        _csv([*_rows(MAP_FRAME)[0], "flow_lpm"], [[*r, r[2]] for r in _rows(MAP_FRAME)[1]]),
        r"column 'flow_lpm'.*more than once",
    ),
    "semicolons, mixed decimal marks": (
        MAP_CSV.replace(b",", b";").replace(b";1.58;", b";1,58;", 1),
        r"decimal commas \(row 1, column 'flow_lpm': '1,58'\) and decimal points",
    ),
    "nan cell": (MAP_CSV.replace(b",1.58,", b",NaN,", 1), r"row 1, column 'flow_lpm'.*finite"),
    "inf cell": (MAP_CSV.replace(b",1.19,", b",inf,", 1), r"row 1, column 'torque_nm'.*finite"),
    "text cell": (MAP_CSV.replace(b",1.58,", b",n/a,", 1), r"row 1, column 'flow_lpm'.*'n/a'"),
    "negative cell": (MAP_CSV.replace(b",1.58,", b",-1.58,", 1), r"row 1, .*negative"),
    "bad first displacement": (
        MAP_CSV.replace(b",4.0\n", b",-4.0\n", 1),
        r"row 1, column 'displacement_cc_rev'",
    ),
}


@pytest.mark.parametrize("case", list(MAP_CASES))
def test_bad_map_files_give_a_clear_map_error(tmp_path, case):
    data, pattern = MAP_CASES[case]
    path = _write(tmp_path, data)
    with pytest.raises(dhp.MapError, match=pattern) as info:
        maps.read(path)
    assert str(path) in str(info.value)


CYCLE_CASES = {
    "empty": (b"", r"empty"),
    "header only": (b"t_s,flow_lpm\n", r"at least two points"),
    "truncated mid-row": (CYCLE_CSV[: CYCLE_CSV.index(b"\n", 40) + 2], r"row \d+, column"),
    "interior blank line": (b"t_s,flow_lpm\n0,2\n\n5,10\n10,2\n", r"row 2, column 't_s'"),
    "utf-16": (CYCLE_CSV.decode().encode("utf-16"), r"UTF-16"),
    "latin-1": (b"t_s,flow_lpm\n0,2\n5,1\xb50\n", r"UTF-8"),
    "extra column": (b"t_s,flow_lpm,colour\n0,2,red\n5,10,red\n", r"unknown column"),
    "two pressures": (
        b"t_s,flow_lpm,pressure_bar,pressure_mpa\n0,2,100,10\n5,10,100,10\n",
        r"2 pressure columns",
    ),
    "negative pressure": (
        b"t_s,flow_lpm,pressure_mpa\n0,2,10\n5,10,-1\n",
        r"row 2, column 'pressure_mpa'.*negative",
    ),
    "pressure text": (
        b"t_s,flow_lpm,pressure_mpa\n0,2,10\n5,10,high\n",
        r"row 2, column 'pressure_mpa'",
    ),
    "pressure empty": (
        b"t_s,flow_lpm,pressure_mpa\n0,2,10\n5,10,\n",
        r"row 2, column 'pressure_mpa'",
    ),
    "pressure inf": (
        b"t_s,flow_lpm,pressure_mpa\n0,2,10\n5,10,inf\n",
        r"row 2, column 'pressure_mpa'",
    ),
    "duplicated column": (b"t_s,flow_lpm,t_s\n0,2,0\n5,10,5\n", r"'t_s'.*more than once"),
    "two flows": (b"t_s,flow_lpm,flow_m3s\n0,2,1\n5,10,1\n", r"2 flow columns"),
    "text cell": (b"t_s,flow_lpm\n0,2\n5,ten\n", r"row 2, column 'flow_lpm'.*'ten'"),
    "inf cell": (b"t_s,flow_lpm\n0,2\ninf,10\n", r"row 2, column 't_s'.*finite"),
    "nan cell": (b"t_s,flow_lpm\n0,2\n5,NaN\n", r"row 2, column 'flow_lpm'"),
    "negative flow": (b"t_s,flow_lpm\n0,2\n5,-1\n", r"row 2, column .flow_lpm.*negative"),
}


@pytest.mark.parametrize("case", list(CYCLE_CASES))
def test_bad_cycle_files_give_a_clear_input_error(tmp_path, case):
    data, pattern = CYCLE_CASES[case]
    path = _write(tmp_path, data, "cycle.csv")
    with pytest.raises(dhp.InputError, match=pattern) as info:
        cycles.read(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize(
    ("kind", "frame", "pattern"),
    [
        ("map", MAP_FRAME.with_columns(pl.col("speed_rpm") > 1000), r"expected numbers"),
        ("map", MAP_FRAME.with_columns(extra=pl.lit(1.0)), r"column 'extra'"),
        ("map", MAP_FRAME.head(0), r"no rows"),
        ("cycle", CYCLE_FRAME.with_columns(pl.col("flow_lpm") > 5), r"expected numbers"),
        ("cycle", CYCLE_FRAME.with_columns(pl.struct("t_s").alias("t_s")), r"expected numbers"),
        (
            "cycle",
            CYCLE_FRAME.with_columns(pl.col("t_s").cast(pl.Int64).cast(pl.Duration("ms"))),
            r"expected numbers",
        ),
        ("cycle", CYCLE_FRAME.with_columns(pl.concat_list("t_s")), r"expected numbers"),
        ("cycle", CYCLE_FRAME.with_columns(extra=pl.lit(1.0)), r"unknown column"),
    ],
)
def test_parquet_of_the_wrong_content(tmp_path, kind, frame, pattern):
    path = tmp_path / "table.parquet"
    frame.write_parquet(path)
    read, _, error = READERS[kind]
    with pytest.raises(error, match=pattern) as info:
        read(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize("kind", ["map", "cycle"])
def test_truncated_parquet(tmp_path, kind):
    valid = MAP_PARQUET if kind == "map" else CYCLE_PARQUET
    read, _, error = READERS[kind]
    for cut in (0, 4, len(valid) // 2, len(valid) - 1):
        path = _write(tmp_path, valid[:cut], f"cut{cut}.parquet")
        with pytest.raises(error, match=r"empty|Parquet|cycle table") as info:
            read(path)
        assert str(path) in str(info.value)


@pytest.mark.parametrize("kind", ["map", "cycle"])
def test_a_panicking_parquet_reader_gives_a_dhp_error(tmp_path, kind):
    """polars panics on some damaged footers (PanicException is a BaseException): find
    one such single-byte edit, and check the reader turns it into dhp's error."""
    valid = MAP_PARQUET if kind == "map" else CYCLE_PARQUET
    for pos in range(_footer_start(valid), len(valid) - 8):
        for byte in (0x00, 0x7F, 0xFF):
            data = bytearray(valid)
            data[pos] = byte
            try:
                pl.read_parquet(io.BytesIO(bytes(data)))
            except pl.exceptions.PanicException:
                break
            except pl.exceptions.PolarsError:
                continue
        else:
            continue
        break
    else:
        pytest.skip("this polars does not panic on any single-byte footer edit")
    read, _, error = READERS[kind]
    path = _write(tmp_path, bytes(data), "panics.parquet")
    with pytest.raises(error, match=r"cannot be read") as info:
        read(path)
    assert str(path) in str(info.value)


def test_a_cycle_pressure_without_its_unit_names_the_units(tmp_path):
    path = tmp_path / "cycle.csv"
    path.write_text("t_s,flow_lpm,pressure\n0,1,10\n1,1,10\n", encoding="utf-8")
    with pytest.raises(dhp.InputError, match=r"'pressure': cannot tell the unit: name it "):
        cycles.read(path)
