"""The examples in the docstrings run and say what they show (doctest)."""

from __future__ import annotations

import doctest
import importlib
import pkgutil
import re
from pathlib import Path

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
        "dhp.pump.digital",
        "dhp.pump.unit",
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


# The documentation site (mkdocs.yml, docs/): every page of the navigation exists, the
# getting-started page gives the README's commands as they are, and each public module
# has its reference page.

_ROOT = Path(__file__).resolve().parents[1]


def _nav_pages() -> list[str]:
    text = (_ROOT / "mkdocs.yml").read_text()
    nav = text[text.index("\nnav:") :]
    return re.findall(r"([\w./-]+\.md)\s*$", nav, flags=re.M)


def test_every_page_of_the_site_navigation_exists():
    pages = _nav_pages()
    assert len(pages) >= 20, pages
    missing = [p for p in pages if not (_ROOT / "docs" / p).is_file()]
    assert not missing, f"nav pages missing from docs/: {missing}"
    for kept in ("cycles.md", "switching.md", "fuzzing.md", "reliability.md"):
        assert kept in pages


def test_getting_started_gives_the_readme_commands_exactly():
    readme = (_ROOT / "README.md").read_text()
    commands = [b.strip() for b in re.findall(r"```bash\n(.*?)```", readme, flags=re.S)][:2]
    page = (_ROOT / "docs" / "getting-started.md").read_text()
    shown = [b.strip() for b in re.findall(r"```bash\n(.*?)```", page, flags=re.S)]
    assert shown == commands


def test_each_public_module_has_a_reference_page():
    pages = set(_nav_pages())
    documented = {
        m.group(1)
        for p in pages
        if p.startswith("reference/")
        for m in re.finditer(r"^::: (dhp[\w.]*)", (_ROOT / "docs" / p).read_text(), flags=re.M)
    }
    public = {f"dhp.{name}" for name in dhp.SUBMODULES if name != "cli"} | {"dhp"}
    assert public <= documented, f"no reference page: {sorted(public - documented)}"
