"""The README's set-up commands stay true."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    return [b.strip() for b in re.findall(r"```bash\n(.*?)```", text, flags=re.S)]


def test_ci_runs_exactly_the_readme_test_command():
    test_command = next(c for c in _commands() if "pytest" in c)
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert test_command in ci


def test_main_command_is_a_real_subcommand():
    main_command = _commands()[0]
    assert main_command.startswith("pip install . && dhp ")
    from dhp.cli import build_parser

    sub = main_command.split("&& dhp ")[1].split()
    build_parser().parse_args(sub)


def test_every_python_snippet_runs(tmp_path, monkeypatch):
    """Every ```python block of the README, in order, in one namespace (as a reader
    pastes them), the quick start's among them."""
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    start, end = text.index("## Quick start"), text.index("## Which design")
    assert re.findall(r"```python\n(.*?)```", text[start:end], flags=re.S), "no quick start"
    monkeypatch.chdir(tmp_path)  # savefig("p1.png") lands here
    namespace: dict[str, object] = {}
    for block in blocks:
        exec(compile(block, "README.md", "exec"), namespace)
    assert (tmp_path / "p1.png").exists()
    assert namespace["result"].summary.mean_eta_g > 0.5  # the simulation block ran


def test_pre_commit_runs_the_checks_ci_runs_before_the_tests():
    """Each check of the README's test command (all but installing and testing) is a
    pre-commit hook with the same command, and so is ``ruff format --check``."""
    test_command = next(c for c in _commands() if "pytest" in c)
    config = (ROOT / ".pre-commit-config.yaml").read_text()
    entries = {e.strip() for e in re.findall(r"^\s+entry:\s*(.+)$", config, flags=re.M)}
    checks = [
        step.strip().removesuffix(" .")
        for step in test_command.split("&&")
        if not step.strip().startswith(("pip ", "cargo test", "python -m pytest"))
    ]
    assert len(checks) >= 4, checks
    assert "ruff format --check" in entries
    missing = [c for c in checks if c not in entries]
    assert not missing, f"CI checks without a pre-commit hook: {missing}"
