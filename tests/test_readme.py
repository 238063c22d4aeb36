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


def test_quick_start_snippets_run(tmp_path, monkeypatch):
    text = (ROOT / "README.md").read_text()
    start, end = text.index("## Quick start"), text.index("## Which design")
    code = "\n".join(re.findall(r"```python\n(.*?)```", text[start:end], flags=re.S))
    monkeypatch.chdir(tmp_path)  # savefig("p1.png") lands here
    exec(compile(code, "README.md", "exec"), {})
    assert (tmp_path / "p1.png").exists()
