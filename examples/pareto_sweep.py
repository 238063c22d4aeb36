"""Which design? A small sweep over unit sizes and its Pareto front.

Every two- and three-unit design from a handful of sizes (in m³/rad, written in
cm³/rev through dhp.units) is scored over the paper's cycle at 10 MPa by the compiled
core (quasi-statically, on all cores); designs that cannot serve the whole cycle are
dropped; the non-dominated front of useful efficiency against flow resolution (the
largest gap between the flows the combinations give at the lowest speed) is printed
(in cm³/rev and L/min) and drawn into pareto_sweep.png.
"""

from dhp import cycles, plot, sweep
from dhp import units as u

sizes = [u.cc_per_rev(s) for s in (2, 3, 4, 5.5, 8, 11)]  # m³/rad
designs = sweep.grid(sizes, [2, 3], min_total=u.cc_per_rev(12), max_total=u.cc_per_rev(24))
frame = sweep.run(designs, cycles.paper(), load_pressures=[u.mpa(10.0)])
print(f"{len(designs)} designs scored, {frame['covers_cycle'].sum()} cover the cycle")

covering = frame.filter(frame["covers_cycle"])
objectives = {"useful_efficiency": "max", "flow_resolution_m3s": "min"}  # the frame is SI
front = sweep.pareto(covering, objectives).sort("useful_efficiency", descending=True)
shown = front.select(
    "displacements_m3_rad", "useful_efficiency", "flow_resolution_m3s", "commutations"
)
print(sweep.in_display_units(shown))  # cm³/rev and L/min to read

fig = plot.pareto_front(covering, front=front)
fig.savefig("pareto_sweep.png", dpi=100)
