"""Sweeps that choose the motor with the units: every design scored on each drive."""

from __future__ import annotations

import polars as pl
import pytest

import dhp
from dhp import catalog, cycles, drives, sweep
from dhp import units as u
from dhp.sweep import config as sweep_config

DESIGNS = [tuple(u.cc_per_rev(x) for x in d) for d in ((4, 5.5, 8), (2, 4, 8))]


@pytest.fixture(scope="module")
def family() -> list[dhp.FixedUnit]:
    return [catalog.load(n) for n in ("azpw-4", "azpw-5.5", "azpw-8")]


@pytest.fixture(scope="module")
def sizes() -> list[drives.Drive]:
    base = drives.load("im-ie3-7.5-vfd")
    return [drives.scaled(base, kw * 1e3) for kw in (4.0, 7.5, 11.0)]


# The 4 kW size's map ends where its torque limit does: at 20 MPa the points near it are
# flagged, as they should be.
@pytest.mark.filterwarnings("ignore::dhp.ExtrapolationWarning")
def test_each_design_on_each_drive_scores_as_the_pump_alone(family, sizes):
    frame = sweep.run(DESIGNS, load_pressures=(u.mpa(10), u.mpa(20)), family=family, drives=sizes)
    assert frame.height == len(DESIGNS) * len(sizes) * 2
    for row in frame.iter_rows(named=True):
        units = [sweep.family_unit(family, x) for x in row["displacements_m3_rad"]]
        drive = next(d for d in sizes if d.name == row["drive"])
        pump = dhp.DigitalPump(units, drive=drive)
        s = dhp.score(pump, cycles.paper(), row["load_pressure_pa"])
        assert row["energy_electrical_j"] == pytest.approx(s.energy_electrical, rel=1e-12)
        assert row["energy_in_j"] == pytest.approx(s.energy_in, rel=1e-12)
        assert row["drive_rated_w"] == drive.rated_power
        assert row["useful_wire_efficiency"] == pytest.approx(
            s.energy_useful / s.energy_electrical, rel=1e-12
        )
    # Rows by design, cycle and load; a design's drives in the order given.
    first = frame.filter((pl.col("design_id") == 0) & (pl.col("load_pressure_pa") == 10e6))
    assert first["drive"].to_list() == [d.name for d in sizes]


def test_a_drive_too_small_shows_as_unserved_time(family):
    tiny = drives.scaled(drives.load("im-ie3-7.5-vfd"), 1.5e3)
    frame = sweep.run(DESIGNS[:1], load_pressures=(u.mpa(20),), family=family, drives=[tiny])
    assert frame["unserved_s"][0] > 0 and not frame["covers_cycle"][0]


def test_the_mix_and_the_checkpoints_keep_the_drives(family, sizes, tmp_path):
    frame = sweep.run(
        DESIGNS,
        load_pressures=(u.mpa(10),),
        family=family,
        drives=sizes,
        out=tmp_path,
        chunk_size=1,
    )
    again = sweep.run(
        DESIGNS,
        load_pressures=(u.mpa(10),),
        family=family,
        drives=sizes,
        out=tmp_path,
        chunk_size=1,
    )
    assert again.equals(frame)
    with pytest.raises(dhp.InputError, match="different sweep"):
        sweep.run(
            DESIGNS,
            load_pressures=(u.mpa(10),),
            family=family,
            drives=sizes[:1],
            out=tmp_path,
            chunk_size=1,
        )
    mixed = sweep.mix(frame, {"paper": 2.0})
    assert {"drive", "energy_electrical_j", "useful_wire_efficiency"} <= set(mixed.columns)
    assert mixed.height == frame.height
    assert mixed["energy_electrical_j"].to_list() == pytest.approx(
        (2 * frame["energy_electrical_j"]).to_list()
    )
    # One cycle in the mix: its efficiencies are the cycle's own.
    for column in ("cycle_efficiency", "wire_to_oil_efficiency", "useful_wire_efficiency"):
        assert mixed[column].to_list() == pytest.approx(frame[column].to_list(), rel=1e-12)


def test_bad_drives_are_named(family):
    with pytest.raises(dhp.InputError, match=r"drives\[0\]"):
        sweep.run(DESIGNS, family=family, drives=["im-ie3-7.5-vfd"])  # type: ignore[list-item]


def test_the_configuration_names_its_drive_section(tmp_path):
    def read(text: str) -> sweep_config.SweepConfig:
        path = tmp_path / "s.toml"
        path.write_text('[designs]\nfamily = "list"\ndesigns_cc = [[4, 8]]\n' + text)
        return sweep_config.read_sweep(path)

    config = read('[drive]\ndrives = ["im-ie3-7.5-vfd"]\nrated_power_kw = [4, 7.5]\n')
    assert config.drives == ["im-ie3-7.5-vfd"] and config.drive_sizes == [4e3, 7.5e3]
    with pytest.raises(dhp.InputError, match=r"\[drive\] 'rated_power_kw' needs 'drives'"):
        read("[drive]\nrated_power_kw = [4]\n")
    with pytest.raises(dhp.InputError, match=r"\[drive\] every size"):
        read('[drive]\ndrives = ["im-ie3-7.5-vfd"]\nrated_power_kw = [0]\n')
    with pytest.raises(dhp.InputError, match="drive"):
        read('[drive]\nmotors = ["im-ie3-7.5-vfd"]\n')


def test_the_cli_sweeps_a_drive_family(tmp_path, capsys):
    from dhp.cli import main

    config = tmp_path / "s.toml"
    config.write_text(
        '[designs]\nfamily = "list"\ndesigns_cc = [[4, 5.5, 8]]\n'
        '[drive]\ndrives = ["pm-servo-7-inverter", "nope"]\n'
    )
    assert main(["sweep", str(config), "--out", str(tmp_path / "a"), "-q"]) == 2
    assert "[drive] drives" in capsys.readouterr().err
    config.write_text(
        '[designs]\nfamily = "list"\ndesigns_cc = [[4, 5.5, 8]]\n'
        '[drive]\ndrives = ["pm-servo-7-inverter"]\nrated_power_kw = [5.5, 7.5]\n'
    )
    assert main(["sweep", str(config), "--out", str(tmp_path / "b"), "-q", "--verify", "1"]) == 0
    capsys.readouterr()
    verified = pl.read_csv(tmp_path / "b" / "verify.csv")
    assert verified["drive"][0].startswith("pm-servo-7-inverter")
    assert 0.5 < verified["dynamic_useful_wire"][0] < verified["dynamic_useful"][0]
