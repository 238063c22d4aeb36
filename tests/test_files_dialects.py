"""Files as they come (issue 14): dialects that are read, and refusals that say what to do.

Every accepted dialect is generated from the shipped-style table
(``dhp.synth.table(dhp.synth.UNITS["azpw-4"])``, and the paper cycle) and must read back
to the unit the plain CSV gives: the same loss tables to 1e-12 relative to the table's
largest value. Every refusal must name the file, the line, row and column it claims,
what was seen and what to do; where the message proposes a remedy (``columns=``,
``skip_rows=``, a column name), the test applies it and the file then reads.
"""

from __future__ import annotations

import ast
import io
import os
import re
from pathlib import Path

import numpy as np
import polars as pl
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dhp
from dhp import FileFormat, cycles, maps, synth
from dhp import units as u

FRAME = synth.table(synth.UNITS["azpw-4"])  # 102 rows, displacement in the file
PLAIN = FRAME.write_csv()
D = u.cc_per_rev(4.0)
# A variable unit on a small grid (the default 3-D grid takes seconds to fit).
VFRAME = synth.table(synth.UNITS["a10vo-28"])
VGRID = dict(fraction_nodes=np.linspace(0.0, 1.0, 6), pressure_nodes=np.linspace(0.0, 2.8e7, 8))
CYCLE = cycles.paper().frame()
# A deeper search: DHP_FILE_EXAMPLES=2000 python -m pytest tests/test_files_dialects.py
EXAMPLES = int(os.environ.get("DHP_FILE_EXAMPLES", "60"))

# A data sheet's own headers, and the mapping to dhp's names.
OWN = {
    "speed_rpm": "Speed [rpm]",
    "pressure_bar": "Pressure [bar]",
    "flow_lpm": "Flow [l/min]",
    "torque_nm": "Torque [Nm]",
    "displacement_cc_rev": "Displacement [cm3/rev]",
}
MAPPING = {v: k for k, v in OWN.items()}


def _write(tmp_path: Path, name: str, data: str | bytes) -> Path:
    path = tmp_path / name
    if isinstance(data, str):
        path.write_text(data, encoding="utf-8", newline="")
    else:
        path.write_bytes(data)
    return path


@pytest.fixture(scope="module")
def plain(tmp_path_factory: pytest.TempPathFactory) -> dhp.FixedUnit:
    path = tmp_path_factory.mktemp("plain") / "plain.csv"
    path.write_text(PLAIN)
    unit = maps.read(path)
    assert isinstance(unit, dhp.FixedUnit)
    return unit


def _same(a: dhp.FixedUnit | dhp.VariableUnit, b: dhp.FixedUnit | dhp.VariableUnit) -> None:
    for x, y in ((a.leakage_table, b.leakage_table), (a.torque_loss_table, b.torque_loss_table)):
        assert x.shape == y.shape
        np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-12 * np.abs(y).max())
    np.testing.assert_array_equal(a.speed_nodes, b.speed_nodes)
    np.testing.assert_array_equal(a.pressure_nodes, b.pressure_nodes)


def _european(frame: pl.DataFrame, separator: str = ";") -> str:
    """As a German Excel writes CSV: ';' between fields, decimal commas."""
    return frame.write_csv(separator=separator).replace(".", ",")


def _excel(text: str) -> bytes:
    """With Excel's byte-order mark and CRLF line ends."""
    return b"\xef\xbb\xbf" + text.replace("\n", "\r\n").encode()


def _with_index(frame: pl.DataFrame, header: str, start: int, separator: str = ",") -> str:
    """As pandas writes a frame with its index (header '' by default)."""
    return frame.with_row_index(header, offset=start).write_csv(separator=separator)


METADATA = (
    "Hydraulik GmbH - Datenblatt AZPW-4\nExported: 12.03.2024, 10:15\n\nOil: ISO VG 46 at 50 °C\n"
)


# --- dialects that read to the plain CSV's unit ----------------------------------------


DIALECTS = {
    "semicolon, decimal comma": _european(FRAME),
    "semicolon, decimal comma, BOM, CRLF": _excel(_european(FRAME)),
    "tab, decimal comma": _european(FRAME, "\t"),
    "tab, decimal point": FRAME.write_csv(separator="\t"),
    "CR line ends": PLAIN.replace("\n", "\r"),
    "metadata above the header": METADATA + PLAIN,
    "metadata with semicolons above a European table": "Pumpe;AZPW-4\nDatum;12.03.2024\n"
    + _european(FRAME),
    "comment lines": "# digitised from the data sheet\n" + PLAIN.replace("\n", "\n# x\n", 3),
    "pandas index, empty header": _with_index(FRAME, "", 0),
    "pandas index, Unnamed: 0": _with_index(FRAME, "Unnamed: 0", 0),
    "index column from 1": _with_index(FRAME, "index", 1),
    "European export with an index": _with_index(FRAME, "", 0, ";").replace(".", ","),
    "a separator at the end of every line": PLAIN.replace("\n", ";\n").replace(",", ";"),
    "quoted headers and cells": "\n".join(
        ",".join(f'"{c}"' for c in line.split(",")) for line in PLAIN.splitlines()
    )
    + "\n",
}


@pytest.mark.parametrize("dialect", list(DIALECTS))
def test_dialects_read_to_the_plain_unit(tmp_path, plain, dialect):
    data = DIALECTS[dialect]
    unit = maps.read(_write(tmp_path, "sheet.csv", data))
    _same(unit, plain)
    assert unit.report.points == plain.report.points


@pytest.mark.parametrize(
    ("data", "options"),
    [
        (_european(FRAME), {"separator": ";", "decimal": ","}),
        (_european(FRAME, "\t"), {"separator": "\t"}),
        (FRAME.write_csv(separator="|"), {"separator": "|"}),
        (FRAME.write_csv(separator="|").replace(".", ","), {"separator": "|", "decimal": ","}),
        (METADATA + PLAIN, {"skip_rows": 4}),
        ("title\nmore,text,here,and,there\n" + PLAIN, {"skip_rows": 2}),
        # Quoted decimal commas in a comma-separated file: only with decimal=','.
        (
            "\n".join(
                [PLAIN.splitlines()[0]]
                + [
                    ",".join(f'"{c}"'.replace(".", ",") for c in line.split(","))
                    for line in PLAIN.splitlines()[1:]
                ]
            ),
            {"decimal": ","},
        ),
    ],
    ids=[
        "given ;",
        "given tab",
        "pipe",
        "pipe, comma",
        "skip_rows",
        "skip_rows past a table-like line",
        "quoted commas",
    ],
)
def test_dialects_given_by_options(tmp_path, plain, data, options):
    _same(maps.read(_write(tmp_path, "sheet.csv", data), format=FileFormat(**options)), plain)


def test_a_data_sheet_export_needs_no_editing(tmp_path, plain):
    """All at once: Excel's BOM and CRLF, ';' and decimal commas, metadata lines above
    the header, the sheet's own headers, a remarks column, an index column."""
    frame = FRAME.rename(OWN).with_columns(Remarks=pl.lit("digitised"))
    text = METADATA.replace(",", ";") + _with_index(frame, "", 0, ";").replace(".", ",")
    path = _write(tmp_path, "export.csv", _excel(text))
    unit = maps.read(path, format=FileFormat(columns={**MAPPING, "Remarks": None}))
    _same(unit, plain)
    # The same file as Parquet (no dialect there; the headers still mapped).
    parquet = tmp_path / "export.parquet"
    frame.with_row_index("__index_level_0__").write_parquet(parquet)
    _same(maps.read(parquet, format=FileFormat(columns={**MAPPING, "Remarks": "comment"})), plain)
    # And as a frame in memory.
    _same(maps.read_frame(frame, columns={**MAPPING, "Remarks": None}, source="x"), plain)


@pytest.mark.parametrize("encoding", ["cp1252", "latin-1", "utf-16", "utf-8-sig"])
def test_other_encodings_with_encoding(tmp_path, plain, encoding):
    frame = FRAME.rename(
        {"torque_nm": "Drehmoment [N·m]" if "utf" in encoding else "Moment [Nm] ±"}
    )
    header = frame.columns[3]
    path = _write(tmp_path, "sheet.csv", frame.write_csv().encode(encoding))
    own = FileFormat(encoding=encoding, columns={header: "torque_nm"})
    _same(maps.read(path, format=own), plain)


def test_percent_efficiencies_read_as_fractions(tmp_path):
    q_th = pl.col("speed_rpm") * u.RAD_S_PER_RPM * D
    t_th = pl.col("pressure_bar") * u.PA_PER_BAR * D
    fractions = FRAME.with_columns(
        eta_v=pl.col("flow_lpm") * u.M3S_PER_LPM / q_th, eta_m=t_th / pl.col("torque_nm")
    ).drop("flow_lpm", "torque_nm")
    percent = fractions.with_columns(
        eta_v_pct=pl.col("eta_v") * 100, eta_m_pct=pl.col("eta_m") * 100
    )
    percent = percent.drop("eta_v", "eta_m")
    a = maps.read(_write(tmp_path, "fractions.csv", fractions.write_csv()))
    b = maps.read(_write(tmp_path, "percent.csv", percent.write_csv()))
    c = maps.read(_write(tmp_path, "percent_eu.csv", _european(percent)))
    _same(b, a)
    _same(c, a)


def test_variable_unit_dialects(tmp_path):
    # Percent settings as a data sheet prints them; the reference holds them /100 (as
    # the reader converts), so both files carry the same numbers.
    pct = VFRAME.with_columns(
        displacement_pct=(pl.col("displacement_fraction") * 100).round(6)
    ).drop("displacement_fraction")
    frame = pct.with_columns(displacement_fraction=pl.col("displacement_pct") * 1e-2).drop(
        "displacement_pct"
    )
    reference = maps.read(_write(tmp_path, "plain.csv", frame.write_csv()), **VGRID)
    assert isinstance(reference, dhp.VariableUnit)
    _same(maps.read(_write(tmp_path, "pct.csv", _european(pct)), **VGRID), reference)
    no_d = frame.drop("displacement_cc_rev")
    _same(
        maps.read(
            _write(tmp_path, "no_d.csv", METADATA + no_d.write_csv()),
            displacement=u.cc_per_rev(28.0),
            **VGRID,
        ),
        reference,
    )


def test_cycle_dialects_read_to_the_same_cycle(tmp_path):
    reference = cycles.read(_write(tmp_path, "plain.csv", CYCLE.write_csv()))
    own = CYCLE.rename({"t_s": "Zeit [s]", "flow_lpm": "Volumenstrom [l/min]"})
    variants = {
        "eu.csv": (_excel(_european(CYCLE)), {}),
        "meta.csv": ("Zyklus Bagger;Messung 3\n\n" + _european(CYCLE), {}),
        "own.csv": (
            _excel(_european(own)),
            {"columns": {"Zeit [s]": "t_s", "Volumenstrom [l/min]": "flow_lpm"}},
        ),
        "index.csv": (_with_index(CYCLE, "", 0), {}),
        "options.csv": (
            "x\ny\n" + _european(CYCLE),
            {"skip_rows": 2, "separator": ";", "decimal": ","},
        ),
    }
    for name, (data, options) in variants.items():
        c = cycles.read(_write(tmp_path, name, data), format=FileFormat(**options))
        np.testing.assert_allclose(c.times, reference.times, rtol=1e-12)
        np.testing.assert_allclose(c.flows, reference.flows, rtol=1e-12)


@st.composite
def _dialect(draw: st.DrawFn, frame: pl.DataFrame) -> tuple[bytes, dict[str, object]]:
    """A random combination: separator, decimal mark, column order, own headers, an
    index column, metadata lines, BOM, line ends, and whether the options are given."""
    separator = draw(st.sampled_from([",", ";", "\t"]))
    comma = separator != "," and draw(st.booleans())
    options: dict[str, object] = {}
    frame = frame.select(draw(st.permutations(frame.columns)))
    if draw(st.booleans()):
        frame = frame.rename({k: v for k, v in OWN.items() if k in frame.columns})
        options["columns"] = {v: k for k, v in OWN.items() if v in frame.columns}
    index = draw(st.sampled_from([None, "", "Unnamed: 0", "index"]))
    if index is not None:
        frame = frame.with_row_index(index, offset=draw(st.sampled_from([0, 1])))
    text = frame.write_csv(separator=separator)
    if comma:
        text = text.replace(".", ",")
    lines = draw(
        st.lists(
            st.sampled_from(
                [
                    "Data sheet",
                    "Datum: 12.03.2024",
                    "",
                    "# comment",
                    "a;b;c",
                    "n=5, p=3",
                    "Typ\tAZPW",
                ]
            ),
            max_size=4,
        )
    )
    if lines:
        if draw(st.booleans()):
            options["skip_rows"] = len(lines)
        text = "\n".join(lines) + "\n" + text
    if draw(st.booleans()):
        options["separator"] = separator
    if comma and draw(st.booleans()):
        options["decimal"] = ","
    end = draw(st.sampled_from(["\n", "\r\n", "\r"]))
    data = text.replace("\n", end).encode()
    if draw(st.booleans()):
        data = b"\xef\xbb\xbf" + data
    return data, options


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=_dialect(FRAME))
def test_any_combination_of_dialects_reads_to_the_plain_unit(tmp_path_factory, case):
    data, options = case
    reference = _reference()
    path = tmp_path_factory.mktemp("dialect") / "sheet.csv"
    path.write_bytes(data)
    _same(maps.read(path, format=FileFormat(**options)), reference)  # type: ignore[arg-type]


_CACHE: dict[str, dhp.FixedUnit] = {}


def _reference() -> dhp.FixedUnit:
    if "unit" not in _CACHE:
        unit = maps.read_frame(pl.read_csv(io.StringIO(PLAIN)), source="plain.csv")
        assert isinstance(unit, dhp.FixedUnit)
        _CACHE["unit"] = unit
    return _CACHE["unit"]


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    data=st.sampled_from([_european(FRAME), METADATA + PLAIN, _with_index(FRAME, "", 0)]),
    edits=st.lists(
        st.tuples(st.integers(0, 10**6), st.sampled_from(list(';,.\t\n\r"é0x '))), max_size=6
    ),
)
def test_corrupted_dialects_read_sanely_or_say_why(tmp_path_factory, data, edits):
    """Replaced characters in a European, a metadata and an indexed file: a sane unit
    or a MapError naming the file; never another exception."""
    text = list(data)
    for pos, char in edits:
        text[pos % len(text)] = char
    path = tmp_path_factory.mktemp("corrupt") / "sheet.csv"
    path.write_text("".join(text), encoding="utf-8")
    try:
        unit = maps.read(path)
    except dhp.MapError as exc:
        assert str(path) in str(exc)
        return
    assert np.isfinite(unit.leakage_table).all() and np.isfinite(unit.torque_loss_table).all()
    assert (unit.leakage_table >= 0).all() and (unit.torque_loss_table >= 0).all()


# --- refusals that say what was seen and what to do ---------------------------------------


def _refusal(
    path: Path,
    error: type[Exception] = dhp.MapError,
    format: FileFormat | None = None,
    **options: object,
) -> str:
    reader = maps.read if error is dhp.MapError else cycles.read
    with pytest.raises(error) as info:
        reader(path, format=format, **options)
    message = str(info.value)
    assert str(path) in message, message
    assert "Traceback" not in message
    return message


def _line(path: Path, message: str) -> str:
    """The file line a message names (``file:L: ...``)."""
    found = re.match(re.escape(str(path)) + r":(\d+):", message)
    assert found, f"no line number in: {message}"
    raw = path.read_bytes().decode("utf-8", errors="replace").replace("\r\n", "\n")
    return raw.lstrip("\ufeff").split("\n")[int(found.group(1)) - 1]


def test_own_headers_without_a_mapping_get_the_mapping_to_pass(tmp_path, plain):
    path = _write(tmp_path, "own.csv", METADATA + FRAME.rename(OWN).write_csv())
    message = _refusal(path)
    assert "line 5 looks like the header" in message, message
    assert "'Speed [rpm]'" in _line(path, message) or "Speed [rpm]" in _line(path, message)
    suggested = ast.literal_eval(re.search(r"columns=(\{.*?\})", message).group(1))  # type: ignore[union-attr]
    assert suggested == MAPPING
    _same(maps.read(path, format=FileFormat(columns=suggested)), plain)


def test_a_partly_unknown_header_names_each_unknown_column_and_the_mapping(tmp_path, plain):
    frame = FRAME.rename({"flow_lpm": "Flow [l/min]", "torque_nm": "Drehmoment"})
    path = _write(tmp_path, "partly.csv", frame.write_csv())
    message = _refusal(path)
    assert message.startswith(f"{path}:1: column 'Flow [l/min]': unknown column"), message
    assert "did you mean flow_lpm?" in message and "also unknown: 'Drehmoment'" in message
    assert "columns={'Flow [l/min]': 'flow_lpm'}" in message
    message = _refusal(path, format=FileFormat(columns={"Flow [l/min]": "flow_lpm"}))
    assert "column 'Drehmoment': unknown column" in message
    both = FileFormat(columns={"Flow [l/min]": "flow_lpm", "Drehmoment": "torque_nm"})
    _same(maps.read(path, format=both), plain)


def test_a_mapping_onto_a_header_the_file_has(tmp_path):
    path = _write(tmp_path, "both.csv", FRAME.rename({"flow_lpm": "Q"}).write_csv())
    message = _refusal(path, format=FileFormat(columns={"Q": "speed_rpm"}))
    assert (
        "columns= maps a header to speed_rpm, and the file has both 'speed_rpm' and 'Q'" in message
    )


def test_wrong_skip_rows_names_the_header_line(tmp_path, plain):
    path = _write(tmp_path, "meta.csv", METADATA + PLAIN)
    message = _refusal(path, format=FileFormat(skip_rows=2))
    assert message.startswith(f"{path}:4: line 4 (the header after skip_rows=2)"), message
    assert "line 5 does: pass skip_rows=4" in message
    _same(maps.read(path, format=FileFormat(skip_rows=4)), plain)
    assert "skips the whole file" in _refusal(path, format=FileFormat(skip_rows=500))


@pytest.mark.parametrize(
    ("columns", "pattern"),
    [
        (
            {"Speed [rpm]": "speed_rmp"},
            r"'speed_rmp' is not a dhp column name; did you mean 'speed_rpm'\?",
        ),
        ({"Speed [rpm]": "rpm"}, r"'rpm' is not a dhp column name"),
        ({"Speed [rpm]": "speed_rpm", "Flow [l/min]": "speed_rpm"}, r"maps both .* to 'speed_rpm'"),
        (
            {
                "Speed [RPM]": "speed_rpm",
                **{k: v for k, v in MAPPING.items() if k != "Speed [rpm]"},
            },
            r"no such column \(nearest: 'Speed \[rpm\]'\)",
        ),
        (
            {**MAPPING, "Pressure [bar]": "speed_rpm", "Speed [rpm]": None},
            r"no pressure column: add one of pressure_bar"
            r".*'Pressure \[bar\]' \(read as speed_rpm\)",
        ),
    ],
)
def test_bad_column_mappings(tmp_path, columns, pattern):
    path = _write(tmp_path, "own.csv", FRAME.rename(OWN).write_csv())
    message = _refusal(path, format=FileFormat(columns=columns))
    assert re.search(pattern, message), message
    with pytest.raises(dhp.InputError, match=r"columns= must map"):
        FileFormat(columns="speed_rpm")  # type: ignore[arg-type]


def test_mixed_decimal_marks_name_both_cells(tmp_path):
    text = _european(FRAME)
    lines = text.splitlines()
    lines[7] = lines[7].replace(",", ".", 1)  # row 7 writes one number with a point
    path = _write(tmp_path, "mixed.csv", "\n".join(lines) + "\n")
    message = _refusal(path)
    seen = next(c for c in lines[7].split(";") if "." in c)
    assert "decimal commas (row 1, column 'pressure_bar': '10,0')" in message, message
    assert "decimal points (row 7, column" in message and f"'{seen}'" in message, message
    assert "pass decimal=',' or decimal='.'" in message
    # Told which mark, the point is refused where it stands.
    message = _refusal(path, format=FileFormat(decimal=","))
    assert re.match(
        re.escape(str(path)) + r":8: row 7, column '\w+': '[\d.]+' holds a '\.'", message
    )


def test_thousands_separators_are_refused_not_guessed(tmp_path):
    lines = _european(FRAME).splitlines()
    k = next(i for i, line in enumerate(lines) if line.startswith("1000;"))
    lines[k] = "1.000" + lines[k][4:]
    path = _write(tmp_path, "thousands.csv", "\n".join(lines) + "\n")
    message = _refusal(path)
    assert "thousands separators (not read: remove them)" in message, message
    message = _refusal(path, format=FileFormat(decimal=","))
    assert message.startswith(f"{path}:{k + 1}: row {k}, column 'speed_rpm': '1.000' holds"), (
        message
    )
    assert "without thousands separators" in message


def test_decimal_commas_in_a_comma_separated_file(tmp_path):
    lines = PLAIN.splitlines()
    lines[3] = lines[3].replace(".", ",", 1)
    path = _write(tmp_path, "commas.csv", "\n".join(lines) + "\n")
    message = _refusal(path)
    width = len(lines[0].split(","))
    assert message.startswith(f"{path}:4: row 3 has {width + 1} fields but the header (line 1)"), (
        message
    )
    assert f"has {width}, separated by ','" in message and "decimal commas" in message


def test_percent_in_a_fraction_column_is_told_to_be_named_pct(tmp_path):
    q_th = pl.col("speed_rpm") * u.RAD_S_PER_RPM * D
    frame = FRAME.with_columns(eta_v=100 * pl.col("flow_lpm") * u.M3S_PER_LPM / q_th).drop(
        "flow_lpm"
    )
    path = _write(tmp_path, "eta.csv", frame.write_csv())
    message = _refusal(path)
    assert re.match(
        re.escape(str(path)) + r":2: row 1, column 'eta_v': volumetric efficiency", message
    )
    assert "look like percent; name the column eta_v_pct" in message
    renamed = _write(tmp_path, "eta_pct.csv", frame.rename({"eta_v": "eta_v_pct"}).write_csv())
    assert isinstance(maps.read(renamed), dhp.FixedUnit)


def test_percent_above_100_names_file_line_row_and_column(tmp_path):
    t_th = pl.col("pressure_bar") * u.PA_PER_BAR * D
    frame = FRAME.with_columns(eta_m_pct=100 * t_th / pl.col("torque_nm")).drop("torque_nm")
    frame = frame.with_columns(
        pl.when(pl.int_range(pl.len()) == 41).then(100.5).otherwise("eta_m_pct").alias("eta_m_pct")
    )
    path = _write(tmp_path, "pct.csv", METADATA + frame.write_csv())
    message = _refusal(path)
    assert message.startswith(
        f"{path}:47: row 42, column 'eta_m_pct': mechanical efficiency 100.5 % is above 100 %"
    ), message
    assert _line(path, message).endswith(",100.5")
    # 100.05 % is within the rounding allowance of data sheets (0.1 %).
    ok = frame.with_columns(pl.col("eta_m_pct").clip(upper_bound=100.05))
    assert isinstance(maps.read(_write(tmp_path, "ok.csv", ok.write_csv())), dhp.FixedUnit)


def test_variable_unit_without_displacement_is_told_both_remedies(tmp_path):
    frame = VFRAME.drop("displacement_cc_rev")
    path = _write(tmp_path, "vdp.csv", frame.write_csv())
    message = _refusal(path, **VGRID)
    assert "variable unit (column 'displacement_fraction' gives its setting)" in message
    assert "pass displacement=" in message and "add a displacement_cc_rev column" in message
    a = maps.read(path, displacement=u.cc_per_rev(28.0), **VGRID)
    with_column = frame.with_columns(displacement_cc_rev=pl.lit(28.0))
    b = maps.read(_write(tmp_path, "vdp_d.csv", with_column.write_csv()), **VGRID)
    _same(a, b)


def test_a_displacement_column_of_settings_is_explained(tmp_path):
    frame = VFRAME.with_columns(
        displacement_cc_rev=pl.col("displacement_cc_rev") * pl.col("displacement_fraction")
    ).drop("displacement_fraction")
    message = _refusal(_write(tmp_path, "settings.csv", frame.write_csv()))
    # The file's displacement is its most common value; the row named is one that differs.
    assert re.search(r"row \d+, column 'displacement_cc_rev': displacement changes", message)
    assert "displacement_fraction (0-1) or displacement_pct" in message


def test_a_fraction_column_in_percent_is_told_to_be_named_pct(tmp_path):
    frame = VFRAME.with_columns(pl.col("displacement_fraction") * 100)
    message = _refusal(_write(tmp_path, "pct.csv", frame.write_csv()), **VGRID)
    assert "displacement fraction must lie in [0, 1], got 5" in message
    assert "name the column displacement_pct" in message
    message = _refusal(
        _write(
            tmp_path,
            "pct2.csv",
            frame.rename({"displacement_fraction": "displacement_pct"})
            .with_columns(pl.col("displacement_pct") * 2)
            .write_csv(),
        ),
        **VGRID,
    )
    assert re.search(
        r"row \d+, column 'displacement_pct': .* in \[0, 100\] %, got 1\d\d %", message
    )


def test_undecodable_bytes_name_line_row_and_column(tmp_path, plain):
    data = FRAME.rename({"torque_nm": "Drehmoment"}).write_csv().encode()
    header = data.replace(b"Drehmoment", b"Drehm\xf6ment")
    path = _write(tmp_path, "header.csv", header)
    message = _refusal(path)
    assert message.startswith(f"{path}:1: column 'Drehm\\xf6ment': not UTF-8 text (byte 0xf6"), (
        message
    )
    assert "encoding='cp1252'" in message
    cp1252 = FileFormat(encoding="cp1252", columns={"Drehmöment": "torque_nm"})
    _same(maps.read(path, format=cp1252), plain)
    cell = _write(
        tmp_path,
        "cell.csv",
        METADATA.encode() + PLAIN.encode().replace(b",1.58,", b",1.5\xb58,", 1),
    )
    message = _refusal(cell)
    assert message.startswith(f"{cell}:6: row 1, column 'flow_lpm': not UTF-8 text (byte 0xb5"), (
        message
    )
    meta = _write(tmp_path, "meta.csv", "Öl: HLP 46\n".encode("latin-1") + PLAIN.encode())
    assert _refusal(meta).startswith(f"{meta}:1: not UTF-8 text (byte 0xd6")


def test_an_unnamed_column_that_is_no_index(tmp_path):
    text = FRAME.with_row_index("", offset=5).write_csv()
    message = _refusal(_write(tmp_path, "idx.csv", text))
    assert "column 1 has no header and is not a row index" in message
    assert "(it holds '5', '6', '7', …)" in message
    text = FRAME.with_columns(pl.lit(1.0).alias("")).write_csv()
    message = _refusal(_write(tmp_path, "unnamed.csv", text))
    assert "column 6 has no header (it holds '1.0', '1.0', '1.0', …)" in message


def test_no_header_anywhere_quotes_the_likely_header(tmp_path):
    text = "Kennfeld\n" + "\n".join(["a,b,c", "1,2,3", "4,5,6"]) + "\n"
    message = _refusal(_write(tmp_path, "abc.csv", text))
    assert "no line in the first 4 names a dhp column" in message
    assert "line 2 looks like the header: 'a', 'b', 'c'" in message
    assert "columns=" in message


def test_options_that_do_not_apply_or_are_invalid(tmp_path):
    parquet = tmp_path / "unit.parquet"
    FRAME.write_parquet(parquet)
    for option, value in (
        ("separator", ";"),
        ("decimal", ","),
        ("skip_rows", 2),
        ("encoding", "cp1252"),
    ):
        given = FileFormat(**{option: value})  # type: ignore[arg-type]
        message = _refusal(parquet, format=given)
        assert f"{option}= applies to CSV files; this is a Parquet file" in message
    # Invalid options are refused when the format is made (tests/test_file_format.py).
    for options, pattern in (
        ({"separator": ";;"}, "separator= must be one character"),
        ({"decimal": ";"}, "decimal= must be '.' or ','"),
        ({"decimal": ",", "separator": ","}, "decimal= and separator= are both ','"),
        ({"encoding": "klingon"}, "not a known text encoding"),
        ({"skip_rows": -1}, "skip_rows= must be a whole number"),
    ):
        with pytest.raises(dhp.InputError, match=re.escape(pattern)):
            FileFormat(**options)  # type: ignore[arg-type]
    xlsx = _write(tmp_path, "sheet.xlsx", b"PK\x03\x04")
    assert "save the sheet as CSV (UTF-8) or Parquet" in _refusal(xlsx)


def test_cycle_refusals_say_what_to_do(tmp_path):
    own = CYCLE.rename({"t_s": "Time [s]", "flow_lpm": "Flow [l/min]"})
    path = _write(tmp_path, "own.csv", _european(own))
    message = _refusal(path, dhp.InputError)
    assert "columns={'Time [s]': 't_s', 'Flow [l/min]': 'flow_lpm'}" in message, message
    mixed = _write(tmp_path, "mixed.csv", _european(CYCLE).replace(";2,0\n", ";2.5\n", 1))
    assert "decimal commas" in _refusal(mixed, dhp.InputError)
    blank = _write(tmp_path, "blank.csv", "Zyklus\nt_s,flow_lpm\n0,2\n\n5,3\n10,3\n")
    message = _refusal(blank, dhp.InputError)
    assert message.startswith(f"{blank}:4: row 2, column 't_s': value is missing; the row is empty")
    extra = _write(tmp_path, "extra.csv", "t_s,flow_lpm,Druck\n0,2,1\n5,3,1\n")
    assert "unknown column(s) 'Druck'" in _refusal(extra, dhp.InputError)


def test_a_commented_or_missing_header_is_named(tmp_path):
    path = _write(tmp_path, "commented.csv", "# " + PLAIN)
    message = _refusal(path)
    assert message.startswith(f"{path}:1: no line in the first 103 names a dhp column"), message
    assert "line 1 would be the header but is a comment ('# speed_rpm,pressure_bar" in message
    assert "remove its '#'" in message
    path = _write(tmp_path, "headerless.csv", "\n".join(PLAIN.splitlines()[1:]) + "\n")
    message = _refusal(path)
    assert "and none looks like a header; line 1 holds '400', '10.0'" in message, message
    assert "add a header line naming the columns (speed_rpm, pressure_bar" in message


def test_a_wrong_separator_option_and_an_unclosed_quote(tmp_path, plain):
    path = _write(tmp_path, "plain.csv", PLAIN)
    message = _refusal(path, format=FileFormat(separator=";"))
    assert message.startswith(f"{path}:1: line 1 names dhp columns when split at ','"), message
    assert "but separator=';' was given" in message
    lines = PLAIN.splitlines()
    lines[9] = lines[9].replace(",", ',"', 1)
    path = _write(tmp_path, "quote.csv", METADATA + "\n".join(lines) + "\n")
    message = _refusal(path)
    assert message.startswith(f"{path}:14: row 9 opens a quote"), message
    assert "close or remove the quote" in message
