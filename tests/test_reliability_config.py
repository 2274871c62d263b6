"""TOML scenarios (`amm.config`) rejected with the key's name, and a fuzz test of
the loader where only `ConfigError` ever escapes.

The loader is `parse_config` (structure, types, kinds) followed by `wire_params` (the `[wire]`
values through `WireParams` validation). Cases the loader lets through today are
`xfail(strict=True)` with the reason, so that fixing them turns the suite red until the mark goes.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

import pytest
from _toml_helpers import Raw, toml_value
from amm import ConfigError
from amm.config import (
    KIND_TABLES,
    KINDS,
    LOAD_KEYS,
    SPECS,
    TABLES,
    example_configs,
    experiment_specs,
    experiments,
    parse_config,
    wire_params,
)
from amm.config import Choice as _Str
from amm.config import Flag as _Bool
from amm.config import Number as _Num
from amm.config import Numbers as _List
from amm.config.scenario import CONVECTION_KEYS
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

BASE = """\
[scenario]
kind = "amm"

[amm]
sds = 2
channels = 4

[load]
kind = "bias_spring"
stiffness = 500.0

[[drive]]
duration = 0.5
voltage = 10.0

[solver]
method = "rk4"
dt = 1e-4

[output]
record_every = 0.01
"""


def _load(text: str) -> None:
    """The whole loader: structure, then the wire parameters."""
    wire_params(parse_config(text))


def _with(table: str, line: str) -> str:
    """BASE with `line` (`key = value`) set in `[table]`: replacing the key's line if the table
    has it, else added to the table (or the table added)."""
    header = f"[[{table}]]" if table == "drive" else f"[{table}]"
    key = line.split("=")[0].strip()
    lines = BASE.splitlines()
    if header not in lines:
        return BASE + f"\n{header}\n{line}\n"
    start = lines.index(header) + 1
    end = next((i for i in range(start, len(lines)) if lines[i].startswith("[")), len(lines))
    for i in range(start, end):
        if lines[i].split("=")[0].strip() == key:
            lines[i] = line
            break
    else:
        lines.insert(start, line)
    return "\n".join(lines) + "\n"


def test_the_base_scenario_and_every_shipped_example_load() -> None:
    _load(BASE)
    for path in example_configs().values():
        cfg = parse_config(path.read_text(encoding="utf-8"), str(path))
        wire_params(cfg)


@pytest.mark.parametrize("table", sorted(t for t in TABLES if t != "scenario"))
def test_unknown_keys_are_rejected_with_their_name(table: str) -> None:
    with pytest.raises(ConfigError, match="`colour`: unknown key"):
        _load(_with(table, 'colour = "red"'))


REJECTED = [
    ("drive", 'duration = "2 s"', "duration"),  # units written into the value
    ("drive", "voltage = -3.0", "voltage"),
    ("drive", "duty = 1.5", "duty"),
    ("drive", "duty = nan", "duty"),
    ("drive", 'pwm = "pulsed"', "pwm"),
    ("amm", "sds = 2.5", "sds"),
    ("amm", "sds = true", "sds"),
    ("solver", 'method = "euler"', "method"),
    ("output", "record_every = nan", "record_every"),
    ("output", "record_every = 0", "record_every"),
    ("wire", "h0 = nan", "h0"),
    ("wire", "h0 = inf", "h0"),
    ("wire", "diameter = 0.15", "diameter"),  # mm written as m: a 15 cm wire
    ("wire", "length = 80", "length"),  # mm written as m
    ("wire", "a_s = 95.0", "a_s"),  # above a_f = 79.7: impossible
    ("wire", "m_s = 85.0", "m_s"),  # above a_f: the hysteresis loop cannot open
    ("wire", 'preset = "nitinol"', "preset"),
    ("wire", "e_a = 83", "e_a"),  # GPa written as Pa
]


@pytest.mark.parametrize(("table", "line", "key"), REJECTED, ids=[f"{t}.{k}" for t, _, k in REJECTED])
def test_bad_values_are_rejected_with_the_key(table: str, line: str, key: str) -> None:
    with pytest.raises(ConfigError) as info:
        _load(_with(table, line))
    assert key in str(info.value), str(info.value)


def test_the_error_gives_the_line() -> None:
    text = _with("wire", "a_s = 95.0")
    line = text.splitlines().index("a_s = 95.0") + 1
    with pytest.raises(ConfigError, match=f":{line}: ") as info:
        _load(text)
    err = info.value
    assert (err.file, err.line, err.key, err.value) == ("<config>", line, "wire.a_s", 95.0)
    assert err.allowed is not None and "a_f" in err.allowed


def test_errors_carry_file_line_key_value_and_allowed() -> None:
    """The attributes, not only the message: what a caller reads without parsing it."""
    text = _with("drive", "voltage = -3.0")
    line = text.splitlines().index("voltage = -3.0") + 1
    with pytest.raises(ConfigError) as info:
        parse_config(text, "s.toml")
    err = info.value
    assert (err.file, err.line, err.key, err.value) == ("s.toml", line, "drive[0].voltage", -3.0)
    assert err.allowed == "a number (finite, >= 0 V)"
    assert str(err).startswith(f"s.toml:{line}: [[drive]] #1 `voltage`: expected a number")
    with pytest.raises(ConfigError) as info:
        parse_config(_with("amm", "colour = 1"), "s.toml")
    assert info.value.key == "amm.colour" and "sds" in (info.value.allowed or "")


# Once gaps of the loader (strict xfails until amm.config closed them): NaN and inf, zero steps
# and counts, no upper bound on the counts, temperatures refused below 0 C, integers too large
# for a float escaping as OverflowError.
FIXED = [
    ("drive", "duration = nan", "duration", "nan", "> 0 s"),
    ("drive", "duration = inf", "duration", "inf", "> 0 s"),
    ("drive", "duration = -inf", "duration", "-inf", "> 0 s"),
    ("drive", "duration = 0.0", "duration", "0.0", "> 0 s"),
    ("drive", "voltage = nan", "voltage", "nan", ">= 0 V"),
    ("drive", "current = -nan", "current", "nan", ">= 0 A"),
    ("load", "stiffness = inf", "stiffness", "inf", ">= 0 N/m"),
    ("output", "record_every = inf", "record_every", "inf", "> 0 s"),
    ("solver", "dt = 0.0", "dt", "0.0", "> 0 s"),
    ("solver", "dt = nan", "dt", "nan", "> 0 s"),
    ("amm", "sds = 0", "sds", "0", "1..4096"),
    ("amm", "channels = 100000", "channels", "100000", "1..4096"),
    ("amm", "strands = 4097", "strands", "4097", "1..4096"),
    ("amm", "sampling_resistance = inf", "sampling_resistance", "inf", ">= 0 ohm"),
    ("wire", "h0 = nan", "h0", "nan", "finite"),
    ("wire", "ambient_temperature = -300.0", "ambient_temperature", "-300.0", "absolute zero"),
    ("wire", "m_f = -274", "m_f", "-274", "absolute zero"),
    pytest.param("wire", "ambient_temperature = -150.0", "ambient_temperature", "-150",
                 "-100 <= ambient_temperature"),
    pytest.param("wire", "m_f = 60.0", "m_f", "60", "m_f < m_s"),
    ("drive", "voltage = 1" + "0" * 400, "voltage", "too large for a float", ">= 0 V"),
    ("drive", "duration = -1" + "0" * 400, "duration", "too large for a float", "> 0 s"),
    ("wire", "h0 = 1" + "0" * 400, "h0", "too large for a float", "finite"),
    ("amm", "sds = 1" + "0" * 400, "sds", "...", "1..4096"),
    ("drive", 'voltage = "14 V"', "voltage", "'14 V'", "without quotes"),
    ("drive", "voltage = 1979-05-27", "voltage", "datetime", ">= 0 V"),
    ("drive", "voltage = [14.0]", "voltage", "[14.0]", ">= 0 V"),
    ("drive", "voltage = {v = 14.0}", "voltage", "{'v': 14.0}", ">= 0 V"),
]


def _id(table: str, line: str, key: str, *_: str) -> str:
    return f"{table}.{key}={line.split('=', 1)[1].strip()[:12]}"


@pytest.mark.parametrize(("table", "line", "key", "shown", "allowed"), FIXED,
                         ids=[_id(*(c.values if hasattr(c, "values") else c)) for c in FIXED])
def test_bad_values_name_the_key_the_value_and_what_is_allowed(
    table: str, line: str, key: str, shown: str, allowed: str
) -> None:
    text = _with(table, line)
    with pytest.raises(ConfigError) as info:
        _load(text)
    msg = str(info.value)
    lineno = next(i + 1 for i, s in enumerate(text.splitlines()) if s == line)
    assert msg.startswith(f"<config>:{lineno}: "), msg
    assert f"`{key}`" in msg and shown in msg and allowed in msg, msg
    assert len(msg) < 400, msg  # a 400-digit integer is shortened


@pytest.mark.parametrize("line", [
    "ambient_temperature = -10.0",
    "ambient_temperature = -100.0",
    "resistivity_reference_temperature = -40.0",
    "alpha_m = -0.005",
])
def test_negative_values_are_accepted_where_physical(line: str) -> None:
    wire_params(parse_config(_with("wire", line)))


def test_a_cold_alloy_is_accepted_and_its_order_is_checked() -> None:
    cold = "m_f = -140.0\nm_s = -120.0\na_s = -100.0\na_f = -90.0\nambient_temperature = -50.0"
    params = wire_params(parse_config(_with("wire", cold)))
    assert (params.m_f, params.a_f, params.ambient_temperature) == (-140.0, -90.0, -50.0)
    with pytest.raises(ConfigError, match=r"`m_f`.*m_f < m_s"):
        _load(_with("wire", cold.replace("m_f = -140.0", "m_f = -110.0")))
    with pytest.raises(ConfigError, match=r"`a_s`.*a_s < a_f"):
        _load(_with("wire", cold.replace("a_s = -100.0", "a_s = -80.0")))


def test_an_integer_too_large_for_a_float_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match=r"voltage.*too large for a float"):
        _load(_with("drive", "voltage = 1" + "0" * 400))


ANKLE = """\
[scenario]
kind = "ankle"

[ankle]
load_torque = 0.1

[[drive]]
duration = 0.3
voltage = 14.0
n = 4
m = 2
"""


def _ankle(extra: str, table: str = "ankle") -> str:
    return ANKLE.replace(f"[{table}]\n", f"[{table}]\n{extra}\n") if f"[{table}]\n" in ANKLE \
        else ANKLE + f"\n[{table}]\n{extra}\n"


SPRING = 'kind = "bias_spring"\nstiffness = 500.0'
# Physically impossible or contradictory combinations, each naming the key.
COMBINATIONS = [
    (_with("drive", "n = 5"), "`n`", "0..4"),
    (_with("drive", "m = 3"), "`m`", "0..2"),
    (_ankle("m = 5", "[drive]").replace("m = 2\n", ""), "`m`", "0..4"),
    (_with("load", "force = 3.0"), "`force`", "does not apply to load kind 'bias_spring'"),
    (BASE.replace(SPRING, 'kind = "tabulated"\nx = [0.0, 0.0]\nf = [1.0, 2.0]'), "`x`", "increasing"),
    (BASE.replace(SPRING, 'kind = "tabulated"\nx = [0.0]\nf = [1.0]'), "`x`", "at least 2 points"),
    (BASE.replace(SPRING, 'kind = "constant"'), "load", "needs `force`"),
    (BASE.replace('kind = "bias_spring"\n', ""), "`kind`", "missing"),
    (_with("solver", "rtol = 1e-3"), "`rtol`", "does not apply to method = 'rk4'"),
    (BASE.replace('method = "rk4"\ndt = 1e-4', 'method = "adaptive"\ndt = 1e-4'), "`dt`", "'adaptive'"),
    (BASE.replace('method = "rk4"\ndt = 1e-4', "rtol = 0.0\natol = 0"), "`atol`", "both 0"),
    (BASE.replace("voltage = 10.0", "duty = 0.5"), "`duty`", "needs `voltage` or `current`"),
    (_with("drive", 'pwm = "resolved"'), "`pwm`", "needs `pwm_period`"),
    (_with("drive", "pwm_period = 1e-3"), "`pwm_period`", 'only applies with pwm = "resolved"'),
    (_with("drive", "current = 1.0"), "`current`", "not both"),
    (_ankle("blocked = true"), "`load_torque`", "blocked joint"),
    (_ankle("moment_arm = 0.0"), "`moment_arm`", "> 0 m"),
    (_ankle("channels = 64\nsds = 64"), "`channels`", "at most 4096"),
    (_with("amm", "strands = 1024"), "`channels`", "8192 wires"),
    (_with("output", "record_every = 1e-9"), "`record_every`", "at most 2000000"),
    (_with("drive", "duration = 1e300"), "`record_every`", "at most 2000000"),
    (_with("scenario", 'name = "../../etc"'), "`name`", "plain file name"),
    (_with("scenario", 'name = "a\\u0000b"'), "`name`", "plain file name"),
    (BASE + '\n[experiment]\nname = "table1"\n', "[experiment]", "does not apply to kind = 'amm'"),
    (ANKLE + "\n[amm]\nsds = 2\n", "[amm]", "does not apply to kind = 'ankle'"),
    ('[scenario]\nkind = "experiment"\n[experiment]\nname = "table1"\n[wire]\nh0 = 10.0\n',
     "[wire]", "does not apply to kind = 'experiment'"),
    (_with("drive", 'direction = "dorsiflexion"'), "`direction`", "only ankle"),
]


@pytest.mark.parametrize(("text", "key", "why"), COMBINATIONS,
                         ids=[f"{k}:{w[:24]}" for _, k, w in COMBINATIONS])
def test_impossible_combinations_are_rejected_with_the_key(text: str, key: str, why: str) -> None:
    with pytest.raises(ConfigError) as info:
        _load(text)
    assert key in str(info.value) and why in str(info.value), str(info.value)


EXPERIMENT = '[scenario]\nkind = "experiment"\n[experiment]\nname = "{name}"\n{extra}\n'


@pytest.mark.parametrize(("name", "extra", "fragment"), [
    ("Watchdog", "", "unknown experiment 'Watchdog'"),  # a class of the matrix module, not a figure
    ("dataclass", "", "unknown experiment 'dataclass'"),
    ("hold", "", "unknown experiment 'hold'"),
    ("holding", "setpoint = 20.0", "`setpoint`: unknown key"),
    ("holding", "geometry = 1.0", "`geometry`: unknown key"),  # an object: not settable from TOML
    ("holding", "setpoint_deg = nan", "`setpoint_deg`: expected a number"),
    ("holding", 'setpoint_deg = "20 deg"', "without quotes"),
    ("holding", "hold_s = -1.0", "`hold_s`: expected a number (finite, > 0 s)"),
    ("holding", "plantarflexion = 1", "`plantarflexion`: expected true or false"),
    ("holding", "loads = []", "`loads`: expected a non-empty list"),
    ("holding", "same_drive_nm = [4]", "`same_drive_nm`: expected 2 integers"),
    ("table1", "sds = [1, 2.5]", "`sds`: expected a non-empty list of integers"),
    ("table2", "quick = 'yes'", "`quick`: expected true or false"),
    ("fig12_holding", "duration = inf", "`duration`"),
    ("fig9_self_sensing", "seed = 1.5", "`seed`: expected an integer"),
    ("fig4_bearing_capacity", "loads = [12.0, -1.0]", "`loads`"),
])
def test_experiment_parameters_are_checked_against_the_experiment(
    name: str, extra: str, fragment: str
) -> None:
    with pytest.raises(ConfigError, match=re.escape(fragment)):
        parse_config(EXPERIMENT.format(name=name, extra=extra))


def test_every_settable_experiment_parameter_is_in_the_signature() -> None:
    import inspect

    for name, fn in experiments().items():
        params = inspect.signature(fn).parameters
        assert set(experiment_specs(fn)) <= set(params), name
        assert "progress" not in experiment_specs(fn), name


def test_check_validates_what_the_run_would_reject(tmp_path: Path) -> None:
    """`amm simulate --check` runs the whole validation: the wire's and the ankle's too."""
    from amm.cli import main

    for i, text in enumerate([_with("wire", "a_s = 95.0"), _ankle("inertia = 0.0")]):
        p = tmp_path / f"c{i}.toml"
        p.write_text(text, encoding="utf-8")
        assert main(["simulate", str(p), "--check"]) == 2


def test_files_that_cannot_be_read_are_config_errors(tmp_path: Path) -> None:
    from amm.config import load_config

    (tmp_path / "latin1.toml").write_bytes(b'[scenario]\nkind = "amm"\nname = "caf\xe9"\n')
    with pytest.raises(ConfigError, match="UTF-8"):
        load_config(tmp_path / "latin1.toml")
    (tmp_path / "dir.toml").mkdir()
    with pytest.raises(ConfigError, match="cannot read"):
        load_config(tmp_path / "dir.toml")
    with pytest.raises(ConfigError, match="no such file"):
        load_config("a\0b.toml")
    with pytest.raises(ConfigError, match="no such file"):
        load_config("x" * 5000 + ".toml")
    with pytest.raises(ConfigError, match="nested too deeply"):
        parse_config("[scenario]\nkind = 'amm'\n[amm]\nsds = " + "[" * 5000 + "]" * 5000 + "\n")


# ----- fuzzing: only ConfigError may escape ---------------------------------------------------------
#
# Three generators: free-form documents (any table, nested tables, dotted and quoted keys, unknown
# keys, every TOML value type including dates, NaN/inf literals and integers of hundreds of
# digits), documents built from the loader's own key specs with values at and beyond every bound
# (so that the deep checks, not just the unknown-key one, are reached), and mutated shipped
# examples. The property: parsing raises nothing but ConfigError, and a document it accepts builds
# (the bank, every segment's channel mask, the experiment's keyword arguments) without an error.


RAW = st.sampled_from([
    "nan", "+nan", "-nan", "inf", "+inf", "-inf", "1e999", "-1e999", "1e-999", "5e-324", "0x10", "0o17",
    "0b101", "1_000", "-0.0", "+0", "1979-05-27", "07:32:00", "1979-05-27T07:32:00Z", "1979-05-27 07:32:00",
    "1" + "0" * 400, "-" + "9" * 310, '"nan"', '"inf"', '"-inf"', '"1e999"', '"2 s"', '"14 V"', '"80 mm"',
    '""', "'''multi\nline'''", "[]", "{}", "[[]]", "[{}]", '[1, "a", true]',
]).map(Raw)
huge_ints = st.one_of(st.integers(-(10**400), 10**400), st.integers(2**53, 2**70),
                      st.integers(-(2**70), -(2**53)))
scalars = st.one_of(
    st.integers(-(2**63), 2**63 - 1),
    huge_ints,
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 1, 2, 4, 4096, 4097, 0.0, 0.5, 1.0, 1e-4, 14.0, 500.0, -1.0, 80.0, -273.15, -300.0]),
    st.text(max_size=12),
    st.sampled_from(["amm", "ankle", "experiment", "rk4", "adaptive", "resolved", "averaged",
                     "table_a1", "flexinol_lt_006", "bias_spring", "tabulated", "blocked", "dorsiflexion",
                     "holding", "table1", "fig12_holding", "Watchdog", "nan", "inf", "2 s"]),
    st.booleans(),
    RAW,
)
values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=3)
                      | st.dictionaries(st.sampled_from(["a", "kind", "x", "duration"]), inner, max_size=2),
                      max_leaves=5)
odd_keys = st.sampled_from(["bogus", "Kind", "colour", '"sds "', '""', '"a.b"', "x.y", "sds.value",
                            "duration.s", '"duration"', "'voltage'", '"\\u00fc"'])


def _key(key: str) -> str:
    return key if key[0] in "\"'" or "." in key else json.dumps(key)


@st.composite
def documents(draw: st.DrawFn) -> str:
    lines: list[str] = []
    if draw(st.booleans()):  # keys before any table header
        top = draw(st.sampled_from(["kind", "scenario", "drive", "x"]))
        lines.append(f"{top} = {toml_value(draw(values))}")
    names = [*TABLES, "experiment", "extra", "amm.sub", "scenario.kind", "drive.extra", "wire.h0"]
    tables = draw(st.lists(st.sampled_from(names), max_size=7, unique=True))
    for table in tables:
        known = list(SPECS.get(table, {})) or ["name", "kind"]
        repeats = draw(st.integers(1, 3)) if table == "drive" else 1
        for _ in range(repeats):
            array = table == "drive" or draw(st.integers(0, 9)) == 0
            lines.append(f"[[{table}]]" if array else f"[{table}]")
            keys = draw(st.lists(st.one_of(st.sampled_from(known), odd_keys), max_size=6, unique=True))
            lines += [f"{_key(key)} = {toml_value(draw(values))}" for key in keys]
    return "\n".join(lines) + "\n"


def _bounds(spec: Any) -> st.SearchStrategy[Any]:
    """Values for a key: valid ones, the bounds and just beyond, and wrong types."""
    wrong = st.one_of(st.sampled_from([True, "1.0", [1.0], {"v": 1.0}]), RAW, huge_ints)
    if isinstance(spec, _Num):
        edges = [v for v in (spec.lo, spec.hi) if math.isfinite(v)]
        near = [x + d for x in edges for d in (-1, -1e-9, 0, 1e-9, 1)]
        if spec.integer:
            return st.one_of(st.integers(int(max(spec.lo, -5)), int(min(spec.hi, 8))),
                             st.sampled_from([int(x) for x in near]), wrong, st.sampled_from([2.0, 1.5]))
        return st.one_of(st.floats(-1e3, 1e3), st.sampled_from(near or [0.0]), st.floats(), wrong,
                         st.sampled_from([1e-12, 1e300, 0.3, 14.0, 72.0, -10.0]))
    if isinstance(spec, _Str):
        return st.one_of(st.sampled_from(spec.choices or ("a", "x.y")), st.text(max_size=6), wrong)
    if isinstance(spec, _Bool):
        return st.one_of(st.booleans(), wrong)
    if isinstance(spec, _List):
        return st.one_of(st.lists(_bounds(spec.item), max_size=5),
                         st.lists(st.floats(0, 1), min_size=2, max_size=4).map(sorted), wrong)
    return wrong


def _valid(spec: Any) -> st.SearchStrategy[Any]:
    """Typical values a key allows (so that documents get past it to the deeper checks)."""
    if isinstance(spec, _Num):
        if spec.integer:
            return st.integers(int(max(spec.lo, 1)), int(min(spec.hi, 4)))
        typical = [0.0, 1e-4, 0.01, 0.3, 0.5, 1.0, 14.0, 20.0, 72.0, 500.0, -10.0, 1e-3]
        return st.sampled_from([x for x in typical if spec.ok(x)] or [spec.lo + 1.0])
    if isinstance(spec, _Str):
        return st.sampled_from(spec.choices or ("t",))
    if isinstance(spec, _Bool):
        return st.booleans()
    if isinstance(spec, _List):
        points = st.sampled_from([0.0, 1e-3, 2e-3, 4e-3])
        return st.lists(points, min_size=2, max_size=4, unique=True).map(sorted)
    return st.nothing()


@st.composite
def _value(draw: st.DrawFn, spec: Any, strict: int) -> Any:
    """Mostly a typical value (`strict` in 0..10 tenths), else one at or beyond a bound."""
    if spec is not None and draw(st.integers(0, 9)) < strict:
        return draw(_valid(spec))
    return draw(_bounds(spec))


@st.composite
def spec_documents(draw: st.DrawFn) -> str:
    """Documents of the right shape: a kind, its tables, their keys, values mostly typical and
    otherwise at the bounds, beyond them or of a wrong type."""
    kind = draw(st.sampled_from(KINDS))
    strict = draw(st.sampled_from([0, 5, 9, 10]))
    data: dict[str, Any] = {"scenario": {"kind": kind}}
    if draw(st.booleans()):
        data["scenario"]["name"] = draw(st.sampled_from(["t", "../t", "a/b", ".", "ok name", "a\x00b", ""]))
    tables = list(KIND_TABLES[kind])
    if draw(st.integers(0, 5)) == 0:
        tables.append(draw(st.sampled_from(sorted(TABLES))))  # sometimes a table of another kind
    drive: list[dict[str, Any]] = []
    for table in tables:
        if table == "experiment":
            exps = experiments()
            name = draw(st.sampled_from([*exps, "Watchdog", "hold"]))
            specs = experiment_specs(exps[name]) if name in exps else {}
            keys = draw(st.lists(st.sampled_from([*specs, "bogus"]), max_size=3, unique=True))
            data[table] = {"name": name, **{k: draw(_value(specs.get(k), strict)) for k in keys}}
            continue
        if table != "drive" and draw(st.booleans()):
            continue
        specs = dict(SPECS[table])
        if table == "load" and strict:  # a kind and (mostly) its own keys
            load_kind = draw(st.sampled_from(sorted(LOAD_KEYS)))
            specs = {k: specs[k] for k in LOAD_KEYS[load_kind]} if draw(st.integers(0, 9)) < strict else specs
            row = {"kind": load_kind, **{k: draw(_value(specs[k], strict)) for k in LOAD_KEYS[load_kind]}}
            data[table] = row
            continue
        if table == "convection" and strict:  # likewise a kind and (mostly) its own keys
            how = draw(st.sampled_from(sorted(CONVECTION_KEYS)))
            own = [*CONVECTION_KEYS[how], "emissivity"]
            keys = draw(st.lists(st.sampled_from(own if draw(st.integers(0, 9)) < strict else list(specs)),
                                 max_size=3, unique=True))
            data[table] = {"kind": how, **{k: draw(_value(specs[k], strict)) for k in keys if k != "kind"}}
            continue
        for _ in range(draw(st.integers(1, 3)) if table == "drive" else 1):
            keys = draw(st.lists(st.sampled_from(list(specs)), max_size=5, unique=True))
            row = {k: draw(_value(specs[k], strict)) for k in keys}
            if table == "drive":
                row.setdefault("duration", draw(st.sampled_from([0.01, 0.3, 1e-6])))
                drive.append(row)
            else:
                data[table] = row
    lines: list[str] = []
    for table, row in data.items():
        lines.append(f"[{table}]")
        lines += [f"{json.dumps(k)} = {toml_value(v)}" for k, v in row.items()]
    for row in drive:
        lines.append("[[drive]]")
        lines += [f"{json.dumps(k)} = {toml_value(v)}" for k, v in row.items()]
    return "\n".join(lines) + "\n"


def _load_and_build(text: str) -> bool:
    """The loader on `text` and, for an accepted document, what a run builds from it (the bank,
    each segment's channel mask, the experiment's arguments). True when accepted."""
    import inspect

    import numpy as np
    from amm.config import build_system

    try:
        cfg = parse_config(text)
        wire_params(cfg)
    except ConfigError:
        return False
    if cfg.kind == "experiment":
        assert cfg.experiment is not None
        inspect.signature(experiments()[cfg.experiment.name]).bind(**cfg.experiment.arguments)
        return True
    bank, mask_of, _ = build_system(cfg)
    for seg in cfg.drive:
        mask = np.asarray(mask_of(seg))
        assert mask.shape == (bank.channels_per_system,) and set(np.unique(mask)) <= {0.0, 1.0}
    return True


def _fuzz(n: int) -> Any:
    return settings(max_examples=n, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@_fuzz(150)
@given(text=documents())
def test_fuzzed_documents_only_ever_raise_config_error(text: str) -> None:
    _load_and_build(text)


@_fuzz(250)
@given(text=spec_documents())
def test_documents_at_the_bounds_only_ever_raise_config_error(text: str) -> None:
    _load_and_build(text)


def test_the_bound_generator_reaches_accepted_documents() -> None:
    """The generator at the bounds does not only produce rejects (else the property is weak)."""
    accepted = {"amm": 0, "ankle": 0, "experiment": 0}

    @settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow], database=None,
              derandomize=True)
    @given(text=spec_documents())
    def run(text: str) -> None:
        if _load_and_build(text):
            accepted[parse_config(text).kind] += 1

    run()
    assert all(n > 0 for n in accepted.values()), accepted


@pytest.mark.slow
@_fuzz(5000)
@given(text=st.one_of(documents(), spec_documents()))
def test_long_fuzzing_of_the_loader(text: str) -> None:
    _load_and_build(text)


@_fuzz(100)
@given(data=st.data())
def test_mutated_examples_only_ever_raise_config_error(data: st.DataObject) -> None:
    """Shipped examples with lines dropped, duplicated, garbled or given another value."""
    examples = sorted(example_configs().items())
    _, path = data.draw(st.sampled_from(examples), label="example")
    lines = path.read_text(encoding="utf-8").splitlines()
    for _ in range(data.draw(st.integers(1, 4), label="mutations")):
        i = data.draw(st.integers(0, max(len(lines) - 1, 0)), label="line")
        how = data.draw(st.sampled_from(["drop", "duplicate", "garble", "truncate", "revalue"]))
        if not lines:
            break
        if how == "drop":
            del lines[i]
        elif how == "duplicate":
            lines.insert(i, lines[i])
        elif how == "garble":
            junk = data.draw(st.text(alphabet="=[]{}\"'.,#-+0123456789aen \\", max_size=6), label="junk")
            cut = data.draw(st.integers(0, len(lines[i])), label="cut")
            lines[i] = lines[i][:cut] + junk + lines[i][cut:]
        elif how == "revalue" and "=" in lines[i]:
            lines[i] = lines[i].split("=")[0] + "= " + toml_value(data.draw(values, label="value"))
        else:
            lines[i] = lines[i][: len(lines[i]) // 2]
    _load_and_build("\n".join(lines) + "\n")


# ----- a run that goes wrong is never reported as a success --------------------------------------

ABSURD = '[scenario]\nkind = "amm"\n[[drive]]\nduration = 0.05\n{drive}\n[[drive]]\nduration = 0.05\n'


def test_a_solver_failure_stops_the_trace_and_the_command_exits_1(tmp_path: Path, capsys: Any) -> None:
    """1 GV on one wire: the adaptive solver fails at once. Before, the run went on recording the
    frozen state with a running clock and `amm simulate` exited 0."""
    from amm.cli import main
    from amm.config import run_config

    res = run_config(parse_config(ABSURD.format(drive="voltage = 1e9")), tmp_path / "a", plot=False)
    s = res.summary
    assert s["status"] != 0 and s["status_name"] != "ok"
    assert res.columns["time_s"][-1] == pytest.approx(s["fail_time_s"]) == pytest.approx(s["duration_s"])
    assert any("solver failed" in w for w in s["warnings"])
    p = tmp_path / "absurd.toml"
    p.write_text(ABSURD.format(drive="voltage = 1e9"), encoding="utf-8")
    assert main(["simulate", str(p), "--out", str(tmp_path / "b"), "--no-plot"]) == 1
    assert "solver failed" in capsys.readouterr().err


def test_a_temperature_beyond_the_model_is_reported(tmp_path: Path, capsys: Any) -> None:
    """50 A through a 150 um wire: the core integrates it to about 1e9 C with status ok; the run
    must not present that as a plain result."""
    from amm.cli import main
    from amm.config import MODEL_TEMPERATURE_LIMIT, run_config

    text = ABSURD.format(drive="current = 50.0")
    res = run_config(parse_config(text), None, plot=False)
    assert res.summary["peak_temperature_C"] > MODEL_TEMPERATURE_LIMIT
    assert res.summary["warnings"], res.summary
    p = tmp_path / "hot.toml"
    p.write_text(text, encoding="utf-8")
    assert main(["simulate", str(p), "--out", str(tmp_path / "o"), "--no-plot"]) in (0, 1)
    assert "warning" in capsys.readouterr().err
    ok = run_config(parse_config(ABSURD.format(drive="current = 1.2")), None, plot=False)
    assert ok.summary["warnings"] == [] and ok.summary["status"] == 0
