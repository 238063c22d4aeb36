"""The examples in the docstrings run and say what they show (doctest)."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import dhp

FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def _modules() -> list[str]:
    names = ["dhp"]
    for info in pkgutil.walk_packages(dhp.__path__, "dhp."):
        if info.name.rsplit(".", 1)[-1] != "__main__":
            names.append(info.name)
    return names


def _examples(name: str) -> list[doctest.DocTest]:
    module = importlib.import_module(name)
    tests = doctest.DocTestFinder(exclude_empty=True).find(module, name)
    return [t for t in tests if t.examples]


MODULES = [name for name in _modules() if _examples(name)]


def test_the_package_has_examples_to_run():
    # Units, catalog, pumps, units' immutability, sweeps, plots, the package itself.
    assert {
        "dhp",
        "dhp.units",
        "dhp.catalog",
        "dhp.pump",
        "dhp._unit",
        "dhp.sweep",
        "dhp.plot",
    } <= set(MODULES)
    assert sum(len(t.examples) for m in MODULES for t in _examples(m)) >= 30


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # an example that writes a file writes it here
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    for test in _examples(name):
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed in {name}"


def test_a_wrong_example_fails():
    parser = doctest.DocTestParser()
    test = parser.get_doctest(">>> 1 + 1\n3\n", {}, "wrong", "wrong.py", 0)
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    runner.run(test, out=lambda _: None)
    assert runner.summarize(verbose=False).failed == 1
