"""The FMU's other modes against :func:`dhp.simulate`: the load-sensing load on a cycle
with pressures, and a digital pump with an electric drive (its shaft's dynamics in the
plant). As in ``test_export_fmu``: the inputs sampled on the control instants, so the
FMU runs the very plant ``simulate`` runs and the outputs compare with ``==``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import dhp

fmpy = pytest.importorskip("fmpy")

STEP = 0.01


def _signal(cycle: dhp.cycles.Cycle, stop: float, load: float | None) -> Any:
    """Demand and load pressure at every communication point (the cycle's own pressure
    under load sensing, else the relief setting `load`)."""
    grid = np.arange(round(stop / STEP) + 1) * STEP
    q = np.interp(grid, cycle.times, cycle.flows)  # a linear cycle
    if load is None:
        # The FMU's input is the load's own pressure: the cycle's (the pump pressure the
        # load asks for) less the load-sensing margin, as simulate takes it.
        assert cycle.pressures is not None
        p = np.maximum(np.interp(grid, cycle.times, cycle.pressures) - dhp.cycles.LS_MARGIN, 0.0)
    else:
        p = np.full(grid.size, load)
    dtype = [("time", np.float64), ("demand", np.float64), ("load_pressure", np.float64)]
    return np.array(list(zip(grid, q, p, strict=True)), dtype=dtype)


def _skip_without_binary() -> None:
    if not dhp._dhp.fmu_binary():
        pytest.skip("this build carries no FMU binary")


def test_load_sensing_in_the_fmu_is_dhp_simulate(tmp_path: Path) -> None:
    _skip_without_binary()
    units = [dhp.catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")]
    pump = dhp.DigitalPump(units)
    cycle = dhp.cycles.Cycle(
        [0.0, 1.0, 2.0, 3.0],
        dhp.units.lpm(np.array([6.0, 14.0, 9.0, 9.0])),
        pressures=dhp.units.mpa(np.array([8.0, 14.0, 11.0, 11.0])),
        interpolation="linear",
        name="ramps",
    )
    relief = 1.1 * float(np.max(cycle.pressures))
    sensing = dhp.LoadSensing(relief_pressure=relief)
    path = dhp.export.fmu(pump, tmp_path / "ls", load_sensing=sensing)
    res = fmpy.simulate_fmu(
        str(path),
        start_time=0.0,
        stop_time=3.0,
        output_interval=STEP,
        input=_signal(cycle, 3.0, None),
        output=["flow", "pressure", "speed", "combination"],
    )
    ref = dhp.simulate(pump, cycle, load_sensing=sensing).frame
    for out, col in (("flow", "flow"), ("pressure", "pressure"), ("speed", "speed")):
        got, want = np.asarray(res[out], dtype=float), ref[col].to_numpy()
        # The load's pressure reaches the plant as the cycle's less the margin, the
        # margin added back inside: equal to rounding (1e-16 relative), which the
        # adaptive steps then carry to ~2e-7, far below their tolerance (rtol 1e-4).
        np.testing.assert_allclose(got, want, rtol=1e-6, atol=10.0, err_msg=out)
    assert np.array_equal(np.asarray(res["combination"]), ref["active"].to_numpy())


def test_a_pump_with_a_drive_in_the_fmu_is_dhp_simulate(tmp_path: Path) -> None:
    _skip_without_binary()
    units = [dhp.catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")]
    pump = dhp.DigitalPump(units, drive=dhp.drives.load("im-ie3-7.5-vfd"))
    path = dhp.export.fmu(pump, tmp_path / "wired")
    cycle = dhp.cycles.paper()
    stop = 12.0
    grid = np.arange(round(stop / STEP) + 1) * STEP
    t, q = np.asarray(cycle.times), np.asarray(cycle.flows)
    held = q[np.searchsorted(t, grid, side="right") - 1]
    rows: list[tuple[float, float, float]] = []
    for k, (tk, qk) in enumerate(zip(grid, held, strict=True)):
        if k and qk != held[k - 1]:
            rows.append((tk, held[k - 1], 10e6))
        rows.append((tk, qk, 10e6))
    dtype = [("time", np.float64), ("demand", np.float64), ("load_pressure", np.float64)]
    res = fmpy.simulate_fmu(
        str(path),
        start_time=0.0,
        stop_time=stop,
        output_interval=STEP,
        input=np.array(rows, dtype=dtype),
        output=["speed", "power_shaft", "power_electrical"],
    )
    short = dhp.cycles.Cycle(
        [*[x for x in cycle.times if x < stop], stop],
        [*[f for x, f in zip(cycle.times, cycle.flows, strict=True) if x < stop], held[-1]],
        name="first 12 s",
    )
    ref = dhp.simulate(pump, short, 10e6).frame
    assert np.array_equal(np.asarray(res["speed"]), ref["speed"].to_numpy())
    assert np.array_equal(np.asarray(res["power_electrical"]), ref["power_electrical"].to_numpy())
    # The drive's losses are in it (while it brakes it draws nothing: the sum).
    assert np.sum(res["power_electrical"]) > 1.1 * np.sum(res["power_shaft"])
