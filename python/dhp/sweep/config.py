"""The sweep configuration (TOML), read into typed tables with msgspec.

:class:`SweepFile` and its tables (:class:`Designs`, :class:`CycleTable`, ...) are the
schema: every section a configuration may have, every key of each and the type of its
value; nothing else is read. msgspec converts the parsed TOML into them (unknown names
refused, types strict: ``2``, not ``"2"``; ``nan`` and ``inf`` refused), and this module
turns its error into a message: an unknown section or key suggests the nearest valid
name (or the section a known key belongs in), a value of the wrong type names the key
path, the value and the type expected (written from the type itself). The checks no
type can state follow: a design set that comes out empty (a grid whose totals filter
out every design, a minimum above the maximum), keys the chosen family or policy does
not read, sizes and pressures that are not positive. Every error is a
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

A section is a field of :class:`SweepFile`; an array of tables (``[[cycles]]``) is a
``list`` of its table there. :data:`SCHEMA` is the same, by section name.

The keys name their units (``sizes_cc``, ``pressures_mpa``, ``speed_range_rpm``), as a
data file's columns do; what this module returns is SI, converted here: a family's
sizes are computed in cm³/rev as written and each then converted to m³/rad
(:func:`dhp.sweep.designs.grid_in` and its siblings), the designs dhp 0.2 gave, bit for
bit.
"""

import difflib
import math
import re
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal, cast, get_args, get_origin, get_type_hints

import msgspec
import msgspec.inspect as mi
from msgspec import Meta

from dhp._dhp import ControlSettings, DhpError, InputError, Policy
from dhp._lib.fileformat import FileFormat
from dhp.cycles import paper, read
from dhp.pump.digital import DEFAULT_SPEED_RANGE
from dhp.sweep.designs import CC_REV, binary_in, equal_in, from_cc, geometric_in, grid_in
from dhp.units import rpm, to_rpm

__all__ = [
    "SCHEMA",
    "CycleSpec",
    "Section",
    "SweepConfig",
    "SweepFile",
    "designs",
    "parse",
    "read_sweep",
    "sweep_config",
]

Design = tuple[float, ...]

# --- value types (msgspec reads them; messages describe them from these) ----------------

_MAX = sys.float_info.max
#: A finite number (TOML's nan and inf are refused); an integer is one too.
Number = Annotated[float, Meta(ge=-_MAX, le=_MAX)]
#: A whole number (2 or 2.0), read as a float and used as an int.
Integer = Annotated[float, Meta(ge=-_MAX, le=_MAX, multiple_of=1)]
Numbers = Number | Annotated[list[Number], Meta(min_length=1)]  # one is a list of one
Integers = Integer | Annotated[list[Integer], Meta(min_length=1)]
Strings = Annotated[list[str], Meta(min_length=1)]
DesignFamily = Literal["grid", "list", "binary", "equal", "geometric"]
PolicyName = Literal["greedy", "min_dwell", "cost_aware"]


def _doc(text: str, **meta: Any) -> Meta:
    return Meta(description=text, **meta)


class _Table(msgspec.Struct, forbid_unknown_fields=True, kw_only=True):
    """A table of the configuration: its keys are its fields (absent: None)."""


class Designs(_Table):
    """the designs to score"""

    family: Annotated[DesignFamily, _doc("grid, list, binary, equal or geometric")] = "grid"
    sizes_cc: Annotated[Numbers | None, _doc("grid: the sizes to combine, cm³/rev")] = None
    n: Annotated[Integers | None, _doc("units per design (default 3)")] = None
    min_total_cc: Annotated[Number | None, _doc("grid: smallest total displacement, cm³/rev")] = (
        None
    )
    max_total_cc: Annotated[Number | None, _doc("grid: largest total displacement, cm³/rev")] = None
    designs_cc: Annotated[
        Annotated[list[Annotated[list[Number], Meta(min_length=1)]], Meta(min_length=1)] | None,
        _doc("list: the designs, each a list of cm³/rev", examples=[[[4, 8], [2, 4, 8]]]),
    ] = None
    smallest_cc: Annotated[Number | None, _doc("binary: the smallest unit, cm³/rev")] = None
    total_cc: Annotated[Number | None, _doc("equal, geometric: total displacement, cm³/rev")] = None
    ratio: Annotated[Number | None, _doc("geometric: ratio of neighbouring sizes")] = None


class CycleTable(_Table):
    """the duty cycle"""

    source: Annotated[str, _doc('"paper", or a cycle file beside the configuration')] = "paper"
    separator: Annotated[str | None, _doc("the file's field separator")] = None
    decimal: Annotated[str | None, _doc('"." or ","')] = None
    skip_rows: Annotated[Integer | None, _doc("lines above the header")] = None
    encoding: Annotated[str | None, _doc("the file's text encoding")] = None
    columns: Annotated[
        Annotated[dict[str, str], Meta(min_length=1)] | None,
        _doc(
            'the file\'s headers mapped to t_s, flow_lpm, ... ("" ignores a column)',
            examples=[{"Time [s]": "t_s"}],
        ),
    ] = None


class CyclesTable(CycleTable):
    """several duty cycles, weighted into a machine's mix (instead of [cycle])"""

    weight: Annotated[Number, _doc("repetitions of this cycle in the machine's mix")] = 1.0


class Sizing(_Table):
    """designs scaled to the cycles"""

    flow_percentile: Annotated[
        Number | None,
        _doc("scale each design so its largest flow covers this percentile of the cycles' flow"),
    ] = None


class Control(_Table):
    """the digital controller's switching policy"""

    policy: Annotated[PolicyName, _doc('"greedy" (default), "min_dwell" or "cost_aware"')] = (
        "greedy"
    )
    switch_margin: Annotated[
        Number | None,
        _doc(f"greedy's margin, a share of power ({ControlSettings().switch_margin:g})"),
    ] = None
    control_period_s: Annotated[
        Number | None,
        _doc(f"the controller's period, s ({ControlSettings().control_period:g})"),
    ] = None
    dwell_s: Annotated[Number | None, _doc("min_dwell: least time on a combination, s")] = None
    horizon_s: Annotated[Number | None, _doc("cost_aware: the horizon of the saving, s")] = None
    switch_energy_j: Annotated[Number | None, _doc("cost_aware: a commutation's cost, J")] = None
    optimum_penalty_j: Annotated[
        Number | None, _doc("also each design's optimal schedule at this cost per commutation, J")
    ] = None


class DriveTable(_Table):
    """the electric drive (optional; without it an ideal speed source)"""

    drives: Annotated[
        Strings | None, _doc("catalog drive names or drive map files; each design on each")
    ] = None
    rated_power_kw: Annotated[
        Numbers | None, _doc("a family of sizes of each drive (dhp.drives.scaled), kW")
    ] = None


class Loads(_Table):
    """the load pressures"""

    pressures_mpa: Annotated[Numbers | None, _doc("load pressures, MPa (default [10, 20])")] = None


class PumpTable(_Table):
    """the units and the drive"""

    speed_range_rpm: Annotated[
        tuple[Number, Number] | None,
        _doc(
            "shaft speed range, rpm",
            examples=[[round(to_rpm(v)) for v in DEFAULT_SPEED_RANGE]],
        ),
    ] = None
    family: Annotated[
        Strings | None, _doc("catalog names or map files the units are built from")
    ] = None


class SweepFile(msgspec.Struct, forbid_unknown_fields=True, kw_only=True):
    """A sweep configuration as written, its types checked (:func:`parse`)."""

    designs: Designs = msgspec.field(default_factory=Designs)
    cycle: CycleTable | None = None
    cycles: list[CyclesTable] = []
    sizing: Sizing = msgspec.field(default_factory=Sizing)
    control: Control = msgspec.field(default_factory=Control)
    drive: DriveTable = msgspec.field(default_factory=DriveTable)
    loads: Loads = msgspec.field(default_factory=Loads)
    pump: PumpTable = msgspec.field(default_factory=PumpTable)


@dataclass(frozen=True)
class Section:
    """A section of :class:`SweepFile`: its table and whether it is an array of tables
    (``many``, ``[[name]]``)."""

    table: type[_Table]
    many: bool = False

    @property
    def keys(self) -> tuple[str, ...]:
        """The keys it may have."""
        return self.table.__struct_fields__

    @property
    def doc(self) -> str:
        """What it is for."""
        return (self.table.__doc__ or "").strip()


def _fields(table: type[msgspec.Struct]) -> dict[str, mi.Field]:
    """A table's keys and their types, as msgspec sees them."""
    return {f.name: f for f in cast(mi.StructType, mi.type_info(table)).fields}


def _sections() -> dict[str, Section]:
    found = {}
    for f in _fields(SweepFile).values():
        t, many = f.type, isinstance(f.type, mi.ListType)
        if isinstance(t, mi.ListType):
            t = t.item_type
        if isinstance(t, mi.UnionType):  # an optional table: Table | None
            t = next(m for m in t.types if isinstance(m, mi.StructType))
        found[f.name] = Section(cast(type[_Table], cast(mi.StructType, t).cls), many)
    return found


#: Every section by name (derived from :class:`SweepFile`).
SCHEMA: dict[str, Section] = _sections()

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
#: The keys of ``[control]`` each policy reads (``policy``, the period and the optimum
#: always).
POLICY_KEYS = {
    "greedy": ("switch_margin",),
    "min_dwell": ("dwell_s", "switch_margin"),
    "cost_aware": ("horizon_s", "switch_energy_j"),
}


# --- messages ---------------------------------------------------------------------------


def _what(value: object) -> str:
    """`value` as a message shows it: its text and its TOML type."""
    kinds: list[tuple[type | tuple[type, ...], str]] = [
        (bool, "a boolean"),
        (str, "a string"),
        (int, "an integer"),
        (float, "a number"),
        (list, "a list"),
        (dict, "a table"),
    ]
    kind = next((name for t, name in kinds if isinstance(value, t)), type(value).__name__)
    if isinstance(value, float) and not math.isfinite(value):
        kind = "not a finite number"
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    return f"{text} ({kind})"


def _toml(value: object) -> str:
    """`value` as TOML writes it (for examples in messages)."""
    if isinstance(value, dict):
        return "{" + ", ".join(f'"{k}" = {_toml(v)}' for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return f'"{value}"' if isinstance(value, str) else f"{value:g}"


def _expected(t: mi.Type, plural: bool = False, alone: bool = True) -> str:
    """What a value of type `t` must be, in words (``an integer or a non-empty list of
    integers``); a number on its own is ``a finite number``."""
    if isinstance(t, mi.Metadata):
        examples = (t.extra_json_schema or {}).get("examples")
        text = _expected(t.type, plural, alone)
        return f"{text}, e.g. {_toml(examples[0])}" if examples and not plural else text
    if isinstance(t, mi.UnionType):
        kinds = [m for m in t.types if not isinstance(m, mi.NoneType)]
        return " or ".join(_expected(m, plural, len(kinds) == 1) for m in kinds)
    if isinstance(t, mi.ListType):
        kind = "non-empty list" if t.min_length else "list"
        noun = f"{kind}s" if plural else f"a {kind}"
        return f"{noun} of {_expected(t.item_type, True)}"
    if isinstance(t, mi.TupleType):
        count = {2: "two"}.get(len(t.item_types), str(len(t.item_types)))
        return f"a list of {count} {_expected(t.item_types[0], True)}"
    if isinstance(t, mi.DictType):
        kind = "non-empty table" if t.min_length else "table"
        return f"a {kind} of {_expected(t.value_type, True)}"
    if isinstance(t, mi.FloatType):
        if t.multiple_of == 1:
            return "integers" if plural else "an integer"
        return "numbers" if plural else "a finite number" if alone else "a number"
    if isinstance(t, mi.StrType):
        return "strings" if plural else "a string"
    return "tables" if plural else "a table"


def _nearest(name: str, valid: Sequence[str]) -> str | None:
    found = difflib.get_close_matches(name, list(valid), n=1, cutoff=0.6)
    return found[0] if found else None


def _home(key: str) -> str | None:
    """The section a key belongs in, if any has it."""
    return next((name for name, s in SCHEMA.items() if key in s.keys), None)


def _unknown(name: str, section: str | None, config: Mapping[str, Any]) -> str:
    """The message for an unknown `name` at the top (`section` None) or in a section."""
    home = _home(name)
    if section is None:
        if home is not None:
            return f"'{name}' belongs in a [{home}] table"
        near = _nearest(name, list(SCHEMA))
        hint = f"; did you mean [{near}]?" if near else ""
        what = (
            f"section [{name}]" if isinstance(config.get(name), (dict, list)) else f"key '{name}'"
        )
        return f"unknown {what}{hint} (sections: {', '.join(SCHEMA)})"
    keys = SCHEMA[section].keys
    if home is not None:
        hint = f"; '{name}' belongs in [{home}]"
    else:
        near = _nearest(name, keys)
        hint = f"; did you mean '{near}'?" if near else ""
    return f"[{section}] unknown key '{name}'{hint} (keys: {', '.join(keys)})"


_STEP = re.compile(r"\.(\w+)|\[(\d+)\]|\[\.\.\.\]")


def _refusal(error: msgspec.ValidationError, config: Mapping[str, Any]) -> str:
    """msgspec's `error` (``Expected `int`, got `str` - at `$.designs.n[1]```) as this
    module says it: the key path, the value and the type expected."""
    what, at, path = str(error).rpartition(" - at `$")
    if not at:
        what, path = str(error), "`"
    steps: list[str | int | None] = [
        m[1] or (int(m[2]) if m[2] else None) for m in _STEP.finditer(path[:-1])
    ]
    unknown = re.fullmatch(r"Object contains unknown field `(.*)`", what, re.S)
    if unknown:
        return _unknown(unknown[1], None if not steps else str(steps[0]), config)
    name = str(steps[0])
    section = SCHEMA[name]
    table = config[name]
    rest = steps[1:]
    if section.many and rest and isinstance(rest[0], int) and isinstance(table, list):
        table, rest = table[rest[0]], rest[1:]
    if not rest:
        kind = f"an array of tables ([[{name}]])" if section.many else f"a table ([{name}])"
        return f"'{name}' must be {kind}, got {_what(config[name])}"
    key = str(rest[0])
    value = table[key]
    spec = _fields(section.table)[key]
    literal = _choices(section.table, key)
    if literal is not None and isinstance(value, str):
        near = _nearest(value, literal)
        hint = f"; did you mean '{near}'?" if near else ""
        return f"[{name}] {key} '{value}' is not one of {', '.join(literal)}{hint}"
    item: object = value
    where = key
    for step in rest[1:]:
        if not isinstance(step, int) or not isinstance(item, list):
            break  # a table's value: msgspec names no key
        item, where = item[step], f"{where}[{step}]"
    inner = f"; {where} is {_what(item)}" if item is not value else ""
    expected = _expected(spec.type) if literal is None else "one of " + ", ".join(literal)
    return f"[{name}] '{key}' must be {expected}, got {_what(value)}{inner}"


def _choices(table: type[_Table], key: str) -> tuple[str, ...] | None:
    """The values a key of literal type may take, in the order written."""
    hint = get_type_hints(table, include_extras=True)[key]
    while get_origin(hint) is Annotated:
        hint = get_args(hint)[0]
    return get_args(hint) if get_origin(hint) is Literal else None


def parse(config: Mapping[str, Any], source: str) -> SweepFile:
    """A parsed configuration (TOML's tables as dicts) as a :class:`SweepFile`.

    Raises :class:`dhp.InputError` naming `source`: an unknown section or key (with the
    nearest valid name), a section that is not a table, a value of the wrong type.
    """
    try:
        return msgspec.convert(config, SweepFile, strict=True)
    except msgspec.ValidationError as exc:
        raise InputError(f"{source}: {_refusal(exc, config)}") from None


# --- what the types cannot say ----------------------------------------------------------


def _listed(value: float | list[float]) -> list[float]:
    return value if isinstance(value, list) else [value]


def _given(table: _Table) -> list[str]:
    return [k for k in table.__struct_fields__ if getattr(table, k) is not None]


def _positive(values: Sequence[float], where: str, unit: str) -> None:
    bad = [v for v in values if not v > 0]
    if bad:
        raise InputError(f"{where} must be positive ({unit}), got {bad[0]:g}")


def _needed(table: _Table, key: str, where: str) -> Any:
    """`table`'s value of `key`, which the family or policy needs."""
    value = getattr(table, key)
    if value is None:
        spec = cast(mi.Metadata, _fields(type(table))[key].type)
        doc = (spec.extra_json_schema or {})["description"]
        raise InputError(f"{where} needs '{key}' ({doc})")
    return value


def designs(config: Mapping[str, Any], source: str) -> list[Design]:
    """The designs (tuples of displacements, m³/rad) a configuration's ``[designs]``
    table names; never an empty list.

    Raises :class:`dhp.InputError` naming `source`, the section and the key.
    """
    return _designs(parse(config, source).designs, source)


def _designs(table: Designs, source: str) -> list[Design]:
    family = table.family
    where = f"{source}: [designs] family '{family}'"
    for key in _given(table):
        if key != "family" and key not in FAMILIES[family]:
            users = [f for f, keys in FAMILIES.items() if key in keys]
            raise InputError(
                f"{where} does not read '{key}' (it is for {' and '.join(users)}; "
                f"{family} reads {', '.join(FAMILIES[family])})"
            )
    for key in _REQUIRED[family]:
        _needed(table, key, where)
    counts = [int(k) for k in _listed(table.n if table.n is not None else 3)]
    bad = [k for k in counts if k < 1]
    if bad:
        raise InputError(f"{where}: 'n' must be at least 1 unit per design, got {bad[0]}")
    if family == "grid":
        sizes = _listed(_needed(table, "sizes_cc", where))
        _positive(sizes, f"{where}: every size in 'sizes_cc'", "cm³/rev")
        lo, hi = table.min_total_cc, table.max_total_cc
        if lo is not None and hi is not None and lo > hi:
            raise InputError(
                f"{where}: min_total_cc {lo:g} is above max_total_cc {hi:g}: no design fits"
            )
        found = grid_in(sizes, counts, lo, hi, CC_REV)
        if not found:
            raise InputError(
                f"{where} gives no designs: no {' or '.join(map(str, counts))} of the sizes "
                f"{sizes} total between {'-' if lo is None else f'{lo:g}'} and "
                f"{'-' if hi is None else f'{hi:g}'} cm³/rev (min_total_cc, max_total_cc)"
            )
        return found
    if family == "list":
        listed: list[list[float]] = _needed(table, "designs_cc", where)
        for k, design in enumerate(listed):
            _positive(design, f"{where}: every size of designs_cc[{k}]", "cm³/rev")
        return [from_cc(design) for design in listed]
    if family == "binary":
        smallest: float = _needed(table, "smallest_cc", where)
        _positive([smallest], f"{where}: 'smallest_cc'", "cm³/rev")
        return [binary_in(k, smallest, CC_REV) for k in counts]
    total: float = _needed(table, "total_cc", where)
    _positive([total], f"{where}: 'total_cc'", "cm³/rev")
    if family == "equal":
        return [equal_in(k, total, CC_REV) for k in counts]
    ratio: float = _needed(table, "ratio", where)
    _positive([ratio], f"{where}: 'ratio'", "a ratio of sizes")
    return [geometric_in(k, ratio, total, CC_REV) for k in counts]


@dataclass(frozen=True)
class CycleSpec:
    """Where a sweep's cycle comes from: ``"paper"``, or a file (`path`) read by
    :func:`dhp.cycles.read` in `format` (a :class:`dhp.FileFormat` of the table's
    `options`: separator, decimal, ...)."""

    source: str
    path: Path | None = None
    options: dict[str, Any] = field(default_factory=dict)
    weight: float = 1.0
    format: FileFormat = field(default_factory=FileFormat)

    def load(self) -> Any:
        """The :class:`dhp.cycles.Cycle`."""
        if self.path is None:
            return paper()
        return read(self.path, format=self.format)


def _cycle(table: CycleTable, source: str, base: Path, section: str = "cycle") -> CycleSpec:
    name = table.source
    options = {k: getattr(table, k) for k in DIALECT if getattr(table, k) is not None}
    if "skip_rows" in options:
        options["skip_rows"] = int(options["skip_rows"])
    if "columns" in options:  # "" ignores a column: TOML has no null
        options["columns"] = {k: v or None for k, v in options["columns"].items()}
    weight = table.weight if isinstance(table, CyclesTable) else 1.0
    if not weight > 0:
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
    try:
        fmt = FileFormat(**options)
    except InputError as exc:
        raise InputError(f"{source}: [{section}] {exc}") from None
    return CycleSpec(name, base / name, options, weight, fmt)


def _cycles(checked: SweepFile, source: str, base: Path) -> list[CycleSpec]:
    """The cycles: one ``[cycle]`` (default the paper's) or several ``[[cycles]]``."""
    if checked.cycle is not None and checked.cycles:
        raise InputError(f"{source}: give one [cycle] or several [[cycles]], not both")
    if not checked.cycles:
        return [_cycle(checked.cycle or CycleTable(), source, base)]
    specs = [_cycle(t, source, base, "cycles") for t in checked.cycles]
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


def _control(table: Control, source: str) -> tuple[ControlSettings, float | None]:
    """The controller's settings (:class:`dhp.ControlSettings`) and the optimum's
    penalty a ``[control]`` table names."""
    name = table.policy
    where = f"{source}: [control] policy '{name}'"
    for key in _given(table):
        always = ("policy", "optimum_penalty_j", "control_period_s")
        if key not in always and key not in POLICY_KEYS[name]:
            raise InputError(
                f"{where} does not read '{key}' (it reads {', '.join(POLICY_KEYS[name])})"
            )
    penalty = table.optimum_penalty_j
    needs = {"min_dwell": ("dwell_s",), "cost_aware": ("horizon_s", "switch_energy_j")}
    given = [_needed(table, key, where) for key in needs.get(name, ())]
    try:
        if name == "min_dwell":
            policy = Policy.min_dwell(*given)
        elif name == "cost_aware":
            policy = Policy.cost_aware(*given)
        else:
            policy = None
        control = ControlSettings(
            control_period=table.control_period_s,
            switch_margin=table.switch_margin,
            policy=policy,
        )
    except InputError as exc:
        raise InputError(f"{source}: [control] {exc}") from None
    if penalty is not None and not penalty >= 0:
        raise InputError(f"{source}: [control] 'optimum_penalty_j' must be >= 0, got {penalty:g}")
    return control, penalty


def sweep_config(config: Mapping[str, Any], source: str, base: Path) -> SweepConfig:
    """Check a parsed sweep configuration against :class:`SweepFile` (`source` names it
    in messages; a cycle file is found relative to `base`).

    Raises :class:`dhp.InputError` naming `source`, the section and the key.
    """
    checked = parse(config, source)
    chosen = _designs(checked.designs, source)
    given = checked.loads.pressures_mpa
    loads = [10.0, 20.0] if given is None else _listed(given)
    _positive(loads, f"{source}: [loads] every pressure in 'pressures_mpa' (load_pressures)", "MPa")
    speeds = checked.pump.speed_range_rpm
    lo, hi = tuple(to_rpm(v) for v in DEFAULT_SPEED_RANGE) if speeds is None else speeds
    if not 0 < lo < hi:
        raise InputError(
            f"{source}: [pump] 'speed_range_rpm' must be [low, high] with 0 < low < high "
            f"(rpm), got [{lo:g}, {hi:g}]"
        )
    family = checked.pump.family or ["azpw-4", "azpw-5.5", "azpw-8"]
    percentile = checked.sizing.flow_percentile
    if percentile is not None and not (0 < percentile <= 100):
        raise InputError(
            f"{source}: [sizing] 'flow_percentile' must be in (0, 100], got {percentile:g}"
        )
    control, penalty = _control(checked.control, source)
    drives = checked.drive.drives or []
    sizes = None if checked.drive.rated_power_kw is None else _listed(checked.drive.rated_power_kw)
    if sizes is not None:
        if not drives:
            raise InputError(f"{source}: [drive] 'rated_power_kw' needs 'drives' to scale")
        _positive(sizes, f"{source}: [drive] every size in 'rated_power_kw'", "kW")
    return SweepConfig(
        source=source,
        designs=chosen,
        control=control,
        optimum_penalty=penalty,
        cycles=_cycles(checked, source, base),
        load_pressures=[p * 1e6 for p in loads],
        speed_range=(rpm(lo), rpm(hi)),
        family=list(family),
        flow_percentile=percentile,
        drives=list(drives),
        drive_sizes=None if sizes is None else [kw * 1e3 for kw in sizes],
    )


def read_sweep(path: str | Path) -> SweepConfig:
    """Read and check a sweep configuration file (TOML).

    Raises :class:`dhp.InputError` naming the file: missing, unreadable, not TOML, or
    not what :class:`SweepFile` allows.
    """
    if sys.version_info < (3, 11):
        raise DhpError("dhp sweep needs Python >= 3.11 (tomllib)")
    path = Path(path)
    try:
        data = msgspec.toml.decode(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"{path}: no such sweep configuration") from None
    except IsADirectoryError:
        raise InputError(f"{path}: is a folder, not a sweep configuration") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot be read ({exc.strerror})") from None
    except msgspec.DecodeError as exc:
        raise InputError(f"{path}: not valid TOML: {exc}") from None
    return sweep_config(data, str(path), path.parent)
