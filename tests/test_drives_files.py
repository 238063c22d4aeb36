"""The drive reader on corrupted and random tables (issue 17).

The property, as for pump maps (tests/test_files_corrupted.py): reading either succeeds
with a sane drive (finite tables, efficiencies in [0, 1), a positive torque limit) or
raises :class:`dhp.MapError` (or :class:`dhp.InputError`) naming the file. Never a bare
polars, numpy, ``UnicodeDecodeError``, ``IndexError`` or ``KeyError``.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dhp
from dhp import drives
from dhp.synth import drives as synth_drives
from tests.test_files_corrupted import _byte_corruption

EXAMPLES = settings(
    max_examples=int(os.environ.get("DHP_FILE_EXAMPLES", "100")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

# A small valid file: every 300 rpm, torques every 20 % (keeps each example quick).
_FRAME = synth_drives.table("pm-servo-7-inverter").filter(
    np.round(synth_drives.table("pm-servo-7-inverter")["speed_rpm"]) % 300 == 0
)
VALID_CSV = _FRAME.write_csv().encode()


def _sane(drive: drives.Drive) -> None:
    assert np.isfinite(drive.loss_table).all() and (drive.loss_table >= 0).all()
    assert np.isfinite(drive.limit_torques).all() and (drive.limit_torques > 0).all()
    assert np.isfinite(drive.inertia) and drive.inertia >= 0
    report = drive.report
    assert report is not None
    lo, hi = report.speed_data
    omega = np.linspace(lo, max(hi, lo + 1e-3), 7)[:, None]
    torque = np.linspace(0, max(report.torque_data[1], 1e-3), 7)
    eta = drive.efficiency(omega, torque)
    # In [0, 1]: a node whose data (or fit, clipped at 0) has no loss at a loaded point
    # reads η = 1; a map without any loss is refused (test below). Flagging implausible
    # nodes is issue 30's plausibility check.
    assert np.isfinite(eta).all() and ((eta >= 0) & (eta <= 1)).all()
    assert np.isfinite(drive.electrical_power(omega, torque)).all()


def _outcome(data: bytes, suffix: str = ".csv") -> object:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"drive{suffix}"
        path.write_bytes(data)
        try:
            drive = drives.read(path)
        except dhp.DhpError as exc:
            assert isinstance(exc, (dhp.MapError, dhp.InputError)), f"{type(exc).__name__}: {exc}"
            assert str(path) in str(exc), f"the message does not name the file: {exc}"
            return exc
    _sane(drive)
    return drive


def test_the_valid_file_reads():
    assert isinstance(_outcome(VALID_CSV), drives.Drive)


@EXAMPLES
@given(data=_byte_corruption(VALID_CSV))
def test_corrupted_drive_csv_bytes(data):
    _outcome(data)


COLUMNS = [
    "speed_rpm",
    "speed_rad_s",
    "torque_nm",
    "eta",
    "eta_pct",
    "loss_w",
    "loss_kw",
    "power_in_w",
    "power_in_kw",
    "torque_max_nm",
    "inertia_kgm2",
    "comment",
    "efficiency",
    "",
]
CELLS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=32).map(repr),
    st.integers(-5, 3000).map(str),
    st.sampled_from(["", "NaN", "inf", "-1", "0", "abc", "1,5", "1e400", "95 %", "  ", '"x"']),
)


@st.composite
def _tables(draw: st.DrawFn) -> bytes:
    """Random headers from dhp's vocabulary (and a few others) over random cells."""
    header = draw(st.lists(st.sampled_from(COLUMNS), min_size=1, max_size=5))
    rows = draw(st.lists(st.lists(CELLS, min_size=len(header), max_size=len(header)), max_size=12))
    lines = [",".join(header)] + [",".join(r) for r in rows]
    return ("\n".join(lines) + "\n").encode()


@EXAMPLES
@given(data=_tables())
def test_random_tables(data):
    _outcome(data)


@st.composite
def _plausible(draw: st.DrawFn) -> bytes:
    """Well-formed tables with random numbers: the physics checks must hold the line."""
    quantity = draw(st.sampled_from(["eta", "eta_pct", "loss_w", "power_in_kw"]))
    n = draw(st.integers(1, 15))
    number = st.floats(-10, 3000, allow_nan=False, allow_infinity=False)
    lines = [f"speed_rpm,torque_nm,{quantity}"]
    for _ in range(n):
        lines.append(",".join(repr(draw(number)) for _ in range(3)))
    return ("\n".join(lines) + "\n").encode()


@EXAMPLES
@given(data=_plausible())
def test_random_numbers_in_valid_columns(data):
    _outcome(data)


def test_a_map_without_any_loss_is_refused(tmp_path):
    path = tmp_path / "lossless.csv"
    path.write_text("speed_rpm,torque_nm,loss_w\n0,0,0\n0,10,0\n1000,0,0\n1000,10,0\n")
    expected = r"lossless.csv:1: column 'loss_w': every row's loss is 0"
    with pytest.raises(dhp.MapError, match=expected):
        drives.read(path)
