"""``best_many(fallback=True)``: the controller's command for demands the pump cannot
serve exactly, the same rule :func:`dhp.score` and :func:`dhp.simulate` apply, so a sum
over a cycle counts every instant (issue 15)."""

from __future__ import annotations

import numpy as np
import polars as pl
import pytest

import dhp
from dhp import cycles
from dhp import units as u


def test_served_rows_are_best_many_and_unserved_rows_are_filled(paper_dhp):
    low, high = paper_dhp.flow_range(10e6)
    q = np.array([0.0, 0.3 * low, u.lpm(12.0), 1.5 * high, u.lpm(20.0)])
    p = np.full(q.size, 10e6)
    plain, filled = paper_dhp.best_many(q, p), paper_dhp.best_many(q, p, fallback=True)
    assert plain["status"].to_list() == filled["status"].to_list()
    served = plain["status"] == "feasible"
    assert plain.filter(served).equals(filled.filter(served))
    assert plain.filter(~served & (plain["status"] != "standby"))["power_in"].null_count() == 2
    assert filled["power_in"].null_count() == 0
    below = filled.row(1, named=True)
    assert below["status"] == "below_minimum" and below["flow"] >= q[1]
    assert below["speed"] == pytest.approx(paper_dhp.speed_range[0])
    above = filled.row(3, named=True)
    assert above["status"] == "above_maximum"
    assert above["n_active"] == 3 and above["speed"] == pytest.approx(paper_dhp.speed_range[1])
    assert above["flow"] == pytest.approx(high, rel=1e-9)


def test_the_fallback_is_the_scorers(paper_dhp, paper_vdp):
    # Held at one demand no combination serves, the scorer runs the fallback's point:
    # its shaft energy is the fallback's power times the time (no margin: no history).
    for pump, q in ((paper_dhp, 1.6 * paper_dhp.flow_range(10e6)[1]), (paper_vdp, u.lpm(90))):
        steady = cycles.Cycle(np.array([0.0, 2.0]), np.array([q, q]))
        s = dhp.score(pump, steady, 10e6)
        p = s.energy_out / (s.volume_demanded * (1 - s.shortfall))  # the scorer's pressure
        row = pump.best_many([q], [p], fallback=True).row(0, named=True)
        assert row["status"] == "above_maximum"
        assert s.energy_in == pytest.approx(row["power_in"] * 2.0, rel=1e-9)


def test_a_cycles_energy_counts_every_instant(paper_dhp):
    c = cycles.random(20.0, seed=2)
    frame = paper_dhp.best_many(c.flows, c.pressures, fallback=True)
    assert frame["power_in"].null_count() == 0
    unserved = frame.filter(pl.col("status").is_in(["below_minimum", "above_maximum"]))
    assert unserved.height > 0  # the default cycle goes past this pump on purpose
