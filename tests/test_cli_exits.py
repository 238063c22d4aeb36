"""How a command ends (issue 14): an ``--out`` that cannot be written is refused at
the door, one line ``dhp <command>: --out <path>: ...`` with exit status 2, creating
nothing; Ctrl-C ends every command with one line and 130; a closed output pipe
(``dhp point ... | head -1``) ends it quietly with 141.
"""

from __future__ import annotations

import io
import os
import shlex
import subprocess
import sys
from pathlib import Path

import polars as pl
import pytest

import dhp
from dhp import cli
from tests.commands import NEEDS_TOMLLIB, SMALL, interrupt, one_line, write_toml

pytestmark = NEEDS_TOMLLIB


# --- output folders ----------------------------------------------------------------


def _argv(command: str, out: Path, tmp_path: Path) -> list[str]:
    if command == "sweep":
        return ["sweep", str(write_toml(tmp_path, SMALL)), "--out", str(out)]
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
        line = one_line(capsys.readouterr().err, f"dhp {command}: --out {out}: ")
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
        line = one_line(capsys.readouterr().err, f"dhp {command}: --out {out}: ")
        assert f"{where} cannot be written (Permission denied)" in line


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root writes anywhere")
def test_out_in_a_read_only_folder(tmp_path, capsys):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        for out in (locked, locked / "sub"):
            assert cli.main(["maps", "azpw-4", "--out", str(out)]) == 2
            assert "cannot be written" in one_line(capsys.readouterr().err, "dhp maps: --out ")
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
    line = one_line(capsys.readouterr().err, "dhp maps: ")
    assert line.endswith("maps.csv: No space left on device")


# --- Ctrl-C ------------------------------------------------------------------------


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

    monkeypatch.setattr(dhp.study if target is None else target, name, interrupt)
    if argv[0] != "point":
        argv = [*argv, "--out", str(tmp_path / "o")]
    assert cli.main(argv) == 130
    captured = capsys.readouterr()
    assert captured.err == f"dhp {argv[0]}: interrupted\n"


# --- a reader that goes away (dhp point ... | head -1) -----------------------------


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
    config = write_toml(tmp_path, SMALL)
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
    one_line(capsys.readouterr().err, "dhp point: Broken pipe")
