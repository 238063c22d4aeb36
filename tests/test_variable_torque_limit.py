"""The variable pump on a drive that cannot give the torque a demand needs: the
controller commands the most flow within the drive's limit (issue 28's defect: it
commanded ε = 0, no flow, and the study's VDP-on-the-VFD row showed a 31 % shortfall)."""

from __future__ import annotations

import numpy as np
import pytest

import dhp
from dhp import catalog, cycles, drives
from dhp import units as u


@pytest.fixture(scope="module")
def vdp_on_vfd() -> dhp.VariableDisplacementPump:
    return dhp.VariableDisplacementPump(
        catalog.load("a10vo-28"), reference="nominal", drive=drives.load("im-ie3-7.5-vfd")
    )


def test_the_command_is_the_largest_displacement_within_the_limit(vdp_on_vfd):
    limit = float(vdp_on_vfd.drive.torque_max(vdp_on_vfd.speed))
    frame = vdp_on_vfd.best_many([u.lpm(25.0)], u.mpa(20), fallback=True)
    row = frame.row(0, named=True)
    assert row["status"] == "torque_limited"
    # At the limit, not short of it (the torque is bilinear in ε: bisected to 1e-12).
    assert row["torque"] <= limit and row["torque"] == pytest.approx(limit, rel=1e-9)
    assert u.to_lpm(row["flow"]) == pytest.approx(22.66, abs=0.01)  # was 0
    more = vdp_on_vfd.evaluate(row["displacement_fraction"] + 1e-6, u.mpa(20))
    assert more.torque > limit  # any larger displacement is past the limit


def test_the_plant_and_the_scorer_deliver_within_the_limit(vdp_on_vfd):
    # 25 L/min at 20 MPa for 3 s: past the drive's torque; the pump now delivers what the
    # drive allows instead of nothing.
    cycle = cycles.Cycle(np.array([0.0, 3.0]), np.full(2, u.lpm(25.0)))
    quasi = dhp.score(vdp_on_vfd, cycle, u.mpa(20))
    # The relief valve settles a little above 20 MPa for the flow delivered, so the
    # limit allows a little less than at 20 MPa (22.66 L/min): ~87 % of the demand.
    assert 0.09 < quasi.shortfall < 0.15  # was 1: nothing delivered
    assert quasi.time_by_status["torque_limited"] == pytest.approx(cycle.duration)
    plant = dhp.simulate(vdp_on_vfd, cycle, u.mpa(20)).summary
    assert plant.shortfall == pytest.approx(quasi.shortfall, abs=1e-3)
