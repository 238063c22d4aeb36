"""The optimal schedule priced by switching costs measured in the plant: each
commutation costs what :func:`dhp.control.switching_costs` measured for its direction
(a downsizing switch is not an upsizing one), not a count."""

from __future__ import annotations

import numpy as np
import pytest

import dhp
from dhp import units as u
from dhp.control.switching import switching_costs


@pytest.fixture(scope="module")
def table(paper_dhp):
    # 5.5 and 8 cm³/rev alone and together, where the first two trade places.
    # The paper's stepped speed: what its switches cost (dhp's default costs less).
    return switching_costs(
        paper_dhp,
        [6e6, 10e6],
        [u.lpm(3.5), u.lpm(4.5)],
        combinations=[0b010, 0b100, 0b110],
        control=dhp.ControlSettings.paper(),
    )


def test_the_table_goes_to_the_core_with_each_direction(table):
    pressures, flows, pairs, energies = table.grid()
    assert pressures == [6e6, 10e6] and len(flows) == 2
    assert (2, 4) in pairs and (4, 2) in pairs
    up, down = energies[pairs.index((2, 4))], energies[pairs.index((4, 2))]
    assert up != down  # measured per direction
    assert np.isfinite(up).any() and np.isfinite(down).any()


def test_measured_costs_price_the_plan(paper_dhp, table):
    # Demands hovering where 5.5 and 8 cm³/rev trade places (3.75 L/min), at 8 MPa.
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 6.0, 0.05)
    q = u.lpm(rng.uniform(3.3, 4.3, t.size))
    cycle = dhp.cycles.Cycle(np.r_[t, 6.0], np.r_[q, q[-1]], name="hover")
    free = dhp.schedule(paper_dhp, cycle, 8e6)
    priced = dhp.schedule(paper_dhp, cycle, 8e6, switching_costs=table)
    assert free.commutations > 10
    # Paying what each switch costs, the plan switches less, uses more steady energy,
    # and its cost is its energy plus the switches' measured energies.
    assert priced.commutations < free.commutations
    assert priced.energy_in >= free.energy_in
    switching = priced.cost - priced.energy_in
    assert switching > 0
    energies = table.frame["energy"].clip(lower_bound=0.0)
    cheapest, dearest = float(energies.min()), float(energies.max())  # type: ignore[arg-type]
    assert cheapest <= switching / priced.commutations <= dearest
    # Here a downsizing switch (8 → 5.5 cm³/rev) costs ten times an upsizing one: the plan
    # takes the cheap direction. And it beats the free plan priced the same way, whose
    # every switch costs at least the cheapest measured one.
    assert dearest > 5 * cheapest
    assert priced.cost < free.energy_in + cheapest * free.commutations


def test_switching_costs_must_be_a_table(paper_dhp):
    with pytest.raises(dhp.InputError, match=r"switching_costs: a dhp\.switching"):
        dhp.schedule(paper_dhp, dhp.cycles.paper(), 10e6, switching_costs={})  # type: ignore[arg-type]
