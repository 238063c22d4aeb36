"""The hand-written stub of the compiled module matches it."""

from __future__ import annotations

import subprocess
import sys

import pytest


@pytest.mark.slow
def test_stub_matches_compiled_module():
    pytest.importorskip("mypy")
    run = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "dhp._dhp"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stdout + run.stderr


def test_package_is_typed():
    from importlib.resources import files

    assert files("dhp").joinpath("py.typed").is_file()
    assert files("dhp").joinpath("_dhp.pyi").is_file()
