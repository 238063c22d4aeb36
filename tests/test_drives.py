"""Electric drives (issue 17, the data side): :mod:`dhp.drives` and :mod:`dhp.synth.drives`.

Hand-computed maps, the file format and every refusal it names, the IEC standard-points
form, the shipped catalog against the class figures it is calibrated to, pickling, and
a motor and its inverter combined. Fuzzing of the reader: tests/test_drives_files.py.
"""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import polars as pl
import pytest

import dhp
from dhp import drives
from dhp.synth import drives as synth_drives
from dhp.units import rpm

RATED = rpm(1475)  # the IE3 motor's rated speed, rad/s
T_RATED = 7500 / RATED  # its rated torque, N·m


def _write(tmp_path: Path, text: str, name: str = "drive.csv") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _grid_frame(loss: object = None) -> pl.DataFrame:
    """Points on 0-1500 rpm × 0-40 N·m with a loss bilinear in speed and torque."""
    speeds = np.arange(0, 1501, 250.0)
    torques = np.arange(0, 41, 10.0)
    s, t = (a.ravel() for a in np.meshgrid(speeds, torques, indexing="ij"))
    w = s * np.pi / 30
    values = 50 + 0.2 * w + 3.0 * t + 0.01 * w * t if loss is None else loss
    return pl.DataFrame({"speed_rpm": s, "torque_nm": t, "loss_w": values})


# --- the Drive type --------------------------------------------------------------------


def test_a_known_loss_map_evaluates_to_it():
    speeds, torques = np.array([0.0, 100.0, 200.0]), np.array([0.0, 20.0, 50.0])
    w, t = np.meshgrid(speeds, torques, indexing="ij")
    loss = 40 + 0.5 * w + 2 * t + 0.01 * w * t  # bilinear: reproduced exactly
    drive = drives.Drive(speeds, torques, loss, torque_limit=50.0, inertia=0.02, name="hand")
    omega, torque = np.array([30.0, 150.0, 199.0]), np.array([5.0, 33.0, 49.0])
    expected = 40 + 0.5 * omega + 2 * torque + 0.01 * omega * torque
    np.testing.assert_allclose(drive.loss_power(omega, torque), expected, rtol=1e-12)
    np.testing.assert_allclose(
        drive.electrical_power(omega, torque), omega * torque + expected, rtol=1e-12
    )
    np.testing.assert_allclose(
        drive.efficiency(omega, torque), omega * torque / (omega * torque + expected), rtol=1e-12
    )
    assert drive.efficiency(0.0, 10.0) == 0.0 and drive.efficiency(100.0, 0.0) == 0.0
    assert not drive.extrapolated(omega, torque).any()
    assert drive.extrapolated(250.0, 10.0) and drive.extrapolated(100.0, 60.0)
    assert drive.inertia == 0.02 and float(drive.torque_max(123.0)) == 50.0
    assert drive.rated_power is None


def test_a_torque_limit_curve_is_piecewise_linear_and_constant_beyond():
    drive = drives.Drive(
        [0.0, 200.0],
        [0.0, 100.0],
        np.zeros((2, 2)),
        torque_limit=([0.0, 100.0, 200.0], [90.0, 90.0, 45.0]),
    )
    np.testing.assert_allclose(
        drive.torque_max([0.0, 50.0, 150.0, 200.0, 300.0]), [90, 90, 67.5, 45, 45]
    )


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"torque_limit": -1.0}, "torque_limit"),
        ({"torque_limit": ([0.0, 0.0], [1.0, 2.0])}, "torque_limit"),
        ({"torque_limit": ([0.0], [1.0, 2.0])}, "torque_limit"),
        ({"torque_limit": "80"}, "torque_limit"),
        ({"rated_speed": -3.0}, "rated_speed"),
        ({"inertia": "0.1"}, "inertia"),
    ],
)
def test_bad_arguments_are_named(kwargs, message):
    with pytest.raises(dhp.InputError, match=message):
        drives.Drive([0.0, 1.0], [0.0, 1.0], np.zeros((2, 2)), **kwargs)


def test_drives_are_immutable_and_renamed_keeps_the_rating():
    drive = drives.load("im-ie3-7.5-vfd")
    with pytest.raises(AttributeError, match="immutable"):
        drive.name = "other"  # type: ignore[misc]
    copy = drive.renamed("mine")
    assert copy.name == "mine" and copy.rated_power == pytest.approx(7500)
    assert copy.report is drive.report and drive.name == "im-ie3-7.5-vfd"


def test_pickle_round_trip():
    drive = drives.load("pm-servo-7-inverter")
    back = pickle.loads(pickle.dumps(drive))
    assert back.name == drive.name and back.rated_torque == drive.rated_torque
    assert back.report == drive.report and back.inertia == drive.inertia
    np.testing.assert_array_equal(back.loss_table, drive.loss_table)
    np.testing.assert_array_equal(back.covered, drive.covered)
    np.testing.assert_array_equal(back.limit_torques, drive.limit_torques)
    omega, torque = np.linspace(0, 200, 7), np.linspace(0, 90, 7)
    np.testing.assert_array_equal(back.loss_power(omega, torque), drive.loss_power(omega, torque))


def test_combined_motor_and_inverter_losses_add():
    motor = drives.read_frame(synth_drives.table("im-ie3-7.5-vfd", part="motor"), name="motor")
    inverter = drives.read_frame(
        synth_drives.table("im-ie3-7.5-vfd", part="inverter"), name="inverter"
    )
    both = motor.combined(inverter)
    rng = np.random.default_rng(3)
    omega, torque = rng.uniform(0, rpm(1400), 50), rng.uniform(0, 80, 50)
    np.testing.assert_allclose(
        both.loss_power(omega, torque),
        motor.loss_power(omega, torque) + inverter.loss_power(omega, torque),
        rtol=1e-9,
    )
    assert both.inertia == pytest.approx(motor.inertia + inverter.inertia)
    assert both.name == "motor + inverter"
    # The shipped drive is the same motor and inverter written as one table.
    shipped = drives.load("im-ie3-7.5-vfd")
    np.testing.assert_allclose(
        both.loss_power(omega, torque), shipped.loss_power(omega, torque), rtol=2e-3, atol=0.5
    )
    limit = drives.Drive([0.0, 1.0], [0.0, 1.0], np.zeros((2, 2)), torque_limit=30.0)
    assert float(shipped.combined(limit).torque_max(50.0)) == pytest.approx(30.0)
    with pytest.raises(dhp.InputError, match="other"):
        shipped.combined("inverter")  # type: ignore[arg-type]


# --- reading files ---------------------------------------------------------------------


def test_a_file_of_known_losses_reads_to_them(tmp_path):
    path = tmp_path / "known.csv"
    _grid_frame().write_csv(path)
    drive = drives.read(path, torque_limit=40.0, inertia=0.03)
    omega = rpm(np.array([100.0, 700.0, 1333.0]))
    torque = np.array([3.0, 17.0, 39.0])
    expected = 50 + 0.2 * omega + 3 * torque + 0.01 * omega * torque
    np.testing.assert_allclose(drive.loss_power(omega, torque), expected, rtol=2e-3)
    assert drive.name == "known" and drive.inertia == 0.03
    report = drive.report
    assert report is not None and report.points == 35 and report.given == ("loss_w",)
    assert report.loss_extrapolated == 0 and report.loss_residual_max < 0.5
    assert "drive, 35 points" in report.describe()


def test_efficiency_in_percent_equals_efficiency_as_fraction(tmp_path):
    frame = _grid_frame().filter((pl.col("speed_rpm") > 0) & (pl.col("torque_nm") > 0))
    shaft = frame["speed_rpm"] * np.pi / 30 * frame["torque_nm"]
    eta = shaft / (shaft + frame["loss_w"])
    fraction = frame.select("speed_rpm", "torque_nm").with_columns(eta=eta)
    percent = frame.select("speed_rpm", "torque_nm").with_columns(eta_pct=100 * eta)
    a = drives.read_frame(fraction, torque_limit=40.0)
    b = drives.read_frame(percent, torque_limit=40.0)
    c = drives.read_frame(frame, torque_limit=40.0)
    np.testing.assert_allclose(a.loss_table, b.loss_table, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(a.loss_table, c.loss_table, rtol=1e-6, atol=1e-6)


def test_loss_and_input_power_columns_give_the_same_drive():
    frame = _grid_frame()
    shaft = frame["speed_rpm"] * np.pi / 30 * frame["torque_nm"]
    by_input = frame.select("speed_rpm", "torque_nm").with_columns(
        power_in_kw=(shaft + frame["loss_w"]) / 1e3
    )
    in_kw = frame.select("speed_rpm", "torque_nm").with_columns(loss_kw=frame["loss_w"] / 1e3)
    in_rad_s = frame.select(
        speed_rad_s=frame["speed_rpm"] * np.pi / 30,
        torque_nm=frame["torque_nm"],
        loss_w=frame["loss_w"],
    )
    reference = drives.read_frame(frame)
    for other in (by_input, in_kw, in_rad_s):
        np.testing.assert_allclose(
            drives.read_frame(other).loss_table, reference.loss_table, rtol=1e-9, atol=1e-6
        )


def test_agreeing_loss_columns_are_accepted():
    frame = _grid_frame()
    shaft = frame["speed_rpm"] * np.pi / 30 * frame["torque_nm"]
    both = frame.with_columns(power_in_w=shaft + frame["loss_w"])
    assert drives.read_frame(both).report.given == ("loss_w", "power_in_w")


def test_a_data_sheet_export_reads_with_its_dialect(tmp_path):
    text = (
        "Motor XY data sheet\n"
        "Drehzahl [1/min];Moment [Nm];Wirkungsgrad [%]\n"
        "500;10;80,5\n500;40;86,0\n1500;10;88,0\n1500;40;91,0\n"
    )
    path = _write(tmp_path, text)
    sheet = dhp.FileFormat(
        columns={
            "Drehzahl [1/min]": "speed_rpm",
            "Moment [Nm]": "torque_nm",
            "Wirkungsgrad [%]": "eta_pct",
        }
    )
    drive = drives.read(path, format=sheet, torque_limit=40.0)
    assert float(drive.efficiency(rpm(1500), 40.0)) == pytest.approx(0.91, abs=2e-3)


def test_torque_limit_and_inertia_columns_and_their_defaults():
    shipped = drives.load("im-ie3-7.5-vfd")
    assert shipped.inertia == 0.04
    assert float(shipped.torque_max(rpm(1000))) == pytest.approx(1.8 * T_RATED, rel=1e-4)
    assert float(shipped.torque_max(rpm(1800))) == pytest.approx(
        1.8 * T_RATED * 1475 / 1800, rel=1e-4
    )
    plain = drives.read_frame(_grid_frame())
    assert float(plain.torque_max(10.0)) == 40.0 and plain.inertia == 0.0
    notes = " ".join(plain.report.notes)
    assert "no torque limit given" in notes and "no inertia given" in notes


# --- refusals ------------------------------------------------------------------------------

GOOD = "speed_rpm,torque_nm,loss_w\n0,0,50\n1000,0,80\n0,40,120\n1000,40,300\n"


@pytest.mark.parametrize(
    ("text", "where", "message"),
    [
        (GOOD.replace("1000,0,80", "1000,0,nan"), "row 2, column 'loss_w'", "finite"),
        (GOOD.replace("1000,0,80", "1000,0,inf"), "row 2, column 'loss_w'", "finite"),
        (
            GOOD.replace("1000,0,80", "-1000,0,80"),
            "row 2, column 'speed_rpm'",
            "speed must not be negative",
        ),
        (
            GOOD.replace("0,40,120", "0,-40,120"),
            "row 3, column 'torque_nm'",
            "torque must not be negative",
        ),
        (
            GOOD.replace("1000,0,80", "1000,0,-80"),
            "row 2, column 'loss_w'",
            "loss power must not be negative",
        ),
        (GOOD.replace("1000,0,80", "1000,0,abc"), "row 2, column 'loss_w'", "not a number"),
        (
            GOOD + "1000,40,320\n",
            "row 5, column 'loss_w'",
            "rows 4 and 5 give the same point different values",
        ),
        ("speed_rpm,torque_nm,loss_w\n1000,0,80\n1000,40,300\n", "", "all rows have one speed"),
        ("speed_rpm,torque_nm,loss_w\n0,40,80\n1000,40,300\n", "", "all rows have one torque"),
        ("speed_rpm,torque_nm\n0,0\n1000,40\n", "", "no loss column"),
        ("speed_rpm,loss_w\n0,0\n1000,40\n", "", "no torque column"),
        (
            "speed_rpm,torque_nm,loss_w,loss_kw\n0,0,1,0.001\n",
            "column 'loss_kw'",
            "loss is given twice",
        ),
        (
            "speed_rpm,torque_nm,efficiency\n0,0,1\n",
            "column 'efficiency'",
            "eta (fraction 0-1) or eta_pct",
        ),
        ("speed_rpm,torque_nm,loss_w,colour\n0,0,1,red\n", "column 'colour'", "unknown column"),
        ("speed_rpm,torque_nm,loss_w\n", "", "no rows"),
    ],
)
def test_refusals_name_file_row_and_column(tmp_path, text, where, message):
    path = _write(tmp_path, text)
    with pytest.raises(dhp.MapError) as err:
        drives.read(path)
    assert str(path) in str(err.value) and where in str(err.value) and message in str(err.value)


EFF = "speed_rpm,torque_nm,{col}\n500,10,{a}\n500,40,{b}\n1500,10,{c}\n1500,40,{d}\n"


@pytest.mark.parametrize(
    ("col", "values", "where", "message"),
    [
        (
            "eta",
            (0.8, 0.86, 1.2, 0.9),
            "row 3, column 'eta'",
            "efficiency 1.2 > 1: physically impossible",
        ),
        (
            "eta",
            (80, 86, 88, 90),
            "row 1, column 'eta'",
            "look like percent; name the column eta_pct",
        ),
        ("eta_pct", (80, 86, 101, 90), "row 3, column 'eta_pct'", "101 % is above 100 %"),
        ("eta", (0.8, 0.0, 0.88, 0.9), "row 2, column 'eta'", "has an efficiency > 0"),
        ("eta", (0.8, -0.5, 0.88, 0.9), "row 2, column 'eta'", "must not be negative"),
        (
            "power_in_w",
            (600, 2300, 1500, 7000),
            "row 3, column 'power_in_w'",
            "below the shaft power",
        ),
        (
            "power_in_kw",
            (0.6, 2.3, 1.5, 7.0),
            "row 3, column 'power_in_kw'",
            "below the shaft power",
        ),
    ],
)
def test_impossible_efficiencies_and_inputs_are_refused(tmp_path, col, values, where, message):
    path = _write(tmp_path, EFF.format(col=col, a=values[0], b=values[1], c=values[2], d=values[3]))
    with pytest.raises(dhp.MapError) as err:
        drives.read(path)
    assert str(path) in str(err.value) and where in str(err.value) and message in str(err.value)


def test_an_efficiency_at_zero_shaft_power_gives_no_loss(tmp_path):
    path = _write(
        tmp_path, "speed_rpm,torque_nm,eta\n0,10,0\n500,10,0.8\n500,40,0.86\n1500,40,0.9\n"
    )
    with pytest.raises(dhp.MapError, match=r"row 1, column 'eta'.*shaft power is zero"):
        drives.read(path)


def test_two_loss_columns_that_disagree_are_refused(tmp_path):
    text = (
        "speed_rpm,torque_nm,loss_w,eta\n"
        "500,10,100,0.84\n500,40,300,0.5\n1500,10,150,0.9\n1500,40,500,0.92\n"
    )
    path = _write(tmp_path, text)
    with pytest.raises(dhp.MapError) as err:
        drives.read(path)
    message = str(err.value)
    assert str(path) in message and "row 2, column 'eta'" in message and "disagree" in message


def test_torque_limit_refusals(tmp_path):
    text = (
        "speed_rpm,torque_nm,loss_w,torque_max_nm\n"
        "0,0,50,40\n1000,0,80,30\n0,40,120,40\n1000,40,300,30\n"
    )
    path = _write(tmp_path, text)
    with pytest.raises(dhp.MapError, match=r"row 4, column 'torque_nm'.*above the torque limit"):
        drives.read(path)
    ok = _write(tmp_path, text.replace(",30\n", ",40\n"), "ok.csv")
    assert float(drives.read(ok).torque_max(0.0)) == 40.0
    with pytest.raises(dhp.MapError, match="given twice"):
        drives.read(ok, torque_limit=40.0)
    bad = _write(tmp_path, text.replace(",30\n", ",0\n"), "zero.csv")
    with pytest.raises(dhp.MapError, match=r"row 2, column 'torque_max_nm'.*> 0"):
        drives.read(bad)
    with pytest.raises(dhp.InputError, match="torque_limit"):
        drives.read(_write(tmp_path, GOOD, "good.csv"), torque_limit=-5.0)
    differ = _write(tmp_path, text.replace("1000,0,80,30", "1000,0,80,35"), "differ.csv")
    with pytest.raises(
        dhp.MapError, match=r"row 4, column 'torque_max_nm'.*different torque limits"
    ):
        drives.read(differ)


def test_inertia_refusals(tmp_path):
    text = (
        "speed_rpm,torque_nm,loss_w,inertia_kgm2\n"
        "0,0,50,0.04\n1000,0,80,0.04\n0,40,120,0.04\n1000,40,300,0.05\n"
    )
    with pytest.raises(
        dhp.MapError, match=r"row 4, column 'inertia_kgm2'.*one file describes one drive"
    ):
        drives.read(_write(tmp_path, text))
    same = _write(tmp_path, text.replace("0.05", "0.04"), "same.csv")
    assert drives.read(same).inertia == 0.04
    with pytest.raises(dhp.MapError, match="argument says"):
        drives.read(same, inertia=0.2)


def test_a_missing_file_is_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError):
        drives.read(tmp_path / "none.csv")


# --- the IEC standard-points form ----------------------------------------------------------


def test_standard_points_recover_a_model_of_their_form():
    n, t = (np.array(p, float) / 100 for p in zip(*drives.PDS_POINTS, strict=True))
    losses_pct = 2.0 + 1.0 * n + 1.5 * n * n + 0.5 * t + 4.0 * t * t
    drive = drives.from_standard_points(
        drives.PDS_POINTS, losses_pct, rated_power=7500, rated_speed=RATED, torque_limit=90.0
    )
    omega, torque = np.array([0.3, 0.77, 1.0]) * RATED, np.array([0.2, 0.6, 1.0]) * T_RATED
    nn, tt = omega / RATED, torque / T_RATED
    expected = 75 * (2.0 + nn + 1.5 * nn * nn + 0.5 * tt + 4.0 * tt * tt)
    # On the grid the model is interpolated bilinearly: within a few watts of it.
    np.testing.assert_allclose(drive.loss_power(omega, torque), expected, rtol=5e-3, atol=1.0)
    assert drive.report.loss_residual_max < 1e-6
    assert drive.rated_power == pytest.approx(7500) and drive.rated_torque == pytest.approx(T_RATED)
    assert float(drive.torque_max(RATED)) == 90.0
    # Below 25 % torque the points say nothing: flagged.
    assert drive.extrapolated(0.5 * RATED, 0.1 * T_RATED)
    assert not drive.extrapolated(0.5 * RATED, 0.6 * T_RATED)


def test_standard_points_of_the_shipped_drive_interpolate_it():
    spec = synth_drives.DRIVES["im-ie3-7.5-vfd"]
    n, t = (np.array(p, float) / 100 for p in zip(*drives.PDS_POINTS, strict=True))
    losses = spec.loss(n * RATED, t * T_RATED) / 7500 * 100
    drive = drives.from_standard_points(
        drives.PDS_POINTS, losses, rated_power=7500, rated_speed=RATED
    )
    omega = np.array([0.25, 0.5, 0.75, 1.0]) * RATED
    torque = np.array([0.5, 0.75, 1.0, 0.6]) * T_RATED
    np.testing.assert_allclose(drive.loss_power(omega, torque), spec.loss(omega, torque), rtol=0.06)
    model = drives.fit_standard_points(
        drives.PDS_POINTS, losses, rated_power=7500, rated_speed=RATED
    )
    assert all(c >= 0 for c in model.coefficients)


@pytest.mark.parametrize(
    ("args", "kwargs", "message"),
    [
        ((drives.PDS_POINTS, [1.0] * 7), {}, "losses_pct: one relative loss per point"),
        ((drives.PDS_POINTS, [1.0] * 7 + [-1.0]), {}, r"losses_pct\[7\]"),
        ((drives.PDS_POINTS, [1.0] * 7 + [float("nan")]), {}, r"losses_pct\[7\]"),
        (([(0, 25), (-5, 50)], [1.0, 2.0]), {}, r"points\[1\]"),
        (([(0, 25, 1)], [1.0]), {}, "points"),
        (([(0, 25), (50, 50)], [1.0, 2.0]), {}, "cannot fit 5 terms"),
        (([(0, 25), (0, 25)], [1.0, 2.0]), {"terms": ("constant",)}, "same point"),
        ((drives.PDS_POINTS, [1.0] * 8), {"terms": ("cubic",)}, "terms"),
        ((drives.PDS_POINTS, [1.0] * 8), {"rated_power": -1.0}, "rated_power"),
        ((drives.PDS_POINTS, [1.0] * 8), {"rated_speed": 0.0}, "rated_speed"),
        ((drives.PDS_POINTS, [1.0] * 8), {"reference_power": 0.0}, "reference_power"),
        ((drives.PDS_POINTS, [1.0] * 8), {"speed_nodes": [1.0]}, "speed_nodes"),
    ],
)
def test_standard_point_refusals_name_the_argument(args, kwargs, message):
    options = {"rated_power": 7500.0, "rated_speed": RATED, **kwargs}
    with pytest.raises(dhp.InputError, match=message):
        drives.from_standard_points(*args, **options)


# --- the catalog against its calibration ---------------------------------------------------


def test_the_catalog_lists_and_loads_its_drives():
    assert drives.names() == [
        "im-ie3-7.5-6p-grid",
        "im-ie3-7.5-grid",
        "im-ie3-7.5-vfd",
        "pm-servo-7-inverter",
    ]
    assert set(drives.RATINGS) == set(drives.names()) == set(synth_drives.DRIVES)
    assert drives.load("im-ie3-7.5-vfd") is drives.load("im-ie3-7.5-vfd")
    with pytest.raises(drives.UnknownDriveError, match="no catalog drive 'x'"):
        drives.load("x")
    with pytest.raises(KeyError):
        drives.load("x")
    for name, rating in drives.RATINGS.items():
        spec = synth_drives.DRIVES[name]
        assert rating.rated_torque == pytest.approx(spec.rated_torque)
        assert rating.description == spec.description


def test_ie3_motor_on_the_grid_meets_the_class_minimum_at_its_rated_point():
    # The model is calibrated to the IE3 minimum, 90.4 % (IEC 60034-30-1, 7.5 kW,
    # 4 poles, 50 Hz). Read back from the shipped file (loss rounded to 0.1 W, fitted
    # on its own nodes) it stays within 0.05 points of it.
    motor = drives.load("im-ie3-7.5-grid")
    assert float(motor.efficiency(RATED, T_RATED)) == pytest.approx(0.904, abs=5e-4)
    assert not motor.extrapolated(RATED, T_RATED)


def test_the_6_pole_grid_motor_meets_its_class_minimum_at_970_rpm():
    # IE3 minimum 89.1 % (IEC 60034-30-1, 7.5 kW, 6 poles, 50 Hz). Read back from the
    # shipped file it stays within 0.05 points of it, and its map covers its slip
    # speeds up to the breakdown torque.
    motor = drives.load("im-ie3-7.5-6p-grid")
    rated = rpm(970)
    torque = 7500 / rated
    assert motor.rated_speed == pytest.approx(rated) and motor.rated_power == pytest.approx(7500)
    assert float(motor.efficiency(rated, torque)) == pytest.approx(0.891, abs=5e-4)
    assert not motor.extrapolated(rated, torque)
    six = synth_drives.IE3_MOTOR_6P
    shares = np.array([0.0, 0.5, 1.0, 2.49])  # up to the breakdown torque, 2.5 × T_r
    assert not motor.extrapolated(six.grid_speed(shares * torque), shares * torque).any()
    assert float(motor.torque_max(rated)) == pytest.approx(2.5 * torque, rel=1e-5)
    assert motor.inertia == pytest.approx(0.075)
    # Part load: flat from 50 to 100 %, falling below, as the 4-pole motor's.
    eta = motor.efficiency(six.grid_speed(np.array([0.25, 0.5, 0.75]) * torque),
                           np.array([0.25, 0.5, 0.75]) * torque)  # fmt: skip
    assert eta[0] < eta[1] < eta[2] and np.all(eta[1:] > 0.88) and eta[0] < 0.86


def test_the_6_pole_motor_turns_the_variable_pump_near_the_papers_speed():
    unit = dhp.catalog.load("a10vo-28")
    six = dhp.VariableDisplacementPump(
        unit, speed=rpm(970), drive=drives.load("im-ie3-7.5-6p-grid")
    )
    four = dhp.VariableDisplacementPump(unit, speed=rpm(1475), drive=drives.load("im-ie3-7.5-grid"))
    q, p = 20 / 60e3, 10e6
    a, b = six.best(q, p), four.best(q, p)
    assert a.power_electrical < b.power_electrical  # the slower pump wastes less


def test_the_vfd_torque_limit_bends_exactly_at_base_speed():
    # A breakpoint at the base speed (1475 rpm): T_max there is 1.8 × T_r, not a value
    # interpolated between 1400 and 1500 rpm; above it constant power, exact at its
    # breakpoints.
    drive = drives.load("im-ie3-7.5-vfd")
    top = 1.8 * T_RATED
    assert float(drive.torque_max(RATED)) == pytest.approx(top, abs=1e-4)
    assert np.isclose(drive.limit_speeds, RATED, rtol=1e-9).any()
    for speed in (1500.0, 1600.0, 1700.0, 1800.0):
        assert float(drive.torque_max(rpm(speed))) == pytest.approx(top * 1475 / speed, abs=1e-4)
    assert float(drive.torque_max(rpm(700))) == pytest.approx(top, abs=1e-4)
    # the loss map has the base speed as a node and meets the model there
    spec = synth_drives.DRIVES["im-ie3-7.5-vfd"]
    assert np.isclose(drive.speed_nodes, RATED).any()
    torques = np.array([0.2, 0.6, 1.0, 1.8]) * T_RATED
    np.testing.assert_allclose(
        drive.loss_power(RATED, torques), spec.loss(RATED, torques), rtol=1e-3, atol=0.2
    )


def test_lattice_tables_are_gridded_on_their_own_rows():
    # Unevenly spaced rows (a breakpoint at 1475 rpm) become nodes, so a table read
    # with the default grid reproduces the model between its rows too.
    frame = synth_drives.table("im-ie3-7.5-vfd", part="motor")
    drive = drives.read_frame(frame, name="motor")
    speeds = np.unique(frame["speed_rpm"].to_numpy())
    np.testing.assert_allclose(drive.speed_nodes, rpm(speeds), rtol=1e-12)
    assert drive.torque_nodes[0] == 0 and drive.torque_nodes.size == 19
    rng = np.random.default_rng(5)
    omega, torque = rng.uniform(0, rpm(1400), 200), rng.uniform(0, 80, 200)
    model = synth_drives.DRIVES["im-ie3-7.5-vfd"].motor_loss(omega, torque)
    assert np.abs(drive.loss_power(omega, torque) - model).max() < 0.01 * model.max()


def test_part_load_efficiency_falls_at_low_torque():
    for name, speed in (
        ("im-ie3-7.5-grid", RATED),
        ("im-ie3-7.5-vfd", RATED),
        ("pm-servo-7-inverter", rpm(1500)),
    ):
        drive = drives.load(name)
        eta = drive.efficiency(speed, np.array([0.1, 0.25, 0.5]) * T_RATED)
        assert np.all(np.diff(eta) > 0), (name, eta)
    grid = drives.load("im-ie3-7.5-grid")
    # Typical IE3 part-load shape: flat between 50 and 100 %, falling below.
    eta = grid.efficiency(
        synth_drives.IE3_MOTOR.grid_speed([0.5 * T_RATED, 0.75 * T_RATED]),
        [0.5 * T_RATED, 0.75 * T_RATED],
    )
    assert np.all((eta > 0.895) & (eta < 0.915))


def test_the_pm_drive_beats_the_induction_drive_at_low_speed_and_torque():
    im, pm = drives.load("im-ie3-7.5-vfd"), drives.load("pm-servo-7-inverter")
    omega, torque = np.meshgrid(rpm(np.array([300.0, 500.0, 800.0])), [5.0, 10.0, 15.0])
    assert np.all(pm.efficiency(omega, torque) > im.efficiency(omega, torque) + 0.05)
    assert np.all(pm.loss_power(omega, torque) < im.loss_power(omega, torque))


def test_the_calibration_figures():
    rows = {figure: value for figure, _, value in synth_drives.calibration()}
    assert rows["IE3 motor on the grid, rated point: η %"] == pytest.approx(90.4, abs=0.01)
    assert rows["IE3 6-pole motor on the grid, rated point: η %"] == pytest.approx(89.1, abs=0.01)
    assert rows["VFD at (90 %, 100 %): losses % of rated apparent power"] < 2.5
    assert 93 < rows["servo motor at its rated point: η %"] < 94


def test_the_shipped_files_are_what_the_generator_writes(tmp_path):
    written = synth_drives.write_drives(tmp_path)
    shipped = Path(drives.catalog.DATA_DIR)
    for path in written:
        assert path.read_bytes() == (shipped / path.name).read_bytes(), path.name


def test_regenerative_is_kept_through_combined_and_pickling():
    loss = np.full((2, 2), 100.0)
    burnt = drives.Drive([0.0, 200.0], [0.0, 50.0], loss, torque_limit=50.0)
    returned = drives.Drive([0.0, 200.0], [0.0, 50.0], loss, torque_limit=50.0, regenerative=True)
    assert not burnt.regenerative and returned.regenerative
    assert not burnt.combined(returned).regenerative
    assert returned.combined(returned).regenerative
    assert pickle.loads(pickle.dumps(returned)).regenerative
    with pytest.raises(dhp.InputError, match="regenerative"):
        drives.Drive([0.0, 1.0], [0.0, 1.0], np.zeros((2, 2)), regenerative="yes")  # type: ignore[arg-type]


def test_a_vanishing_efficiency_is_refused(tmp_path):
    path = _write(tmp_path, EFF.format(col="eta", a=0.8, b=1e-320, c=0.88, d=0.9))
    with pytest.raises(dhp.MapError, match=r"row 2, column 'eta'.*too small"):
        drives.read(path)


# --- a family of sizes ---------------------------------------------------------------------


def test_the_default_exponents_are_the_fits_of_the_published_figures():
    powers = np.array(list(drives.IE3_4POLE_50HZ))
    eta = np.array(list(drives.IE3_4POLE_50HZ.values()))
    slope = np.polyfit(np.log(powers), np.log(powers * (1 / eta - 1)), 1)[0]
    assert slope == pytest.approx(0.694, abs=1e-3)
    assert drives.LOSS_EXPONENT == pytest.approx(slope, abs=0.01)
    figures = drives.ROTOR_INERTIAS
    presets = [(p, j) for p, j, source in figures if "preset" in source]
    x, y = np.log([p for p, _ in presets]), np.log([j for _, j in presets])
    preset_slope = np.polyfit(x, y, 1)[0]
    # pooled: one slope, one offset per source
    groups = [0 if "preset" in source else 1 for *_, source in figures]
    a = np.column_stack(
        [np.log([p for p, *_ in figures])] + [np.equal(groups, g).astype(float) for g in (0, 1)]
    )
    pooled = np.linalg.lstsq(a, np.log([j for _, j, _ in figures]), rcond=None)[0][0]
    assert preset_slope == pytest.approx(1.48, abs=0.01)
    assert pooled == pytest.approx(1.55, abs=0.01)
    assert preset_slope <= drives.INERTIA_EXPONENT <= pooled


@pytest.mark.parametrize("power", [3000.0, 4000.0, 5500.0, 11000.0, 15000.0])
def test_scaled_grid_motors_meet_the_ie3_minima_of_their_sizes(power):
    # The 7.5 kW motor (calibrated to 90.4 %) scaled with the default exponents meets
    # each size's IE3 minimum within 0.1 points: the class table's own resolution (its
    # figures are rounded to 0.1 %); the fit itself is within 0.05 points.
    motor = drives.load("im-ie3-7.5-grid")
    size = drives.scaled(motor, power)
    assert size.rated_power == pytest.approx(power)
    assert size.rated_speed == motor.rated_speed
    eta = float(size.efficiency(size.rated_speed, size.rated_torque))
    assert eta == pytest.approx(drives.IE3_4POLE_50HZ[power], abs=1e-3)
    assert not size.extrapolated(size.rated_speed, size.rated_torque)


def test_scaled_vfd_drive_motor_keeps_its_relative_map():
    motor = drives.read_frame(
        synth_drives.table("im-ie3-7.5-vfd", part="motor"),
        rated_speed=RATED,
        rated_torque=T_RATED,
        name="im-ie3-7.5-vfd motor",
    )
    ratio = 11000 / 7500
    big = drives.scaled(motor, 11000)
    assert big.name == "im-ie3-7.5-vfd motor × 1.47"
    rng = np.random.default_rng(11)
    omega, torque = rng.uniform(0, rpm(1800), 40), rng.uniform(0, 70, 40)
    np.testing.assert_allclose(
        big.loss_power(omega, ratio * torque),
        ratio**drives.LOSS_EXPONENT * motor.loss_power(omega, torque),
        rtol=1e-9,
    )
    np.testing.assert_allclose(big.limit_speeds, motor.limit_speeds)
    np.testing.assert_allclose(big.limit_torques, ratio * motor.limit_torques, rtol=1e-12)
    np.testing.assert_allclose(big.torque_max(omega), ratio * motor.torque_max(omega), rtol=1e-12)
    assert big.inertia == pytest.approx(motor.inertia * ratio**drives.INERTIA_EXPONENT)
    assert big.rated_torque == pytest.approx(ratio * T_RATED) and big.report is None
    # On its own converter, the motor's rated efficiency rises with size as the class does.
    eta = [float(d.efficiency(RATED, d.rated_torque)) for d in (motor, big)]
    assert eta[1] - eta[0] == pytest.approx(0.914 - 0.904, abs=2e-3)


def test_scaling_by_one_returns_the_same_drive_and_the_exponents_are_options():
    drive = drives.load("im-ie3-7.5-vfd")
    same = drives.scaled(drive, 7500.0)
    np.testing.assert_array_equal(same.loss_table, drive.loss_table)
    np.testing.assert_array_equal(same.torque_nodes, drive.torque_nodes)
    np.testing.assert_array_equal(same.covered, drive.covered)
    assert same.inertia == drive.inertia and same.name == "im-ie3-7.5-vfd × 1"
    flat = drives.scaled(drive, 15000.0, loss_exponent=1.0, inertia_exponent=0.0, name="big")
    assert flat.name == "big" and flat.inertia == drive.inertia
    np.testing.assert_allclose(flat.loss_table, 2 * drive.loss_table, rtol=1e-12)
    np.testing.assert_allclose(flat.torque_nodes, 2 * drive.torque_nodes, rtol=1e-12)
    assert flat.regenerative == drive.regenerative


def test_a_scaled_drive_pickles():
    big = drives.scaled(drives.load("pm-servo-7-inverter"), 10e3)
    back = pickle.loads(pickle.dumps(big))
    assert back.name == big.name and back.rated_torque == big.rated_torque
    assert back.rated_speed == big.rated_speed and back.inertia == big.inertia
    np.testing.assert_array_equal(back.loss_table, big.loss_table)
    np.testing.assert_array_equal(back.limit_torques, big.limit_torques)
    omega, torque = np.linspace(0, 200, 7), np.linspace(0, 140, 7)
    np.testing.assert_array_equal(back.loss_power(omega, torque), big.loss_power(omega, torque))


@pytest.mark.parametrize(
    ("args", "kwargs", "message"),
    [
        ((drives.Drive([0.0, 1.0], [0.0, 1.0], np.zeros((2, 2))), 5e3), {}, "drive:.*rated power"),
        (("im-ie3-7.5-vfd", 5e3), {}, "drive: a dhp.drives.Drive"),
        ((None, 0.0), {}, "rated_power: a power > 0"),
        ((None, -5e3), {}, "rated_power: a power > 0"),
        ((None, float("nan")), {}, "rated_power: a power > 0"),
        ((None, float("inf")), {}, "rated_power: a power > 0"),
        ((None, "5 kW"), {}, "rated_power: expected a real number"),
        ((None, True), {}, "rated_power: expected a real number"),
        ((None, 5e3), {"loss_exponent": float("nan")}, "loss_exponent"),
        ((None, 5e3), {"loss_exponent": -0.7}, "loss_exponent"),
        ((None, 5e3), {"inertia_exponent": "4/3"}, "inertia_exponent"),
        ((None, 5e3), {"name": ""}, "name"),
    ],
)
def test_scaled_refusals_name_the_argument(args, kwargs, message):
    drive = drives.load("im-ie3-7.5-vfd") if args[0] is None else args[0]
    with pytest.raises(dhp.InputError, match=message):
        drives.scaled(drive, args[1], **kwargs)
