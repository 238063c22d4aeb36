"""``dhp sweep`` on the command line (issue 14): a configuration's errors are one
line on stderr, ``dhp sweep: <file>: ...``, exit status 2, before anything is written;
a sweep announces its designs, loads and a time estimate, shows progress, and
``--quiet`` silences both; Ctrl-C says the command that resumes it.
"""

from __future__ import annotations

import io
import shlex

import polars as pl
import pytest

import dhp
from dhp import cli
from dhp.cli import sweep as sweep_cli
from tests.commands import NEEDS_TOMLLIB, SMALL, interrupt, one_line, write_toml

pytestmark = NEEDS_TOMLLIB


# --- a configuration's errors ------------------------------------------------------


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
    config = write_toml(tmp_path, SMALL + text if text.startswith("[cycels]") else text)
    out = tmp_path / "out"
    assert cli.main(["sweep", str(config), "--out", str(out)]) == 2
    captured = capsys.readouterr()
    line = one_line(captured.err, f"dhp sweep: {config}: ")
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
        assert expected in one_line(capsys.readouterr().err, f"dhp sweep: {path}: ")


def test_a_family_member_that_is_not_a_fixed_unit_names_the_config(tmp_path, capsys):
    for family, expected in (("a10vo-28", "a fixed unit is needed"), ("nope", "neither")):
        config = write_toml(tmp_path, SMALL + f"[pump]\nfamily = ['{family}']\n")
        assert cli.main(["sweep", str(config), "--out", str(tmp_path / "o")]) == 2
        line = one_line(capsys.readouterr().err, f"dhp sweep: {config}: [pump] family: ")
        assert expected in line


# --- a sweep announces itself, shows progress, and --quiet silences both -----------


def test_a_sweep_announces_designs_loads_and_an_estimate(tmp_path, capsys):
    config = write_toml(tmp_path, SMALL + "[loads]\npressures_mpa = [10, 15, 20]\n")
    assert cli.main(["sweep", str(config), "--out", str(tmp_path / "o")]) == 0
    captured = capsys.readouterr()
    line = one_line(captured.err, "dhp sweep: 3 designs × 3 loads on cycle 'paper' (9 scores)")
    assert "about" in line and "timed on 3 designs" in line
    assert "3 designs × 3 loads" in captured.out


def test_quiet_prints_nothing_on_stderr(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(sweep_cli, "PROGRESS_DELAY", 0.0)
    config = write_toml(tmp_path, SMALL)
    assert cli.main(["sweep", str(config), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    assert "3 designs × 2 loads" in captured.out


def test_no_progress_bar_without_a_terminal(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(sweep_cli, "PROGRESS_DELAY", 0.0)
    config = write_toml(tmp_path, "[designs]\nsizes_cc = [2, 4, 8]\nn = 2\n")  # 6 designs
    assert cli.main(["sweep", str(config), "--out", str(tmp_path / "o"), "--chunk-size", "2"]) == 0
    # The estimate is the one line: stderr is not a terminal, so tqdm draws no bar.
    one_line(capsys.readouterr().err, "dhp sweep: 6 designs × 2 loads")


class _Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_on_a_terminal_is_a_tqdm_bar_rewritten_in_place():
    stream = _Terminal()
    progress = sweep_cli.Progress("dhp sweep", "designs", stream, delay=0.0)
    progress.start(50)
    for k in range(1, 6):
        progress(k * 10, 50)
    progress.close()
    text = stream.getvalue()
    assert text.startswith("\r") and text.endswith("\n") and text.count("\n") == 1
    last = text.rsplit("\r", 1)[1]
    assert last.startswith("dhp sweep: 100%") and "50/50" in last and " designs/s]" in last
    # Without start(), the first report starts the bar; a total that changes is followed.
    late = sweep_cli.Progress("dhp sweep", "designs", _Terminal(), delay=0.0)
    late(1, 4)
    late(60, 120)
    late.close()
    assert "60/120" in late.stream.getvalue()


def test_progress_is_silent_before_its_delay_without_a_terminal_or_when_disabled():
    for stream, kwargs in [
        (_Terminal(), {"delay": 60.0}),  # a short run on a terminal
        (io.StringIO(), {"delay": 0.0}),  # a log file, a pipe
        (_Terminal(), {"delay": 0.0, "disable": True}),  # --quiet
    ]:
        progress = sweep_cli.Progress("dhp sweep", "designs", stream, **kwargs)
        progress.start(2)
        progress(1, 2)
        progress(2, 2)
        progress.close()
        assert stream.getvalue() == "", kwargs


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


# --- Ctrl-C, and the command that resumes ------------------------------------------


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
    config = write_toml(tmp_path, SMALL, "my sweep.toml")  # a space, quoted in the hint
    out = tmp_path / "results"
    monkeypatch.setattr(dhp.sweep, "run", interrupt)
    assert cli.main(["sweep", str(config), "--out", str(out), *extra]) == 130
    line = one_line(capsys.readouterr().err, "dhp sweep: interrupted; ")
    command = shlex.join(["dhp", "sweep", str(config), "--out", str(out), *resume])
    assert line.endswith(f"resume with: {command}")
    assert f"kept in {out}" in line


def test_ctrl_c_during_the_estimate_and_mid_sweep_then_the_hint_resumes(
    tmp_path, capsys, monkeypatch
):
    config = write_toml(tmp_path, "[designs]\nsizes_cc = [2, 4, 5.5, 8]\nn = [1, 2]\n")
    out = tmp_path / "results"
    monkeypatch.setattr(sweep_cli, "estimate_seconds", interrupt)
    assert cli.main(["sweep", str(config), "--out", str(out), "--chunk-size", "3"]) == 130
    one_line(capsys.readouterr().err, "dhp sweep: interrupted; the finished chunks are kept")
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


# --- the files are SI, what people read is in display units ----------------------------


def test_the_chunks_are_si_and_the_table_and_mix_csv_are_in_display_units(tmp_path, capsys):
    dhp.cycles.paper().scaled(0.5).frame().write_csv(tmp_path / "half.csv")
    config = write_toml(
        tmp_path,
        SMALL
        + '[[cycles]]\nsource = "paper"\nweight = 2\n[[cycles]]\nsource = "half.csv"\n'
        + "[loads]\npressures_mpa = [10]\n",
    )
    out = tmp_path / "o"
    assert cli.main(["sweep", str(config), "--out", str(out), "-q", "--verify", "1"]) == 0
    printed = capsys.readouterr().out
    for shown in ("displacements_cc", "load_pressure_mpa", "energy_in_kj", "flow_resolution_lpm"):
        assert shown in printed
    chunks = pl.read_parquet(out / "chunk-*.parquet").sort("design_id", "cycle")
    assert {"displacements_m3_rad", "load_pressure_pa", "energy_in_j"} <= set(chunks.columns)
    assert not {"displacements_cc", "load_mpa", "energy_in_kj"} & set(chunks.columns)
    assert chunks["load_pressure_pa"].to_list() == [10e6] * 6
    # mix.csv: the weighted sum of the chunks' rows, in kJ, MPa, L/min and cm³/rev.
    mix = pl.read_csv(out / "mix.csv")
    assert mix["displacements_cc"].to_list() == ["4.0 + 8.0", "2.0 + 4.0 + 8.0", "5.5 + 8.0"]
    assert mix["load_pressure_mpa"].to_list() == [10.0] * 3
    weights = chunks["cycle"].replace_strict({"paper": 2.0, "half": 1.0})
    mixed = chunks.with_columns(e=weights * pl.col("energy_in_j")).group_by(
        "design_id", maintain_order=True
    )
    expected = mixed.agg(pl.col("e").sum(), pl.col("flow_max_m3s").min())
    assert mix["energy_in_kj"].to_list() == pytest.approx((expected["e"] / 1e3).to_list())
    assert mix["flow_max_lpm"].to_list() == pytest.approx(
        dhp.units.to_lpm(expected["flow_max_m3s"].to_numpy()).tolist(), rel=1e-15
    )
    verified = pl.read_csv(out / "verify.csv")["displacements_cc"][0]  # "2 + 4 + 8"
    sizes = [[float(x) for x in d.split(" + ")] for d in mix["displacements_cc"]]
    assert [float(x) for x in verified.split(" + ")] in sizes
