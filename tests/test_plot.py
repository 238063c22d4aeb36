"""Figures draw their data (rendered and compared, not just counted), take ``ax=`` by
keyword, and plot what the core computes."""

from __future__ import annotations

import inspect

import numpy as np
import polars as pl
import pytest
from matplotlib.figure import Figure

import dhp
from dhp import cycles, plot, sweep
from dhp import units as u
from tests.figures import assert_drawn, ink_fraction, render


def test_assert_drawn_fails_on_blank_empty_and_hidden_figures():
    blank = Figure()
    blank.subplots()
    with pytest.raises(AssertionError, match="no data artists"):
        assert_drawn(blank)
    nan = Figure()
    nan.subplots().plot([np.nan, np.nan], [np.nan, np.nan])
    with pytest.raises(AssertionError, match="no finite data"):
        assert_drawn(nan)
    outside = Figure()
    a = outside.subplots()
    a.plot([0.0, 1.0], [0.0, 1.0])
    a.set(xlim=(5, 6), ylim=(5, 6))  # the data are off the view
    with pytest.raises(AssertionError, match="outside the view"):
        assert_drawn(outside)
    half = Figure()
    first, second = half.subplots(1, 2)
    first.plot([0.0, 1.0], [0.0, 1.0])
    second.grid(True)  # a grid is not data
    with pytest.raises(AssertionError, match="axes 1"):
        assert_drawn(half)
    drawn = Figure()
    drawn.subplots().plot([0.0, 1.0], [0.0, 1.0])
    assert_drawn(drawn)


def test_ink_fraction_tells_a_blank_image_from_a_drawn_one():
    blank = Figure()
    blank.subplots().set_axis_off()
    assert ink_fraction(render(blank)) == 0.0
    drawn = Figure()
    drawn.subplots().fill_between([0, 1], [0, 0], [1, 1])
    assert ink_fraction(render(drawn)) > 0.3


@pytest.fixture(scope="module")
def runs(paper_dhp, paper_vdp):
    window = cycles.Cycle(np.array([0.0, 0.6, 1.2]), u.lpm(np.array([4.0, 12.0, 12.0])))
    return {
        "digital": [dhp.simulate(paper_dhp, window, u.mpa(p)) for p in (10, 20)],
        "variable": dhp.simulate(paper_vdp, window, u.mpa(10)),
    }


def test_every_unit_and_pump_figure_draws(gear_units, paper_dhp, paper_vdp):
    assert_drawn(plot.unit_map(gear_units[0], resolution=41))
    assert_drawn(plot.unit_map(paper_vdp.unit, resolution=41))
    assert_drawn(plot.combination_efficiency(gear_units, points=40))
    assert_drawn(plot.flow_combinations(paper_dhp))
    assert_drawn(plot.flow_speed(paper_dhp, u.lpm(6)))


def test_every_result_figure_draws(runs):
    assert_drawn(plot.simulation(runs["digital"][0]))
    assert_drawn(runs["variable"].plot())
    assert_drawn(plot.cycle_traces(runs["digital"], ("flow", "eta_g", "speed")))
    table = pl.DataFrame(
        {"pump": ["A", "B", "A", "B"], "load_pressure_pa": [10e6, 10e6, 20e6, 20e6]}
    ).with_columns(energy_in_j=pl.Series([1e3, 2e3, 3e3, 4e3]))
    bars = plot.energy_bars(table)  # a study table, SI: drawn in kJ
    assert_drawn(bars)
    assert [p.get_height() for p in bars.axes[0].patches] == [1.0, 2.0, 3.0, 4.0]
    assert [t.get_text() for t in bars.axes[0].get_legend().get_texts()] == [
        "10.0 MPa",
        "20.0 MPa",
    ]


def test_sweep_figures_draw():
    frame = sweep.run(
        sweep.grid(u.cc_per_rev(np.array([2, 4, 5.5, 8])), [2, 3]), load_pressures=[u.mpa(10)]
    )
    front = sweep.pareto(
        frame.filter(pl.col("covers_cycle")),
        {"useful_efficiency": "max", "flow_resolution_m3s": "min"},
    )
    assert front.height >= 1
    assert_drawn(plot.pareto_front(frame, front=front))
    assert_drawn(plot.design_map(frame))


def test_design_map_puts_each_design_in_its_cell():
    designs = [[2.0, 4.0], [2.0, 8.0], [4.0, 8.0], [2.0, 4.0, 8.0]]
    frame = pl.DataFrame(
        {
            "displacements_m3_rad": [[u.cc_per_rev(x) for x in d] for d in designs],
            "useful_efficiency": [0.5, 0.6, 0.7, 0.9],
        }
    )
    fig = plot.design_map(frame, mark=None)
    mesh = fig.axes[0].collections[0]
    values = np.ma.filled(mesh.get_array(), np.nan).reshape(2, 2)  # rows: 4, 8; cols: 2, 4
    # (2, 4): the best of the two-unit design and the three-unit one over 8.
    np.testing.assert_array_equal(values, [[0.9, np.nan], [0.6, 0.7]])
    # The cells are centred on the sizes in cm³/rev (x 2, 4; y 4, 8); the mark is a design
    # (m³/rad), drawn in its cell.
    np.testing.assert_allclose(mesh.get_coordinates()[:, :, 0][0], [1.0, 3.0, 5.0])
    np.testing.assert_allclose(mesh.get_coordinates()[:, :, 1][:, 0], [2.0, 6.0, 10.0])
    fig = plot.design_map(frame, mark=[u.cc_per_rev(2.0), u.cc_per_rev(8.0)])
    star = fig.axes[0].lines[0]
    assert (star.get_xdata()[0], star.get_ydata()[0]) == (2.0, 8.0)
    assert star.get_label() == "design 2/8"
    assert plot.design_map(frame).axes[0].lines[0].get_label() == "paper design 4/5.5/8"
    # A mark in cm³/rev, as before: the same figure, with a warning.
    with pytest.warns(DeprecationWarning, match="mark in cm³/rev is deprecated"):
        old = plot.design_map(frame, mark=(2.0, 8.0))
    assert old.axes[0].lines[0].get_xydata().tolist() == star.get_xydata().tolist()
    with pytest.raises(dhp.InputError, match="two- or three-unit"):
        plot.design_map(frame.head(0))


def test_curves_are_the_cores_batch_evaluations(paper_dhp):
    fig = plot.combination_efficiency(paper_dhp, [u.mpa(15)], points=40)
    lines = fig.axes[0].lines
    assert len(lines) == len(paper_dhp.combinations())
    speeds = np.linspace(*paper_dhp.speed_range, 40)
    for line, combo in zip(lines, paper_dhp.combinations(), strict=True):
        points = [paper_dhp.evaluate(combo, w, u.mpa(15)) for w in speeds]
        np.testing.assert_array_equal(
            line.get_xdata(), u.to_lpm(np.array([p.flow for p in points]))
        )
        np.testing.assert_array_equal(line.get_ydata(), [p.eta_g for p in points])


def test_ax_is_a_keyword_and_is_drawn_on(paper_dhp, gear_units, runs):
    host = Figure()
    one = host.subplots()
    assert plot.flow_speed(paper_dhp, ax=one) is host
    assert one.lines
    three = Figure().subplots(1, 3)
    assert plot.unit_map(gear_units[1], ax=three) is three[0].get_figure()
    four = Figure().subplots(4, 1)
    assert plot.simulation(runs["digital"][0], ax=four) is four[0].get_figure()
    with pytest.raises(TypeError):
        plot.flow_combinations(paper_dhp, one)
    with pytest.raises(dhp.InputError, match="ax: this figure draws on 3"):
        plot.unit_map(gear_units[1], ax=[one])
    with pytest.raises(dhp.InputError, match="quantities"):
        plot.cycle_traces(runs["digital"], ("no_such_column",))
    for name in plot.__all__:
        params = inspect.signature(getattr(plot, name)).parameters
        assert params["ax"].kind is inspect.Parameter.KEYWORD_ONLY, name
