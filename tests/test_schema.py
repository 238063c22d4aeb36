"""Each output schema written once (issue 27): the summary's figures and the trace's
columns are defined in the core (dhp-core ``summary::FIGURES``,
``plant::TRACE_COLUMNS``); the binding's dicts, :class:`dhp.Summary`'s fields, the
frame's columns and the docs' tables are derived from them."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import polars as pl
import pytest

import dhp
from dhp import _dhp, catalog, cycles
from dhp.plant.simulation import TRACE_COLUMNS
from dhp.plant.summary import SUMMARY_FIGURES

ROOT = Path(__file__).resolve().parents[1]


def test_the_summary_type_is_written_from_the_core():
    if not (ROOT / "tools" / "schema.py").exists():
        pytest.skip("not a source checkout")
    done = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "schema.py"), "--check"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    names = [f.name for f in dataclasses.fields(dhp.Summary)]
    figures = [name for name, *_ in SUMMARY_FIGURES]
    assert names[: len(figures)] == figures
    assert names[len(figures) :] == ["time_by_status", "steps", "rejected_steps"]
    kinds = {name: kind for name, _, _, kind in SUMMARY_FIGURES}
    hints = {f.name: f.type for f in dataclasses.fields(dhp.Summary)}
    assert all(hints[n] == ("int" if kinds[n] == "count" else "float") for n in figures)
    assert len(set(figures)) == len(figures)
    assert all(unit and meaning for _, unit, meaning, _ in SUMMARY_FIGURES)


def test_every_figure_reaches_python_from_both_the_plant_and_the_scorer():
    pump = dhp.DigitalPump([dhp.FixedUnit.ideal(d) for d in (1e-6, 2e-6)])
    cycle = cycles.Cycle(np.array([0.0, 0.5, 1.0]), np.array([1e-4, 2e-4, 2e-4]))
    figures = {name for name, *_ in SUMMARY_FIGURES}
    for summary in (dhp.score(pump, cycle, 10e6), dhp.simulate(pump, cycle, 10e6).summary):
        values = summary.as_dict()
        assert figures <= set(values)
        assert isinstance(values["commutations"], int)
        assert all(np.isfinite(values[name]) for name in figures)


@pytest.mark.parametrize("kind", ["digital", "variable"])
def test_the_frame_has_the_cores_columns_in_its_order(kind):
    cycle = cycles.Cycle(np.array([0.0, 0.5]), np.array([1e-4, 1e-4]))
    if kind == "digital":
        pump: dhp.DigitalPump | dhp.VariableDisplacementPump = dhp.DigitalPump(
            [dhp.FixedUnit.ideal(d) for d in (1e-6, 2e-6)]
        )
    else:
        pump = dhp.VariableDisplacementPump(catalog.load("a10vo-28"))
    frame = dhp.simulate(pump, cycle, 10e6).frame
    expected = [n for n, _, _, pumps in TRACE_COLUMNS if pumps in ("both", kind)]
    if kind == "digital":
        expected += ["flow_unit_0", "flow_unit_1"]
        assert frame["active"].dtype == pl.UInt32
    assert frame.columns == expected
    assert len({n for n, *_ in TRACE_COLUMNS}) == len(TRACE_COLUMNS)


def test_the_docs_tables_are_the_cores():
    sys.path.insert(0, str(ROOT / "tools" / "docs"))
    try:
        import schema  # type: ignore[import-not-found]
    finally:
        sys.path.pop(0)
    page = schema.on_page_markdown("a\n<!-- schema: summary -->\nb\n<!-- schema: trace -->\n")
    for name, *_ in (*_dhp.summary_schema(), *_dhp.trace_schema()):
        assert f"| `{name}` |" in page
    assert "<!-- schema" not in page
