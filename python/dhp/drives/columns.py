"""The columns of a drive data table: unit-named, in the vocabulary of pump maps.

Every column name carries its unit (``speed_rpm``, ``torque_nm``, ``loss_kw``,
``eta_pct``); each names one quantity and the factor that takes it to SI (efficiencies
to fractions). :func:`quantities` finds which quantity each column gives, refusing
unknown, unit-less and ambiguous columns with the nearest valid name.
"""

from __future__ import annotations

from dhp._dhp import MapError
from dhp._lib import tables
from dhp._lib.columns import IGNORED, also_unknown, by_quantity, known, unknown
from dhp.units import RAD_S_PER_RPM

__all__ = ["IGNORED", "LOSS_GROUP", "QUANTITY_HINT", "SCHEMA", "UNITS", "quantities"]

# column name -> (quantity, factor to SI)
UNITS: dict[str, tuple[str, float]] = {
    "speed_rpm": ("speed", RAD_S_PER_RPM),
    "speed_rad_s": ("speed", 1.0),
    "torque_nm": ("torque", 1.0),
    "eta": ("eta", 1.0),
    "eta_pct": ("eta", 1e-2),
    "loss_w": ("loss", 1.0),
    "loss_kw": ("loss", 1e3),
    "power_in_w": ("power_in", 1.0),
    "power_in_kw": ("power_in", 1e3),
    "torque_max_nm": ("torque_max", 1.0),
    "inertia_kgm2": ("inertia", 1.0),
}
#: The quantities a row's losses may come from, most direct first.
LOSS_GROUP = ("loss", "power_in", "eta")
QUANTITY_HINT = {
    "speed": "speed_rpm or speed_rad_s",
    "torque": "torque_nm (shaft torque), or torque_max_nm (the torque limit)",
    "eta": "eta (fraction 0-1) or eta_pct (percent)",
    "efficiency": "eta (fraction 0-1) or eta_pct (percent)",
    "loss": "loss_w or loss_kw",
    "losses": "loss_w or loss_kw",
    "power": "power_in_w or power_in_kw (electrical input power)",
    "input": "power_in_w or power_in_kw (electrical input power)",
    "inertia": "inertia_kgm2",
}

SCHEMA = tables.Schema(
    names=frozenset(UNITS),
    ignored=IGNORED,
    error=MapError,
    example="speed_rpm, torque_nm, loss_w",
)


def quantities(table: tables.Table) -> dict[str, str]:
    """Quantity -> column of `table`, refusing unknown, unit-less and ambiguous columns."""
    strange = unknown(table, UNITS)
    if strange:
        column, others = strange[0], strange[1:]
        header = table.headers.get(column, column)
        stem = header.strip().lower().replace(" ", "_").split("_")[0]
        near = tables.suggest(header, UNITS)
        if stem in QUANTITY_HINT:
            message = (
                f"cannot tell what this column holds in which unit: name it {QUANTITY_HINT[stem]}"
            )
        else:
            message = "unknown column"
            if near:
                message += f" (did you mean {near}?)"
        message += also_unknown(table, others) + known(UNITS)
        raise table.fail(message + "; columns={...} maps a file's own headers", column=column)
    required = {q: QUANTITY_HINT[q] for q in ("speed", "torque")}
    found = by_quantity(table, UNITS, IGNORED, required)
    if not any(q in found for q in LOSS_GROUP):
        raise table.fail(
            "no loss column: add one of eta / eta_pct (efficiency), loss_w / loss_kw "
            "(loss power) or power_in_w / power_in_kw (electrical input power)"
        )
    return found
