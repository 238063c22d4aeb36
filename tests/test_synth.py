"""The representative data: dhp.synth's loss model, the shipped files, units of any size.

Hand computations use the loss model's formulas written out here (dhp.synth.model):

    q_loss = Δp/μ·(c_s·D + c_s_eps·ε·D + k_s)
    T_loss = μ·ω·(c_v·D + c_v_eps·ε·D + k_v) + Δp·(c_f·D + c_f_eps·ε·D) + c_h_eps·Δp²·ε·D + t_0

Error budget of a map against its model: a data sheet rounds flow to 0.01 L/min and
torque to 0.01 N·m (and rounding never makes η exceed 1, so a value can move by up to
one step), and the model is linear or nearly so between the map's nodes. So a map's
flow is within 0.01 L/min and its torque within 0.01 N·m of the model, and its
η_g = Δp·q/(T·ω) within η_g·(0.01 L/min / q + 0.01 N·m / T).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

import dhp
from dhp import catalog, maps, synth
from dhp import units as u
from dhp.synth.writer import calibration_section

ROOT = Path(__file__).resolve().parents[1]
FLOW_STEP = u.lpm(0.01)  # m³/s, one data-sheet rounding step
TORQUE_STEP = 0.01  # N·m
VDP_SPEED = u.rpm(1050.0)


def _tool():
    """tools/calibrate_synth.py (a script, not package code), imported by path."""
    name = "calibrate_synth"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / f"{name}.py")
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]


def _eta_g(q_loss, t_loss, omega, dp, d):
    """Global efficiency from losses (Eqs. 1-3): Δp·(ω·D − q_loss) / (ω·(Δp·D + T_loss))."""
    return dp * (omega * d - q_loss) / (omega * (dp * d + t_loss))


# --- the package keeps its public names ------------------------------------------------


def test_public_names_survive_the_split():
    for name in ("LossModel", "SynthUnit", "UNITS", "VISCOSITY", "DENSITY", "table"):
        assert hasattr(synth, name), name
    assert callable(synth.write_catalog) and callable(synth.unit)
    assert sorted(synth.UNITS) == ["a10vo-28", "azpw-4", "azpw-5.5", "azpw-8"]
    assert synth.UNITS["azpw-4"].model is synth.UNITS["azpw-8"].model  # one gear frame
    assert synth.table(synth.UNITS["azpw-4"]).height == 102


# --- the shipped files are the writer's output -----------------------------------------


def test_write_catalog_reproduces_the_shipped_files(tmp_path):
    """Deterministic: the writer, given the shipped calibration section, writes exactly
    the five shipped files (so the CSVs are the current coefficients' tables)."""
    shipped = catalog.DATA_DIR / "PROVENANCE.md"
    section = calibration_section(shipped.read_text(encoding="utf-8"))
    assert section is not None
    written = synth.write_catalog(tmp_path, calibration=section)
    assert [p.name for p in written] == [
        "azpw-4.csv",
        "azpw-5.5.csv",
        "azpw-8.csv",
        "a10vo-28.csv",
        "PROVENANCE.md",
    ]
    for path in written:
        assert path.read_bytes() == (catalog.DATA_DIR / path.name).read_bytes(), path.name


def test_the_entry_point_keeps_the_calibration_section(tmp_path):
    from dhp.synth.__main__ import main

    (tmp_path / "PROVENANCE.md").write_text(
        "old\n<!-- calibration: begin (written by tools/calibrate_synth.py) -->\n"
        "## Calibration\n\nkept\n<!-- calibration: end -->\n",
        encoding="utf-8",
    )
    assert main([str(tmp_path)]) == 0
    text = (tmp_path / "PROVENANCE.md").read_text(encoding="utf-8")
    assert calibration_section(text) == "## Calibration\n\nkept\n"
    assert text.startswith("# Provenance of the shipped pump data")
    fresh = tmp_path / "fresh"
    synth.write_catalog(fresh)
    assert "Not computed yet" in calibration_section((fresh / "PROVENANCE.md").read_text())


@pytest.mark.slow
def test_provenance_calibration_is_current_and_every_target_is_met():
    """The section in PROVENANCE.md is what the tool computes now, through dhp's engine
    on the maps; every calibration figure is met; the DHP trend is reported as an
    outcome, not a target."""
    shipped = calibration_section((catalog.DATA_DIR / "PROVENANCE.md").read_text("utf-8"))
    text = _tool().calibration()
    assert shipped == text
    rows = [r for r in text.splitlines() if r.startswith("| a10vo-28 ") or r.startswith("| azpw")]
    assert len(rows) >= 20
    assert all(r.endswith("| met |") for r in rows), [r for r in rows if "not met" in r]
    assert "Outcome, not tuned" in text
    assert "67 / 65 %" in text and "NOT used" in text


# --- the piston map: Fig. 11b's trend and the figures kept ------------------------------


def _vdp_hand(q: float, dp: float) -> tuple[float, float, float, float]:
    """The A10VO model at 1050 rpm delivering q at Δp, by hand: (ε, η_v, η_m, η_g).

    Delivered flow ω·ε·D − Δp/μ·(c_s·D + c_s_eps·ε·D) = q is linear in ε."""
    spec = synth.UNITS["a10vo-28"]
    m, d, w = spec.model, spec.displacement, VDP_SPEED
    eps = (q + dp * m.c_s * d / m.mu) / (w * d - dp * m.c_s_eps * d / m.mu)
    eta_v = 1.0 - dp * (m.c_s + m.c_s_eps * eps) / (m.mu * w * eps)
    t_th = dp * eps * d
    t_loss = (
        m.mu * w * d * (m.c_v + m.c_v_eps * eps)
        + m.t_0
        + dp * d * (m.c_f + m.c_f_eps * eps)
        + m.c_h_eps * dp**2 * eps * d
    )
    eta_m = t_th / (t_th + t_loss)
    return eps, eta_v, eta_m, eta_v * eta_m


def _map_tolerance(q: float, torque: float, eta_g: float) -> float:
    return eta_g * (FLOW_STEP / q + TORQUE_STEP / torque)


@pytest.mark.parametrize("q_lpm", [2.0, 5.0, 10.0, 15.0, 20.0, 25.0])
def test_vdp_is_better_at_20_than_at_10_mpa_over_the_cycle_flows(paper_vdp, q_lpm):
    """Fig. 11b: η_g higher at 20 MPa. The hand-computed gap exceeds what the map's
    rounding could hide, and the engine on the shipped map agrees with the hand value
    within that rounding budget."""
    q = u.lpm(q_lpm)
    hand, engine = {}, {}
    for p_mpa in (10.0, 20.0):
        dp = u.mpa(p_mpa)
        eps, _, _, eta_g = _vdp_hand(q, dp)
        point = paper_vdp.best(q, dp)
        tol = _map_tolerance(q, point.torque, eta_g)
        assert point.eta_g == pytest.approx(eta_g, abs=tol)
        d = synth.UNITS["a10vo-28"].displacement
        assert point.displacement_fraction == pytest.approx(eps, abs=FLOW_STEP / (VDP_SPEED * d))
        hand[p_mpa], engine[p_mpa] = eta_g, point.eta_g
        assert tol < 0.0025
    assert hand[20.0] - hand[10.0] > 0.005  # half a point at 25 L/min, more below
    assert engine[20.0] > engine[10.0]


def test_vdp_keeps_the_figures_it_met_before(paper_vdp):
    spec = synth.UNITS["a10vo-28"]
    m, d, w = spec.model, spec.displacement, VDP_SPEED
    # Below 40 % at 2 L/min at both loads (hand and engine).
    for p in (u.mpa(10), u.mpa(20)):
        assert _vdp_hand(u.lpm(2.0), p)[3] < 0.39
        assert paper_vdp.best(u.lpm(2.0), p).eta_g < 0.39
    # About 80 % at ε = 0.86 (within 2 points), at both loads.
    for p in (u.mpa(10), u.mpa(20)):
        assert paper_vdp.evaluate(0.86, p).eta_g == pytest.approx(0.80, abs=0.02)
    # η_m at ε = 0.86 peaks where d/dΔp of T_loss/Δp vanishes: Δp*² = A/(c_h_eps·ε·D),
    # A the pressure-independent loss torque.
    eps = 0.86
    a = m.mu * w * d * (m.c_v + m.c_v_eps * eps) + m.t_0
    p_star = np.sqrt(a / (m.c_h_eps * eps * d))
    assert u.to_mpa(p_star) == pytest.approx(17.0, abs=0.3)
    p = u.mpa(np.linspace(5.0, 28.0, 2301))
    eta_m = np.asarray(paper_vdp.unit.efficiency(w, p, eps)[1])
    # The map is piecewise linear between pressure nodes 1.12 MPa apart.
    assert u.to_mpa(p[int(np.argmax(eta_m))]) == pytest.approx(u.to_mpa(p_star), abs=1.12)
    # η_v lower at small ε and at 20 MPa (Fig. 11a).
    grid = np.linspace(0.07, 0.86, 80)
    ev10 = np.asarray(paper_vdp.unit.efficiency(w, u.mpa(10), grid)[0])
    ev20 = np.asarray(paper_vdp.unit.efficiency(w, u.mpa(20), grid)[0])
    assert np.all(np.diff(ev10) > 0) and np.all(np.diff(ev20) > 0)
    assert np.all(ev20 < ev10)


def test_vdp_mean_over_the_cycle_displacements_is_higher_at_20_mpa(paper_vdp):
    grid = np.linspace(0.07, 0.86, 80)
    mean = {
        p: np.mean([paper_vdp.evaluate(float(e), u.mpa(p)).eta_g for e in grid])
        for p in (10.0, 20.0)
    }
    assert mean[20.0] - mean[10.0] > 0.02


# --- units of any size by the model's own size law -------------------------------------


@pytest.mark.parametrize("cc", [4.0, 5.5, 8.0])
def test_unit_reproduces_the_shipped_gear_units(cc):
    """The same model and grid through the same ingestion: the tables differ only by the
    shipped file's data-sheet rounding (one step: 0.01 L/min, 0.01 N·m)."""
    made = synth.unit("azpw", u.cc_per_rev(cc))
    shipped = catalog.load(f"azpw-{cc:g}")
    assert isinstance(made, dhp.FixedUnit)
    assert made.name == f"azpw-{cc:g}"
    assert made.displacement == pytest.approx(shipped.displacement, rel=1e-12)
    np.testing.assert_array_equal(made.speed_nodes, shipped.speed_nodes)
    np.testing.assert_array_equal(made.pressure_nodes, shipped.pressure_nodes)
    np.testing.assert_allclose(made.leakage_table, shipped.leakage_table, rtol=0, atol=FLOW_STEP)
    np.testing.assert_allclose(
        made.torque_loss_table, shipped.torque_loss_table, rtol=0, atol=TORQUE_STEP
    )
    # Unrounded, the map is the model itself (linear in ω and Δp: bilinear is exact).
    spec = synth.UNITS[f"azpw-{cc:g}"]
    w, p = np.meshgrid(u.rpm(np.linspace(500, 1700, 7)), u.mpa(np.linspace(1, 25, 7)))
    model_q = w * spec.displacement - spec.model.flow_loss(w, p, spec.displacement)
    np.testing.assert_allclose(made.flow(w, p), model_q, rtol=1e-9)


@pytest.mark.slow  # fits a piston map over speed × pressure × ε (~5 s)
def test_unit_of_the_piston_family_reproduces_the_shipped_map():
    made = synth.unit("a10vo", u.cc_per_rev(28.0))
    shipped = catalog.load("a10vo-28")
    assert isinstance(made, dhp.VariableUnit)
    np.testing.assert_allclose(made.leakage_table, shipped.leakage_table, rtol=0, atol=FLOW_STEP)
    np.testing.assert_allclose(
        made.torque_loss_table, shipped.torque_loss_table, rtol=0, atol=TORQUE_STEP
    )


def test_a_large_gear_unit_beats_its_linearly_scaled_sibling_by_the_size_independent_terms():
    """At 17.5 cm³/rev (the study's single unit), linear scaling of the 8 cm³/rev map
    scales k_s, k_v and t_0 with D as well. By hand, the linearly scaled unit has the
    model's losses plus (r − 1)·(Δp·k_s/μ) of leakage and (r − 1)·(μ·ω·k_v + t_0) of
    torque, r = 17.5/8; the maps' η_g differ by what that gives, within the shipped
    8 cm³/rev map's rounding scaled by r."""
    m = synth.UNITS["azpw-8"].model
    d8, d = u.cc_per_rev(8.0), u.cc_per_rev(17.5)
    r = d / d8
    big = synth.unit("azpw", d, name="single 17.5")
    linear = maps.scaled(catalog.load("azpw-8"), d)
    assert big.name == "single 17.5"
    w, p = np.meshgrid(u.rpm(np.linspace(500, 1700, 13)), u.mpa(np.linspace(5, 25, 9)))

    q_loss = p / m.mu * (m.c_s * d + m.k_s)
    t_loss = m.mu * w * (m.c_v * d + m.k_v) + m.c_f * p * d + m.t_0
    eta_model = _eta_g(q_loss, t_loss, w, p, d)
    eta_linear = _eta_g(
        q_loss + (r - 1) * p * m.k_s / m.mu,
        t_loss + (r - 1) * (m.mu * w * m.k_v + m.t_0),
        w,
        p,
        d,
    )
    gain = eta_model - eta_linear
    assert 0.012 < gain.min() and gain.max() < 0.032  # 1.3-3.1 points over 5-25 MPa

    q_linear = w * d - (q_loss + (r - 1) * p * m.k_s / m.mu)
    tol = eta_linear * (r * FLOW_STEP / q_linear + r * TORQUE_STEP / (p * d))
    np.testing.assert_allclose(np.asarray(big.efficiency(w, p)[2]), eta_model, rtol=1e-9)
    measured = np.asarray(big.efficiency(w, p)[2]) - np.asarray(linear.efficiency(w, p)[2])
    assert np.all(np.abs(measured - gain) <= tol)


def test_unit_refuses_what_it_cannot_make():
    with pytest.raises(KeyError, match="azpw"):
        synth.unit("gerotor", u.cc_per_rev(8.0))  # type: ignore[call-overload]
    for bad in (0.0, -1e-6, float("nan"), float("inf"), None):
        with pytest.raises(dhp.InputError, match="displacement"):
            synth.unit("azpw", bad)  # type: ignore[arg-type]


@pytest.mark.slow  # fits a piston map over speed × pressure × ε (~5 s)
def test_family_of_knows_the_shipped_and_made_units_and_nothing_else(tmp_path):
    """The study scales by the model where it knows it, linearly for a user's map."""
    assert synth.family_of(catalog.load("azpw-8")) == "azpw"
    assert synth.family_of(catalog.load("a10vo-28")) == "a10vo"
    assert synth.family_of(synth.unit("azpw", u.cc_per_rev(17.5))) == "azpw"
    assert synth.family_of(synth.unit("a10vo", u.cc_per_rev(45.0))) == "a10vo"
    # The same table as a user's file (even under a catalogue name) is a user's map.
    path = tmp_path / "azpw-8.csv"
    synth.table(synth.UNITS["azpw-8"]).write_csv(path)
    assert synth.family_of(maps.read(path)) is None
    assert synth.family_of(maps.scaled(catalog.load("azpw-8"), u.cc_per_rev(17.5))) is None
    renamed = maps.scaled(catalog.load("azpw-8"), u.cc_per_rev(17.5), name="azpw-8")
    assert synth.family_of(renamed) is None
    assert synth.family_of(dhp.FixedUnit.ideal(u.cc_per_rev(8.0))) is None
