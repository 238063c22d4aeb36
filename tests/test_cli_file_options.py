"""Files as they come, on the command line (issue 14): the readers' options
(``dhp maps --separator --decimal --skip-rows --encoding --column HEADER=NAME``,
``dhp study --cycle-separator ... --cycle-column ...`` and the same keys in a sweep's
``[cycle]`` table) make the one :class:`dhp.FileFormat` the readers of
``tests/test_files_dialects.py`` take.
"""

from __future__ import annotations

from pathlib import Path

import polars as pl
import pytest

import dhp
from dhp import cli, cycles, synth
from dhp.sweep import config as sweep_config
from tests.commands import NEEDS_TOMLLIB, SMALL, one_line, write_toml

pytestmark = NEEDS_TOMLLIB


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
    line = one_line(capsys.readouterr().err, "dhp maps: ")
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
    assert seen == [{"format": dhp.FileFormat(**options)}]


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
    assert seen == [{"format": dhp.FileFormat(**options)}]
    assert "stop here" in one_line(capsys.readouterr().err, "dhp study: ")
    # The options without a cycle file are an error, not ignored.
    assert cli.main(["study", "--out", str(tmp_path / "o"), *flags]) == 2
    line = one_line(capsys.readouterr().err, "dhp study: --cycle-")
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
    a = write_toml(tmp_path, SMALL + "[cycle]\nsource = 'plain.csv'\n", "a.toml")
    b = write_toml(
        tmp_path,
        SMALL
        + "[cycle]\nsource = 'euro.csv'\nseparator = ';'\ndecimal = ','\nskip_rows = 1\n"
        + 'columns = {"Zeit [s]" = "t_s", "Volumenstrom [l/min]" = "flow_lpm"}\n',
        "b.toml",
    )
    assert sweep_config.read_sweep(b).cycle.options == {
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
    c = write_toml(tmp_path, SMALL + "[cycle]\nsource = 'euro.csv'\n", "c.toml")
    assert cli.main(["sweep", str(c), "--out", str(tmp_path / "c")]) == 2
    assert "euro.csv" in one_line(capsys.readouterr().err, "dhp sweep: ")
