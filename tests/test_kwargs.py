"""One name per concept (after python-control's ``tests/kwargs_test.py``).

Walks every public function and method of dhp's public modules and checks:

- no parameter carries a synonym of a name dhp has chosen (:data:`SYNONYMS`): the load
  is ``load_pressure`` (one) or ``load_pressures`` (several), the output sampling is
  ``output_period``, the Axes to draw on is ``ax``, ...;
- ``ax`` is keyword-only wherever it appears;
- a parameter shared by several functions has one default everywhere
  (:data:`SAME_DEFAULT`);
- every public function and method has a docstring and type hints on its parameters
  and return.

Point-level methods keep the math names of the paper (``q``, ``p`` for a demand at the
pump, ``omega``, ``dp``, ``eps`` for a unit's operating point); functions over a cycle,
a study, a sweep or a figure name the load ``load_pressure(s)``.

:data:`PENDING` lists offenders in modules being changed elsewhere, each with the
change it waits for; an entry that no longer offends fails the test, so the list
shrinks as they are fixed.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from collections.abc import Callable, Iterator
from typing import Any

import pytest

import dhp

#: Names that mean a concept dhp names otherwise: synonym -> the name to use.
SYNONYMS = {
    "pressures": "load_pressures",
    "loads": "load_pressures",
    "load": "load_pressure",
    "pressure": "load_pressure (or p at a pump's point)",
    "load_p": "load_pressure",
    "output_rate": "output_period",
    "sample_rate": "output_period",
    "sample_period": "output_period",
    "control_rate": "control_period",
    "axes": "ax",
    "axis": "ax",
    "fig": "ax",
    "figure": "ax",
    "speed_limits": "speed_range",
    "omega_range": "speed_range",
    "rpm_range": "speed_range (rad/s)",
    "displacement_range": "bounds",
    "combo": "combination",
    "mask": "combination (or masks, several)",
    "units_list": "units",
    "n_points": "points",
}

#: Parameters whose default must be the same wherever they have one (None aside).
SAME_DEFAULT = (
    "speed_range",
    "standby_speed",
    "control_period",
    "output_period",
    "switch_margin",
    "load_pressures",
    "interpolation",
    "encoding",
)

#: Uses a synonym rule would flag that mean something else: (qualname, parameter) -> why.
ALLOWED = {
    ("dhp.pump.unit.PeakEfficiency.__init__", "pressure"): "a field: the pressure rise at the peak",
    ("dhp.export.lookup.ControllerTable.__init__", "pressure"): (
        "a field: the table's pressure axis, beside its flow axis"
    ),
    ("dhp.control.switching.switching_costs", "pressures"): "a grid of pump pressures p, not loads",
    ("dhp.control.switching.SwitchingCostTable.__init__", "pressures"): (
        "the grid's pump pressures p, not loads"
    ),
    ("dhp.cycles.cycle.Cycle.__init__", "pressures"): (
        "a cycle's pump pressure over time, sampled beside its flows; not constant loads"
    ),
}

#: Offenders in modules another change is editing: "module.qualname: problem" -> why.
PENDING: dict[str, str] = {}


def _public_modules() -> Iterator[Any]:
    yield dhp
    for info in pkgutil.walk_packages(dhp.__path__, "dhp."):
        parts = info.name.split(".")
        if any(p.startswith("_") for p in parts[1:]):
            continue
        yield importlib.import_module(info.name)


def _public_names(module: Any) -> list[str]:
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n in vars(module) if not n.startswith("_")]
    return [n for n in names if not n.startswith("_")]


def _callables() -> dict[str, Callable[..., Any]]:
    """Every public function and method defined in dhp, by qualified name."""
    found: dict[str, Callable[..., Any]] = {}
    for module in _public_modules():
        for name in _public_names(module):
            obj = getattr(module, name)
            home = getattr(obj, "__module__", "") or ""
            if not home.startswith("dhp"):
                continue
            if inspect.isfunction(obj):
                found[f"{obj.__module__}.{obj.__qualname__}"] = obj
            elif inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    public = not attr.startswith("_") or attr in ("__init__", "__new__")
                    if isinstance(member, (staticmethod, classmethod)):
                        member = member.__func__
                    if public and callable(member) and not inspect.isclass(member):
                        found[f"{obj.__module__}.{obj.__qualname__}.{attr}"] = member
    return found


def _signature(fn: Callable[..., Any]) -> inspect.Signature | None:
    try:
        return inspect.signature(fn)
    except (TypeError, ValueError):  # a compiled callable without a text signature
        return None


def _problems() -> list[str]:
    problems = []
    defaults: dict[str, dict[str, object]] = {name: {} for name in SAME_DEFAULT}
    for qualname, fn in sorted(_callables().items()):
        sig = _signature(fn)
        if sig is None:
            continue
        python = inspect.isfunction(fn)
        for param in sig.parameters.values():
            if param.name in ("self", "cls"):
                continue
            if param.name in SYNONYMS and (qualname, param.name) not in ALLOWED:
                problems.append(f"{qualname}: {param.name} -> {SYNONYMS[param.name]}")
            if param.name == "ax" and param.kind is not inspect.Parameter.KEYWORD_ONLY:
                problems.append(f"{qualname}: ax must be keyword-only")
            if param.name in defaults and param.default not in (inspect.Parameter.empty, None):
                defaults[param.name][qualname] = param.default
            if python and param.annotation is inspect.Parameter.empty:
                if param.kind not in (param.VAR_POSITIONAL, param.VAR_KEYWORD):
                    problems.append(f"{qualname}: parameter {param.name} has no type hint")
        if python:
            if sig.return_annotation is inspect.Signature.empty and fn.__name__ != "__init__":
                problems.append(f"{qualname}: no return type hint")
            if not (fn.__doc__ or "").strip() and fn.__name__ not in ("__init__", "__new__"):
                problems.append(f"{qualname}: no docstring")
    for name, seen in defaults.items():
        values = {repr(v) for v in seen.values()}
        if len(values) > 1:
            listed = ", ".join(f"{q}={v!r}" for q, v in sorted(seen.items()))
            problems.append(f"{name}: defaults differ ({listed})")
    return problems


def test_the_walk_sees_the_public_api():
    found = _callables()
    for expected in (
        "dhp.plant.simulation.simulate",
        "dhp.plant.score.score",
        "dhp.sweep.run.run",
        "dhp.sweep.optimize.optimize",
        "dhp.plot.unit_map",
        "dhp.pump.digital.DigitalPump.best_many",
        "dhp.pump.digital.DigitalPump.evaluate_many",
        "dhp.pump.unit.FixedUnit.peak_efficiency",
        "dhp.catalog.load",
        "dhp.maps.read.read",
        "dhp.cycles.read.read",
    ):
        assert expected in found, expected
    assert len(found) > 100


def test_one_name_per_concept_and_keyword_only_ax():
    problems = _problems()
    unexpected = [p for p in problems if p not in PENDING]
    assert not unexpected, "\n".join(unexpected)
    fixed = [p for p in PENDING if p not in problems]
    assert not fixed, "fixed, remove from PENDING:\n" + "\n".join(fixed)


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("def f(pressures): 'd'", "f: pressures -> load_pressures"),
        ("def f(*, axes=None) -> None: 'd'", "f: axes -> ax"),
        ("def f(ax=None) -> None: 'd'", "f: ax must be keyword-only"),
        ("def f(x) -> None: 'd'", "f: parameter x has no type hint"),
        ("def f(x: int): 'd'", "f: no return type hint"),
        ("def f(x: int) -> None: pass", "f: no docstring"),
    ],
)
def test_the_checks_can_fail(monkeypatch, source, expected):
    namespace: dict[str, Any] = {}
    exec(source, namespace)
    fn = namespace["f"]
    fn.__module__, fn.__qualname__ = "dhp.fake", "f"
    monkeypatch.setattr("tests.test_kwargs._callables", lambda: {"f": fn})
    assert expected in _problems()


def test_differing_defaults_are_found(monkeypatch):
    def a(*, control_period: float = 0.01) -> None:
        """d"""

    def b(*, control_period: float = 0.02) -> None:
        """d"""

    monkeypatch.setattr("tests.test_kwargs._callables", lambda: {"a": a, "b": b})
    assert any(p.startswith("control_period: defaults differ") for p in _problems())
