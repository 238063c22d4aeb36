"""A commutation's cost measured in the plant (issue 16): ``dhp.control.switching``."""

from __future__ import annotations

import pytest

import dhp
from dhp import units as u
from dhp.control.switching import switching_cost

#: The paper's controller: these tests measure its stepped speed's switches.
PAPER = dhp.ControlSettings.paper()

Q = u.lpm(5.0)  # served alone by the 4 and the 5.5 cm³/rev units and by both


def test_staying_costs_nothing(paper_dhp):
    c = switching_cost(paper_dhp, 0b011, 0b011, Q, 10e6, control=PAPER)
    assert abs(c.energy) < 1e-6 and abs(c.shortfall) < 1e-12


def test_a_switch_is_measured_to_its_steady_state(paper_dhp):
    # 4 + 5.5 cm³/rev at 526 rpm down to 4 cm³/rev at 1 250 rpm: the speed steps up at
    # once while the 5.5's valve still connects it for its dead time: a flow peak
    # (more volume to the load than steady running, a negative shortfall) and a loss.
    c = switching_cost(paper_dhp, 0b011, 0b001, Q, 10e6, control=PAPER)
    assert c.energy > 10.0 and c.shortfall < 0.0
    assert c.balance_error < 1e-5
    # The other way the 5.5 connects only after its dead time, at the lower speed: a
    # flow dip, the load short of volume.
    assert switching_cost(paper_dhp, 0b001, 0b011, Q, 10e6, control=PAPER).shortfall > 0.0
    # Settled: a longer wait after the switch changes nothing that matters.
    longer = switching_cost(paper_dhp, 0b011, 0b001, Q, 10e6, settle=3.0, control=PAPER)
    assert longer.energy == pytest.approx(c.energy, rel=1e-3)
    assert longer.shortfall == pytest.approx(c.shortfall, rel=1e-3)
    # A higher pressure costs more (every throttling loss scales with it).
    assert switching_cost(paper_dhp, 0b011, 0b001, Q, 20e6, control=PAPER).energy > c.energy


def test_bad_arguments_are_named(paper_dhp, paper_vdp):
    with pytest.raises(dhp.InputError, match="from_combination: combination 0b1 cannot"):
        switching_cost(paper_dhp, 0b001, 0b011, u.lpm(9.0), 10e6)
    with pytest.raises(dhp.InputError, match=r"^pump:"):
        switching_cost(paper_vdp, 1, 1, Q, 10e6)  # type: ignore[arg-type]
    with pytest.raises(dhp.InputError, match=r"^p: a pump pressure above"):
        switching_cost(paper_dhp, 1, 2, Q, 1e6)
    with pytest.raises(dhp.InputError, match=r"^q:"):
        switching_cost(paper_dhp, 1, 2, 0.0, 10e6)
    with pytest.raises(dhp.InputError, match=r"^to_combination: a combination bit mask"):
        switching_cost(paper_dhp, 1, True, Q, 10e6)  # type: ignore[arg-type]
    with pytest.raises(dhp.InputError, match=r"^settle:"):
        switching_cost(paper_dhp, 1, 2, Q, 10e6, settle=0.0)


def test_a_table_of_costs_holds_against_fresh_runs_between_its_nodes(paper_dhp):
    from dhp.control.switching import switching_costs

    table = switching_costs(
        paper_dhp,
        [8e6, 16e6],
        [u.lpm(4.5), u.lpm(6.0)],
        combinations=[0b001, 0b010, 0b011],
        control=PAPER,
    )
    assert table.frame.height == 6 * 4  # every ordered pair serves every node here
    # Off the nodes, bilinear interpolation against fresh plant runs: within 5 % or
    # 0.5 J (the costs are smooth in p and q: 3 % worst on this 2 × 2 grid).
    for a, b in ((1, 2), (2, 1), (1, 3), (3, 1), (2, 3), (3, 2)):
        for q, p in ((u.lpm(5.0), 12e6), (u.lpm(5.5), 10e6)):
            fresh = switching_cost(paper_dhp, a, b, q, p, control=PAPER).energy
            assert table.cost(a, b, q, p) == pytest.approx(fresh, rel=0.05, abs=0.5), (a, b)
    with pytest.raises(dhp.InputError, match="outside the measured grid"):
        table.cost(1, 2, u.lpm(5.0), 20e6)
    with pytest.raises(dhp.InputError, match="was not measured"):
        table.cost(1, 4, u.lpm(5.0), 12e6)
    with pytest.raises(dhp.InputError, match=r"^pressures: at least two"):
        switching_costs(paper_dhp, [8e6], [u.lpm(5.0), u.lpm(6.0)])


def test_a_coordinated_switch_costs_less_than_the_stepped_one(paper_dhp):
    # Coordinated, the speed waits for the 5.5's valve to vent it instead of racing
    # ahead of it: no flow peak to throttle, so the downsizing switch costs a fraction
    # of the stepped one (here it even saves a little: the steady runs' average is not
    # the path the switch takes).
    stepped = switching_cost(paper_dhp, 0b011, 0b001, Q, 10e6, control=PAPER)
    coordinated = switching_cost(paper_dhp, 0b011, 0b001, Q, 10e6)
    assert abs(coordinated.energy) < 0.5 * stepped.energy
    assert abs(coordinated.shortfall) < abs(stepped.shortfall)
