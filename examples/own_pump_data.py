"""Your own pump data: a data sheet as it comes, read into a unit and mapped.

A supplier's table rarely uses dhp's column names. This script writes one the way a
German spreadsheet would export it (headers with units in brackets, ``;`` between
fields, decimal commas), then reads it with :func:`dhp.maps.read`, mapping the headers
to dhp's names. It prints what ingestion did and the unit's best efficiency, and draws
its efficiency maps into own_pump_data.png. The numbers are those of the shipped
azpw-5.5 table (representative data), so the result can be compared with the catalog.
"""

import polars as pl

import dhp
from dhp import catalog, plot
from dhp import units as u

# A data sheet as a supplier might send it (made here from the shipped table).
sheet = pl.read_csv(catalog.path("azpw-5.5")).drop("displacement_cc_rev")
sheet = sheet.rename(
    {
        "speed_rpm": "Drehzahl [1/min]",
        "pressure_bar": "Druck [bar]",
        "flow_lpm": "Volumenstrom [l/min]",
        "torque_nm": "Drehmoment [Nm]",
    }
)
sheet.write_csv("datasheet.csv", separator=";", decimal_comma=True)

# Read it: the separator and the decimal commas are recognised; the headers are mapped.
own_headers = dhp.FileFormat(
    columns={
        "Drehzahl [1/min]": "speed_rpm",
        "Druck [bar]": "pressure_bar",
        "Volumenstrom [l/min]": "flow_lpm",
        "Drehmoment [Nm]": "torque_nm",
    }
)
unit = dhp.maps.read(
    "datasheet.csv",
    displacement=u.cc_per_rev(5.5),
    format=own_headers,
    name="my 5.5 cc gear pump",
)
print(unit.report.describe())

peak = unit.peak_efficiency()
print(
    f"peak eta_g {peak.eta_g:.3f} at {u.to_rpm(peak.speed):.0f} rpm, "
    f"{u.to_mpa(peak.pressure):.1f} MPa"
)
eta_v, eta_m, eta_g = unit.efficiency(u.rpm(1200.0), u.mpa(15.0))
print(f"at 1200 rpm and 15 MPa: eta_v {eta_v:.3f}, eta_m {eta_m:.3f}, eta_g {eta_g:.3f}")

fig = plot.unit_map(unit)
fig.savefig("own_pump_data.png", dpi=100)
