"""What the command line's tests share: a small sweep configuration and the example, a
TOML file written from text, the one line a refusal prints on stderr, and a Ctrl-C."""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "sweep.toml"
SMALL = '[designs]\nfamily = "list"\ndesigns_cc = [[4, 8], [2, 4, 8], [5.5, 8]]\n'

#: For a module whose tests read a sweep configuration (TOML, read with tomllib).
NEEDS_TOMLLIB = pytest.mark.skipif(sys.version_info < (3, 11), reason="tomllib")


def write_toml(tmp_path: Path, text: str, name: str = "sweep.toml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def one_line(err: str, prefix: str) -> str:
    """The single line of stderr, checked to start with `prefix`."""
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(prefix), err
    assert "Traceback" not in err
    return lines[0]


def interrupt(*args, **kwargs):  # type: ignore[no-untyped-def]
    raise KeyboardInterrupt
