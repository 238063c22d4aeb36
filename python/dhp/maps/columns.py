"""The columns of a pump data table: dhp's unit-named column schema and quantity hints.

Every column name carries its unit (``speed_rpm``, ``flow_lpm``, ``eta_v_pct``); each
names one quantity and the factor that takes it to SI (efficiencies to fractions).
:func:`quantities` finds which quantity each column of a table gives, refusing
unknown, unit-less and ambiguous columns with the nearest valid name.
"""

from __future__ import annotations

from dhp._dhp import MapError
from dhp._lib import tables
from dhp._lib.columns import IGNORED, also_unknown, by_quantity, known, unknown
from dhp.units import M3RAD_PER_CC_REV, M3S_PER_LPM, PA_PER_BAR, RAD_S_PER_RPM

__all__ = [
    "EFFICIENCIES",
    "FLOW_GROUP",
    "IGNORED",
    "QUANTITY_HINT",
    "SCHEMA",
    "TORQUE_GROUP",
    "UNITS",
    "quantities",
]

# column name -> (quantity, factor to SI)
UNITS: dict[str, tuple[str, float]] = {
    "speed_rpm": ("speed", RAD_S_PER_RPM),
    "speed_rad_s": ("speed", 1.0),
    "pressure_bar": ("pressure", PA_PER_BAR),
    "pressure_mpa": ("pressure", 1e6),
    "pressure_kpa": ("pressure", 1e3),
    "pressure_pa": ("pressure", 1.0),
    "pressure_psi": ("pressure", 6894.757293168),
    "flow_lpm": ("flow", M3S_PER_LPM),
    "flow_m3s": ("flow", 1.0),
    "flow_gpm": ("flow", 3.785411784e-3 / 60.0),
    "eta_v": ("eta_v", 1.0),
    "eta_v_pct": ("eta_v", 1e-2),
    "torque_nm": ("torque", 1.0),
    "power_kw": ("power", 1e3),
    "eta_m": ("eta_m", 1.0),
    "eta_m_pct": ("eta_m", 1e-2),
    "displacement_fraction": ("fraction", 1.0),
    "displacement_pct": ("fraction", 1e-2),
    "displacement_cc_rev": ("displacement", M3RAD_PER_CC_REV),
    "displacement_m3_rad": ("displacement", 1.0),
}
QUANTITY_HINT = {
    "speed": "speed_rpm or speed_rad_s",
    "pressure": "pressure_bar, pressure_mpa, pressure_kpa, pressure_pa or pressure_psi",
    "flow": "flow_lpm, flow_m3s or flow_gpm",
    "torque": "torque_nm",
    "eta": "eta_v or eta_m (fractions 0-1), eta_v_pct or eta_m_pct (percent)",
    "displacement": (
        "displacement_cc_rev or displacement_m3_rad (the unit's displacement), "
        "displacement_fraction (0-1) or displacement_pct (a variable unit's setting)"
    ),
}
FLOW_GROUP = ("flow", "eta_v")
TORQUE_GROUP = ("torque", "power", "eta_m")
EFFICIENCIES = {"eta_v": "volumetric efficiency", "eta_m": "mechanical efficiency"}

SCHEMA = tables.Schema(
    names=frozenset(UNITS),
    ignored=IGNORED,
    error=MapError,
    example="speed_rpm, pressure_bar, flow_lpm, torque_nm",
)


def quantities(table: tables.Table) -> dict[str, str]:
    """Quantity -> column of `table`, refusing unknown, unit-less and ambiguous columns."""
    strange = unknown(table, UNITS)
    if strange:
        column, others = strange[0], strange[1:]
        stem = column.split("_")[0]
        near = _guess(table.headers.get(column, column))
        if stem in QUANTITY_HINT:
            message = f"cannot tell the unit of this column: name it {QUANTITY_HINT[stem]}"
        else:
            message = "unknown column"
        if near:
            message += f" (did you mean {near}?)"
        message += also_unknown(table, others)
        guesses = [(table.headers.get(c, c), _guess(table.headers.get(c, c))) for c in strange]
        shown = [f"{h!r}: {g!r}" for h, g in guesses if g is not None]
        if shown:
            message += "; rename, or map with columns={" + ", ".join(shown) + "}"
        raise table.fail(message + known(UNITS), column=column)
    found = by_quantity(table, UNITS, IGNORED, {q: QUANTITY_HINT[q] for q in ("speed", "pressure")})
    if not any(q in found for q in FLOW_GROUP) and not any(q in found for q in TORQUE_GROUP):
        raise table.fail("no flow or torque column: add flow_lpm and/or torque_nm")
    if sum(q in found for q in FLOW_GROUP) > 1:
        raise table.fail("give flow as one of flow_* or eta_v, not both")
    if sum(q in found for q in TORQUE_GROUP) > 1:
        raise table.fail("give torque as one of torque_nm, power_kw or eta_m, not several")
    return found


def _guess(header: str) -> str | None:
    """The dhp name a header most likely means; a unit-less quantity (``pressure``)
    gets none, since its unit cannot be guessed."""
    near = tables.suggest(header, UNITS, close=False)
    if near is not None:
        return near
    near = tables.suggest(header, UNITS)
    stem = header.strip().lower().split("_")[0].split(" ")[0]
    if near is None or stem in QUANTITY_HINT:
        return None
    return near
