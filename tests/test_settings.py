"""Settings as objects, each default written once (issue 27).

The controller's settings (:class:`dhp.ControlSettings`) and the integrator's
(:class:`dhp.IntegratorSettings`) are objects whose defaults come from the core's
``Default``; every entry point takes the same objects; the flat keywords they replace
still work for one release with a :class:`DeprecationWarning` naming the replacement;
and no literal copy of a core default is left anywhere in ``python/``.
"""

from __future__ import annotations

import pickle
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

import dhp
from dhp import ControlSettings, IntegratorSettings, LoadSensing, Policy, cycles
from dhp import units as u

PACKAGE = Path(dhp.__file__).parent

#: Every default of the settings objects, read from the core: (setting name, value).
CORE_DEFAULTS = [
    ("control_period", ControlSettings().control_period),
    ("switch_margin", ControlSettings().switch_margin),
    ("rtol", IntegratorSettings().rtol),
    ("atol_scale", IntegratorSettings().atol_scale),
    ("max_step", IntegratorSettings().max_step),
    ("output_period", dhp.SimulationOptions().output_period),
    ("inertia", dhp.DigitalPump([dhp.FixedUnit.ideal(1e-6)]).inertia),
    ("pump_inertia", dhp.DigitalPump([dhp.FixedUnit.ideal(1e-6)]).inertia),
    ("speed_bandwidth", dhp.drives.load("im-ie3-7.5-vfd").speed_bandwidth),
    ("margin", dhp.LoadSensing().margin),
    ("moving_flow", dhp.LoadSensing().moving_flow),
    ("tau", dhp.pump.variable.DEFAULT_TAU),
]

_NUMBER = r"([-+]?(?:\d[\d_]*\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)"


def _literal_copies(name: str, value: float, root: Path = PACKAGE) -> list[str]:
    """Places in python/ where `name` is given `value` as a literal: a default in a
    signature (``name: float = 0.01``), a keyword (``name=0.01``) or a mapping entry
    (``"name": 0.01``)."""
    pattern = re.compile(rf"\b{name}\b['\"]?\s*(?::\s*[\w\[\]|. ]+?)?\s*[=:]\s*{_NUMBER}(?![\w.])")
    found = []
    for path in sorted(root.rglob("*.py*")):
        if path.suffix not in (".py", ".pyi"):
            continue
        for k, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            for match in pattern.finditer(line):
                if float(match.group(1).replace("_", "")) == value:
                    found.append(f"{path.relative_to(root)}:{k}: {line.strip()}")
    return found


@pytest.mark.parametrize(("name", "value"), CORE_DEFAULTS, ids=[n for n, _ in CORE_DEFAULTS])
def test_no_literal_copy_of_a_core_default_in_the_package(name, value):
    assert _literal_copies(name, value) == []


def test_the_literal_scan_finds_a_copy(tmp_path):
    # The scan is only worth its silence if it finds what it looks for.
    (tmp_path / "m.py").write_text(
        "def f(switch_margin: float = 0.01, rtol=1e-4):\n    return {'max_step': 5e-2}\n"
    )
    assert len(_literal_copies("switch_margin", 0.01, tmp_path)) == 1
    assert len(_literal_copies("rtol", 1e-4, tmp_path)) == 1
    assert len(_literal_copies("max_step", 0.05, tmp_path)) == 1
    assert _literal_copies("switch_margin", 0.02, tmp_path) == []


def test_defaults_are_the_papers_controller_coordinated_and_the_documented_integrator():
    control = ControlSettings()
    # The paper's controller, 100 Hz, greedy with a 1 % margin, with its commutations
    # coordinated (these numbers are the documentation's, checked here, not copied).
    assert (control.control_period, control.switch_margin) == (0.01, 0.01)
    assert control.policy == Policy.greedy() and control.commutation == "coordinated"
    assert ControlSettings.commutations() == ["stepped", "follows_valves", "coordinated"]
    assert control.margin_bandwidth == 0.0  # the LS pump commands the demand alone
    # The paper's controller by name (the study runs it whatever the default).
    paper = ControlSettings.paper()
    assert (paper.control_period, paper.switch_margin, paper.commutation) == (0.01, 0.01, "stepped")
    assert paper.policy == Policy.greedy() and paper.margin_bandwidth == 0.0
    integrator = IntegratorSettings()
    assert (integrator.rtol, integrator.atol_scale, integrator.fixed_step) == (1e-4, 1.0, None)
    options = dhp.SimulationOptions()
    assert options.control == control and options.integrator == integrator


def test_replace_keeps_what_is_not_given_and_checks_what_is():
    dwell = ControlSettings(policy=Policy.min_dwell(0.5), switch_margin=0.02)
    faster = dwell.replace(control_period=5e-3)
    assert faster.control_period == 5e-3
    assert faster.switch_margin == 0.02 and faster.policy == Policy.min_dwell(0.5)
    assert dwell.control_period == ControlSettings().control_period  # frozen: a copy
    with pytest.raises(dhp.InputError, match=r"^switch_margin: "):
        dwell.replace(switch_margin=1.0)
    with pytest.raises(dhp.InputError, match=r"^commutation: one of \"stepped\""):
        ControlSettings(commutation="ramped")
    with pytest.raises(dhp.InputError, match=r"^policy: expected a dhp.Policy"):
        ControlSettings(policy="greedy")  # type: ignore[arg-type]
    with pytest.raises(dhp.InputError, match=r"^control_period: expected a real number"):
        ControlSettings(control_period="0.01")  # type: ignore[arg-type]
    with pytest.raises(dhp.InputError, match=r"^rtol: "):
        IntegratorSettings(rtol=0.5)
    with pytest.raises(dhp.InputError, match=r"^fixed_step: expected a real number"):
        IntegratorSettings(fixed_step=True)  # type: ignore[arg-type]


def test_settings_compare_pickle_and_print():
    a = ControlSettings(policy=Policy.cost_aware(0.5, 50.0), commutation="follows_valves")
    b = pickle.loads(pickle.dumps(a))
    assert a == b and a != ControlSettings() and a != "settings"
    assert "cost_aware" in repr(a) and "follows_valves" in repr(a)
    s = IntegratorSettings(rtol=1e-6, fixed_step=1e-3)
    assert pickle.loads(pickle.dumps(s)) == s and "fixed_step=0.001" in repr(s)
    with pytest.raises(TypeError, match="unhashable"):
        hash(a)


@pytest.fixture(scope="module")
def pump() -> dhp.DigitalPump:
    return dhp.DigitalPump([dhp.FixedUnit.ideal(d) for d in (6.36e-7, 8.75e-7, 1.27e-6)])


@pytest.fixture(scope="module")
def cycle() -> cycles.Cycle:
    t = np.array([0.0, 0.4, 0.8, 1.2])
    return cycles.Cycle(t, u.lpm(np.array([6.0, 14.0, 9.0, 9.0])))


def test_every_entry_point_takes_the_same_control_object(pump, cycle):
    control = ControlSettings(switch_margin=0.05, control_period=0.02)
    quasi = dhp.score(pump, cycle, 10e6, control=control)
    plan = dhp.schedule(pump, cycle, 10e6, control=control)
    assert plan.plan.height == len(cycle.instants(0.02))
    q = np.full(4, u.lpm(10.0))
    assert pump.schedule(q, 10e6, control=control).height == 4
    run = dhp.simulate(pump, cycle, 10e6, control=control)
    assert run.options.control == control
    assert run.summary.commutations == quasi.commutations
    # A sweep's controller is the same object: a margin that never lets go of a
    # combination commutes no more than one that always takes the best.
    design = [(6.36e-7, 8.75e-7, 1.27e-6)]
    sticky = dhp.sweep.run(design, cycle, [10e6], control=control.replace(switch_margin=0.9))
    eager = dhp.sweep.run(design, cycle, [10e6], control=control.replace(switch_margin=0.0))
    assert sticky["commutations"][0] <= eager["commutations"][0]


def test_the_period_is_the_controllers_everywhere(pump, cycle):
    slow = ControlSettings(control_period=0.1)
    assert dhp.schedule(pump, cycle, 10e6, control=slow).plan.height == len(cycle.instants(0.1))
    # The scorer holds each decision a period: a slower controller decides fewer times
    # but over the same cycle.
    assert dhp.score(pump, cycle, 10e6, control=slow).duration == pytest.approx(cycle.duration)


def test_the_flat_keywords_still_work_with_a_warning_naming_the_replacement(pump, cycle):
    new = dhp.score(pump, cycle, 10e6, control=ControlSettings(switch_margin=0.2))
    with pytest.warns(DeprecationWarning, match=r"switch_margin=.*ControlSettings\(switch_margin"):
        old = dhp.score(pump, cycle, 10e6, switch_margin=0.2)
    assert old == new
    with pytest.warns(DeprecationWarning, match=r"commutation='follows_valves'"):
        run = dhp.simulate(pump, cycle, 10e6, speed_follows_valves=True)
    assert run.options.control.commutation == "follows_valves"
    with pytest.warns(DeprecationWarning, match=r"IntegratorSettings\(rtol"):
        run = dhp.simulate(pump, cycle, 10e6, rtol=1e-5)
    assert run.options.integrator.rtol == 1e-5
    # Given together, the object is the base and the old keyword changes it.
    base = ControlSettings(control_period=0.02)
    with pytest.warns(DeprecationWarning):
        both = dhp.simulate(pump, cycle, 10e6, control=base, policy=Policy.min_dwell(0.1))
    assert both.options.control == base.replace(policy=Policy.min_dwell(0.1))
    with pytest.warns(DeprecationWarning, match="control_period"):
        plan = dhp.schedule(pump, cycle, 10e6, control_period=0.1)
    assert plan.plan.height == len(cycle.instants(0.1))


def test_an_unknown_keyword_is_the_type_error_python_gives(pump, cycle):
    with pytest.raises(TypeError, match=r"simulate\(\) got an unexpected keyword argument 'rtl'"):
        dhp.simulate(pump, cycle, 10e6, rtl=1e-5)
    with pytest.raises(TypeError, match=r"score\(\) got an unexpected keyword argument"):
        dhp.score(pump, cycle, 10e6, margn=0.1)


def test_a_control_of_the_wrong_kind_is_named(pump, cycle):
    with pytest.raises(dhp.InputError, match=r"^control: expected a dhp.ControlSettings"):
        dhp.simulate(pump, cycle, 10e6, control=Policy.greedy())  # type: ignore[arg-type]
    with pytest.raises(dhp.InputError, match=r"^integrator: expected a dhp.IntegratorSettings"):
        dhp.simulate(pump, cycle, 10e6, integrator={"rtol": 1e-5})  # type: ignore[arg-type]


def test_the_fmu_and_the_table_refuse_what_they_cannot_carry(pump, tmp_path):
    plan = ControlSettings(policy=Policy.min_dwell(0.2))
    with pytest.raises(dhp.InputError, match=r"^control: the FMU runs the greedy controller"):
        dhp.export.fmu(pump, tmp_path / "p.fmu", control=plan)
    with pytest.raises(dhp.InputError, match=r"^control: the FMU's load-sensing pump"):
        dhp.export.fmu(pump, tmp_path / "p.fmu", control=ControlSettings(margin_bandwidth=5.0))
    with pytest.raises(dhp.InputError, match=r"^integrator: the FMU takes"):
        dhp.export.fmu(pump, tmp_path / "p.fmu", integrator=IntegratorSettings(fixed_step=1e-3))
    with pytest.raises(dhp.InputError, match=r"^control: a table holds the greedy"):
        dhp.export.table(pump, control=plan)


def test_no_deprecated_keyword_in_the_docs_examples_or_readme():
    root = PACKAGE.parent.parent
    if not (root / "docs").is_dir():
        pytest.skip("not a source checkout")
    # A flat keyword directly in a call of an entry point (not inside a settings object).
    old = re.compile(
        r"\b(simulate|score|schedule|run|table|fmu)\([^()]*\b(switch_margin|control_period|"
        r"speed_follows_valves|rtol|atol_scale|fixed_step|max_step|policy)=",
        re.S,
    )
    offenders = []
    for path in [
        root / "README.md",
        *(root / "docs").rglob("*.md"),
        *(root / "examples").glob("*.py"),
    ]:
        text = path.read_text(encoding="utf-8")
        for match in old.finditer(text):
            line = text.count("\n", 0, match.start()) + 1
            offenders.append(f"{path.relative_to(root)}:{line}: {match.group(2)}=")
    assert offenders == []


def test_the_study_says_which_controller_it_ran():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        short = cycles.Cycle(np.array([0.0, 1.0, 2.0]), u.lpm(np.array([6.0, 20.0, 20.0])))
        result = dhp.study.run(
            [10e6],
            short,
            quasi_static=True,
            with_sensitivity=False,
            with_policies=False,
            with_drives=False,
        )
    assert result.setup["controller"].startswith("the paper's")


# --- the load-sensing system and the shaft's dynamics ------------------------------------


@pytest.fixture(scope="module")
def sensing_cycle() -> cycles.Cycle:
    t = np.array([0.0, 0.5, 1.0])
    return cycles.Cycle(
        t,
        u.lpm(np.array([8.0, 14.0, 14.0])),
        pressures=np.array([8e6, 12e6, 12e6]),
        interpolation="linear",
    )


def test_one_load_sensing_object_for_the_machine(pump, sensing_cycle):
    default = LoadSensing()
    assert default.margin == dhp.cycles.LS_MARGIN and default.relief_pressure is None
    assert default.standby_pressure is None  # None: the margin
    assert default.relief_for(20e6) == pytest.approx(22e6)  # 10 % above the highest
    wide = LoadSensing(margin=2.5e6, relief_pressure=20e6)
    assert pickle.loads(pickle.dumps(wide)) == wide and wide != default
    s = dhp.score(pump, sensing_cycle, load_sensing=wide)
    plan = dhp.schedule(pump, sensing_cycle, load_sensing=wide)
    run = dhp.simulate(pump, sensing_cycle, load_sensing=wide)
    assert run.load_sensing == wide
    # The margin is the metering loss's pressure: a wider one costs more, everywhere.
    assert s.energy_metering > dhp.score(pump, sensing_cycle).energy_metering
    assert plan.energy_in == pytest.approx(s.energy_in, rel=1e-9)
    design = [(6.36e-7, 8.75e-7, 1.27e-6)]
    frame = dhp.sweep.run(design, sensing_cycle, load_sensing=wide)
    base = dhp.sweep.run(design, sensing_cycle)
    assert frame["energy_metering_j"][0] > base["energy_metering_j"][0]
    with pytest.raises(dhp.InputError, match=r"^load_sensing: only a cycle with pressures"):
        dhp.score(
            pump, cycles.Cycle(np.array([0.0, 1.0]), np.full(2, 1e-4)), 10e6, load_sensing=wide
        )
    with pytest.raises(dhp.InputError, match=r"^relief_pressure: "):
        LoadSensing(relief_pressure=-1.0)
    with pytest.raises(dhp.InputError, match=r"^load_sensing: expected a dhp.LoadSensing"):
        dhp.score(pump, sensing_cycle, load_sensing=2e6)  # type: ignore[arg-type]


def test_the_actuators_and_the_plant_read_the_same_margin():
    t = np.array([0.0, 1.0, 2.0])
    boom = cycles.Cylinder("boom", 2e-3, 1e-3, force=np.full(3, 2e4), velocity=np.full(3, 0.1))
    wide = LoadSensing(margin=2.5e6)
    out = cycles.from_actuators(t, [boom], load_sensing=wide)
    assert out.cycle.pressures == pytest.approx(np.full(3, 10e6 + 2.5e6))
    with pytest.warns(DeprecationWarning, match=r"LoadSensing\(margin"):
        old = cycles.from_actuators(t, [boom], margin=2.5e6)
    assert np.array_equal(old.cycle.pressures, out.cycle.pressures)
    standby = cycles.from_actuators(
        t,
        [cycles.Cylinder("boom", 2e-3, 1e-3, force=np.full(3, 2e4), velocity=np.zeros(3))],
        load_sensing=LoadSensing(margin=2.5e6),
    )
    assert standby.cycle.pressures == pytest.approx(np.full(3, 2.5e6))  # standby: the margin


def test_margin_and_relief_keywords_still_work_with_a_warning(pump, sensing_cycle):
    new = dhp.score(pump, sensing_cycle, load_sensing=LoadSensing(margin=2e6))
    with pytest.warns(DeprecationWarning, match=r"load_sensing=dhp.LoadSensing\(margin"):
        old = dhp.score(pump, sensing_cycle, margin=2e6)
    assert old == new


def test_the_shaft_dynamics_live_on_the_pump_and_the_drive(sensing_cycle):
    units = [dhp.catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")]
    vfd = dhp.drives.load("im-ie3-7.5-vfd")
    slow = vfd.with_speed_bandwidth(2 * np.pi * 5)
    assert slow.speed_bandwidth == pytest.approx(2 * np.pi * 5) and slow.name == vfd.name
    assert pickle.loads(pickle.dumps(slow)).speed_bandwidth == slow.speed_bandwidth
    heavy = dhp.DigitalPump(units, drive=slow, inertia=0.02)
    assert pickle.loads(pickle.dumps(heavy)).inertia == 0.02
    run = dhp.simulate(heavy, sensing_cycle)
    with (
        pytest.warns(DeprecationWarning, match="pump_inertia"),
        pytest.warns(DeprecationWarning, match="speed_bandwidth"),
    ):
        old = dhp.simulate(
            dhp.DigitalPump(units, drive=vfd),
            sensing_cycle,
            pump_inertia=0.02,
            speed_bandwidth=2 * np.pi * 5,
        )
    assert old.summary == run.summary
    # A slower speed loop and a heavier shaft follow the demand less closely.
    quick = dhp.simulate(dhp.DigitalPump(units, drive=vfd), sensing_cycle)
    assert run.summary.flow_error_rms > quick.summary.flow_error_rms
    with pytest.raises(dhp.InputError, match=r"^speed_bandwidth: "):
        vfd.with_speed_bandwidth(0.0)
    with pytest.raises(dhp.InputError, match=r"^inertia: "):
        dhp.DigitalPump(units, inertia=-1.0)


def test_the_digital_pumps_defaults_are_the_cores():
    low, high, standby, vent = dhp._dhp.DigitalPump.defaults()
    assert dhp.pump.DEFAULT_SPEED_RANGE == (low, high)
    assert (u.to_rpm(low), u.to_rpm(high), u.to_rpm(standby), vent) == (500, 1700, 1000, 0)
    pump = dhp.DigitalPump([dhp.FixedUnit.ideal(1e-6)])
    assert pump.speed_range == (low, high) and pump.standby_speed == standby
    # No copy of them in the package: the speed range in rpm or rad/s, a standby default.
    copies = re.compile(
        r"rpm\(\s*1700(\.0*)?\s*\)|\(\s*500(\.0*)?\s*,\s*1700(\.0*)?\s*\)"
        r"|standby_speed[^=\n]*=\s*rpm\("
    )
    found = [
        f"{path.relative_to(PACKAGE)}:{k}"
        for path in sorted(PACKAGE.rglob("*.py"))
        for k, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if copies.search(line)
    ]
    assert found == []
