"""The scenario schema of `amm simulate`: typed tables, and the checks of combinations.

`parse_config` reads the TOML once (`tomllib`), validates every table into the frozen pydantic
models below (each key's type and range from its spec in `values`, each default stated once,
here), then checks what one key alone cannot say (a drive's `n` beyond the matrix, keys that do
not apply to the load kind or the solver method, the wire's parameter order through
`WireParams`, the number of wires and of records). Every error is a `ConfigError` with the
file, the line, the key, the value and what is allowed.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Annotated, Any

from pydantic import BaseModel, Field, ValidationError, create_model

from .._core import MAX_COUNT, Convection, Sheath, WireParams, parameter_names
from ..errors import ConfigError, ParameterError
from ..matrix.law import CONSTITUTIVE, INITIAL_MARTENSITE, WireLaw
from ..simulate import MAX_SAMPLES
from .lines import read_toml
from .loads import DEFAULT_LOAD, LOAD_KEYS, LOAD_KINDS, LoadTable, check_load
from .values import Choice, Flag, Located, Number, Numbers, Spec, Table, is_plain_file_name, specs_of

KINDS = ("amm", "ankle", "experiment")
PRESETS = ("table_a1", "flexinol_lt_006")
#: `[sheath] preset`: the paper's cast (`amm.Sheath.ecoflex_00_30`) or a cell given key by key.
SHEATH_PRESETS = ("ecoflex_00_30", "custom")
#: Keys of `[sheath]` by preset (`shells` applies to both).
SHEATH_KEYS = {
    "ecoflex_00_30": ("height", "width", "strands"),
    "custom": (
        "cell_radius",
        "conductivity",
        "density",
        "specific_heat",
        "outer_h",
        "outer_area_ratio",
        "contact_conductance",
    ),
}
#: `[convection] kind`: a constant coefficient or natural convection (Churchill-Chu), and the keys
#: each kind takes (`emissivity` applies to both).
CONVECTION_KINDS = ("constant", "natural")
CONVECTION_KEYS = {"constant": ("h",), "natural": ("orientation", "length")}
#: The keys `preset = "custom"` must give (the others have `amm.Sheath`'s defaults).
SHEATH_REQUIRED = ("cell_radius", "conductivity", "density", "specific_heat", "outer_h")
#: Absolute zero, degrees C: no temperature of a scenario may be below it.
ABSOLUTE_ZERO_C = -273.15
#: Most wires in the one system a scenario simulates (it is integrated serially).
MAX_WIRES = 4096
#: Wire parameters that are temperatures, degrees C (they may be negative).
TEMPERATURE_KEYS = frozenset(
    {"ambient_temperature", "a_s", "a_f", "m_s", "m_f", "resistivity_reference_temperature"}
)

_COUNT = Number(1, MAX_COUNT, integer=True).field
_DRIVEN = Number(0, MAX_COUNT, integer=True).field
_OHM = Number(0.0, unit="ohm").field
_POSITIVE_S = Number(0.0, open_lo=True, unit="s").field


def _positive(unit: str) -> Any:
    return Number(0.0, open_lo=True, unit=unit).field


def _at_least_0(unit: str = "") -> Any:
    return Number(0.0, unit=unit).field


class ScenarioTable(Table):
    """`[scenario]`: the `kind`, a `name` (it names the output folder), a `description`."""

    kind: Annotated[str, Choice(KINDS).field]
    name: Annotated[str, Choice().field] = ""
    description: Annotated[str, Choice().field] = ""


def wire_spec(key: str) -> Number:
    """What a `WireParams` field may be in a file: finite, a temperature above absolute zero."""
    unit = WireParams.fields()[key][0]
    if key in TEMPERATURE_KEYS:
        return Number(lo=ABSOLUTE_ZERO_C, unit=unit, note="absolute zero")
    return Number(unit=unit)  # ranges and combinations: WireParams (see wire_params)


#: `[wire]`: a `preset`, then any `WireParams` field replacing the preset's value.
WireTable: type[Table] = create_model(  # type: ignore[call-overload]
    "WireTable",
    __base__=Table,
    preset=(Annotated[str, Choice(PRESETS).field], "table_a1"),
    **{k: (Annotated[float | None, wire_spec(k).field], None) for k in parameter_names()},
)


class AmmTable(Table):
    """`[amm]`: `sds` in series, `channels` per SDS, `strands` per channel, resistors (ohm) and
    the silicone's stiffness (N/m)."""

    sds: Annotated[int, _COUNT] = 1
    channels: Annotated[int, _COUNT] = 1
    strands: Annotated[int, _COUNT] = 1
    sampling_resistance: Annotated[float, _OHM] = 1.0
    lead_resistance: Annotated[float, _OHM] = 0.0
    silicone_stiffness: Annotated[float, _at_least_0("N/m")] = 0.0


_CONTACT = Number(0.0, open_lo=True, unit="W/(m^2 K)", note="leave it out for perfect contact")


class SheathTable(Table):
    """`[sheath]`: the silicone cast around every wire (docs/physics.md, "Silicone sheath").
    `preset = "ecoflex_00_30"` (the default) is the paper's SDS, a sheet `height` thick and
    `width` wide (m) with `strands` wires across it; `preset = "custom"` gives the cell:
    `cell_radius` (m), `conductivity` (W/(m K)), `density` (kg/m^3), `specific_heat`
    (J/(kg K)), `outer_h` (W/(m^2 K)) and optionally `outer_area_ratio`, `contact_conductance`
    (W/(m^2 K)). `shells` (1..256) for either; left out, the core picks the count. Without a
    `[sheath]` table the wires are bare."""

    preset: Annotated[str, Choice(SHEATH_PRESETS).field] = "ecoflex_00_30"
    height: Annotated[float | None, _positive("m")] = None
    width: Annotated[float | None, _positive("m")] = None
    strands: Annotated[int | None, _COUNT] = None
    shells: Annotated[int | None, Number(1, 256, integer=True).field] = None
    cell_radius: Annotated[float | None, _positive("m")] = None
    conductivity: Annotated[float | None, _positive("W/(m K)")] = None
    density: Annotated[float | None, _positive("kg/m^3")] = None
    specific_heat: Annotated[float | None, _positive("J/(kg K)")] = None
    outer_h: Annotated[float | None, _at_least_0("W/(m^2 K)")] = None
    outer_area_ratio: Annotated[float | None, _positive("")] = None
    contact_conductance: Annotated[float | None, _CONTACT.field] = None

    def arguments(self) -> dict[str, Any]:
        """The keyword arguments of the preset's constructor that the file gives."""
        keys = (*SHEATH_KEYS[self.preset], "shells")
        return {k: getattr(self, k) for k in keys if self.given(k)}


class LawTable(Table):
    """`[law]`: the wires' constitutive law (`amm.matrix.WireLaw`): `constitutive =
    "liang_rogers"` (the paper's rate form, the default) or `"brinson"` (the total form with two
    martensites, docs/physics.md), and for `brinson` how the wires are installed:
    `initial_martensite` ("detwinned", as delivered and the default; "twinned"; "austenite") and
    `pre_strain` (the strain from the austenite length the wire is stretched to and unloaded from
    before it is installed), or `antagonist = true` for the ankle's antagonistic pair
    (`WireLaw.antagonist`: twinned, pre-stretched half way through the detwinning band)."""

    constitutive: Annotated[str, Choice(CONSTITUTIVE).field] = "liang_rogers"
    initial_martensite: Annotated[str | None, Choice(INITIAL_MARTENSITE).field] = None
    pre_strain: Annotated[float | None, Number(0.0, 0.2).field] = None
    antagonist: Annotated[bool, Flag().field] = False


class ConvectionTable(Table):
    """`[convection]`: how the surface in air loses heat (docs/physics.md, "Convection in the
    bank"), the bare wires' or, with a `[sheath]`, the sheet's free surface: `kind = "constant"`
    with `h` (W/(m^2 K)), or `kind = "natural"` (Churchill-Chu) with an optional `orientation`
    ("horizontal", the default, or "vertical") and `length` (m, the plate's; left out, the core's
    default); `emissivity` (0..1, 0 by default: no radiation) for either. Without the table the
    wires lose `h0 + h2 T^2` (the `[wire]` parameters) or the sheath's `outer_h`."""

    kind: Annotated[str, Choice(CONVECTION_KINDS).field]
    h: Annotated[float | None, _positive("W/(m^2 K)")] = None
    orientation: Annotated[str | None, Choice(("horizontal", "vertical")).field] = None
    length: Annotated[float | None, _positive("m")] = None
    emissivity: Annotated[float, Number(0.0, 1.0).field] = 0.0


class AnkleTable(Table):
    """`[ankle]`: any `AnkleGeometry` field (its default when left out; `tendon_lump`: whether
    the free joint's tendons are the lumped `tendon_stiffness` or only the line, left out: the
    lump for `liang_rogers`, the line for `brinson`, whose antagonist detwins), the load torque
    (N m, and its slope in N m/rad) or a `blocked` joint."""

    moment_arm: Annotated[float | None, _positive("m")] = None
    inertia: Annotated[float | None, _positive("kg m^2")] = None
    damping: Annotated[float | None, _at_least_0("N m s/rad")] = None
    tendon_stiffness: Annotated[float | None, _positive("N/m")] = None
    tendon_preload: Annotated[float | None, _at_least_0("N")] = None
    gravity_torque: Annotated[float | None, _at_least_0("N m")] = None
    line_stiffness: Annotated[float | None, _positive("N/m")] = None
    sensor_stiffness: Annotated[float | None, _positive("N m/rad")] = None
    sds: Annotated[int | None, _COUNT] = None
    channels: Annotated[int | None, _COUNT] = None
    strands: Annotated[int | None, _COUNT] = None
    sampling_resistance: Annotated[float | None, _OHM] = None
    lead_resistance: Annotated[float | None, _OHM] = None
    tendon_lump: Annotated[bool | None, Flag().field] = None
    load_torque: Annotated[float, Number(unit="N m").field] = 0.0
    load_torque_slope: Annotated[float, Number(unit="N m/rad").field] = 0.0
    blocked: Annotated[bool, Flag().field] = False

    def geometry_fields(self) -> dict[str, Any]:
        """The `AnkleGeometry` keyword arguments the file gives."""
        own = ("load_torque", "load_torque_slope", "blocked")
        return {k: getattr(self, k) for k in self.model_fields_set if k not in own}


class DriveSegment(Table):
    """`[[drive]]`: `duration` (s) at `voltage` (V) or `current` (A) on `n` sets of `m` SDSs
    (all by default), with a `duty` and its `pwm` (and `pwm_period`, s), and the ankle's
    `direction`."""

    duration: Annotated[float, _POSITIVE_S]
    voltage: Annotated[float | None, _at_least_0("V")] = None
    current: Annotated[float | None, _at_least_0("A")] = None
    duty: Annotated[float | None, Number(0.0, 1.0).field] = None
    n: Annotated[int | None, _DRIVEN] = None
    m: Annotated[int | None, _DRIVEN] = None
    direction: Annotated[str, Choice(("dorsiflexion", "plantarflexion")).field] = "dorsiflexion"
    pwm: Annotated[str | None, Choice(("averaged", "resolved")).field] = None
    pwm_period: Annotated[float | None, _POSITIVE_S] = None

    def advance_keywords(self) -> dict[str, Any]:
        """The drive's `WireBank.advance` keywords besides the voltage or current."""
        kw: dict[str, Any] = {}
        for key in ("duty", "pwm", "pwm_period"):
            if getattr(self, key) is not None:
                kw[key] = getattr(self, key)
        return kw


class SolverTable(Table):
    """`[solver]`: `method` "adaptive" (Dormand-Prince, `rtol`, `atol`) or "rk4" (step `dt`, s)."""

    method: Annotated[str, Choice(("rk4", "adaptive")).field] = "adaptive"
    dt: Annotated[float, _POSITIVE_S] = 1e-4
    rtol: Annotated[float, _at_least_0()] = 1e-6
    atol: Annotated[float, _at_least_0()] = 1e-8

    def advance_keywords(self) -> dict[str, Any]:
        """The method's `WireBank.advance` keywords."""
        if self.method == "rk4":
            return {"method": "rk4", "dt": self.dt}
        return {"method": "adaptive", "rtol": self.rtol, "atol": self.atol}


class OutputTable(Table):
    """`[output]`: `record_every` (s) of the trace."""

    record_every: Annotated[float, _POSITIVE_S] = 1e-2


class ScenarioFile(Table):
    """A whole scenario document (`[experiment]` is checked against the experiment it names)."""

    scenario: ScenarioTable
    wire: WireTable = WireTable()  # type: ignore[valid-type]
    amm: AmmTable = AmmTable()
    load: LoadTable = DEFAULT_LOAD
    ankle: AnkleTable = AnkleTable()
    law: LawTable = LawTable()
    sheath: SheathTable | None = None
    convection: ConvectionTable | None = None
    drive: tuple[DriveSegment, ...] = ()
    solver: SolverTable = SolverTable()
    output: OutputTable = OutputTable()
    experiment: dict[str, Any] = Field(default_factory=dict)


#: The tables of a scenario and the value spec of each of their keys.
SPECS: dict[str, dict[str, Spec]] = {
    name: specs_of(model)
    for name, model in (
        ("scenario", ScenarioTable),
        ("wire", WireTable),
        ("amm", AmmTable),
        ("load", LoadTable),
        ("ankle", AnkleTable),
        ("law", LawTable),
        ("sheath", SheathTable),
        ("convection", ConvectionTable),
        ("drive", DriveSegment),
        ("solver", SolverTable),
        ("output", OutputTable),
    )
}
#: The keys of every table.
TABLES: dict[str, tuple[str, ...]] = {t: tuple(s) for t, s in SPECS.items()}
#: The tables each scenario kind takes (besides [scenario]).
KIND_TABLES = {
    "amm": ("wire", "law", "amm", "sheath", "convection", "load", "drive", "solver", "output"),
    "ankle": ("wire", "law", "ankle", "sheath", "convection", "drive", "solver", "output"),
    "experiment": ("experiment",),
}


# ----------------------------------------------------------------------------- experiments
def _table2(quick: bool = False) -> Any:
    """Table 2 from Table 1, Fig. 8 and the holds."""
    from ..experiments import ankle as ex

    return ex.table2(ex.table1(quick=quick), ex.torque(quick=quick), ex.holding(quick=quick))


def experiments() -> dict[str, Callable[..., Any]]:
    """The experiments a scenario may name: the ankle's and the figures of `amm.experiments.matrix`."""
    from ..experiments import ankle as ex
    from ..experiments import matrix as mx

    fns: dict[str, Callable[..., Any]] = {
        "table1": ex.table1,
        "torque": ex.torque,
        "holding": ex.holding,
        "table2": _table2,
    }
    for name in sorted(dir(mx)):
        fn = getattr(mx, name)
        if name.startswith("fig") and inspect.isfunction(fn) and fn.__module__ == mx.__name__:
            fns[name] = fn
    return fns


_COUNTS = Number(0, 2**63 - 1, integer=True)
#: Experiment parameters settable from TOML, by their annotation (others, e.g. `geometry`, are not).
_ANNOTATED: dict[str, Spec] = {
    "float": Number(),
    "int": _COUNTS,
    "bool": Flag(),
    "Sequence[int]": Numbers(_COUNTS),
    "Sequence[float]": Numbers(Number()),
    "Any": Numbers(Number(0.0)),  # `loads` of the matrix figures, N
    "tuple[int,int]": Numbers(_COUNTS, length=2),
}


def experiment_specs(fn: Callable[..., Any]) -> dict[str, Spec]:
    """The TOML-settable parameters of an experiment, with what each allows."""
    specs: dict[str, Spec] = {}
    for p in inspect.signature(fn).parameters.values():
        if p.kind not in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY):
            continue
        ann = p.annotation if isinstance(p.annotation, str) else getattr(p.annotation, "__name__", "")
        spec = _ANNOTATED.get(str(ann).replace(" ", ""))
        if spec is None:
            continue
        if isinstance(spec, Number) and not spec.integer:
            if p.name == "duration" or p.name.endswith(("_s", "_time")):
                spec = Number(0.0, open_lo=True, unit="s")
            elif p.name.startswith("noise") or p.name in ("voltage", "load"):
                spec = Number(0.0)
        specs[p.name] = spec
    return specs


@dataclass(frozen=True)
class ExperimentCall:
    """`[experiment]`: the experiment's `name` and its keyword arguments (lists as lists)."""

    name: str
    arguments: dict[str, Any]


def _experiment(loc: Located, table: dict[str, Any]) -> ExperimentCall:
    name = table.get("name")
    if not isinstance(name, str):
        raise loc.error(
            ("experiment", "name") if "name" in table else ("experiment",),
            'missing: give [experiment] name = "table1" (or torque, holding, a matrix figure)',
        )
    fns = experiments()
    if name not in fns:
        raise loc.error(
            ("experiment", "name"),
            f"unknown experiment {name!r} (allowed: {', '.join(fns)})",
            value=name,
            allowed=", ".join(fns),
        )
    specs = experiment_specs(fns[name])
    model: type[BaseModel] = create_model(  # type: ignore[call-overload]
        f"Experiment_{name}",
        __base__=Table,
        name=(str, ...),
        **{k: (Annotated[Any, s.field], None) for k, s in specs.items()},
    )
    try:
        model.model_validate(table)
    except ValidationError as exc:
        raise loc.invalid(exc, model, ("experiment",)) from None
    # the arguments as written (an integer stays one), now that each is known to be allowed
    args = {k: v for k, v in table.items() if k != "name"}
    return ExperimentCall(name, args)


# ----------------------------------------------------------------------------- the scenario
@dataclass(frozen=True)
class Config:
    """A validated scenario: its `kind` and typed tables, the `wire`, the `sheath` (None:
    bare), the wires' `law` and the `convection` (None: the wire's or the sheath's own) they
    make; `path`, `where` (its name in messages)
    and `text` where it came from (for the lines of later errors), `data` the TOML as parsed."""

    kind: str
    file: ScenarioFile
    wire: WireParams | None = None
    sheath: Sheath | None = None
    law: WireLaw = field(default_factory=WireLaw)
    convection: Convection | None = None
    experiment: ExperimentCall | None = None
    path: Path | None = None
    text: str = ""
    data: dict[str, Any] | None = None
    where: str = "<config>"

    @property
    def name(self) -> str:
        """The scenario's name (`[scenario] name`, else the file's stem)."""
        n = self.file.scenario.name
        return n if n else (self.path.stem if self.path else "scenario")

    @property
    def drive(self) -> tuple[DriveSegment, ...]:
        """The `[[drive]]` segments."""
        return self.file.drive

    @property
    def located(self) -> Located:
        """Errors about this scenario, named by its file and line."""
        return Located(self.where, self.text)

    def with_experiment(self, name: str, **arguments: Any) -> Config:
        """The same scenario naming another experiment (checked when it runs)."""
        return replace(self, experiment=ExperimentCall(name, arguments))


def _wire(loc: Located, table: Any) -> WireParams:
    """The `[wire]` table through `WireParams` (ranges and the transformation temperature order)."""
    base = WireParams.flexinol_lt_006() if table.preset == "flexinol_lt_006" else WireParams.table_a1()
    overrides = {k: v for k, v in table.model_dump(exclude_unset=True).items() if k != "preset"}
    if not overrides:
        return base
    try:
        return base.replace(**overrides)
    except ParameterError as exc:
        key = exc.field if exc.field in overrides else None
        path = ("wire", key) if key else ("wire",)
        raise loc.error(
            path,
            f"{exc} (preset {table.preset!r} with the [wire] overrides)",
            value=exc.value,
            allowed=exc.allowed,
        ) from exc


def _sheath(loc: Located, table: SheathTable | None) -> Sheath | None:
    """The `[sheath]` table as an `amm.Sheath` (None without the table); its ranges and the
    cell's own checks (a cell thinner than the wire, too many shells) through `amm.Sheath`."""
    if table is None:
        return None
    for key in type(table).model_fields:
        if key in ("preset", "shells") or not table.given(key) or key in SHEATH_KEYS[table.preset]:
            continue
        other = next(p for p, keys in SHEATH_KEYS.items() if key in keys)
        raise loc.error(
            ("sheath", key),
            f"does not apply to preset = {table.preset!r} (it is a key of preset = {other!r}; "
            f"{table.preset!r} takes: {', '.join((*SHEATH_KEYS[table.preset], 'shells'))})",
        )
    args = table.arguments()
    if table.preset == "custom":
        missing = [k for k in SHEATH_REQUIRED if k not in args]
        if missing:
            raise loc.error(
                ("sheath",),
                f'preset = "custom" needs {", ".join(missing)} (it takes: '
                f"{', '.join((*SHEATH_KEYS['custom'], 'shells'))})",
                allowed=", ".join(SHEATH_REQUIRED),
            )
    try:
        return Sheath(**args) if table.preset == "custom" else Sheath.ecoflex_00_30(**args)
    except ParameterError as exc:
        bad = exc.field if exc.field in args else None
        raise loc.error(
            ("sheath", bad) if bad else ("sheath",),
            f"{exc} (preset {table.preset!r})",
            value=exc.value,
            allowed=exc.allowed,
        ) from exc


def _law(loc: Located, table: LawTable, wire: WireParams) -> WireLaw:
    """The `[law]` table as an `amm.matrix.WireLaw` (its ranges and combinations through it)."""
    if table.antagonist:
        for key in ("initial_martensite", "pre_strain"):
            if table.given(key):
                raise loc.error(
                    ("law", key),
                    "does not apply with antagonist = true (the antagonist is installed twinned, "
                    "half detwinned; give initial_martensite and pre_strain instead of antagonist)",
                )
        if table.constitutive != "brinson":
            raise loc.error(
                ("law", "antagonist"),
                f"needs constitutive = 'brinson' (got {table.constitutive!r}: the rate form's cold "
                "wires cannot be stretched, so it has no antagonist installation)",
                value=True,
                allowed="constitutive = 'brinson'",
            )
        return WireLaw.antagonist(wire)
    args = {k: getattr(table, k) for k in ("initial_martensite", "pre_strain") if table.given(k)}
    try:
        return WireLaw(table.constitutive, **args)
    except ParameterError as exc:
        key = exc.field if exc.field in args else "constitutive"
        raise loc.error(("law", key), str(exc), value=exc.value, allowed=exc.allowed) from exc


def _convection(loc: Located, table: ConvectionTable | None, has_sheath: bool) -> Convection | None:
    """The `[convection]` table as an `amm.Convection` (None without the table), for bare wires
    or, `has_sheath`, the sheet of a cast."""
    if table is None:
        return None
    for key in ("h", "orientation", "length"):
        if table.given(key) and key not in CONVECTION_KEYS[table.kind]:
            other = next(k for k, keys in CONVECTION_KEYS.items() if key in keys)
            raise loc.error(
                ("convection", key),
                f"does not apply to kind = {table.kind!r} (it is a key of kind = {other!r}; "
                f"{table.kind!r} takes: {', '.join((*CONVECTION_KEYS[table.kind], 'emissivity'))})",
            )
    if not has_sheath and table.given("length"):
        raise loc.error(
            ("convection", "length"),
            "applies to a [sheath]'s sheet only (a bare wire's length scale is its diameter)",
            value=table.length,
            allowed="no `length` for bare wires",
        )
    if not has_sheath and table.orientation == "vertical":
        raise loc.error(
            ("convection", "orientation"),
            'is "vertical", which needs a [sheath] (the sheet\'s face; a bare wire is Churchill '
            "and Chu's horizontal cylinder)",
            value=table.orientation,
            allowed='"horizontal" for bare wires',
        )
    if table.kind == "constant":
        if table.h is None:
            raise loc.error(
                ("convection",),
                'kind = "constant" needs `h` (W/(m^2 K))',
                allowed="h > 0 W/(m^2 K)",
            )
        return Convection.constant(table.h)
    kwargs: dict[str, Any] = {}
    if table.orientation is not None:
        kwargs["orientation"] = table.orientation
    if table.length is not None:
        kwargs["length"] = table.length
    return Convection.natural(**kwargs)


def _check_wires(loc: Located, table: str, sds: int, channels: int, strands: int, sides: int = 1) -> None:
    wires = sides * sds * channels * strands
    if wires > MAX_WIRES:
        raise loc.error(
            (table, "channels"),
            f"{'2 x ' if sides == 2 else ''}sds x channels x strands = "
            f"{wires} wires (allowed: at most {MAX_WIRES} in one scenario's system)",
            value=wires,
            allowed=f"at most {MAX_WIRES}",
        )


def ankle_geometry(loc: Located, ankle: AnkleTable, wire: WireParams, law: WireLaw | None = None) -> Any:
    """The `AnkleGeometry` of `[ankle]` with the wires' `law` (default the paper's)."""
    from ..ankle.geometry import AnkleGeometry

    try:
        return AnkleGeometry(wire=wire, law=law or WireLaw(), **ankle.geometry_fields())
    except ParameterError as exc:
        key = exc.field if exc.field in ankle.model_fields else None
        raise loc.error(
            ("ankle", key) if key else ("ankle",), str(exc), value=exc.value, allowed=exc.allowed
        ) from exc


def _check_drive(loc: Located, kind: str, segs: tuple[DriveSegment, ...], channels: int, sds: int) -> None:
    if not segs:
        raise loc.error(("drive",), "missing: give at least one [[drive]] segment with a duration")
    for i, seg in enumerate(segs):
        if seg.voltage is not None and seg.current is not None:
            raise loc.error(("drive", i, "current"), "give `voltage` or `current`, not both")
        driven = seg.voltage is not None or seg.current is not None
        for key in ("duty", "pwm", "pwm_period"):
            if seg.given(key) and not driven:
                raise loc.error(("drive", i, key), "needs `voltage` or `current` in the same segment")
        if seg.pwm == "resolved" and seg.pwm_period is None:
            raise loc.error(("drive", i, "pwm"), 'pwm = "resolved" needs `pwm_period` (s)')
        if seg.pwm_period is not None and seg.pwm != "resolved":
            raise loc.error(("drive", i, "pwm_period"), 'only applies with pwm = "resolved"')
        for key, most, what in (("n", channels, "channels"), ("m", sds, "sds")):
            v = getattr(seg, key)
            if v is not None and v > most:
                raise loc.error(
                    ("drive", i, key),
                    f"{v} (allowed: 0..{most}, the matrix's {what})",
                    value=v,
                    allowed=f"0..{most}",
                )
        if seg.given("direction") and kind != "ankle":
            raise loc.error(("drive", i, "direction"), "only ankle scenarios have a direction")


def _check_solver(loc: Located, solver: SolverTable) -> None:
    other = {"rk4": ("rtol", "atol"), "adaptive": ("dt",)}[solver.method]
    for key in other:
        if solver.given(key):
            raise loc.error(
                ("solver", key),
                f"does not apply to method = {solver.method!r} (rk4 takes dt, adaptive rtol and atol)",
            )
    if solver.method == "adaptive" and solver.rtol == 0 and solver.atol == 0:
        raise loc.error(("solver", "atol"), "rtol and atol are both 0 (allowed: at least one > 0)")


def records(segs: tuple[DriveSegment, ...], record_every: float) -> list[int]:
    """Records of each drive segment (at least one each)."""
    return [max(1, math.ceil(min(seg.duration / record_every - 1e-9, 1e300))) for seg in segs]


def _check_samples(loc: Located, output: OutputTable, segs: tuple[DriveSegment, ...]) -> None:
    rec = output.record_every
    total = float(sum(records(segs, rec)))
    if total > MAX_SAMPLES:
        raise loc.error(
            ("output", "record_every"),
            f"{rec!r} s over the drive's "
            f"{sum(s.duration for s in segs):g} s gives {total:.4g} records (allowed: at most "
            f"{MAX_SAMPLES}; record less often)",
            value=rec,
            allowed=f"at most {MAX_SAMPLES} records",
        )


def _check_name(loc: Located, name: str) -> None:
    if not is_plain_file_name(name):
        raise loc.error(
            ("scenario", "name"),
            f"{name!r} (allowed: a plain file name: it names the output folder)",
            value=name,
            allowed="a plain file name",
        )


def _check_structure(loc: Located, data: dict[str, Any]) -> None:
    """The top-level keys are known tables, and [scenario] gives a kind."""
    known = (*ScenarioFile.model_fields,)
    for top, value in data.items():
        if top not in known:
            raise loc.error(
                (top,),
                f"unknown table or key (allowed tables: {', '.join(known)})",
                value=value,
                allowed=", ".join(known),
                top_key=True,
            )
        if top == "drive":
            if not isinstance(value, list):
                raise loc.error(("drive",), "expected [[drive]] segments (an array of tables)", value=value)
        elif not isinstance(value, dict):
            raise loc.error((top,), f"expected a table [{top}]", value=value, top_key=True)
    scen = data.get("scenario")
    if not isinstance(scen, dict) or "kind" not in scen:
        raise loc.error(
            ("scenario", "kind") if isinstance(scen, dict) else ("scenario",),
            f"missing: give [scenario] kind = one of {', '.join(KINDS)}",
        )


def _check_kind_tables(loc: Located, data: dict[str, Any], kind: str) -> None:
    for top in data:
        if top != "scenario" and top not in KIND_TABLES[kind]:
            raise loc.error(
                (top,),
                f"does not apply to kind = {kind!r} (it takes: "
                f"{', '.join(f'[{t}]' for t in KIND_TABLES[kind])})",
            )


def parse_config(text: str, where: str = "<config>", path: Path | None = None) -> Config:
    """Parse and validate a scenario from TOML `text`; raises `ConfigError` naming key and line."""
    data = read_toml(text, where)
    loc = Located(where, text)
    _check_structure(loc, data)
    try:
        doc = ScenarioFile.model_validate(data)
    except ValidationError as exc:
        raise loc.invalid(exc, ScenarioFile) from None
    kind = doc.scenario.kind
    _check_kind_tables(loc, data, kind)
    if doc.scenario.given("name"):
        _check_name(loc, doc.scenario.name)
    if kind == "experiment":
        return Config(
            kind,
            doc,
            experiment=_experiment(loc, doc.experiment),
            path=path,
            text=text,
            data=data,
            where=where,
        )
    wire = _wire(loc, doc.wire)
    law = _law(loc, doc.law, wire)
    convection = _convection(loc, doc.convection, doc.sheath is not None)
    if kind == "amm":
        check_load(loc, doc.load, ("load",))
        a = doc.amm
        channels, sds = a.channels, a.sds
        _check_wires(loc, "amm", a.sds, a.channels, a.strands)
    else:
        if doc.ankle.blocked:
            for key in ("load_torque", "load_torque_slope"):
                if doc.ankle.given(key):
                    raise loc.error(("ankle", key), "does not apply to a blocked joint (blocked = true)")
        geo = ankle_geometry(loc, doc.ankle, wire, law)
        _check_wires(loc, "ankle", geo.sds, geo.channels, geo.strands, sides=2)
        channels, sds = geo.channels, geo.sds
    _check_drive(loc, kind, doc.drive, channels, sds)
    _check_solver(loc, doc.solver)
    _check_samples(loc, doc.output, doc.drive)
    sheath = _sheath(loc, doc.sheath)
    if sheath is not None:
        _check_sheath_fits(loc, doc.sheath, sheath, wire)
    return Config(
        kind,
        doc,
        wire=wire,
        sheath=sheath,
        law=law,
        convection=convection,
        path=path,
        text=text,
        data=data,
        where=where,
    )


def _check_sheath_fits(loc: Located, table: SheathTable | None, sheath: Sheath, wire: WireParams) -> None:
    """The cell holds the scenario's wire (the core refuses a cell thinner than the wire only
    when the bank is built; a file is checked before it runs)."""
    from .._core import WireBank

    try:
        WireBank(wire, 1, sheath=sheath)
    except ParameterError as exc:
        key = exc.field if table is not None and table.given(str(exc.field)) else None
        raise loc.error(
            ("sheath", key) if key else ("sheath",),
            f"{exc} (with the [wire] diameter {wire.diameter!r} m)",
            value=exc.value,
            allowed=exc.allowed,
        ) from exc


def wire_params(cfg: Config) -> WireParams:
    """The scenario's wire parameters: the preset with the `[wire]` overrides."""
    return cfg.wire if cfg.wire is not None else _wire(cfg.located, cfg.file.wire)


def experiment_error(cfg: Config, message: str) -> ConfigError:
    """An error about the scenario's `[experiment]`."""
    return cfg.located.error(("experiment",), message)


__all__ = [
    "ABSOLUTE_ZERO_C",
    "CONVECTION_KINDS",
    "KINDS",
    "KIND_TABLES",
    "LOAD_KEYS",
    "LOAD_KINDS",
    "MAX_WIRES",
    "PRESETS",
    "SHEATH_KEYS",
    "SHEATH_PRESETS",
    "SPECS",
    "TABLES",
    "AmmTable",
    "AnkleTable",
    "Config",
    "ConvectionTable",
    "DriveSegment",
    "ExperimentCall",
    "LawTable",
    "OutputTable",
    "ScenarioFile",
    "ScenarioTable",
    "SheathTable",
    "SolverTable",
    "experiment_specs",
    "experiments",
    "parse_config",
    "wire_params",
]
