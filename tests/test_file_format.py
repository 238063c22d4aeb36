"""One data-file pipeline (issue 27): how a file is written is one object,
:class:`dhp.FileFormat`, checked when it is made, that every reader of data files (pump
maps, drive maps, cycles) takes as ``format=`` and the command line builds from its
options in one place. The flat keywords it replaces still read the same files, for one
release, with a :class:`DeprecationWarning` naming the replacement.
"""

from __future__ import annotations

import inspect
import pickle
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

import dhp
from dhp import FileFormat, cli, cycles, drives, maps, synth

OWN = {
    "speed_rpm": "Speed [rpm]",
    "pressure_bar": "Pressure [bar]",
    "flow_lpm": "Flow [l/min]",
    "torque_nm": "Torque [Nm]",
    "displacement_cc_rev": "Displacement [cm3/rev]",
}
SHEET = {
    "separator": ";",
    "decimal": ",",
    "skip_rows": 2,
    "columns": {v: k for k, v in OWN.items()},
}


def _sheet(tmp_path: Path) -> Path:
    """A data sheet as a spreadsheet exports it: two title lines, ';', decimal commas,
    the sheet's own headers."""
    frame = synth.table(synth.UNITS["azpw-4"]).rename(OWN)
    path = tmp_path / "sheet.csv"
    text = frame.write_csv(separator=";").replace(".", ",")
    path.write_text("Data sheet AZPW 4 cm3/rev\nexported 2026-12-01\n" + text)
    return path


def _old(reader, *args, **kwargs):  # type: ignore[no-untyped-def]
    """`reader` called with the deprecated keywords, their warnings silenced."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        return reader(*args, **kwargs)


# --- the object ---------------------------------------------------------------------------


def test_the_defaults_find_everything_from_the_file():
    fmt = FileFormat()
    assert (fmt.separator, fmt.decimal, fmt.skip_rows, fmt.columns) == (None, None, None, None)
    assert fmt.encoding == "utf-8"
    assert dhp.FileFormat is FileFormat and "FileFormat" in dhp.__all__
    assert "FileFormat" in dir(dhp)


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        (
            {"separator": ";;"},
            "separator= must be one character such as ',' ';' or '\\t', got ';;'",
        ),
        ({"separator": '"'}, "separator= must be one character"),
        ({"separator": 4}, "separator= must be one character"),
        ({"decimal": ";"}, "decimal= must be '.' or ',', got ';'"),
        ({"decimal": ",", "separator": ","}, "decimal= and separator= are both ','"),
        ({"skip_rows": -1}, "skip_rows= must be a whole number of lines >= 0, got -1"),
        ({"skip_rows": 1.5}, "skip_rows= must be a whole number of lines >= 0, got 1.5"),
        ({"skip_rows": True}, "skip_rows= must be a whole number of lines >= 0, got True"),
        ({"encoding": "klingon"}, "encoding= 'klingon' is not a known text encoding"),
        ({"encoding": None}, "encoding= None is not a known text encoding"),
        ({"columns": "speed_rpm"}, "columns= must map the file's headers to dhp names, got str"),
        ({"columns": {"Speed": 3}}, "columns={'Speed': 3}: headers and names are text"),
        ({"columns": {1: "speed_rpm"}}, "columns={1: 'speed_rpm'}: headers and names are text"),
        ({"columns": {1: None}}, "columns={1: None}: headers and names are text"),
    ],
)
def test_a_bad_field_is_refused_when_made_naming_it(fields, message):
    with pytest.raises(dhp.InputError) as info:
        FileFormat(**fields)
    assert str(info.value).startswith(message), str(info.value)


def test_fields_are_keywords_only():
    with pytest.raises(TypeError):
        FileFormat(";")  # type: ignore[misc]


def test_frozen_comparable_hashable_picklable():
    a = FileFormat(**SHEET)
    b = FileFormat(**{**SHEET, "columns": dict(SHEET["columns"])})  # type: ignore[arg-type]
    assert a == b and hash(a) == hash(b) and a != FileFormat()
    assert a.columns == SHEET["columns"]  # compares as the dict it was made from
    assert list(a.columns) == list(SHEET["columns"])  # type: ignore[arg-type]  # order kept
    back = pickle.loads(pickle.dumps(a))
    assert back == a and hash(back) == hash(a) and back.columns == SHEET["columns"]
    with pytest.raises(AttributeError):
        a.separator = ","  # type: ignore[misc]
    with pytest.raises(TypeError):
        a.columns["x"] = "speed_rpm"  # type: ignore[index]
    assert "separator=';'" in repr(a) and "'Speed [rpm]': 'speed_rpm'" in repr(a)
    # An empty mapping maps nothing: the same as none.
    assert FileFormat(columns={}) == FileFormat()


def test_a_mapping_given_is_copied():
    columns = {"Speed [rpm]": "speed_rpm"}
    fmt = FileFormat(columns=columns)
    columns["Flow"] = "flow_lpm"
    assert dict(fmt.columns or {}) == {"Speed [rpm]": "speed_rpm"}


def test_replace_keeps_what_is_not_given_and_checks_what_is():
    sheet = FileFormat(separator=";", decimal=",")
    latin = sheet.replace(encoding="latin-1", skip_rows=3)
    assert (latin.separator, latin.decimal, latin.skip_rows, latin.encoding) == (
        ";",
        ",",
        3,
        "latin-1",
    )
    assert sheet.encoding == "utf-8"  # the original is unchanged
    assert sheet.replace(decimal=None).decimal is None
    with pytest.raises(dhp.InputError, match=r"decimal= and separator= are both ','"):
        sheet.replace(separator=",")
    with pytest.raises(dhp.InputError, match=r"decimal= must be '.' or ','"):
        sheet.replace(decimal=";")
    with pytest.raises(TypeError, match=r"replace\(\) got an unexpected keyword argument 'sep'"):
        sheet.replace(sep=",")


# --- the readers --------------------------------------------------------------------------


@pytest.mark.parametrize("reader", [maps.read, drives.read, cycles.read])
def test_every_reader_takes_the_format_as_a_keyword(reader):
    parameter = inspect.signature(reader).parameters["format"]
    assert parameter.kind is inspect.Parameter.KEYWORD_ONLY and parameter.default is None
    for old in ("separator", "decimal", "skip_rows", "encoding", "columns"):
        assert old not in inspect.signature(reader).parameters


def _same_unit(a: dhp.FixedUnit | dhp.VariableUnit, b: dhp.FixedUnit | dhp.VariableUnit) -> None:
    np.testing.assert_array_equal(a.leakage_table, b.leakage_table)
    np.testing.assert_array_equal(a.torque_loss_table, b.torque_loss_table)
    assert a.report == b.report


def test_maps_read_reads_with_a_format_what_the_keywords_read(tmp_path):
    path = _sheet(tmp_path)
    new = maps.read(path, format=FileFormat(**SHEET))
    old = _old(maps.read, path, **SHEET)
    _same_unit(new, old)
    plain = tmp_path / "plain.csv"
    synth.table(synth.UNITS["azpw-4"]).write_csv(plain)
    plain_unit = maps.read(plain)
    np.testing.assert_array_equal(new.leakage_table, plain_unit.leakage_table)
    np.testing.assert_array_equal(new.torque_loss_table, plain_unit.torque_loss_table)
    # The format and the other keywords together.
    d = dhp.units.cc_per_rev(4.0)
    _same_unit(
        maps.read(path, d, format=FileFormat(**SHEET), name="mine"),
        _old(maps.read, path, d, name="mine", **SHEET),
    )


def test_drives_read_reads_with_a_format_what_the_keywords_read(tmp_path):
    path = tmp_path / "motor.csv"
    path.write_text(
        "Motor XY data sheet\n"
        "Drehzahl [1/min];Moment [Nm];Wirkungsgrad [%]\n"
        "500;10;80,5\n500;40;86,0\n1500;10;88,0\n1500;40;91,0\n"
    )
    options = {
        "skip_rows": 1,
        "separator": ";",
        "decimal": ",",
        "columns": {
            "Drehzahl [1/min]": "speed_rpm",
            "Moment [Nm]": "torque_nm",
            "Wirkungsgrad [%]": "eta_pct",
        },
    }
    new = drives.read(path, format=FileFormat(**options), torque_limit=40.0)  # type: ignore[arg-type]
    old = _old(drives.read, path, torque_limit=40.0, **options)
    np.testing.assert_array_equal(new.loss_table, old.loss_table)
    assert new.report == old.report
    assert float(new.efficiency(dhp.units.rpm(1500), 40.0)) == pytest.approx(0.91, abs=2e-3)


def test_cycles_read_reads_with_a_format_what_the_keywords_read(tmp_path):
    frame = cycles.paper().frame()
    own = frame.rename({"t_s": "Zeit [s]", "flow_lpm": "Volumenstrom [l/min]"})
    path = tmp_path / "euro.csv"
    path.write_bytes(("Messung 7\n" + own.write_csv(separator=";").replace(".", ",")).encode())
    options = {
        "skip_rows": 1,
        "separator": ";",
        "decimal": ",",
        "encoding": "utf-8-sig",
        "columns": {"Zeit [s]": "t_s", "Volumenstrom [l/min]": "flow_lpm"},
    }
    new = cycles.read(path, "linear", format=FileFormat(**options))  # type: ignore[arg-type]
    old = _old(cycles.read, path, "linear", **options)
    np.testing.assert_array_equal(new.times, old.times)
    np.testing.assert_array_equal(new.flows, old.flows)
    assert new.interpolation == old.interpolation == "linear"
    np.testing.assert_allclose(new.flows, cycles.paper().flows, rtol=1e-12)


def test_a_parquet_file_takes_only_the_columns(tmp_path):
    frame = synth.table(synth.UNITS["azpw-4"]).rename(OWN)
    path = tmp_path / "unit.parquet"
    frame.write_parquet(path)
    unit = maps.read(path, format=FileFormat(columns=SHEET["columns"]))  # type: ignore[arg-type]
    assert isinstance(unit, dhp.FixedUnit)
    with pytest.raises(dhp.MapError, match=r"separator= applies to CSV files"):
        maps.read(path, format=FileFormat(separator=";", columns=SHEET["columns"]))  # type: ignore[arg-type]


# --- the flat keywords, for one release ------------------------------------------------------


@pytest.mark.parametrize(
    ("reader", "where"),
    [
        (maps.read, "dhp.maps.read"),
        (cycles.read, "dhp.cycles.read"),
        (drives.read, "dhp.drives.read"),
    ],
)
def test_the_flat_keywords_warn_naming_the_replacement(tmp_path, reader, where):
    path = tmp_path / "x.csv"
    path.write_text("x\n")
    pattern = re.escape(
        f"{where}: the keyword skip_rows= is deprecated and will be removed in the next "
        "release; pass format=dhp.FileFormat(skip_rows=...) instead"
    )
    with pytest.warns(DeprecationWarning, match=pattern) as caught:
        with pytest.raises(dhp.DhpError):  # the file is no table; the warning comes first
            reader(path, skip_rows=0)
    assert all(Path(w.filename) == Path(__file__) for w in caught)  # the caller's line


def test_maps_keywords_read_the_sheet_with_one_warning_each(tmp_path):
    path = _sheet(tmp_path)
    with pytest.warns(DeprecationWarning) as caught:
        maps.read(path, **SHEET)
    words = sorted(re.search(r"keyword (\w+)=", str(w.message)).group(1) for w in caught)  # type: ignore[union-attr]
    assert words == sorted(SHEET)


@pytest.mark.parametrize(
    ("reader", "error"),
    [(maps.read, dhp.MapError), (drives.read, dhp.MapError), (cycles.read, dhp.InputError)],
)
def test_a_bad_flat_keyword_still_names_the_file_as_before(tmp_path, reader, error):
    path = tmp_path / "plain.csv"
    path.write_text("speed_rpm,torque_nm\n1,2\n")
    for option, value, message in (
        ("separator", ";;", "separator= must be one character such as ',' ';' or '\\t'"),
        ("decimal", ";", "decimal= must be '.' or ','"),
        ("encoding", "klingon", "encoding= 'klingon' is not a known text encoding"),
        ("skip_rows", -1, "skip_rows= must be a whole number of lines >= 0, got -1"),
        ("columns", "speed_rpm", "columns= must map the file's headers to dhp names"),
    ):
        with pytest.raises(error) as info:
            _old(reader, path, **{option: value})
        assert str(info.value).startswith(f"{path}: {message}"), str(info.value)


@pytest.mark.parametrize("reader", [maps.read, drives.read, cycles.read])
def test_a_format_and_a_flat_keyword_together_is_an_error(tmp_path, reader):
    path = tmp_path / "x.csv"
    path.write_text("x\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # refused before any warning
        with pytest.raises(dhp.InputError, match=r"either as format=dhp.FileFormat\(\.\.\.\)"):
            reader(path, format=FileFormat(separator=";"), decimal=",")
        with pytest.raises(dhp.InputError, match=r"\(skip_rows=, columns=\), not both"):
            reader(path, format=FileFormat(), skip_rows=1, columns={"a": "t_s"})


@pytest.mark.parametrize("reader", [maps.read, drives.read, cycles.read])
def test_a_format_of_another_kind_and_unknown_keywords_are_refused(tmp_path, reader):
    path = tmp_path / "x.csv"
    path.write_text("x\n")
    with pytest.raises(dhp.InputError, match=r"^format: expected a dhp.FileFormat .*got dict"):
        reader(path, format={"separator": ";"})
    with pytest.raises(TypeError, match=r"read\(\) got an unexpected keyword argument 'sep'"):
        reader(path, sep=";")


# --- the command line ------------------------------------------------------------------------


def test_the_cli_builds_one_format_from_its_options(tmp_path, monkeypatch, capsys):
    seen = []

    def read(path, displacement=None, *, format=None):  # type: ignore[no-untyped-def]
        seen.append(format)
        raise dhp.MapError(f"{path}: stop here")

    monkeypatch.setattr(dhp.maps, "read", read)
    data = tmp_path / "x.csv"
    data.write_text("x\n")
    flags = ["--separator", "tab", "--decimal", ",", "--skip-rows", "2", "--encoding", "cp1252"]
    flags += ["--column", "Speed [rpm]=speed_rpm", "--column", "Remarks="]
    assert cli.main(["maps", str(data), "--out", str(tmp_path / "o"), *flags]) == 2
    assert seen == [
        FileFormat(
            separator="\t",
            decimal=",",
            skip_rows=2,
            encoding="cp1252",
            columns={"Speed [rpm]": "speed_rpm", "Remarks": None},
        )
    ]
    assert "stop here" in capsys.readouterr().err
    seen.clear()
    assert cli.main(["maps", str(data), "--out", str(tmp_path / "o")]) == 2
    assert seen == [FileFormat()]


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--skip-rows", "-1"], "dhp maps: --skip-rows: skip_rows= must be a whole number"),
        (["--separator", ";;"], "dhp maps: --separator: separator= must be one character"),
        (["--encoding", "klingon"], "dhp maps: --encoding: encoding= 'klingon' is not a known"),
        (
            ["--separator", ",", "--decimal", ","],
            "dhp maps: --decimal: decimal= and separator= are both ','",
        ),
    ],
)
def test_a_bad_file_option_is_named_by_its_flag(tmp_path, capsys, flags, message):
    data = tmp_path / "x.csv"
    data.write_text("x\n")
    assert cli.main(["maps", str(data), "--out", str(tmp_path / "o"), *flags]) == 2
    assert capsys.readouterr().err.startswith(message)


def test_the_study_passes_its_cycle_format(tmp_path, monkeypatch):
    seen = []

    def read(path, interpolation="step", *, format=None):  # type: ignore[no-untyped-def]
        seen.append(format)
        raise dhp.InputError(f"{path}: stop here")

    monkeypatch.setattr(dhp.cycles, "read", read)
    argv = ["study", "--quasi-static", "--out", str(tmp_path / "o"), "--cycle", "c.csv"]
    assert cli.main([*argv, "--cycle-separator", ";", "--cycle-column", "Zeit [s]=t_s"]) == 2
    assert seen == [FileFormat(separator=";", columns={"Zeit [s]": "t_s"})]


def test_no_flat_file_keyword_in_the_docs_examples_or_readme():
    root = Path(dhp.__file__).resolve().parents[2]
    if not (root / "docs").is_dir():
        pytest.skip("not a source checkout")
    # A flat keyword directly in a reader's call (not inside a FileFormat).
    old = re.compile(r"\bread\([^()]*\b(separator|decimal|skip_rows|encoding|columns)=", re.S)
    offenders = []
    for path in [
        root / "README.md",
        *(root / "docs").rglob("*.md"),
        *(root / "examples").glob("*.py"),
    ]:
        text = path.read_text(encoding="utf-8")
        for match in old.finditer(text):
            line = text.count("\n", 0, match.start()) + 1
            offenders.append(f"{path.relative_to(root)}:{line}: {match.group(1)}=")
    assert offenders == []
    assert old.search('maps.read("x.csv", separator=";")')  # the scan finds the old form
    assert not old.search('maps.read("x.csv", format=dhp.FileFormat(separator=";"))')
