"""The pump as an FMI 3.0 co-simulation FMU, with no Python where it runs.

:func:`fmu` writes one ``.fmu`` file (a zip):

- ``binaries/x86_64-linux/dhp_pump.so``: the compiled plant (``crates/dhp-fmu``, the
  same Rust code :func:`dhp.simulate` runs), carried inside the extension module;
- ``resources/pump.json``: the pump (units' loss tables on their grids, speed range,
  standby speed, the variable-displacement alternative, the drive) and the parameters'
  defaults, which the binary reads when it is instantiated;
- ``modelDescription.xml``: the variables (:data:`VARIABLES`) with their SI units.

Inputs: ``demand`` (m³/s) and ``load_pressure`` (Pa: the relief valve's setting, or
with ``load_sensing`` the actuators' pressure, the pump asked for ``margin`` more).
The controller reads them at its instants ``start + k·control_period``; between
communication points they hold. Outputs: delivered ``flow``, system ``pressure``,
shaft ``speed``, ``torque`` and power, electrical power, hydraulic power, the
``combination`` (bit mask, Int32) and the efficiencies. Parameters (fixed: set before
initialisation ends): the speed range, standby speed, switching margin, control
period, integrator tolerances, which pump runs, the load.
"""

from __future__ import annotations

import hashlib
import json
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np

from dhp import _dhp
from dhp._dhp import ControlSettings, InputError, IntegratorSettings, LoadSensing
from dhp._lib.checks import real
from dhp._lib.settings import (
    control_settings,
    integrator_settings,
    load_sensing_settings,
    reject_unknown,
)
from dhp.pump import DigitalPump, VariableDisplacementPump

__all__ = ["FMU_RELIEF_PRESSURE", "MODEL_IDENTIFIER", "VARIABLES", "Variable", "fmu"]

#: The FMU's model identifier: the binary is ``binaries/x86_64-linux/dhp_pump.so``.
MODEL_IDENTIFIER = "dhp_pump"

#: The spec layout and value references the binary knows (``VARIABLES_VERSION`` in
#: ``crates/dhp-fmu/src/variables.rs``).
FORMAT = 1

#: The safety valve's start value under load sensing, Pa, where the LoadSensing given
#: names none: an FMU knows no cycle whose highest pressure it could follow (25 MPa, above
#: the catalog maps' range).
FMU_RELIEF_PRESSURE = 25e6


@dataclass(frozen=True)
class Variable:
    """One variable of the model description."""

    name: str
    value_reference: int
    causality: str  # input, output, parameter
    type: str  # Float64, Int32, Boolean
    unit: str | None
    description: str
    needs: str | None = None  # "digital" or "variable": only in FMUs carrying that pump


#: Every variable, in the model description's order (value references as the binary's).
VARIABLES = (
    Variable("time", 0, "independent", "Float64", "s", "simulation time"),
    Variable("demand", 1, "input", "Float64", "m3/s", "demanded flow"),
    Variable(
        "load_pressure",
        2,
        "input",
        "Float64",
        "Pa",
        "relief valve setting; with load_sensing the actuators' pressure",
    ),
    Variable("flow", 10, "output", "Float64", "m3/s", "flow delivered into the system"),
    Variable("pressure", 11, "output", "Float64", "Pa", "system pressure"),
    Variable("speed", 12, "output", "Float64", "rad/s", "shaft speed"),
    Variable("torque", 13, "output", "Float64", "N.m", "the pump's shaft torque"),
    Variable("power_shaft", 14, "output", "Float64", "W", "shaft power"),
    Variable("power_electrical", 15, "output", "Float64", "W", "power the drive draws"),
    Variable("power_hydraulic", 16, "output", "Float64", "W", "hydraulic power delivered"),
    Variable("eta_v", 17, "output", "Float64", None, "volumetric efficiency"),
    Variable("eta_m", 18, "output", "Float64", None, "mechanical efficiency"),
    Variable("eta_g", 19, "output", "Float64", None, "global efficiency"),
    Variable("eta_system", 20, "output", "Float64", None, "efficiency after the valves"),
    Variable(
        "displacement_fraction", 21, "output", "Float64", None, "VDP swash plate (1: digital)"
    ),
    Variable("relief_flow", 22, "output", "Float64", "m3/s", "flow over the relief valve"),
    Variable("combination", 30, "output", "Int32", None, "active units, bit i = unit i"),
    Variable("speed_min", 40, "parameter", "Float64", "rad/s", "lowest speed", "digital"),
    Variable("speed_max", 41, "parameter", "Float64", "rad/s", "highest speed", "digital"),
    Variable("standby_speed", 42, "parameter", "Float64", "rad/s", "speed at no demand", "digital"),
    Variable("switch_margin", 43, "parameter", "Float64", None, "share of shaft power"),
    Variable("control_period", 44, "parameter", "Float64", "s", "controller period"),
    Variable("rtol", 45, "parameter", "Float64", None, "integrator's relative tolerance"),
    Variable("atol_scale", 46, "parameter", "Float64", None, "scales absolute tolerances"),
    Variable("margin", 47, "parameter", "Float64", "Pa", "load-sensing margin"),
    Variable("relief_pressure", 48, "parameter", "Float64", "Pa", "load sensing: safety valve"),
    Variable("vdp_speed", 49, "parameter", "Float64", "rad/s", "VDP shaft speed", "variable"),
    Variable("vdp_tau", 50, "parameter", "Float64", "s", "VDP swash-plate lag", "variable"),
    Variable("variable_pump", 60, "parameter", "Boolean", None, "run the VDP"),
    Variable("load_sensing", 61, "parameter", "Boolean", None, "a load-sensing load"),
)

#: (name, exponents of kg, m, s, rad) of each unit used.
_UNITS = {
    "m3/s": {"m": 3, "s": -1},
    "Pa": {"kg": 1, "m": -1, "s": -2},
    "rad/s": {"rad": 1, "s": -1},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "W": {"kg": 1, "m": 2, "s": -3},
    "s": {"s": 1},
}


def _table(a: Any) -> Any:
    return np.asarray(a).tolist()


def _covered(a: Any) -> Any:
    return None if a is None else np.asarray(a, dtype=bool).tolist()


def _drive(drive: Any) -> dict[str, Any] | None:
    if drive is None:
        return None
    c = drive._core
    return {
        "speed_nodes": _table(c.speed_nodes),
        "torque_nodes": _table(c.torque_nodes),
        "loss": _table(c.loss_table),
        "covered": _covered(c.covered),
        "limit_speeds": [float(v) for v in c.limit_speeds],
        "limit_torques": [float(v) for v in c.limit_torques],
        "inertia": float(c.inertia),
        "regenerative": bool(c.regenerative),
        "speed_bandwidth": float(c.speed_bandwidth),
    }


def _digital(pump: DigitalPump) -> dict[str, Any]:
    lo, hi = pump.speed_range
    return {
        "units": [
            {
                "name": u.name,
                "displacement": u._core.displacement,
                "speed_nodes": _table(u._core.speed_nodes),
                "pressure_nodes": _table(u._core.pressure_nodes),
                "leakage": _table(u._core.leakage),
                "torque_loss": _table(u._core.torque_loss),
                "leakage_covered": _covered(u._core.leakage_covered),
                "torque_covered": _covered(u._core.torque_covered),
            }
            for u in pump.units
        ],
        "speed_min": lo,
        "speed_max": hi,
        "standby_speed": pump.standby_speed,
        "vent_pressure": pump.vent_pressure,
        "speeds": pump.speeds,
        "drive": _drive(pump.drive),
        "inertia": pump.inertia,
    }


def _variable(pump: VariableDisplacementPump) -> dict[str, Any]:
    c = pump.unit._core
    return {
        "name": pump.unit.name,
        "max_displacement": c.max_displacement,
        "speed_nodes": _table(c.speed_nodes),
        "pressure_nodes": _table(c.pressure_nodes),
        "fraction_nodes": _table(c.fraction_nodes),
        "leakage": _table(c.leakage),
        "torque_loss": _table(c.torque_loss),
        "leakage_covered": _covered(c.leakage_covered),
        "torque_covered": _covered(c.torque_covered),
        "speed": pump.speed,
        "tau": pump.tau,
        "reference": pump.reference,
        "drive": _drive(pump.drive),
    }


def _start(v: Variable, spec: dict[str, Any], kind: str) -> str:
    """The start value of `v` as the model description writes it."""
    d = spec["defaults"]
    digital, variable = spec["digital"], spec["variable"]
    values: dict[str, Any] = {
        "demand": 0.0,
        "load_pressure": d["load_pressure"],
        "speed_min": digital and digital["speed_min"],
        "speed_max": digital and digital["speed_max"],
        "standby_speed": digital and digital["standby_speed"],
        "vdp_speed": variable and variable["speed"],
        "vdp_tau": variable and variable["tau"],
        "variable_pump": kind == "variable",
        **{k: d[k] for k in d if k != "load_pressure"},
    }
    value = values[v.name]
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(float(value))


def _model_description(spec: dict[str, Any], name: str, kind: str, period: float) -> str:
    from dhp._dhp import __version__

    present = [
        v
        for v in VARIABLES
        if v.needs is None or spec["digital" if v.needs == "digital" else "variable"]
    ]
    units = "\n".join(
        f'    <Unit name="{u}"><BaseUnit '
        + " ".join(f'{k}="{e}"' for k, e in exps.items())
        + "/></Unit>"
        for u, exps in _UNITS.items()
    )
    rows = []
    for v in present:
        attrs = [
            f"name={quoteattr(v.name)}",
            f'valueReference="{v.value_reference}"',
            f'causality="{v.causality}"',
            f"description={quoteattr(v.description)}",
        ]
        if v.causality == "parameter":
            attrs.append('variability="fixed"')
        elif v.causality == "independent":
            attrs.append('variability="continuous"')
        elif v.type != "Float64":
            attrs.append('variability="discrete"')
        else:
            attrs.append('variability="continuous"')
        if v.unit is not None:
            attrs.append(f'unit="{v.unit}"')
        if v.causality not in ("output", "independent"):
            attrs.append(f'start="{_start(v, spec, kind)}"')
        rows.append(f"    <{v.type} {' '.join(attrs)}/>")
    outputs = [v for v in present if v.causality == "output"]
    structure = "\n".join(
        [f'    <Output valueReference="{v.value_reference}"/>' for v in outputs]
        + [f'    <InitialUnknown valueReference="{v.value_reference}"/>' for v in outputs]
    )
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName={quoteattr(name)}
  description="dhp pump in its test circuit (compiled plant, no Python needed)"
  generationTool="dhp {__version__}"
  instantiationToken="{spec["instantiation_token"]}"
  variableNamingConvention="flat">
  <CoSimulation
    modelIdentifier="{MODEL_IDENTIFIER}"
    canHandleVariableCommunicationStepSize="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canGetAndSetFMUState="false"
    canSerializeFMUState="false"
    hasEventMode="false"
    canReturnEarlyAfterIntermediateUpdate="false"
    providesIntermediateUpdate="false"/>
  <UnitDefinitions>
{units}
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="errors: bad parameters or inputs, failed steps"/>
    <Category name="logDebug" description="initialisation details"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stepSize="{period!r}"/>
  <ModelVariables>
{chr(10).join(rows)}
  </ModelVariables>
  <ModelStructure>
{structure}
  </ModelStructure>
</fmiModelDescription>
"""


def fmu(
    pump: DigitalPump | VariableDisplacementPump,
    path: str | Path,
    *,
    vdp: VariableDisplacementPump | None = None,
    load_pressure: float = 10e6,
    control: ControlSettings | None = None,
    integrator: IntegratorSettings | None = None,
    load_sensing: bool | LoadSensing = False,
    model_name: str | None = None,
    **deprecated: Any,
) -> Path:
    """Write `pump` as an FMI 3.0 co-simulation FMU to `path` (``.fmu`` added if
    missing); returns the file written.

    `pump` is a :class:`dhp.DigitalPump` (with `vdp`, a
    :class:`dhp.VariableDisplacementPump` carried as the alternative the
    ``variable_pump`` parameter selects) or a variable pump alone. The keywords are the
    parameters' defaults (SI units; a user of the FMU may change each before
    initialisation): the relief setting `load_pressure` (the ``load_pressure`` input's
    start), the controller's switching margin and period from `control` (a
    :class:`dhp.ControlSettings`), the integrator's relative tolerance and absolute
    tolerance scale from `integrator` (a :class:`dhp.IntegratorSettings`; as
    :func:`dhp.simulate` takes both, their defaults the core's), and with
    `load_sensing` (True, or a :class:`dhp.LoadSensing`; its defaults the core's) a
    load-sensing load with its margin and its safety valve at its relief pressure (the
    FMU knows no cycle to derive one from: :data:`FMU_RELIEF_PRESSURE` when not given).
    The
    FMU runs the greedy controller with `control`'s commutations (dhp's default, the
    speed and valves coordinated, or the paper's stepped speed: ``ControlSettings.paper()``;
    an FMU written before 0.3 runs the stepped speed); another policy or a closed margin
    loop in `control` is refused, as is a fixed step or another largest step in
    `integrator`. The keywords ``switch_margin``, ``control_period``, ``rtol``,
    ``atol_scale``, ``margin`` and ``relief_pressure`` still work for this release, with
    a :class:`DeprecationWarning`.

    Raises :class:`dhp.InputError` for a pump of another type, a bad setting, or a build
    of dhp that carries no FMU binary (only Linux x86-64 builds do).
    """
    control = control_settings(control, deprecated, "dhp.export.fmu")
    integrator = integrator_settings(integrator, deprecated, "dhp.export.fmu")
    sensing_on = not isinstance(load_sensing, (bool, np.bool_)) or bool(load_sensing)
    given = None if isinstance(load_sensing, (bool, np.bool_)) else load_sensing
    if given is None and not isinstance(load_sensing, (bool, np.bool_)):
        raise InputError("load_sensing: True, False or a dhp.LoadSensing, got None")
    sensing = load_sensing_settings(given, deprecated, "dhp.export.fmu") or LoadSensing()
    reject_unknown(deprecated, "fmu")
    margin = sensing.margin
    relief_pressure = (
        FMU_RELIEF_PRESSURE if sensing.relief_pressure is None else sensing.relief_pressure
    )
    default_control, default_integrator = ControlSettings(), IntegratorSettings()
    if control.policy != default_control.policy:
        raise InputError(
            f"control: the FMU runs the greedy controller; policy {control.policy!r} is not "
            "exported"
        )
    if control.margin_bandwidth != default_control.margin_bandwidth:
        raise InputError(
            f"control: the FMU's load-sensing pump commands the demand "
            f"(margin_bandwidth={default_control.margin_bandwidth!r}); "
            f"margin_bandwidth={control.margin_bandwidth!r} is not exported"
        )
    if (integrator.fixed_step, integrator.max_step) != (
        default_integrator.fixed_step,
        default_integrator.max_step,
    ):
        raise InputError(
            "integrator: the FMU takes the relative tolerance and the absolute tolerance "
            "scale; a fixed step or another largest step is not exported"
        )
    control_period, switch_margin = control.control_period, control.switch_margin
    rtol, atol_scale = integrator.rtol, integrator.atol_scale
    digital: DigitalPump | None
    variable: VariableDisplacementPump | None
    if isinstance(pump, VariableDisplacementPump):
        if vdp is not None:
            raise InputError("vdp: give it with a digital pump, not with a variable one")
        digital, variable, kind = None, pump, "variable"
    elif isinstance(pump, DigitalPump):
        if vdp is not None and not isinstance(vdp, VariableDisplacementPump):
            raise InputError(f"vdp: a VariableDisplacementPump, got {type(vdp).__name__}")
        digital, variable, kind = pump, vdp, "digital"
    else:
        raise InputError(
            f"pump: a DigitalPump or VariableDisplacementPump, got {type(pump).__name__}"
        )
    for key, value in (
        ("load_pressure", load_pressure),
        ("margin", margin),
        ("relief_pressure", relief_pressure),
    ):
        if real(value, key) <= 0:
            raise InputError(f"{key}: must be > 0, got {value}")
    binary = _dhp.fmu_binary()
    if not binary:
        raise InputError("this build of dhp carries no FMU binary (Linux x86-64 builds do)")
    out = Path(path)
    if out.suffix != ".fmu":
        out = out.with_name(out.name + ".fmu")
    if out.is_dir():
        raise InputError(f"path: {out} is a folder")
    spec: dict[str, Any] = {
        "format": FORMAT,
        "instantiation_token": "",
        "variables": [],
        "digital": None if digital is None else _digital(digital),
        "variable": None if variable is None else _variable(variable),
        "defaults": {
            "load_pressure": float(load_pressure),
            "switch_margin": float(switch_margin),
            "control_period": float(control_period),
            "rtol": float(rtol),
            "atol_scale": float(atol_scale),
            "load_sensing": sensing_on,
            "margin": float(margin),
            "relief_pressure": float(relief_pressure),
            "commutation": control.commutation,
        },
    }
    spec["variables"] = [
        [v.value_reference, v.name]
        for v in VARIABLES
        if v.needs is None or spec["digital" if v.needs == "digital" else "variable"]
    ]
    # The token is the content's digest: the same pump and settings, the same FMU.
    digest = hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()
    spec["instantiation_token"] = (
        f"{{{digest[:8]}-{digest[8:12]}-{digest[12:16]}-{digest[16:20]}-{digest[20:32]}}}"
    )
    name = model_name or f"dhp {kind} pump"
    description = _model_description(spec, name, kind, float(control_period))
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("modelDescription.xml", description)
        z.writestr(f"binaries/x86_64-linux/{MODEL_IDENTIFIER}.so", binary)
        z.writestr("resources/pump.json", json.dumps(spec))
    return out
