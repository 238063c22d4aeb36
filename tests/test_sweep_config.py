"""The sweep configuration (``dhp.sweep.config``, issue 14): read against an explicit
schema. Every configuration valid before stays valid; an unknown section or key is an
error suggesting the valid name; a wrong type names the key, the value and the type
expected; empty design sets and impossible values are errors.

Each class is tried with several members, not only the issue's examples.
"""

from __future__ import annotations

from pathlib import Path
from typing import get_args

import numpy as np
import pytest

import dhp
from dhp import units as u
from dhp.sweep import config as sweep_config
from tests.commands import EXAMPLE, NEEDS_TOMLLIB, SMALL, write_toml

pytestmark = NEEDS_TOMLLIB


def _read(tmp_path: Path, text: str) -> sweep_config.SweepConfig:
    return sweep_config.read_sweep(write_toml(tmp_path, text))


@pytest.mark.parametrize(
    ("text", "count"),
    [
        (
            EXAMPLE.read_text(),
            len(
                dhp.sweep.grid(
                    u.cc_per_rev(np.array([2, 3, 4, 5.5, 6, 8, 10, 12, 14])),
                    [2, 3, 4],
                    min_total=u.cc_per_rev(12),
                    max_total=u.cc_per_rev(30),
                )
            ),
        ),
        ("[designs]\nsizes_cc = [4, 8]\n", 4),  # grid by default, n = 3 by default
        ("[designs]\nsizes_cc = 4\nn = 2\n", 1),  # a number is a list of one
        ('[designs]\nfamily = "grid"\nsizes_cc = [2, 4]\nn = [1, 2.0]\nmax_total_cc = 6\n', 4),
        ('[designs]\nfamily = "grid"\nsizes_cc = [2, 4]\nn = 2\nmin_total_cc = 6\n', 2),
        (SMALL, 3),
        ('[designs]\nfamily = "binary"\nsmallest_cc = 2\nn = [2, 3]\n', 2),
        ('[designs]\nfamily = "equal"\ntotal_cc = 12\n', 1),
        ('[designs]\nfamily = "geometric"\nratio = 1.5\ntotal_cc = 20\nn = [2, 3, 4]\n', 3),
        (SMALL + '[cycle]\nsource = "paper"\n[loads]\npressures_mpa = 15\n', 3),
        (SMALL + "[pump]\nspeed_range_rpm = [600, 1800.5]\nfamily = ['azpw-8']\n", 3),
    ],
)
def test_valid_configurations_stay_valid(tmp_path, text, count):
    config = _read(tmp_path, text)
    assert len(config.designs) == count
    assert all(x > 0 for d in config.designs for x in d)
    assert config.load_pressures and all(p > 1e6 for p in config.load_pressures)
    assert 0 < config.speed_range[0] < config.speed_range[1]


def test_the_keys_in_cm3_per_rev_give_the_designs_they_gave(tmp_path):
    """The keys stay in cm³/rev; each family computes its sizes in them and converts
    each: the designs of dhp 0.2, bit for bit. A total on a bound written in decimals
    is in it (3.3 + 7.1 is 10.399999999999999 in floats)."""
    from dhp.sweep.designs import from_cc

    equal = _read(tmp_path, '[designs]\nfamily = "equal"\ntotal_cc = 20\nn = [3, 7]\n')
    assert equal.designs == [from_cc([20 / 3] * 3), from_cc([20 / 7] * 7)]
    raw = np.array([1.0, 1.5, 2.25])
    text = '[designs]\nfamily = "geometric"\nratio = 1.5\ntotal_cc = 19\nn = 3\n'
    assert _read(tmp_path, text).designs == [from_cc(raw / raw.sum() * 19)]
    text = "[designs]\nsizes_cc = [3.3, 7.1]\nn = 2\nmin_total_cc = 10.4\n"
    assert _read(tmp_path, text).designs == [from_cc([3.3, 7.1]), from_cc([7.1, 7.1])]


def test_defaults_and_si_units(tmp_path):
    config = _read(tmp_path, SMALL)
    assert config.load_pressures == [10e6, 20e6]
    assert config.speed_range == pytest.approx((u.rpm(500), u.rpm(1700)))
    assert config.family == ["azpw-4", "azpw-5.5", "azpw-8"]
    assert config.cycle.path is None and config.cycle.load().name == "paper"
    assert config.designs[0] == pytest.approx((u.cc_per_rev(4), u.cc_per_rev(8)))


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        # unknown sections: the nearest valid name
        ("[cycels]\nsource = 'paper'\n", "unknown section [cycels]; did you mean [cycle"),
        ("[cycles]\nsource = 'paper'\n", "'cycles' must be an array of tables ([[cycles]])"),
        ("[design]\nsizes_cc = [4]\n", "did you mean [designs]?"),
        ("[load]\npressures_mpa = [10]\n", "did you mean [loads]?"),
        ("[pumps]\nfamily = ['azpw-4']\n", "did you mean [pump]?"),
        ("[output]\nfolder = 'x'\n", "unknown section [output] (sections: designs, cycle"),
        ("[[cylce]]\nsource = 'paper'\n", "did you mean [cycle"),
        # unknown keys: the nearest valid key
        (
            "[loads]\npressure_mpa = [10]\n",
            "[loads] unknown key 'pressure_mpa'; did you mean 'pressures_mpa'?",
        ),
        ("[pump]\nspeed_range = [500, 1700]\n", "did you mean 'speed_range_rpm'?"),
        ("[designs]\nsize_cc = [4]\n", "[designs] unknown key 'size_cc'; did you mean 'sizes_cc'?"),
        ("[designs]\nfamilly = 'grid'\n", "did you mean 'family'?"),
        ("[cycle]\nsources = 'paper'\n", "did you mean 'source'?"),
        ("[cycle]\nseperator = ';'\n", "did you mean 'separator'?"),
        ("[pump]\nbogus = 1\n", "[pump] unknown key 'bogus' (keys: speed_range_rpm, family)"),
        # a known key in the wrong place
        ("[pump]\npressures_mpa = [10]\n", "'pressures_mpa' belongs in [loads]"),
        ("pressures_mpa = [10]\n", "'pressures_mpa' belongs in a [loads] table"),
        ("title = 'my sweep'\n", "unknown key 'title'"),
        # a section that is not a table
        ("designs = 3\n", "'designs' must be a table ([designs]), got 3 (an integer)"),
        ("designs = [[4, 8]]\n", "'designs' must be a table"),
        ("[[loads]]\npressures_mpa = 10\n", "'loads' must be a table"),
    ],
)
def test_unknown_names_are_errors_that_suggest_the_valid_one(tmp_path, text, expected):
    if text.startswith(("designs", "[designs]")):
        whole = text  # the designs section itself is tried
    elif text.startswith("["):
        whole = SMALL + text
    else:
        whole = text + SMALL  # top-level keys come before any table
    with pytest.raises(dhp.InputError) as info:
        _read(tmp_path, whole)
    assert expected in str(info.value)
    assert str(info.value).startswith(str(tmp_path / "sweep.toml") + ": ")


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            '[designs]\nsizes_cc = [4, 8]\nn = "3"\n',
            "[designs] 'n' must be an integer or a non-empty list of integers, got '3' (a string)",
        ),
        ("[designs]\nsizes_cc = [4, 8]\nn = 2.5\n", "'n' must be an integer"),
        ('[designs]\nsizes_cc = [4, 8]\nn = [2, "3"]\n', "; n[1] is '3' (a string)"),
        (
            '[designs]\nsizes_cc = "2,4,8"\n',
            "'sizes_cc' must be a number or a non-empty list of numbers, got '2,4,8' (a string)",
        ),
        ("[designs]\nsizes_cc = [4, true]\n", "; sizes_cc[1] is True (a boolean)"),
        ("[designs]\nsizes_cc = [4, nan]\n", "'sizes_cc' must be a number"),
        (
            "[designs]\nsizes_cc = [4, 8]\nmax_total_cc = '20'\n",
            "'max_total_cc' must be a finite number, got '20' (a string)",
        ),
        (
            "[designs]\nfamily = 3\n",
            "'family' must be one of grid, list, binary, equal, geometric, got 3 (an integer)",
        ),
        (
            "[designs]\nfamily = 'list'\ndesigns_cc = [4, 8]\n",
            "'designs_cc' must be a non-empty list of non-empty lists of numbers",
        ),
        (
            "[designs]\nfamily = 'list'\ndesigns_cc = [[4, '8']]\n",
            "; designs_cc[0][1] is '8' (a string)",
        ),
        (
            "[designs]\nfamily = 'binary'\nsmallest_cc = [2]\n",
            "'smallest_cc' must be a finite number, got [2] (a list)",
        ),
        ("[designs]\nfamily = 'equal'\ntotal_cc = '12'\n", "'total_cc' must be a finite number"),
        (SMALL + "[loads]\npressures_mpa = true\n", "'pressures_mpa' must be a number"),
        (SMALL + "[loads]\npressures_mpa = {a = 1}\n", "got {'a': 1} (a table)"),
        (
            SMALL + "[pump]\nspeed_range_rpm = 500\n",
            "'speed_range_rpm' must be a list of two numbers, e.g. [500, 1700], "
            "got 500 (an integer)",
        ),
        (SMALL + "[pump]\nspeed_range_rpm = [500, 1000, 1700]\n", "list of two numbers"),
        (
            SMALL + "[pump]\nfamily = 'azpw-4'\n",
            "'family' must be a non-empty list of strings, got 'azpw-4' (a string)",
        ),
        (SMALL + "[pump]\nfamily = ['azpw-4', 8]\n", "; family[1] is 8 (an integer)"),
        (SMALL + "[cycle]\nsource = 1\n", "'source' must be a string"),
        (SMALL + "[cycle]\nsource = 'c.csv'\nskip_rows = '2'\n", "'skip_rows' must be an integer"),
        (
            SMALL + "[cycle]\nsource = 'c.csv'\ncolumns = {a = 1}\n",
            '\'columns\' must be a non-empty table of strings, e.g. {"Time [s]" = "t_s"}',
        ),
        (
            SMALL + "[cycle]\nsource = 'c.csv'\ncolumns = ['t_s']\n",
            "'columns' must be a non-empty table",
        ),
    ],
)
def test_wrong_types_name_the_key_the_value_and_the_type(tmp_path, text, expected):
    with pytest.raises(dhp.InputError) as info:
        _read(tmp_path, text)
    assert expected in str(info.value)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("[designs]\nsizes_cc = []\n", "'sizes_cc' must be a number or a non-empty list"),
        ("[designs]\nsizes_cc = [4, 8]\nn = []\n", "'n' must be an integer or a non-empty"),
        ("[designs]\nfamily = 'list'\ndesigns_cc = []\n", "non-empty list of non-empty lists"),
        ("[designs]\nfamily = 'list'\ndesigns_cc = [[]]\n", "non-empty list of non-empty lists"),
        (
            "[designs]\nsizes_cc = [4, 8]\nmin_total_cc = 30\nmax_total_cc = 12\n",
            "min_total_cc 30 is above max_total_cc 12",
        ),
        ("[designs]\nsizes_cc = [4, 8]\nmax_total_cc = 5\n", "gives no designs"),
        ("[designs]\nsizes_cc = [4, 8]\nn = 2\nmin_total_cc = 17\n", "gives no designs"),
        ("[designs]\nsizes_cc = [4, 8]\nn = 0\n", "'n' must be at least 1"),
        ("[designs]\nsizes_cc = [4, -8]\n", "every size in 'sizes_cc' must be positive"),
        ("[designs]\nfamily = 'list'\ndesigns_cc = [[4, 0]]\n", "designs_cc[0] must be positive"),
        ("[designs]\nfamily = 'binary'\nsmallest_cc = 0\n", "'smallest_cc' must be positive"),
        ("[designs]\nfamily = 'geometric'\nratio = -2\ntotal_cc = 9\n", "'ratio' must be positive"),
        ("[designs]\nfamily = 'equal'\ntotal_cc = 0\n", "'total_cc' must be positive"),
        ("", "[designs] family 'grid' needs 'sizes_cc'"),
        ("[designs]\nfamily = 'geometric'\nratio = 2\n", "needs 'total_cc'"),
        (
            "[designs]\nfamily = 'grids'\n",
            "is not one of grid, list, binary, equal, geometric; did you mean 'grid'?",
        ),
        (
            "[designs]\nsizes_cc = [4]\nratio = 2\n",
            "family 'grid' does not read 'ratio' (it is for geometric",
        ),
        ("[designs]\nfamily = 'list'\ndesigns_cc = [[4]]\nn = 2\n", "does not read 'n'"),
        (SMALL + "[loads]\npressures_mpa = [10, -20]\n", "must be positive (MPa), got -20"),
        (SMALL + "[loads]\npressures_mpa = [0]\n", "must be positive"),
        (SMALL + "[pump]\nspeed_range_rpm = [1700, 500]\n", "0 < low < high"),
        (SMALL + "[pump]\nspeed_range_rpm = [0, 500]\n", "0 < low < high"),
        (SMALL + "[cycle]\nseparator = ';'\n", "only for a cycle file"),
    ],
)
def test_empty_design_sets_and_impossible_values_are_errors(tmp_path, text, expected):
    with pytest.raises(dhp.InputError) as info:
        _read(tmp_path, text)
    assert expected in str(info.value)


def test_the_example_names_every_section_and_key_of_the_schema():
    """examples/sweep.toml says it names every key dhp reads (in values or comments)."""
    text = EXAMPLE.read_text()
    for name, section in sweep_config.SCHEMA.items():
        assert f"[{name}]" in text, name
        missing = [key for key in section.keys if key not in text]
        assert not missing, (name, missing)


def test_the_schema_is_explicit_and_has_one_place_for_arrays_of_tables():
    assert set(sweep_config.SCHEMA) == {
        "designs",
        "cycle",
        "cycles",
        "sizing",
        "control",
        "drive",
        "loads",
        "pump",
    }
    assert [n for n, s in sweep_config.SCHEMA.items() if s.many] == ["cycles"]
    every = {k for s in sweep_config.SCHEMA.values() for k in s.keys}
    assert set(sweep_config.DIALECT) <= set(sweep_config.SCHEMA["cycle"].keys)
    assert set(sweep_config.DIALECT) <= set(sweep_config.SCHEMA["cycles"].keys)
    assert {k for keys in sweep_config.FAMILIES.values() for k in keys} < every
    # The families and policies the semantic checks know are the values the types allow.
    assert tuple(sweep_config.FAMILIES) == get_args(sweep_config.DesignFamily)
    assert tuple(sweep_config.POLICY_KEYS) == get_args(sweep_config.PolicyName)
    # The array of tables is read as a list, and its keys checked.
    found = sweep_config.parse({"cycles": [{"source": "a"}, {"source": "b"}]}, "x.toml")
    assert [t.source for t in found.cycles] == ["a", "b"]
    with pytest.raises(dhp.InputError, match=r"\[cycles\] unknown key 'weigth'"):
        sweep_config.parse({"cycles": [{"source": "a", "weigth": 1}]}, "x.toml")
    with pytest.raises(dhp.InputError, match=r"array of tables \(\[\[cycles\]\]\)"):
        sweep_config.parse({"cycles": {"source": "a"}}, "x.toml")
    with pytest.raises(
        dhp.InputError, match=r"^x.toml: \[cycles\] 'weight' must be a finite number"
    ):
        sweep_config.parse({"cycles": [{"source": "a"}, {"source": "b", "weight": "2"}]}, "x.toml")


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        # TOML's nan and inf are numbers; a configuration's are finite.
        ("[designs]\nsizes_cc = [4, inf]\n", "; sizes_cc[1] is inf (not a finite number)"),
        (
            "[designs]\nsizes_cc = [4]\nmax_total_cc = nan\n",
            "[designs] 'max_total_cc' must be a finite number, got nan (not a finite number)",
        ),
        (SMALL + "[pump]\nspeed_range_rpm = [500, inf]\n", "'speed_range_rpm' must be a list"),
        # A path into nested lists names the item.
        (
            "[designs]\nfamily = 'list'\ndesigns_cc = [[4, 8], [2, false]]\n",
            "[designs] 'designs_cc' must be a non-empty list of non-empty lists of numbers, "
            "e.g. [[4, 8], [2, 4, 8]], got [[4, 8], [2, False]] (a list); "
            "designs_cc[1][1] is False (a boolean)",
        ),
        # Literal values: the nearest one, from the type.
        (SMALL + "[control]\npolicy = 'cost-aware'\n", "did you mean 'cost_aware'?"),
        (
            SMALL + "[control]\npolicy = 1\n",
            "'policy' must be one of greedy, min_dwell, cost_aware",
        ),
        (SMALL + "[cycle]\nsource = 'c.csv'\nskip_rows = 1.5\n", "'skip_rows' must be an integer"),
    ],
)
def test_types_msgspec_checks_are_said_with_the_key_path(tmp_path, text, expected):
    with pytest.raises(dhp.InputError) as info:
        _read(tmp_path, text)
    assert expected in str(info.value)
    assert str(info.value).startswith(str(tmp_path / "sweep.toml") + ": ")
    assert str(info.value).count("\n") == 0


def test_whole_numbers_written_as_floats_are_integers(tmp_path):
    config = _read(tmp_path, SMALL + "[cycle]\nsource = 'paper'\n")
    assert config.cycle.options == {}
    table = sweep_config.parse({"cycle": {"source": "c.csv", "skip_rows": 2.0}}, "x.toml")
    spec = sweep_config._cycle(table.cycle, "x.toml", tmp_path)
    assert spec.options == {"skip_rows": 2} and isinstance(spec.options["skip_rows"], int)


def test_a_cycle_files_keys_make_one_file_format(tmp_path):
    text = "[cycle]\nsource = 'c.csv'\nseparator = ';'\ndecimal = ','\nskip_rows = 1\n"
    spec = _read(tmp_path, SMALL + text + "columns = {'Zeit' = 't_s', 'x' = ''}\n").cycle
    assert spec.format == dhp.FileFormat(
        separator=";", decimal=",", skip_rows=1, columns={"Zeit": "t_s", "x": None}
    )
    assert _read(tmp_path, SMALL + "[cycle]\nsource = 'c.csv'\n").cycle.format == (dhp.FileFormat())
    # A value the format refuses names the file and the section, on one line.
    with pytest.raises(dhp.InputError, match=r"sweep.toml: \[cycle\] separator= must be one"):
        _read(tmp_path, SMALL + "[cycle]\nsource = 'c.csv'\nseparator = ';;'\n")
