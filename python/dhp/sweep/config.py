"""The sweep configuration (TOML), read against an explicit schema.

:data:`SCHEMA` lists every section a configuration may have, every key of each section
and the type of its value; nothing else is read. An unknown section or key is an error
that suggests the nearest valid name (or the section a known key belongs in), a value of
the wrong type names the key, the value and the type expected, and a design set that
comes out empty (an empty list, a grid whose totals filter out every design, a minimum
above the maximum) is an error rather than an empty result. Every error is a
:class:`dhp.InputError` whose message starts with the file's name, on one line.

A configuration (``examples/sweep.toml`` shows one)::

    [designs]            # family "grid" (default), "list", "binary", "equal", "geometric"
    family = "grid"
    sizes_cc = [2, 4, 8]  # grid: every multiset of n sizes ...
    n = [2, 3]
    max_total_cc = 20     # ... optionally within [min_total_cc, max_total_cc]

    [cycle]
    source = "paper"      # or a file (t_s, flow_lpm) beside the configuration, read as
                          # dhp.cycles.read reads it: separator, decimal, skip_rows,
                          # encoding and columns = {"Time [s]" = "t_s"} pass through
    [loads]
    pressures_mpa = [10, 20]

    [pump]
    speed_range_rpm = [500, 1700]
    family = ["azpw-4", "azpw-5.5", "azpw-8"]

A section is a :class:`Section` of :class:`Key` s in :data:`SCHEMA`; an array of tables
(a future ``[[cycles]]`` of cycles with weights) is a ``Section(..., many=True)`` there,
read by :func:`tables` as a list, and nothing else in this module changes.
"""

from __future__ import annotations

import difflib
import math
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dhp._dhp import ControlSettings, DhpError, InputError, Policy
from dhp.cycles import paper, read
from dhp.pump.digital import DEFAULT_SPEED_RANGE
from dhp.sweep.designs import binary, equal, geometric, grid
from dhp.units import M3RAD_PER_CC_REV, rpm, to_rpm

__all__ = [
    "SCHEMA",
    "CycleSpec",
    "Key",
    "Section",
    "SweepConfig",
    "designs",
    "read_sweep",
    "sweep_config",
    "tables",
]

Design = tuple[float, ...]


# --- value types ---------------------------------------------------------------------


class _Mismatch(Exception):
    """A value is not of its key's type (the caller adds file, section and key); `item`
    is the offending element when the value is a list."""

    def __init__(self, item: object = None) -> None:
        super().__init__()
        self.item = item


def _what(value: object) -> str:
    """`value` as a message shows it: its TOML type and its text."""
    kinds: list[tuple[type | tuple[type, ...], str]] = [
        (bool, "a boolean"),
        (str, "a string"),
        (int, "an integer"),
        (float, "a number"),
        (list, "a list"),
        (dict, "a table"),
    ]
    kind = next((name for t, name in kinds if isinstance(value, t)), type(value).__name__)
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    return f"{text} ({kind})"


def _number(value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _Mismatch(value)
    if not math.isfinite(value):
        raise _Mismatch(value)
    return float(value)


def _integer(value: object) -> int:
    number = _number(value)
    if not number.is_integer():
        raise _Mismatch(value)
    return int(number)


def _string(value: object) -> str:
    if not isinstance(value, str):
        raise _Mismatch(value)
    return value


def _list_of(item: Callable[[object], Any], scalar: bool) -> Callable[[object], list[Any]]:
    """A list of `item` s (a single one a list of one, if `scalar`); never empty."""

    def parse(value: object) -> list[Any]:
        if not isinstance(value, list):
            if not scalar:
                raise _Mismatch
            value = [value]
        if not value:
            raise _Mismatch
        parsed = []
        for v in value:
            try:
                parsed.append(item(v))
            except _Mismatch as exc:
                raise _Mismatch(v if exc.item is None else exc.item) from None
        return parsed

    return parse


def _pair(value: object) -> tuple[float, float]:
    numbers = _list_of(_number, scalar=False)(value)
    if len(numbers) != 2:
        raise _Mismatch
    return numbers[0], numbers[1]


def _columns(value: object) -> dict[str, str | None]:
    """A table of the file's headers to dhp's names ("" ignores a column: TOML has no
    null)."""
    if not isinstance(value, dict) or not value:
        raise _Mismatch
    return {k: (_string(v) or None) for k, v in value.items()}


@dataclass(frozen=True)
class Key:
    """One key of a section: its type (a parser and its name in messages) and meaning."""

    parse: Callable[[object], Any]
    expected: str
    doc: str


def _key(kind: str, doc: str) -> Key:
    parsers: dict[str, tuple[Callable[[object], Any], str]] = {
        "number": (_number, "a finite number"),
        "integer": (_integer, "an integer"),
        "string": (_string, "a string"),
        "numbers": (_list_of(_number, scalar=True), "a number or a non-empty list of numbers"),
        "integers": (
            _list_of(_integer, scalar=True),
            "an integer or a non-empty list of integers",
        ),
        "strings": (_list_of(_string, scalar=False), "a non-empty list of strings"),
        "pair": (_pair, "a list of two numbers, [low, high]"),
        "designs": (
            _list_of(_list_of(_number, scalar=False), scalar=False),
            "a non-empty list of non-empty lists of numbers, e.g. [[4, 8], [2, 4, 8]]",
        ),
        "columns": (
            _columns,
            'a table of the file\'s headers to dhp names, e.g. {"Time [s]" = "t_s"}',
        ),
    }
    parse, expected = parsers[kind]
    return Key(parse, expected, doc)


@dataclass(frozen=True)
class Section:
    """A table of the configuration (``many``: an array of tables, ``[[name]]``)."""

    keys: Mapping[str, Key]
    doc: str
    many: bool = False


# --- the schema ------------------------------------------------------------------------

#: The keys of ``[designs]`` each family reads (``family`` itself always).
FAMILIES: dict[str, tuple[str, ...]] = {
    "grid": ("sizes_cc", "n", "min_total_cc", "max_total_cc"),
    "list": ("designs_cc",),
    "binary": ("smallest_cc", "n"),
    "equal": ("total_cc", "n"),
    "geometric": ("ratio", "total_cc", "n"),
}
_REQUIRED: dict[str, tuple[str, ...]] = {
    "grid": ("sizes_cc",),
    "list": ("designs_cc",),
    "binary": ("smallest_cc",),
    "equal": ("total_cc",),
    "geometric": ("ratio", "total_cc"),
}
#: Keys of ``[cycle]`` passed straight to :func:`dhp.cycles.read` for a file source.
DIALECT = ("separator", "decimal", "skip_rows", "encoding", "columns")

SCHEMA: dict[str, Section] = {
    "designs": Section(
        {
            "family": _key("string", "grid, list, binary, equal or geometric"),
            "sizes_cc": _key("numbers", "grid: the sizes to combine, cm³/rev"),
            "n": _key("integers", "units per design (default 3)"),
            "min_total_cc": _key("number", "grid: smallest total displacement, cm³/rev"),
            "max_total_cc": _key("number", "grid: largest total displacement, cm³/rev"),
            "designs_cc": _key("designs", "list: the designs, each a list of cm³/rev"),
            "smallest_cc": _key("number", "binary: the smallest unit, cm³/rev"),
            "total_cc": _key("number", "equal, geometric: total displacement, cm³/rev"),
            "ratio": _key("number", "geometric: ratio of neighbouring sizes"),
        },
        "the designs to score",
    ),
    "cycle": Section(
        {
            "source": _key("string", '"paper", or a cycle file beside the configuration'),
            "separator": _key("string", "the file's field separator"),
            "decimal": _key("string", '"." or ","'),
            "skip_rows": _key("integer", "lines above the header"),
            "encoding": _key("string", "the file's text encoding"),
            "columns": _key("columns", "the file's headers mapped to t_s, flow_lpm, ..."),
        },
        "the duty cycle",
    ),
    "cycles": Section(
        {
            "source": _key("string", '"paper", or a cycle file beside the configuration'),
            "weight": _key("number", "repetitions of this cycle in the machine's mix (default 1)"),
            "separator": _key("string", "the file's field separator"),
            "decimal": _key("string", '"." or ","'),
            "skip_rows": _key("integer", "lines above the header"),
            "encoding": _key("string", "the file's text encoding"),
            "columns": _key("columns", "the file's headers mapped to t_s, flow_lpm, ..."),
        },
        "several duty cycles, weighted into a machine's mix (instead of [cycle])",
        many=True,
    ),
    "sizing": Section(
        {
            "flow_percentile": _key(
                "number",
                "scale each design so its largest flow covers this percentile of the "
                "cycles' flow, in (0, 100]",
            )
        },
        "designs scaled to the cycles",
    ),
    "control": Section(
        {
            "policy": _key("string", '"greedy" (default), "min_dwell" or "cost_aware"'),
            "switch_margin": _key(
                "number",
                f"greedy's margin, a share of power ({ControlSettings().switch_margin:g})",
            ),
            "control_period_s": _key(
                "number",
                f"the controller's period, s ({ControlSettings().control_period:g})",
            ),
            "dwell_s": _key("number", "min_dwell: least time on a combination, s"),
            "horizon_s": _key("number", "cost_aware: the horizon of the saving, s"),
            "switch_energy_j": _key("number", "cost_aware: a commutation's cost, J"),
            "optimum_penalty_j": _key(
                "number", "also each design's optimal schedule at this cost per commutation, J"
            ),
        },
        "the digital controller's switching policy",
    ),
    "drive": Section(
        {
            "drives": _key(
                "strings",
                "catalog drive names or drive map files; each design is scored on each",
            ),
            "rated_power_kw": _key(
                "numbers",
                "a family of sizes of each drive (dhp.drives.scaled), rated power in kW",
            ),
        },
        "the electric drive (optional; without it an ideal speed source)",
    ),
    "loads": Section(
        {"pressures_mpa": _key("numbers", "load pressures, MPa (default [10, 20])")},
        "the load pressures",
    ),
    "pump": Section(
        {
            "speed_range_rpm": _key(
                "pair",
                "shaft speed range, rpm (default ["
                + ", ".join(f"{to_rpm(v):g}" for v in DEFAULT_SPEED_RANGE)
                + "])",
            ),
            "family": _key("strings", "catalog names or map files the units are built from"),
        },
        "the units and the drive",
    ),
}


# --- reading ---------------------------------------------------------------------------


def _nearest(name: str, valid: Sequence[str]) -> str | None:
    found = difflib.get_close_matches(name, list(valid), n=1, cutoff=0.6)
    return found[0] if found else None


def _home(key: str) -> str | None:
    """The section a key belongs in, if any has it."""
    return next((name for name, s in SCHEMA.items() if key in s.keys), None)


def tables(config: Mapping[str, Any], source: str) -> dict[str, list[Mapping[str, Any]]]:
    """The configuration's sections, each a list of tables (one for a plain table, none
    when absent), after refusing anything :data:`SCHEMA` does not know.

    Raises :class:`dhp.InputError`: an unknown section or key (with the nearest valid
    name), or a section that is not a table.
    """
    found: dict[str, list[Mapping[str, Any]]] = {name: [] for name in SCHEMA}
    for name, value in config.items():
        section = SCHEMA.get(name)
        if section is None:
            home = _home(name)
            if home is not None:
                raise InputError(f"{source}: '{name}' belongs in a [{home}] table")
            near = _nearest(name, list(SCHEMA))
            hint = f"; did you mean [{near}]?" if near else ""
            what = f"section [{name}]" if isinstance(value, (dict, list)) else f"key '{name}'"
            raise InputError(f"{source}: unknown {what}{hint} (sections: {', '.join(SCHEMA)})")
        if section.many:
            items = value if isinstance(value, list) else None
            if items is None or not all(isinstance(t, dict) for t in items):
                raise InputError(
                    f"{source}: '{name}' must be an array of tables ([[{name}]]), "
                    f"got {_what(value)}"
                )
        else:
            if not isinstance(value, dict):
                raise InputError(
                    f"{source}: '{name}' must be a table ([{name}]), got {_what(value)}"
                )
            items = [value]
        for table in items:
            for key in table:
                if key in section.keys:
                    continue
                home = _home(key)
                if home is not None:
                    hint = f"; '{key}' belongs in [{home}]"
                else:
                    near = _nearest(key, list(section.keys))
                    hint = f"; did you mean '{near}'?" if near else ""
                raise InputError(
                    f"{source}: [{name}] unknown key '{key}'{hint} "
                    f"(keys: {', '.join(section.keys)})"
                )
        found[name] = list(items)
    return found


def _value(table: Mapping[str, Any], section: str, key: str, source: str, default: Any) -> Any:
    """`table[key]` parsed by its schema type (`default`, unparsed, when absent)."""
    if key not in table:
        return default
    spec = SCHEMA[section].keys[key]
    value = table[key]
    try:
        return spec.parse(value)
    except _Mismatch as exc:
        inner = (
            f"; {_what(exc.item)} in it is not"
            if isinstance(value, (list, dict)) and exc.item is not None
            else ""
        )
        raise InputError(
            f"{source}: [{section}] '{key}' must be {spec.expected}, got {_what(value)}{inner}"
        ) from None


def _one(found: dict[str, list[Mapping[str, Any]]], name: str) -> Mapping[str, Any]:
    return found[name][0] if found[name] else {}


def _positive(values: Sequence[float], where: str, unit: str) -> None:
    bad = [v for v in values if not v > 0]
    if bad:
        raise InputError(f"{where} must be positive ({unit}), got {bad[0]:g}")


def designs(config: Mapping[str, Any], source: str) -> list[Design]:
    """The designs (tuples of displacements, m³/rad) a configuration's ``[designs]``
    table names; never an empty list.

    Raises :class:`dhp.InputError` naming `source`, the section and the key.
    """
    table = _one(tables(config, source), "designs")
    family = _value(table, "designs", "family", source, "grid")
    where = f"{source}: [designs] family '{family}'"
    if family not in FAMILIES:
        near = _nearest(str(family), list(FAMILIES))
        hint = f"; did you mean '{near}'?" if near else ""
        raise InputError(f"{where} is not one of {', '.join(FAMILIES)}{hint}")
    for key in table:
        if key != "family" and key not in FAMILIES[family]:
            users = [f for f, keys in FAMILIES.items() if key in keys]
            raise InputError(
                f"{where} does not read '{key}' (it is for {' and '.join(users)}; "
                f"{family} reads {', '.join(FAMILIES[family])})"
            )
    for key in _REQUIRED[family]:
        if key not in table:
            raise InputError(f"{where} needs '{key}' ({SCHEMA['designs'].keys[key].doc})")

    def get(key: str, default: Any = None) -> Any:
        return _value(table, "designs", key, source, default)

    counts: list[int] = get("n", [3])
    bad = [k for k in counts if k < 1]
    if bad:
        raise InputError(f"{where}: 'n' must be at least 1 unit per design, got {bad[0]}")
    found: list[Design]
    if family == "grid":
        sizes: list[float] = get("sizes_cc")
        _positive(sizes, f"{where}: every size in 'sizes_cc'", "cm³/rev")
        lo, hi = get("min_total_cc"), get("max_total_cc")
        if lo is not None and hi is not None and lo > hi:
            raise InputError(
                f"{where}: min_total_cc {lo:g} is above max_total_cc {hi:g}: no design fits"
            )
        found = grid(sizes, counts, min_total_cc=lo, max_total_cc=hi)
        if not found:
            raise InputError(
                f"{where} gives no designs: no {' or '.join(map(str, counts))} of the sizes "
                f"{sizes} total between {'-' if lo is None else f'{lo:g}'} and "
                f"{'-' if hi is None else f'{hi:g}'} cm³/rev (min_total_cc, max_total_cc)"
            )
        return found
    if family == "list":
        listed: list[list[float]] = get("designs_cc")
        for k, design in enumerate(listed):
            _positive(design, f"{where}: every size of designs_cc[{k}]", "cm³/rev")
        return [tuple(x * M3RAD_PER_CC_REV for x in design) for design in listed]
    total = get("total_cc")
    if total is not None:
        _positive([total], f"{where}: 'total_cc'", "cm³/rev")
    if family == "binary":
        smallest: float = get("smallest_cc")
        _positive([smallest], f"{where}: 'smallest_cc'", "cm³/rev")
        return [binary(k, smallest) for k in counts]
    if family == "equal":
        return [equal(k, total) for k in counts]
    ratio: float = get("ratio")
    _positive([ratio], f"{where}: 'ratio'", "a ratio of sizes")
    return [geometric(k, ratio, total) for k in counts]


@dataclass(frozen=True)
class CycleSpec:
    """Where a sweep's cycle comes from: ``"paper"``, or a file (`path`) read by
    :func:`dhp.cycles.read` with `options` (its dialect: separator, decimal, ...)."""

    source: str
    path: Path | None = None
    options: dict[str, Any] = field(default_factory=dict)
    weight: float = 1.0

    def load(self) -> Any:
        """The :class:`dhp.cycles.Cycle`."""
        if self.path is None:
            return paper()
        return read(self.path, **self.options)


def _cycle(table: Mapping[str, Any], source: str, base: Path, section: str = "cycle") -> CycleSpec:
    name: str = _value(table, section, "source", source, "paper")
    options = {k: _value(table, section, k, source, None) for k in DIALECT if k in table}
    weight: float = _value(table, section, "weight", source, 1.0) if section == "cycles" else 1.0
    if not (math.isfinite(weight) and weight > 0):
        raise InputError(
            f"{source}: [[cycles]] '{name}': 'weight' must be positive, got {weight:g}"
        )
    if name == "paper":
        if options:
            raise InputError(
                f"{source}: [{section}] {', '.join(options)}: only for a cycle file "
                '(source = "paper" is built in)'
            )
        return CycleSpec(name, weight=weight)
    return CycleSpec(name, base / name, options, weight)


def _cycles(found: dict[str, list[Mapping[str, Any]]], source: str, base: Path) -> list[CycleSpec]:
    """The cycles: one ``[cycle]`` (default the paper's) or several ``[[cycles]]``."""
    if found["cycle"] and found["cycles"]:
        raise InputError(f"{source}: give one [cycle] or several [[cycles]], not both")
    if not found["cycles"]:
        return [_cycle(_one(found, "cycle"), source, base)]
    specs = [_cycle(t, source, base, "cycles") for t in found["cycles"]]
    sources = [s.source for s in specs]
    twice = sorted({s for s in sources if sources.count(s) > 1})
    if twice:
        raise InputError(f"{source}: [[cycles]] lists {', '.join(twice)} more than once")
    return specs


@dataclass(frozen=True)
class SweepConfig:
    """A sweep configuration, checked and in SI.

    Attributes:
        source: the file it was read from (for messages).
        designs: the designs, tuples of displacements in m³/rad (never empty).
        cycles: where the duty cycles come from, each with its weight in the mix.
        load_pressures: Pa (for the flow-only cycles).
        flow_percentile: scale the designs to cover this percentile of the cycles'
            flow (:func:`dhp.sweep.sized`), or None to score them as given.
        speed_range: rad/s, low < high.
        family: catalog names or map files the units are built from.
        drives: catalog drive names or drive map files (empty: an ideal source).
        drive_sizes: rated powers (W) each drive is scaled to, or None as given.
    """

    source: str
    designs: list[Design]
    cycles: list[CycleSpec]
    load_pressures: list[float]
    speed_range: tuple[float, float]
    family: list[str]
    flow_percentile: float | None = None
    control: ControlSettings = field(default_factory=ControlSettings)
    drives: list[str] = field(default_factory=list)
    drive_sizes: list[float] | None = None
    optimum_penalty: float | None = None

    @property
    def cycle(self) -> CycleSpec:
        """The first (with ``[cycle]``, the only) cycle."""
        return self.cycles[0]


#: The keys of ``[control]`` each policy reads (``policy``, the period and the optimum
#: always).
POLICY_KEYS = {
    "greedy": ("switch_margin",),
    "min_dwell": ("dwell_s", "switch_margin"),
    "cost_aware": ("horizon_s", "switch_energy_j"),
}


def _control(table: Mapping[str, Any], source: str) -> tuple[ControlSettings, float | None]:
    """The controller's settings (:class:`dhp.ControlSettings`) and the optimum's
    penalty a ``[control]`` table names."""

    def get(key: str, default: Any) -> Any:
        return _value(table, "control", key, source, default)

    name = get("policy", "greedy")
    where = f"{source}: [control] policy '{name}'"
    if name not in POLICY_KEYS:
        near = _nearest(str(name), list(POLICY_KEYS))
        hint = f"; did you mean '{near}'?" if near else ""
        raise InputError(f"{where} is not one of {', '.join(POLICY_KEYS)}{hint}")
    for key in table:
        always = ("policy", "optimum_penalty_j", "control_period_s")
        if key not in always and key not in POLICY_KEYS[name]:
            raise InputError(
                f"{where} does not read '{key}' (it reads {', '.join(POLICY_KEYS[name])})"
            )
    penalty = get("optimum_penalty_j", None)
    needs = {"min_dwell": ("dwell_s",), "cost_aware": ("horizon_s", "switch_energy_j")}
    for key in needs.get(name, ()):
        if key not in table:
            raise InputError(f"{where} needs '{key}' ({SCHEMA['control'].keys[key].doc})")
    try:
        if name == "min_dwell":
            policy = Policy.min_dwell(get("dwell_s", None))
        elif name == "cost_aware":
            policy = Policy.cost_aware(get("horizon_s", None), get("switch_energy_j", None))
        else:
            policy = None
        control = ControlSettings(
            control_period=get("control_period_s", None),
            switch_margin=get("switch_margin", None),
            policy=policy,
        )
    except InputError as exc:
        raise InputError(f"{source}: [control] {exc}") from None
    if penalty is not None and not (math.isfinite(penalty) and penalty >= 0):
        raise InputError(f"{source}: [control] 'optimum_penalty_j' must be >= 0, got {penalty:g}")
    return control, penalty


def sweep_config(config: Mapping[str, Any], source: str, base: Path) -> SweepConfig:
    """Check a parsed sweep configuration against :data:`SCHEMA` (`source` names it in
    messages; a cycle file is found relative to `base`).

    Raises :class:`dhp.InputError` naming `source`, the section and the key.
    """
    found = tables(config, source)
    chosen = designs(config, source)
    loads = _value(_one(found, "loads"), "loads", "pressures_mpa", source, [10.0, 20.0])
    _positive(loads, f"{source}: [loads] every pressure in 'pressures_mpa' (load_pressures)", "MPa")
    pump = _one(found, "pump")
    default = tuple(to_rpm(v) for v in DEFAULT_SPEED_RANGE)
    lo, hi = _value(pump, "pump", "speed_range_rpm", source, default)
    if not 0 < lo < hi:
        raise InputError(
            f"{source}: [pump] 'speed_range_rpm' must be [low, high] with 0 < low < high "
            f"(rpm), got [{lo:g}, {hi:g}]"
        )
    family = _value(pump, "pump", "family", source, ["azpw-4", "azpw-5.5", "azpw-8"])
    percentile = _value(_one(found, "sizing"), "sizing", "flow_percentile", source, None)
    if percentile is not None and not (0 < percentile <= 100):
        raise InputError(
            f"{source}: [sizing] 'flow_percentile' must be in (0, 100], got {percentile:g}"
        )
    control, penalty = _control(_one(found, "control"), source)
    drive = _one(found, "drive")
    drives = _value(drive, "drive", "drives", source, [])
    sizes = _value(drive, "drive", "rated_power_kw", source, None)
    if sizes is not None:
        if not drives:
            raise InputError(f"{source}: [drive] 'rated_power_kw' needs 'drives' to scale")
        _positive(sizes, f"{source}: [drive] every size in 'rated_power_kw'", "kW")
    return SweepConfig(
        source=source,
        designs=chosen,
        control=control,
        optimum_penalty=penalty,
        cycles=_cycles(found, source, base),
        load_pressures=[p * 1e6 for p in loads],
        speed_range=(rpm(lo), rpm(hi)),
        family=family,
        flow_percentile=percentile,
        drives=list(drives),
        drive_sizes=None if sizes is None else [kw * 1e3 for kw in sizes],
    )


def read_sweep(path: str | Path) -> SweepConfig:
    """Read and check a sweep configuration file (TOML).

    Raises :class:`dhp.InputError` naming the file: missing, unreadable, not TOML, or
    not what :data:`SCHEMA` allows.
    """
    if sys.version_info < (3, 11):
        raise DhpError("dhp sweep needs Python >= 3.11 (tomllib)")
    import tomllib

    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"{path}: no such sweep configuration") from None
    except IsADirectoryError:
        raise InputError(f"{path}: is a folder, not a sweep configuration") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot be read ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path}: not valid TOML: {exc}") from None
    return sweep_config(data, str(path), path.parent)
