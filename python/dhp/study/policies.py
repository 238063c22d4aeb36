"""The digital pump's switching policies in the study: shaft energy and commutations of
each policy and of the optimum (:func:`dhp.schedule` at several penalties per
commutation) on the study's cycle at each load, quasi-statically and, unless the study
is quasi-static, in the plant."""

from __future__ import annotations

from collections.abc import Sequence

import polars as pl

from dhp._dhp import ControlSettings, LoadSensing, Policy
from dhp.control.schedule import schedule
from dhp.cycles import Cycle
from dhp.plant.score import score
from dhp.plant.simulation import simulate
from dhp.pump import DigitalPump
from dhp.study.loads import load_label

__all__ = ["PENALTIES", "POLICIES", "policies"]

_PAPER = ControlSettings.paper()
#: The online controllers compared: the paper's, two policies that weigh a switch, the
#: paper's with the speed following the valves, and dhp's default (the speed and valves
#: coordinated). Commutations are a plant setting; the scorer has no valves.
POLICIES: tuple[tuple[str, ControlSettings], ...] = (
    (f"greedy, {100 * _PAPER.switch_margin:g} % margin", _PAPER),
    ("min_dwell 0.5 s", _PAPER.replace(policy=Policy.min_dwell(0.5))),
    ("cost_aware 0.5 s, 50 J", _PAPER.replace(policy=Policy.cost_aware(0.5, 50.0))),
    ("greedy, speed follows the valves", _PAPER.replace(commutation="follows_valves")),
    ("greedy, coordinated (dhp's default)", ControlSettings()),
)
#: Penalties per commutation (J) of the optimum's energy–commutations front; the plant
#: follows the plans of those in :data:`FOLLOWED`.
PENALTIES = (0.0, 5.0, 20.0, 50.0, 200.0)
FOLLOWED = (5.0, 50.0)


def policies(
    pump: DigitalPump,
    cycle: Cycle,
    load_pressures: Sequence[float | None],
    *,
    quasi_static: bool = False,
    load_sensing: LoadSensing | None = None,
) -> pl.DataFrame:
    """One row per policy (or optimum at a penalty) and load: ``energy_in_j`` (J) and
    ``commutations`` quasi-statically, ``plant_energy_in_j`` and
    ``plant_commutations`` in the plant (null when quasi-static, or for a plan the plant
    does not follow). A load of None is the load-sensing load of `load_sensing`."""
    rows = []
    for load in load_pressures:
        label = load_label(load)
        sensing = load_sensing if load is None else None
        for name, control in POLICIES:
            quasi = score(pump, cycle, load, control=control, load_sensing=sensing)
            plant = (
                None
                if quasi_static
                else simulate(pump, cycle, load, control=control, load_sensing=sensing).summary
            )
            rows.append(_row(name, "online", label, quasi.energy_in, quasi.commutations, plant))
        for penalty in PENALTIES:
            plan = schedule(pump, cycle, load, load_sensing=sensing, commutation_penalty=penalty)
            plant = None
            if not quasi_static and penalty in FOLLOWED:
                followed = ControlSettings(policy=plan.policy())
                plant = simulate(pump, cycle, load, control=followed, load_sensing=sensing).summary
            name = f"optimal, {penalty:g} J per commutation"
            rows.append(_row(name, "optimal", label, plan.energy_in, plan.commutations, plant))
    return pl.DataFrame(rows, infer_schema_length=None)


def _row(
    name: str, kind: str, load: str, energy: float, commutations: int, plant: object
) -> dict[str, object]:
    from dhp.plant.summary import Summary

    assert plant is None or isinstance(plant, Summary)
    return {
        "policy": name,
        "kind": kind,
        "load": load,
        "energy_in_j": energy,
        "commutations": commutations,
        "plant_energy_in_j": None if plant is None else plant.energy_in,
        "plant_commutations": None if plant is None else plant.commutations,
    }
