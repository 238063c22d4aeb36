"""Loss maps: the core grid, ingestion of manufacturer tables, the catalog."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import polars as pl
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dhp
from dhp import catalog, maps, synth
from dhp import units as u

GEAR = ("azpw-4", "azpw-5.5", "azpw-8")


def test_catalog_lists_and_loads_the_four_units():
    assert catalog.names() == ["a10vo-28", "azpw-4", "azpw-5.5", "azpw-8"]
    for name in GEAR:
        unit = catalog.load(name)
        assert isinstance(unit, dhp.FixedUnit)
        assert unit.name == name
    vdp = catalog.load("a10vo-28")
    assert isinstance(vdp, dhp.VariableUnit)
    assert vdp.max_displacement == pytest.approx(u.cc_per_rev(28.0))
    with pytest.raises(KeyError, match="azpw-4"):
        catalog.load("nope")


def test_ideal_unit_is_lossless_everywhere():
    unit = dhp.FixedUnit.ideal(u.cc_per_rev(4.0))
    omega = u.rpm(np.linspace(100, 3000, 7))
    dp = u.mpa(np.linspace(0.1, 30, 7))
    ev, em, eg = unit.efficiency(omega, dp)
    np.testing.assert_array_equal(ev, 1.0)
    np.testing.assert_array_equal(em, 1.0)
    np.testing.assert_array_equal(eg, 1.0)
    np.testing.assert_allclose(unit.flow(omega, dp), omega * unit.displacement, rtol=1e-15)
    assert not unit.extrapolated(omega, dp).any()


@pytest.mark.parametrize("name", [*GEAR, "a10vo-28"])
def test_round_trip_synth_csv_read_agrees_with_the_loss_model(name):
    """synth → CSV → read → evaluate reproduces the loss model.

    Error budget: the shipped tables round flow to 0.01 L/min and torque to 0.01 N·m
    (so ±0.005 at each point), the map is bilinear between nodes 10 bar apart (the model
    is nearly linear in Δp and ω, so between curves the error stays small), and the
    fit's curvature penalty is weak. We assert 0.02 L/min and 0.03 N·m over the data
    range, a few rounding steps.
    """
    spec = synth.UNITS[name]
    unit = catalog.load(name)
    rng = np.random.default_rng(1)
    n = 400
    omega = u.rpm(rng.uniform(800 if spec.kind == "variable" else 500, 1700, n))
    dp = u.bar(rng.uniform(20, 240, n))
    if spec.kind == "variable":
        eps = rng.uniform(0.1, 1.0, n)
        model_q = omega * eps * spec.displacement - spec.model.flow_loss(
            omega, dp, spec.displacement, eps
        )
        model_t = dp * eps * spec.displacement + spec.model.torque_loss(
            omega, dp, spec.displacement, eps
        )
        q, t = unit.flow(omega, dp, eps), unit.torque(omega, dp, eps)
    else:
        model_q = omega * spec.displacement - spec.model.flow_loss(omega, dp, spec.displacement)
        model_t = dp * spec.displacement + spec.model.torque_loss(omega, dp, spec.displacement)
        q, t = unit.flow(omega, dp), unit.torque(omega, dp)
    assert np.max(np.abs(u.to_lpm(q - model_q))) < 0.02
    assert np.max(np.abs(t - model_t)) < 0.03


def test_efficiency_is_eq_1_to_3(gear_units):
    unit = gear_units[0]
    omega, dp = u.rpm(1200.0), u.mpa(15.0)
    ev, em, eg = unit.efficiency(omega, dp)
    q, t = unit.flow(omega, dp), unit.torque(omega, dp)
    assert ev == pytest.approx(q / (omega * unit.displacement), rel=1e-12)
    assert em == pytest.approx(dp * unit.displacement / t, rel=1e-12)
    assert eg == pytest.approx(dp * q / (t * omega), rel=1e-12)
    assert 0 < eg < ev <= 1 and eg < em <= 1


def test_drag_at_zero_pressure_is_finite_and_positive(gear_units):
    for unit in gear_units:
        assert unit.loss_torque(u.rpm(1000), 0.0) > 0
        assert unit.leakage(u.rpm(1000), 0.0) == pytest.approx(0.0, abs=1e-12)
        # No data below 10 bar: honest about it.
        assert unit.extrapolated(u.rpm(1000), 0.0)
        assert not unit.extrapolated(u.rpm(1000), u.bar(100))


def test_report_says_what_was_read(gear_units):
    report = gear_units[0].report
    assert report.kind == "fixed"
    assert report.points == report.flow_points == report.torque_points > 50
    assert report.pressure_data == pytest.approx((u.bar(10), u.bar(250)))
    assert 0 < report.leakage_extrapolated < 0.2  # the 0-bar column lies outside the data
    assert report.flow_residual_max < u.lpm(0.01)
    assert "extrapolated" in report.describe()


def _table(tmp_path: Path, frame: pl.DataFrame, name: str = "unit.csv") -> Path:
    path = tmp_path / name
    frame.write_csv(path)
    return path


def test_a_user_file_in_other_units_reads_to_the_same_map(tmp_path):
    frame = synth.table(synth.UNITS["azpw-8"])
    si = frame.select(
        speed_rad_s=pl.col("speed_rpm") * (2 * np.pi / 60),
        pressure_mpa=pl.col("pressure_bar") / 10,
        flow_m3s=pl.col("flow_lpm") / 60000,
        torque_nm=pl.col("torque_nm"),
    )
    other = maps.read(_table(tmp_path, si), displacement=u.cc_per_rev(8.0))
    shipped = catalog.load("azpw-8")
    omega = u.rpm(np.linspace(500, 1700, 13))
    dp = u.mpa(np.linspace(1, 25, 13))
    np.testing.assert_allclose(other.flow(omega, dp), shipped.flow(omega, dp), rtol=1e-9)
    np.testing.assert_allclose(other.torque(omega, dp), shipped.torque(omega, dp), rtol=1e-9)


def test_scattered_digitised_points_grid_and_say_where_they_extrapolate(tmp_path):
    """Points at irregular speeds on three pressure curves, flow and torque digitised
    separately: the map still follows the model between the curves."""
    spec = synth.UNITS["azpw-5.5"]
    rng = np.random.default_rng(7)
    rows = []
    for p_bar in (30.0, 120.0, 210.0):
        for rpm_ in np.sort(rng.uniform(600, 1800, 9)):
            omega, dp = u.rpm(rpm_), u.bar(p_bar)
            q = omega * spec.displacement - spec.model.flow_loss(omega, dp, spec.displacement)
            t = dp * spec.displacement + spec.model.torque_loss(omega, dp, spec.displacement)
            rows.append(
                {
                    "speed_rpm": rpm_,
                    "pressure_bar": p_bar,
                    "flow_lpm": u.to_lpm(q),
                    "torque_nm": None,
                }
            )
            rows.append(
                {"speed_rpm": rpm_ + 3.0, "pressure_bar": p_bar, "flow_lpm": None, "torque_nm": t}
            )
    path = _table(tmp_path, pl.DataFrame(rows))
    unit = maps.read(path, displacement=spec.displacement)
    assert unit.report.flow_points == unit.report.torque_points == 27
    omega, dp = u.rpm(1200.0), u.bar(165.0)  # between curves: interpolated
    q_model = omega * spec.displacement - spec.model.flow_loss(omega, dp, spec.displacement)
    assert unit.flow(omega, dp) == pytest.approx(q_model, rel=2e-3)
    assert not unit.extrapolated(omega, dp)
    assert unit.extrapolated(u.rpm(1200.0), u.bar(250.0))  # above the last curve
    assert unit.report.torque_extrapolated > 0


def test_units_pickle(gear_units, paper_vdp):
    unit = pickle.loads(pickle.dumps(gear_units[1]))
    assert unit.name == "azpw-5.5"
    assert unit.flow(100.0, 1e7) == gear_units[1].flow(100.0, 1e7)
    v = pickle.loads(pickle.dumps(paper_vdp.unit))
    assert v.torque(100.0, 1e7, 0.5) == paper_vdp.unit.torque(100.0, 1e7, 0.5)
    ideal = pickle.loads(pickle.dumps(dhp.FixedUnit.ideal(1e-6)))
    assert ideal.efficiency(100.0, 1e7) == (1.0, 1.0, 1.0)


def test_broadcasting_and_scalars(gear_units):
    unit = gear_units[0]
    assert isinstance(unit.flow(100.0, 1e7), float)
    grid = unit.flow(np.array([[50.0], [100.0]]), np.array([1e6, 1e7, 2e7]))
    assert grid.shape == (2, 3)
    with pytest.raises(dhp.InputError, match="broadcast"):
        unit.flow(np.zeros(2), np.zeros(3))
    with pytest.raises(dhp.InputError, match=r"dp\[1\]"):
        unit.flow(np.array([1.0, 2.0]), np.array([1.0, np.nan]))
    with pytest.raises(dhp.InputError, match="omega"):
        unit.efficiency(-1.0, 1e7)


# --- bad files: each class gives a MapError that names file, row and column ---------

GOOD = {
    "speed_rpm": [500.0, 1000.0, 1500.0, 500.0, 1000.0, 1500.0],
    "pressure_bar": [50.0, 50.0, 50.0, 200.0, 200.0, 200.0],
    "flow_lpm": [1.9, 3.9, 5.9, 1.7, 3.7, 5.7],
    "torque_nm": [4.0, 4.1, 4.2, 14.0, 14.1, 14.2],
}


def _bad(tmp_path: Path, change) -> Path:
    data = {k: list(v) for k, v in GOOD.items()}
    change(data)
    path = tmp_path / "bad.csv"
    lines = [",".join(data)] + [
        ",".join("" if v is None else str(v) for v in row)
        for row in zip(*data.values(), strict=True)
    ]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_the_good_table_reads(tmp_path):
    unit = maps.read(_bad(tmp_path, lambda d: None), displacement=u.cc_per_rev(4.0))
    assert isinstance(unit, dhp.FixedUnit)


@pytest.mark.parametrize(
    ("change", "pattern"),
    [
        (lambda d: d.pop("speed_rpm"), r"bad\.csv: no speed column"),
        (lambda d: d.update(colour=["red"] * 6), r"column 'colour'.*unknown column"),
        (
            lambda d: d.update(pressure=d.pop("pressure_bar")),
            r"column 'pressure'.*cannot tell the unit",
        ),
        (lambda d: d.update(pressure_mpa=[5.0] * 6), r"pressure is given twice"),
        (lambda d: d["flow_lpm"].__setitem__(2, float("nan")), r"row 3, column 'flow_lpm'.*finite"),
        (lambda d: d["speed_rpm"].__setitem__(1, -1000.0), r"row 2, column 'speed_rpm'.*negative"),
        (lambda d: d["flow_lpm"].__setitem__(4, -0.5), r"row 5, column 'flow_lpm'.*negative"),
        (
            lambda d: d["flow_lpm"].__setitem__(0, 2.5),
            r"row 1, column 'flow_lpm'.*volumetric efficiency would be 1\.2",
        ),
        (
            lambda d: d["torque_nm"].__setitem__(3, 10.0),
            r"row 4, column 'torque_nm'.*mechanical efficiency",
        ),
        (
            lambda d: [v.append(v[0] if k != "flow_lpm" else 1.5) for k, v in d.items()],
            r"rows 1 and 7 give the same point different values",
        ),
        (
            lambda d: d.update(
                pressure_bar=[50.0] * 6,
                flow_lpm=[1.9] * 6,
                speed_rpm=[500.0, 700.0, 900.0, 1100.0, 1300.0, 1500.0],
            ),
            r"too few points to span a grid.*one pressure",
        ),
        (
            lambda d: d["speed_rpm"].__setitem__(3, "fast"),
            r"row 4, column 'speed_rpm'.*'fast' is not a number",
        ),
    ],
)
def test_bad_files_name_the_problem(tmp_path, change, pattern):
    path = _bad(tmp_path, change)
    with pytest.raises(dhp.MapError, match=pattern):
        maps.read(path, displacement=u.cc_per_rev(4.0))


def test_agreeing_duplicates_are_merged(tmp_path):
    def dup(d):
        for v in d.values():
            v.append(v[0])

    unit = maps.read(_bad(tmp_path, dup), displacement=u.cc_per_rev(4.0))
    assert unit.report.merged_duplicates == 2  # once for flow, once for torque


def test_missing_displacement_and_empty_files(tmp_path):
    with pytest.raises(dhp.MapError, match="displacement unknown"):
        maps.read(_bad(tmp_path, lambda d: None))
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    with pytest.raises(dhp.MapError, match="empty"):
        maps.read(empty, displacement=1e-6)
    header = tmp_path / "header.csv"
    header.write_text("speed_rpm,pressure_bar,flow_lpm\n")
    with pytest.raises(dhp.MapError, match="no rows"):
        maps.read(header, displacement=1e-6)
    binary = tmp_path / "latin1.csv"
    binary.write_bytes("speed_rpm,pressure_bar,flow_lpm\n500,\xe9\xff,1\n".encode("latin-1"))
    with pytest.raises(dhp.MapError, match=r"latin1\.csv"):
        maps.read(binary, displacement=1e-6)
    with pytest.raises(FileNotFoundError):
        maps.read(tmp_path / "missing.csv", displacement=1e-6)


def test_parquet_reads_like_csv(tmp_path):
    frame = synth.table(synth.UNITS["azpw-4"])
    path = tmp_path / "azpw.parquet"
    frame.write_parquet(path)
    unit = maps.read(path)
    assert unit.flow(150.0, 1.2e7) == pytest.approx(
        catalog.load("azpw-4").flow(150.0, 1.2e7), rel=1e-12
    )


def test_efficiency_columns_instead_of_flow_and_torque(tmp_path):
    d = u.cc_per_rev(4.0)
    frame = (
        pl.DataFrame(GOOD)
        .with_columns(
            eta_v=pl.col("flow_lpm") / (pl.col("speed_rpm") * 4.0e-3),
            eta_m=(pl.col("pressure_bar") * 1e5 * d) / pl.col("torque_nm"),
        )
        .drop("flow_lpm", "torque_nm")
    )
    a = maps.read(_table(tmp_path, frame), displacement=d)
    b = maps.read(_bad(tmp_path, lambda _: None), displacement=d)
    assert a.flow(100.0, 1e7) == pytest.approx(b.flow(100.0, 1e7), rel=1e-9)
    assert a.torque(100.0, 1e7) == pytest.approx(b.torque(100.0, 1e7), rel=1e-9)


# --- the package: one concept per module, numerics in the core -----------------------


def test_the_public_api_is_unchanged():
    assert callable(maps.read) and callable(maps.read_frame) and callable(maps.scaled)
    assert maps.MapError is dhp.MapError
    assert issubclass(maps.MapReport, object) and maps.MapReport.__module__ == "dhp.maps.report"
    assert set(maps.__all__) == {
        "DEFAULT_SMOOTHING",
        "MapError",
        "MapReport",
        "read",
        "read_frame",
        "scaled",
    }


def test_default_smoothing_is_the_cores():
    from dhp.maps import fit

    assert maps.DEFAULT_SMOOTHING == dhp._dhp.DEFAULT_SMOOTHING == 1e-2
    assert fit.DEFAULT_SMOOTHING is dhp._dhp.DEFAULT_SMOOTHING
    import inspect

    for function in (maps.read, maps.read_frame):
        default = inspect.signature(function).parameters["smoothing"].default
        assert default is dhp._dhp.DEFAULT_SMOOTHING


def _modules() -> dict[str, Path]:
    root = Path(dhp.__file__).parent
    return {
        ".".join(p.relative_to(root.parent).with_suffix("").parts): p for p in root.rglob("*.py")
    }


def test_no_module_imports_another_modules_private_names():
    import ast

    for name, path in _modules().items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("dhp"):
                private = [
                    a.name
                    for a in node.names
                    if a.name.startswith("_") and not a.name.startswith("__")
                ]
                # Private *modules* of the package (dhp._dhp, dhp._lib.tables) are fine.
                private = [p for p in private if f"{node.module}.{p}" not in _modules()]
                private = [p for p in private if not (node.module == "dhp" and p == "_dhp")]
                assert not private, f"{name} imports {private} from {node.module}"


def test_maps_modules_say_what_they_hold_and_report_is_a_leaf():
    import ast

    for name, path in _modules().items():
        if name.startswith("dhp.maps") or name == "dhp._lib.tables":
            tree = ast.parse(path.read_text())
            assert ast.get_docstring(tree), f"{name} has no module docstring"

    def imported(name: str) -> list[str]:
        """The dhp modules `name` imports."""
        found = []
        for node in ast.walk(ast.parse(_modules()[name].read_text())):
            if isinstance(node, ast.ImportFrom | ast.Import):
                names = (
                    [node.module]
                    if isinstance(node, ast.ImportFrom)
                    else [a.name for a in node.names]
                )
                found += [n for n in names if n and n.split(".")[0] == "dhp"]
        return found

    # The report imports nothing from dhp but leaves (the layout both reports share).
    for module in imported("dhp.maps.report"):
        assert module.startswith("dhp._lib."), module
        assert imported(module) == [], (module, imported(module))
    # dhp.pump.unit names MapReport from the leaf, not from the reader (no import circle).
    assert "from dhp.maps.report import MapReport" in _modules()["dhp.pump.unit"].read_text()


def test_scaled_is_the_cores_scaling(gear_units):
    unit = gear_units[2]
    big = maps.scaled(unit, 1.5 * unit.displacement)
    assert big.displacement == 1.5 * unit.displacement
    ratio = big.displacement / unit.displacement  # 1.5 to rounding, as the old numpy code
    np.testing.assert_array_equal(big.leakage_table, unit.leakage_table * ratio)
    np.testing.assert_array_equal(big.torque_loss_table, unit.torque_loss_table * ratio)
    np.testing.assert_array_equal(big.speed_nodes, unit.speed_nodes)
    np.testing.assert_array_equal(big._core.leakage_covered, unit._core.leakage_covered)
    assert big.name == "azpw-8×1.5" and big.report is unit.report
    # Efficiency maps are unchanged by the scaling law.
    omega, dp = u.rpm(np.linspace(600, 1600, 5)), u.bar(np.linspace(30, 240, 5))
    np.testing.assert_allclose(big.efficiency(omega, dp), unit.efficiency(omega, dp), rtol=1e-12)
    # The same unit the sweep's family builds outside its sizes.
    family = dhp._dhp.family_unit([g._core for g in gear_units], 1.5 * unit.displacement)
    np.testing.assert_array_equal(big.leakage_table, family.leakage)
    assert maps.scaled(unit, np.float32(1e-6), name="x").name == "x"
    for bad in (0.0, -1e-6, float("nan"), float("inf"), "big"):
        with pytest.raises(dhp.InputError, match="scaled: displacement must be a positive"):
            maps.scaled(unit, bad)  # type: ignore[arg-type]


def test_eval_grid_interpolates_like_the_units(gear_units, paper_vdp):
    rng = np.random.default_rng(3)
    unit = gear_units[0]
    axes = [unit.speed_nodes.tolist(), unit.pressure_nodes.tolist()]
    omega = rng.uniform(0, 300, 500)  # beyond the axes on both sides: clamped
    dp = rng.uniform(-1e6, 4e7, 500).clip(0)
    got = dhp._dhp.eval_grid(axes, unit.leakage_table.ravel(), [omega, dp])
    np.testing.assert_array_equal(got, unit.leakage(omega, dp))
    v = paper_vdp.unit
    axes3 = [v.speed_nodes.tolist(), v.pressure_nodes.tolist(), v.fraction_nodes.tolist()]
    eps = rng.uniform(0, 1, 500)
    got = dhp._dhp.eval_grid(axes3, v.torque_loss_table.ravel(), [omega, dp, eps])
    want = v.loss_torque(omega, dp, eps)
    np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13 * np.abs(want).max())
    with pytest.raises(dhp.InputError, match=r"coords\[1\]\[0\]"):
        dhp._dhp.eval_grid(axes, unit.leakage_table.ravel(), [omega[:1], np.array([np.nan])])
    with pytest.raises(dhp.InputError, match="needs"):
        dhp._dhp.eval_grid(axes, np.zeros(3), [omega, dp])


def test_the_report_measures_the_fit_at_the_data(tmp_path):
    """The residuals in the report are the map's own errors at the data points."""
    frame = synth.table(synth.UNITS["azpw-4"])
    unit = maps.read_frame(frame, source="azpw-4.csv")
    omega = frame["speed_rpm"].to_numpy() * u.RAD_S_PER_RPM
    dp = frame["pressure_bar"].to_numpy() * u.PA_PER_BAR
    q_loss = omega * unit.displacement - frame["flow_lpm"].to_numpy() * u.M3S_PER_LPM
    residual = np.abs(unit.leakage(omega, dp) - q_loss)
    assert unit.report.flow_residual_max == pytest.approx(residual.max(), rel=1e-9)
    assert unit.report.flow_residual_rms == pytest.approx(np.sqrt(np.mean(residual**2)), rel=1e-9)


@settings(max_examples=200, deadline=None)
@given(omega=st.floats(0.0, 1e4), dp=st.floats(0.0, 1e9))
def test_unit_efficiencies_stay_in_bounds(gear_units, omega, dp):
    ev, em, eg = gear_units[2].efficiency(omega, dp)
    assert 0.0 <= ev <= 1.0 and 0.0 <= em <= 1.0 and eg == pytest.approx(ev * em)
