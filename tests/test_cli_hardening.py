"""The command line, hardened (issue 14): strict sweep configurations, output folders
checked at the door, Ctrl-C, a sweep that announces itself and shows progress,
``--version`` and the file options of the readers.

Each class is tried with several members, not only the issue's examples; every refusal
must be one line on stderr, ``dhp <command>: ...``, with exit status 2 (130 for Ctrl-C).
"""

from __future__ import annotations

import io
import os
import shlex
import subprocess
import sys
import textwrap
from pathlib import Path

import polars as pl
import pytest

import dhp
from dhp import _cli_sweep as sweep_cli
from dhp import _config, cli, cycles, synth
from dhp import units as u

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "sweep.toml"
SMALL = '[designs]\nfamily = "list"\ndesigns_cc = [[4, 8], [2, 4, 8], [5.5, 8]]\n'

pytestmark = pytest.mark.skipif(sys.version_info < (3, 11), reason="tomllib")


def _toml(tmp_path: Path, text: str, name: str = "sweep.toml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def _read(tmp_path: Path, text: str) -> _config.SweepConfig:
    return _config.read_sweep(_toml(tmp_path, text))


def _one_line(err: str, prefix: str) -> str:
    """The single line of stderr, checked to start with `prefix`."""
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(prefix), err
    assert "Traceback" not in err
    return lines[0]


# --- 1. strict sweep configurations --------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "count"),
    [
        (
            EXAMPLE.read_text(),
            len(
                dhp.sweep.grid(
                    [2, 3, 4, 5.5, 6, 8, 10, 12, 14], [2, 3, 4], min_total_cc=12, max_total_cc=30
                )
            ),
        ),
        ("[designs]\nsizes_cc = [4, 8]\n", 4),  # grid by default, n = 3 by default
        ("[designs]\nsizes_cc = 4\nn = 2\n", 1),  # a number is a list of one
        ('[designs]\nfamily = "grid"\nsizes_cc = [2, 4]\nn = [1, 2.0]\nmax_total_cc = 6\n', 4),
        ('[designs]\nfamily = "grid"\nsizes_cc = [2, 4]\nn = 2\nmin_total_cc = 6\n', 2),
        (SMALL, 3),
        ('[designs]\nfamily = "binary"\nsmallest_cc = 2\nn = [2, 3]\n', 2),
        ('[designs]\nfamily = "equal"\ntotal_cc = 12\n', 1),
        ('[designs]\nfamily = "geometric"\nratio = 1.5\ntotal_cc = 20\nn = [2, 3, 4]\n', 3),
        (SMALL + '[cycle]\nsource = "paper"\n[loads]\npressures_mpa = 15\n', 3),
        (SMALL + "[pump]\nspeed_range_rpm = [600, 1800.5]\nfamily = ['azpw-8']\n", 3),
    ],
)
def test_valid_configurations_stay_valid(tmp_path, text, count):
    config = _read(tmp_path, text)
    assert len(config.designs) == count
    assert all(x > 0 for d in config.designs for x in d)
    assert config.load_pressures and all(p > 1e6 for p in config.load_pressures)
    assert 0 < config.speed_range[0] < config.speed_range[1]


def test_defaults_and_si_units(tmp_path):
    config = _read(tmp_path, SMALL)
    assert config.load_pressures == [10e6, 20e6]
    assert config.speed_range == pytest.approx((u.rpm(500), u.rpm(1700)))
    assert config.family == ["azpw-4", "azpw-5.5", "azpw-8"]
    assert config.cycle.path is None and config.cycle.load().name == "paper"
    assert config.designs[0] == pytest.approx((u.cc_per_rev(4), u.cc_per_rev(8)))


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        # unknown sections: the nearest valid name
        ("[cycels]\nsource = 'paper'\n", "unknown section [cycels]; did you mean [cycle"),
        ("[cycles]\nsource = 'paper'\n", "'cycles' must be an array of tables ([[cycles]])"),
        ("[design]\nsizes_cc = [4]\n", "did you mean [designs]?"),
        ("[load]\npressures_mpa = [10]\n", "did you mean [loads]?"),
        ("[pumps]\nfamily = ['azpw-4']\n", "did you mean [pump]?"),
        ("[output]\nfolder = 'x'\n", "unknown section [output] (sections: designs, cycle"),
        ("[[cylce]]\nsource = 'paper'\n", "did you mean [cycle"),
        # unknown keys: the nearest valid key
        (
            "[loads]\npressure_mpa = [10]\n",
            "[loads] unknown key 'pressure_mpa'; did you mean 'pressures_mpa'?",
        ),
        ("[pump]\nspeed_range = [500, 1700]\n", "did you mean 'speed_range_rpm'?"),
        ("[designs]\nsize_cc = [4]\n", "[designs] unknown key 'size_cc'; did you mean 'sizes_cc'?"),
        ("[designs]\nfamilly = 'grid'\n", "did you mean 'family'?"),
        ("[cycle]\nsources = 'paper'\n", "did you mean 'source'?"),
        ("[cycle]\nseperator = ';'\n", "did you mean 'separator'?"),
        ("[pump]\nbogus = 1\n", "[pump] unknown key 'bogus' (keys: speed_range_rpm, family)"),
        # a known key in the wrong place
        ("[pump]\npressures_mpa = [10]\n", "'pressures_mpa' belongs in [loads]"),
        ("pressures_mpa = [10]\n", "'pressures_mpa' belongs in a [loads] table"),
        ("title = 'my sweep'\n", "unknown key 'title'"),
        # a section that is not a table
        ("designs = 3\n", "'designs' must be a table ([designs]), got 3 (an integer)"),
        ("designs = [[4, 8]]\n", "'designs' must be a table"),
        ("[[loads]]\npressures_mpa = 10\n", "'loads' must be a table"),
    ],
)
def test_unknown_names_are_errors_that_suggest_the_valid_one(tmp_path, text, expected):
    if text.startswith(("designs", "[designs]")):
        whole = text  # the designs section itself is tried
    elif text.startswith("["):
        whole = SMALL + text
    else:
        whole = text + SMALL  # top-level keys come before any table
    with pytest.raises(dhp.InputError) as info:
        _read(tmp_path, whole)
    assert expected in str(info.value)
    assert str(info.value).startswith(str(tmp_path / "sweep.toml") + ": ")


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            '[designs]\nsizes_cc = [4, 8]\nn = "3"\n',
            "[designs] 'n' must be an integer or a non-empty list of integers, got '3' (a string)",
        ),
        ("[designs]\nsizes_cc = [4, 8]\nn = 2.5\n", "'n' must be an integer"),
        ('[designs]\nsizes_cc = [4, 8]\nn = [2, "3"]\n', "'3' (a string) in it is not"),
        (
            '[designs]\nsizes_cc = "2,4,8"\n',
            "'sizes_cc' must be a number or a non-empty list of numbers, got '2,4,8' (a string)",
        ),
        ("[designs]\nsizes_cc = [4, true]\n", "True (a boolean) in it is not"),
        ("[designs]\nsizes_cc = [4, nan]\n", "'sizes_cc' must be a number"),
        (
            "[designs]\nsizes_cc = [4, 8]\nmax_total_cc = '20'\n",
            "'max_total_cc' must be a finite number, got '20' (a string)",
        ),
        ("[designs]\nfamily = 3\n", "'family' must be a string, got 3 (an integer)"),
        (
            "[designs]\nfamily = 'list'\ndesigns_cc = [4, 8]\n",
            "'designs_cc' must be a non-empty list of non-empty lists of numbers",
        ),
        ("[designs]\nfamily = 'list'\ndesigns_cc = [[4, '8']]\n", "'8' (a string) in it is not"),
        (
            "[designs]\nfamily = 'binary'\nsmallest_cc = [2]\n",
            "'smallest_cc' must be a finite number, got [2] (a list)",
        ),
        ("[designs]\nfamily = 'equal'\ntotal_cc = '12'\n", "'total_cc' must be a finite number"),
        (SMALL + "[loads]\npressures_mpa = true\n", "'pressures_mpa' must be a number"),
        (SMALL + "[loads]\npressures_mpa = {a = 1}\n", "got {'a': 1} (a table)"),
        (
            SMALL + "[pump]\nspeed_range_rpm = 500\n",
            "'speed_range_rpm' must be a list of two numbers, [low, high], got 500 (an integer)",
        ),
        (SMALL + "[pump]\nspeed_range_rpm = [500, 1000, 1700]\n", "list of two numbers"),
        (
            SMALL + "[pump]\nfamily = 'azpw-4'\n",
            "'family' must be a non-empty list of strings, got 'azpw-4' (a string)",
        ),
        (SMALL + "[pump]\nfamily = ['azpw-4', 8]\n", "8 (an integer) in it is not"),
        (SMALL + "[cycle]\nsource = 1\n", "'source' must be a string"),
        (SMALL + "[cycle]\nsource = 'c.csv'\nskip_rows = '2'\n", "'skip_rows' must be an integer"),
        (
            SMALL + "[cycle]\nsource = 'c.csv'\ncolumns = {a = 1}\n",
            "'columns' must be a table of the file's headers to dhp names",
        ),
        (SMALL + "[cycle]\nsource = 'c.csv'\ncolumns = ['t_s']\n", "'columns' must be a table"),
    ],
)
def test_wrong_types_name_the_key_the_value_and_the_type(tmp_path, text, expected):
    with pytest.raises(dhp.InputError) as info:
        _read(tmp_path, text)
    assert expected in str(info.value)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("[designs]\nsizes_cc = []\n", "'sizes_cc' must be a number or a non-empty list"),
        ("[designs]\nsizes_cc = [4, 8]\nn = []\n", "'n' must be an integer or a non-empty"),
        ("[designs]\nfamily = 'list'\ndesigns_cc = []\n", "non-empty list of non-empty lists"),
        ("[designs]\nfamily = 'list'\ndesigns_cc = [[]]\n", "non-empty list of non-empty lists"),
        (
            "[designs]\nsizes_cc = [4, 8]\nmin_total_cc = 30\nmax_total_cc = 12\n",
            "min_total_cc 30 is above max_total_cc 12",
        ),
        ("[designs]\nsizes_cc = [4, 8]\nmax_total_cc = 5\n", "gives no designs"),
        ("[designs]\nsizes_cc = [4, 8]\nn = 2\nmin_total_cc = 17\n", "gives no designs"),
        ("[designs]\nsizes_cc = [4, 8]\nn = 0\n", "'n' must be at least 1"),
        ("[designs]\nsizes_cc = [4, -8]\n", "every size in 'sizes_cc' must be positive"),
        ("[designs]\nfamily = 'list'\ndesigns_cc = [[4, 0]]\n", "designs_cc[0] must be positive"),
        ("[designs]\nfamily = 'binary'\nsmallest_cc = 0\n", "'smallest_cc' must be positive"),
        ("[designs]\nfamily = 'geometric'\nratio = -2\ntotal_cc = 9\n", "'ratio' must be positive"),
        ("[designs]\nfamily = 'equal'\ntotal_cc = 0\n", "'total_cc' must be positive"),
        ("", "[designs] family 'grid' needs 'sizes_cc'"),
        ("[designs]\nfamily = 'geometric'\nratio = 2\n", "needs 'total_cc'"),
        (
            "[designs]\nfamily = 'grids'\n",
            "is not one of grid, list, binary, equal, geometric; did you mean 'grid'?",
        ),
        (
            "[designs]\nsizes_cc = [4]\nratio = 2\n",
            "family 'grid' does not read 'ratio' (it is for geometric",
        ),
        ("[designs]\nfamily = 'list'\ndesigns_cc = [[4]]\nn = 2\n", "does not read 'n'"),
        (SMALL + "[loads]\npressures_mpa = [10, -20]\n", "must be positive (MPa), got -20"),
        (SMALL + "[loads]\npressures_mpa = [0]\n", "must be positive"),
        (SMALL + "[pump]\nspeed_range_rpm = [1700, 500]\n", "0 < low < high"),
        (SMALL + "[pump]\nspeed_range_rpm = [0, 500]\n", "0 < low < high"),
        (SMALL + "[cycle]\nseparator = ';'\n", "only for a cycle file"),
    ],
)
def test_empty_design_sets_and_impossible_values_are_errors(tmp_path, text, expected):
    with pytest.raises(dhp.InputError) as info:
        _read(tmp_path, text)
    assert expected in str(info.value)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("[cycels]\nsource = 'paper'\n", "did you mean [cycle"),
        ("[loads]\npressure_mpa = [10]\n", "did you mean 'pressures_mpa'?"),
        ('[designs]\nsizes_cc = [4, 8]\nn = "3"\n', "got '3' (a string)"),
        ("[designs]\nsizes_cc = [4, 8]\nmax_total_cc = 2\n", "gives no designs"),
        ("designs = [", "not valid TOML"),
    ],
)
def test_cli_prints_config_errors_as_one_line_and_exits_2(tmp_path, capsys, text, expected):
    config = _toml(tmp_path, SMALL + text if text.startswith("[cycels]") else text)
    out = tmp_path / "out"
    assert cli.main(["sweep", str(config), "--out", str(out)]) == 2
    captured = capsys.readouterr()
    line = _one_line(captured.err, f"dhp sweep: {config}: ")
    assert expected in line
    assert captured.out == ""
    assert not out.exists()  # refused before anything was written


def test_cli_config_files_that_cannot_be_read(tmp_path, capsys):
    cases = {
        tmp_path / "missing.toml": "no such sweep configuration",
        tmp_path: "is a folder",
    }
    latin = tmp_path / "latin.toml"
    latin.write_bytes(b"# Gr\xf6\xdfe\n" + SMALL.encode())
    cases[latin] = "not UTF-8"
    for path, expected in cases.items():
        assert cli.main(["sweep", str(path), "--out", str(tmp_path / "o")]) == 2
        assert expected in _one_line(capsys.readouterr().err, f"dhp sweep: {path}: ")


def test_a_family_member_that_is_not_a_fixed_unit_names_the_config(tmp_path, capsys):
    for family, expected in (("a10vo-28", "a fixed unit is needed"), ("nope", "neither")):
        config = _toml(tmp_path, SMALL + f"[pump]\nfamily = ['{family}']\n")
        assert cli.main(["sweep", str(config), "--out", str(tmp_path / "o")]) == 2
        line = _one_line(capsys.readouterr().err, f"dhp sweep: {config}: [pump] family: ")
        assert expected in line


def test_the_example_names_every_section_and_key_of_the_schema():
    """examples/sweep.toml says it names every key dhp reads (in values or comments)."""
    text = EXAMPLE.read_text()
    for name, section in _config.SCHEMA.items():
        assert f"[{name}]" in text, name
        missing = [key for key in section.keys if key not in text]
        assert not missing, (name, missing)


def test_the_schema_is_explicit_and_has_one_place_for_arrays_of_tables():
    assert set(_config.SCHEMA) == {
        "designs",
        "cycle",
        "cycles",
        "sizing",
        "control",
        "drive",
        "loads",
        "pump",
    }
    assert [n for n, s in _config.SCHEMA.items() if s.many] == ["cycles"]
    every = {k for s in _config.SCHEMA.values() for k in s.keys}
    assert set(_config.DIALECT) <= set(_config.SCHEMA["cycle"].keys)
    assert set(_config.DIALECT) <= set(_config.SCHEMA["cycles"].keys)
    assert {k for keys in _config.FAMILIES.values() for k in keys} < every
    # The array of tables is read as a list, and its keys checked.
    found = _config.tables({"cycles": [{"source": "a"}, {"source": "b"}]}, "x.toml")
    assert [t["source"] for t in found["cycles"]] == ["a", "b"]
    with pytest.raises(dhp.InputError, match=r"\[cycles\] unknown key 'weigth'"):
        _config.tables({"cycles": [{"source": "a", "weigth": 1}]}, "x.toml")
    with pytest.raises(dhp.InputError, match=r"array of tables \(\[\[cycles\]\]\)"):
        _config.tables({"cycles": {"source": "a"}}, "x.toml")


# --- 6. files as they come: the readers' options on the command line -----------------------

OWN = {
    "speed_rpm": "Speed [rpm]",
    "pressure_bar": "Pressure [bar]",
    "flow_lpm": "Flow [l/min]",
    "torque_nm": "Torque [Nm]",
    "displacement_cc_rev": "Displacement [cm3/rev]",
}


def test_maps_reads_a_data_sheet_export_with_the_reader_options(tmp_path, capsys):
    frame = synth.table(synth.UNITS["azpw-4"])
    plain = tmp_path / "plain.csv"
    frame.write_csv(plain)
    sheet = tmp_path / "sheet.csv"
    text = frame.rename(OWN).write_csv(separator=";").replace(".", ",")
    sheet.write_text("Data sheet AZPW 4 cm3/rev\nexported 2026-12-01\n" + text)
    assert cli.main(["maps", str(plain), "--out", str(tmp_path / "a")]) == 0
    columns = [f"--column={v}={k}" for k, v in OWN.items()]
    argv = ["maps", str(sheet), "--out", str(tmp_path / "b"), "--skip-rows", "2"]
    assert cli.main([*argv, "--separator", ";", "--decimal", ",", *columns]) == 0
    capsys.readouterr()
    a = pl.read_csv(tmp_path / "a" / "maps.csv").drop("unit")
    b = pl.read_csv(tmp_path / "b" / "maps.csv").drop("unit")
    assert a.equals(b)
    # Without the mapping the reader says what to pass; the CLI shows it on one line.
    assert cli.main([*argv, "--out", str(tmp_path / "c")]) == 2
    line = _one_line(capsys.readouterr().err, "dhp maps: ")
    assert "sheet.csv" in line


@pytest.mark.parametrize(
    ("flags", "options"),
    [
        (["--separator", "tab"], {"separator": "\t"}),
        (["--separator", "\\t", "--decimal", "."], {"separator": "\t", "decimal": "."}),
        (["--skip-rows", "3", "--encoding", "cp1252"], {"skip_rows": 3, "encoding": "cp1252"}),
        (
            ["--column", "Speed [rpm]=speed_rpm", "--column", "Remarks="],
            {"columns": {"Speed [rpm]": "speed_rpm", "Remarks": None}},
        ),
        (["--column", "a=b=speed_rpm"], {"columns": {"a=b": "speed_rpm"}}),
        ([], {}),
    ],
)
def test_maps_passes_the_file_options_straight_to_the_reader(tmp_path, monkeypatch, flags, options):
    seen = []

    def read(path, displacement=None, **kwargs):
        seen.append(kwargs)
        raise dhp.MapError(f"{path}: stop here")

    monkeypatch.setattr(dhp.maps, "read", read)
    data = tmp_path / "x.csv"
    data.write_text("x\n")
    assert cli.main(["maps", str(data), "--out", str(tmp_path / "o"), *flags]) == 2
    assert seen == [options]


@pytest.mark.parametrize(
    ("flags", "options"),
    [
        (["--cycle-separator", ";", "--cycle-decimal", ","], {"separator": ";", "decimal": ","}),
        (["--cycle-skip-rows", "1"], {"skip_rows": 1}),
        (
            ["--cycle-column", "Time [s]=t_s", "--cycle-column", "Q [l/min]=flow_lpm"],
            {"columns": {"Time [s]": "t_s", "Q [l/min]": "flow_lpm"}},
        ),
        (["--cycle-encoding", "latin-1"], {"encoding": "latin-1"}),
    ],
)
def test_study_passes_the_cycle_file_options_to_the_reader(
    tmp_path, monkeypatch, capsys, flags, options
):
    seen = []

    def read(path, interpolation="step", **kwargs):
        seen.append(kwargs)
        raise dhp.InputError(f"{path}: stop here")

    monkeypatch.setattr(dhp.cycles, "read", read)
    argv = ["study", "--quasi-static", "--out", str(tmp_path / "o"), "--cycle", "c.csv", *flags]
    assert cli.main(argv) == 2
    assert seen == [options]
    assert "stop here" in _one_line(capsys.readouterr().err, "dhp study: ")
    # The options without a cycle file are an error, not ignored.
    assert cli.main(["study", "--out", str(tmp_path / "o"), *flags]) == 2
    line = _one_line(capsys.readouterr().err, "dhp study: --cycle-")
    assert line.endswith("only with --cycle FILE")
    assert all(f"{flag}" in line for flag in flags if flag.startswith("--cycle-"))


def test_a_column_option_without_equals_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["maps", "x.csv", "--column", "Speed [rpm]"])
    assert info.value.code == 2
    assert "HEADER=NAME" in capsys.readouterr().err


def _european_cycle(tmp_path: Path) -> None:
    frame = cycles.paper().frame()
    plain = tmp_path / "plain.csv"
    frame.write_csv(plain)
    own = frame.rename({"t_s": "Zeit [s]", "flow_lpm": "Volumenstrom [l/min]"})
    euro = tmp_path / "euro.csv"
    euro.write_text("Messung 7\n" + own.write_csv(separator=";").replace(".", ","))


def test_a_sweep_cycle_file_is_read_with_the_config_dialect(tmp_path, capsys):
    _european_cycle(tmp_path)  # plain.csv and euro.csv
    a = _toml(tmp_path, SMALL + "[cycle]\nsource = 'plain.csv'\n", "a.toml")
    b = _toml(
        tmp_path,
        SMALL
        + "[cycle]\nsource = 'euro.csv'\nseparator = ';'\ndecimal = ','\nskip_rows = 1\n"
        + 'columns = {"Zeit [s]" = "t_s", "Volumenstrom [l/min]" = "flow_lpm"}\n',
        "b.toml",
    )
    assert _config.read_sweep(b).cycle.options == {
        "separator": ";",
        "decimal": ",",
        "skip_rows": 1,
        "columns": {"Zeit [s]": "t_s", "Volumenstrom [l/min]": "flow_lpm"},
    }
    for config in (a, b):
        assert cli.main(["sweep", str(config), "--out", str(tmp_path / config.stem), "-q"]) == 0
    capsys.readouterr()
    ra = pl.read_parquet(tmp_path / "a" / "*.parquet").drop("cycle")
    rb = pl.read_parquet(tmp_path / "b" / "*.parquet").drop("cycle")
    assert ra.equals(rb)
    # The same file without its dialect is refused by the reader, naming the file.
    c = _toml(tmp_path, SMALL + "[cycle]\nsource = 'euro.csv'\n", "c.toml")
    assert cli.main(["sweep", str(c), "--out", str(tmp_path / "c")]) == 2
    assert "euro.csv" in _one_line(capsys.readouterr().err, "dhp sweep: ")


# --- 2. output folders ---------------------------------------------------------------------


def _argv(command: str, out: Path, tmp_path: Path) -> list[str]:
    if command == "sweep":
        return ["sweep", str(_toml(tmp_path, SMALL)), "--out", str(out)]
    if command == "maps":
        return ["maps", "azpw-4", "--out", str(out)]
    return ["study", "--quasi-static", "--out", str(out)]


WRITERS = ["study", "sweep", "maps"]


@pytest.mark.parametrize("command", WRITERS)
def test_out_a_file_or_inside_a_file_is_one_line(tmp_path, capsys, command):
    file = tmp_path / "a-file"
    file.write_text("x")
    cases = {
        file: "is a file, not a folder",
        file / "sub": f"{file} is a file, so no folder can be made inside it",
        file / "sub" / "deeper": f"{file} is a file, so no folder",
    }
    for out, expected in cases.items():
        assert cli.main(_argv(command, out, tmp_path)) == 2
        line = _one_line(capsys.readouterr().err, f"dhp {command}: --out {out}: ")
        assert expected in line
    assert file.read_text() == "x"


@pytest.mark.parametrize("command", WRITERS)
def test_out_a_folder_that_cannot_be_written_is_one_line(tmp_path, capsys, monkeypatch, command):
    import tempfile

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    for out, where in (
        (tmp_path, "the folder"),
        (tmp_path / "new" / "sub", f"its parent {tmp_path}"),
    ):
        assert cli.main(_argv(command, out, tmp_path)) == 2
        line = _one_line(capsys.readouterr().err, f"dhp {command}: --out {out}: ")
        assert f"{where} cannot be written (Permission denied)" in line


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root writes anywhere")
def test_out_in_a_read_only_folder(tmp_path, capsys):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        for out in (locked, locked / "sub"):
            assert cli.main(["maps", "azpw-4", "--out", str(out)]) == 2
            assert "cannot be written" in _one_line(capsys.readouterr().err, "dhp maps: --out ")
    finally:
        locked.chmod(0o700)


def test_the_door_check_creates_nothing(tmp_path):
    target = tmp_path / "a" / "b" / "c"
    assert cli.check_output_folder(target) == target
    assert not (tmp_path / "a").exists()
    assert cli.check_output_folder(tmp_path) == tmp_path
    assert list(tmp_path.iterdir()) == []  # the probe file is gone


def test_a_write_failing_later_is_one_line_too(tmp_path, capsys, monkeypatch):
    def full(self, *args, **kwargs):
        raise OSError(28, "No space left on device", str(tmp_path / "o" / "maps.csv"))

    monkeypatch.setattr(pl.DataFrame, "write_csv", full)
    assert cli.main(["maps", "azpw-4", "--out", str(tmp_path / "o")]) == 2
    line = _one_line(capsys.readouterr().err, "dhp maps: ")
    assert line.endswith("maps.csv: No space left on device")


# --- 3. Ctrl-C -----------------------------------------------------------------------------


def _interrupt(*args, **kwargs):
    raise KeyboardInterrupt


@pytest.mark.parametrize(
    ("argv", "target", "name"),
    [
        (["point", "6", "10"], dhp.DigitalPump, "candidates"),
        (["point", "6", "10", "--vdp", "a10vo-28"], dhp.VariableDisplacementPump, "best"),
        (["maps", "azpw-4"], dhp.catalog, "load"),
        (["study", "--quasi-static"], None, "run"),
        (["study", "--cycle", "c.csv"], dhp.cycles, "read"),
    ],
)
def test_ctrl_c_ends_each_command_with_one_line_and_130(
    tmp_path, capsys, monkeypatch, argv, target, name
):
    import dhp.study

    monkeypatch.setattr(dhp.study if target is None else target, name, _interrupt)
    if argv[0] != "point":
        argv = [*argv, "--out", str(tmp_path / "o")]
    assert cli.main(argv) == 130
    captured = capsys.readouterr()
    assert captured.err == f"dhp {argv[0]}: interrupted\n"


@pytest.mark.parametrize(
    ("extra", "resume"),
    [
        ([], []),
        (["--chunk-size", "2"], ["--chunk-size", "2"]),
        (
            ["--chunk-size", "1", "--verify", "1", "--quiet"],
            ["--chunk-size", "1", "--verify", "1", "--quiet"],
        ),
    ],
)
def test_ctrl_c_in_a_sweep_says_the_command_that_resumes_it(
    tmp_path, capsys, monkeypatch, extra, resume
):
    config = _toml(tmp_path, SMALL, "my sweep.toml")  # a space, quoted in the hint
    out = tmp_path / "results"
    monkeypatch.setattr(dhp.sweep, "run", _interrupt)
    assert cli.main(["sweep", str(config), "--out", str(out), *extra]) == 130
    line = _one_line(capsys.readouterr().err, "dhp sweep: interrupted; ")
    command = shlex.join(["dhp", "sweep", str(config), "--out", str(out), *resume])
    assert line.endswith(f"resume with: {command}")
    assert f"kept in {out}" in line


def test_ctrl_c_during_the_estimate_and_mid_sweep_then_the_hint_resumes(
    tmp_path, capsys, monkeypatch
):
    config = _toml(tmp_path, "[designs]\nsizes_cc = [2, 4, 5.5, 8]\nn = [1, 2]\n")
    out = tmp_path / "results"
    monkeypatch.setattr(sweep_cli, "estimate_seconds", _interrupt)
    assert cli.main(["sweep", str(config), "--out", str(out), "--chunk-size", "3"]) == 130
    _one_line(capsys.readouterr().err, "dhp sweep: interrupted; the finished chunks are kept")
    monkeypatch.undo()

    calls = []

    def stop_after_two_chunks(self, done, of):
        calls.append(done)
        if len(calls) == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(sweep_cli.Progress, "__call__", stop_after_two_chunks)
    assert cli.main(["sweep", str(config), "--out", str(out), "--chunk-size", "3"]) == 130
    line = capsys.readouterr().err.splitlines()[-1]
    assert line.startswith("dhp sweep: interrupted; ")
    assert len(list(out.glob("chunk-*.parquet"))) == 2
    monkeypatch.undo()
    words = shlex.split(line.split("resume with: ", 1)[1])
    assert words[:2] == ["dhp", "sweep"]
    assert cli.main(words[1:]) == 0
    err = capsys.readouterr().err
    assert "finished chunks in" in err and "are reused" in err
    frame = pl.read_parquet(out / "chunk-*.parquet")
    assert frame["design_id"].n_unique() == 14 and frame.height == 28


# --- 4. a sweep announces itself, shows progress, and --quiet silences both ----------------


def test_a_sweep_announces_designs_loads_and_an_estimate(tmp_path, capsys):
    config = _toml(tmp_path, SMALL + "[loads]\npressures_mpa = [10, 15, 20]\n")
    assert cli.main(["sweep", str(config), "--out", str(tmp_path / "o")]) == 0
    captured = capsys.readouterr()
    line = _one_line(captured.err, "dhp sweep: 3 designs × 3 loads on cycle 'paper' (9 scores)")
    assert "about" in line and "timed on 3 designs" in line
    assert "3 designs × 3 loads" in captured.out


def test_quiet_prints_nothing_on_stderr(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(sweep_cli, "PROGRESS_DELAY", 0.0)
    config = _toml(tmp_path, SMALL)
    assert cli.main(["sweep", str(config), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    assert "3 designs × 2 loads" in captured.out


def test_progress_lines_per_chunk_without_a_terminal(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(sweep_cli, "PROGRESS_DELAY", 0.0)
    monkeypatch.setattr(sweep_cli, "PROGRESS_INTERVAL", 0.0)
    config = _toml(tmp_path, "[designs]\nsizes_cc = [2, 4, 8]\nn = 2\n")  # 6 designs
    assert cli.main(["sweep", str(config), "--out", str(tmp_path / "o"), "--chunk-size", "2"]) == 0
    lines = capsys.readouterr().err.splitlines()
    assert lines[0].startswith("dhp sweep: 6 designs × 2 loads")
    assert [ln.split(" designs")[0] for ln in lines[1:]] == [
        "dhp sweep: 2/6",
        "dhp sweep: 4/6",
        "dhp sweep: 6/6",
    ]
    assert "\r" not in "".join(lines)


class _Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize("steps", [[1.0, 2.5, 5.0, 12.0, 30.0, 31.0, 31.5], [0.5, 1.0, 60.0]])
def test_progress_without_a_terminal_is_periodic_and_quiet_at_first(steps):
    clock, stream = _Clock(), io.StringIO()
    progress = sweep_cli.Progress(
        "dhp sweep", "designs", stream, delay=3.0, interval=10.0, clock=clock
    )
    shown = []
    for k, t in enumerate(steps, 1):
        clock.now = 100.0 + t
        before = stream.getvalue().count("\n")
        progress(k, len(steps))
        if stream.getvalue().count("\n") > before:
            shown.append(t)
    progress.close()
    # Nothing before the delay; then at most one line per interval, and always the last.
    assert all(t >= 3.0 for t in shown)
    assert all(b - a >= 10.0 for a, b in zip(shown[:-1], shown[:-1][1:], strict=False))
    assert shown[-1] == steps[-1]
    assert all(ln.startswith("dhp sweep: ") for ln in stream.getvalue().splitlines())
    assert f"{len(steps)}/{len(steps)} designs (100 %)" in stream.getvalue()


def test_progress_on_a_terminal_rewrites_one_line():
    clock, stream = _Clock(), _Terminal()
    progress = sweep_cli.Progress(
        "dhp sweep", "designs", stream, delay=1.0, interval=10.0, clock=clock
    )
    for k in range(1, 6):
        clock.now = 100.0 + k
        progress(k * 10, 50)
    progress.close()
    text = stream.getvalue()
    assert text.count("\r") == 5 and text.endswith("\n") and text.count("\n") == 1
    assert "[" + "#" * 30 + "]" in text and "50/50 designs" in text
    # Time counts from start(): a late start delays the first line and sets the rate.
    late = sweep_cli.Progress("dhp sweep", "designs", io.StringIO(), delay=1.0, clock=clock)
    clock.now += 100.0
    late.start()
    clock.now += 0.5
    late(1, 4)
    assert late.stream.getvalue() == ""
    clock.now += 1.5
    late(60, 120)
    assert "60/120 designs (50 %), 1,800/min, 2.0 s left" in late.stream.getvalue()
    quiet = sweep_cli.Progress("dhp sweep", "designs", _Terminal(), delay=5.0, clock=clock)
    quiet(1, 2)
    quiet.close()
    assert quiet.stream.getvalue() == ""


@pytest.mark.parametrize("n", [0, 1, 7, 200, 201, 5000])
def test_the_estimate_times_a_sample_and_extrapolates(n):
    designs = [(float(k + 1),) for k in range(n)]
    clock = _Clock()
    calls = []

    def score(some):
        calls.append(len(some))
        clock.now += 0.002 * len(some)  # 2 ms a design

    seconds, timed = sweep_cli.estimate_seconds(designs, score, clock=clock)
    assert timed == min(200, n)
    assert calls == ([] if n == 0 else [1, min(200, n)])  # a warm-up, then the sample
    assert seconds == pytest.approx(0.002 * n)


@pytest.mark.parametrize(
    ("seconds", "text"),
    [
        (0.04, "0.0 s"),
        (3.2, "3.2 s"),
        (42.0, "42 s"),
        (600.0, "10.0 min"),
        (3 * 3600.0, "3.0 h"),
        (float("inf"), "unknown time"),
    ],
)
def test_durations_read_as_people_say_them(seconds, text):
    assert sweep_cli._duration(seconds) == text


# --- 5. --version --------------------------------------------------------------------------


def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out == f"dhp {dhp.__version__}\n"
    run = subprocess.run(
        [sys.executable, "-m", "dhp", "--version"],
        capture_output=True,
        text=True,
        timeout=60,
        env={**os.environ, "PYTHONPATH": str(Path(dhp.__file__).parents[1])},
    )
    assert run.returncode == 0 and run.stdout == f"dhp {dhp.__version__}\n"


# --- values outside the data, as the command line sees them --------------------------------


@pytest.mark.parametrize("pressure", ["250", "2500bar", "1e10pa", "60mpa"])
def test_point_far_beyond_the_data_is_one_line_naming_the_pressure(capsys, pressure):
    assert cli.main(["point", "10", pressure]) == 2
    line = _one_line(capsys.readouterr().err, "dhp point: p: ")
    assert "maps' data" in line


def test_study_with_bar_given_as_mpa_is_refused_before_anything_is_written(tmp_path, capsys):
    out = tmp_path / "study"
    assert cli.main(["study", "--quasi-static", "-q", "--pressures", "250", "--out", str(out)]) == 2
    line = _one_line(capsys.readouterr().err, "dhp study: load_pressure: ")
    assert "250" in line and "bar" in line
    assert not out.exists()


# --- a reader that goes away (dhp point ... | head -1) -------------------------------------


def _with_closed_stdout(argv: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    """``python -m dhp <argv>`` writing into a pipe nobody reads any more: the read end is
    closed before the command starts, so its first write meets a broken pipe (what
    ``| head -1`` does to the rest of the output, without the race)."""
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        return subprocess.run(
            [sys.executable, "-m", "dhp", *argv],
            stdout=write_end,
            stderr=subprocess.PIPE,
            text=True,
            timeout=300,
            cwd=cwd,
            env={**os.environ, "PYTHONPATH": str(Path(dhp.__file__).parents[1])},
        )
    finally:
        os.close(write_end)


@pytest.mark.parametrize(
    "argv",
    [["point", "6", "10"], ["point", "2lpm", "200bar", "--vdp", "a10vo-28"], ["--help"]],
)
def test_a_closed_pipe_ends_the_command_quietly_with_141(tmp_path, argv):
    run = _with_closed_stdout(argv, tmp_path)
    assert run.returncode == cli.EXIT_PIPE_CLOSED, run.stderr
    assert run.stderr == ""


def test_a_sweep_into_a_closed_pipe_keeps_its_results_and_says_nothing(tmp_path):
    config = _toml(tmp_path, SMALL)
    out = tmp_path / "results"
    run = _with_closed_stdout(["sweep", str(config), "--out", str(out), "-q"], tmp_path)
    assert run.returncode == cli.EXIT_PIPE_CLOSED, run.stderr
    assert run.stderr == ""
    assert pl.read_parquet(out / "chunk-*.parquet").height == 3 * 2  # designs × loads


def test_piped_into_head_there_is_no_traceback_and_no_message(tmp_path):
    """The case as typed (the pipe may or may not break before the output is written)."""
    python = shlex.quote(sys.executable)
    run = subprocess.run(
        ["bash", "-c", f"set -o pipefail; {python} -m dhp point 6 10 | head -1"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(Path(dhp.__file__).parents[1])},
    )
    assert run.returncode in (0, cli.EXIT_PIPE_CLOSED), run.stderr
    assert run.stdout.startswith("demand 6 L/min at 10 MPa") and run.stdout.count("\n") == 1
    assert run.stderr == ""


class _ClosedPipe(io.StringIO):
    def write(self, text: str) -> int:
        raise BrokenPipeError(32, "Broken pipe")


def test_a_closed_stdout_in_process_returns_141_and_leaves_the_streams(capsys, monkeypatch):
    closed = _ClosedPipe()
    monkeypatch.setattr(sys, "stdout", closed)
    assert cli.main(["point", "6", "10"]) == cli.EXIT_PIPE_CLOSED
    assert sys.stdout is closed  # main puts back the streams it watched
    assert capsys.readouterr().err == ""


def test_a_broken_pipe_elsewhere_stays_an_error(capsys, monkeypatch):
    """Only the output's own pipe is silent: one inside the work (a worker's connection)
    is reported as any OSError is."""

    def broken(*args, **kwargs):
        raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr(dhp.DigitalPump, "candidates", broken)
    assert cli.main(["point", "6", "10"]) == 2
    _one_line(capsys.readouterr().err, "dhp point: Broken pipe")
