"""Issue 7, item 4: TOML scenarios (`amm.config`) rejected with the key's name, and a fuzz test of
the loader where only `ConfigError` ever escapes.

The loader is `parse_config` (structure, types, kinds) followed by `wire_params` (the `[wire]`
values through `WireParams` validation). Cases the loader lets through today are
`xfail(strict=True)` with the reason, so that fixing them turns the suite red until the mark goes.
"""

from __future__ import annotations

import json
import math
from typing import Any

import pytest
from amm import ConfigError
from amm.config import TABLES, example_configs, parse_config, wire_params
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
    with pytest.raises(ConfigError, match=f":{line}: "):
        _load(text)


# What the loader accepts today although it should not (or rejects although it should not).
GAPS = [
    ("drive", "duration = nan", "duration", "NaN passes `_is_number` and `float(v) < 0`"),
    ("drive", "duration = inf", "duration", "inf passes the >= 0 check"),
    ("drive", "voltage = nan", "voltage", "NaN passes"),
    ("load", "force = inf", "force", "inf passes"),
    ("output", "record_every = inf", "record_every", "only > 0 is checked"),
    ("solver", "dt = 0.0", "dt", "0 passes the >= 0 check; the core rejects it only at run time"),
    ("amm", "sds = 0", "sds", "integers are only checked >= 0; WireBank rejects 0 at run time"),
    ("amm", "channels = 100000", "channels", "no upper bound; WireBank allows at most 4096"),
]


@pytest.mark.parametrize(("table", "line", "key", "why"), GAPS, ids=[f"{t}.{k}" for t, _, k, _ in GAPS])
@pytest.mark.xfail(strict=True, reason="amm.config accepts it (see the case's `why`)")
def test_known_gaps_in_the_loader(table: str, line: str, key: str, why: str) -> None:
    with pytest.raises(ConfigError, match=key):
        _load(_with(table, line))


@pytest.mark.xfail(strict=True, reason="negative values are refused for every numeric key but temperatures "
                   "(ambient -100..300 C, transformation temperatures) may be negative")
def test_a_cold_ambient_is_accepted() -> None:
    _load(_with("wire", "ambient_temperature = -10.0"))


@pytest.mark.xfail(strict=True, reason="tomllib reads integers of any size; float(v) in parse_config raises "
                   "OverflowError, which escapes as itself rather than ConfigError")
def test_an_integer_too_large_for_a_float_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match="voltage"):
        _load(_with("drive", "voltage = 1" + "0" * 400))


# ----- fuzzing: only ConfigError may escape ---------------------------------------------------------

def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return "{" + ", ".join(f"{json.dumps(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"


scalars = st.one_of(
    st.integers(-(2**63), 2**63 - 1),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 1, 2, 4, 0.0, 0.5, 1.0, 1e-4, 14.0, 500.0, -1.0, 80.0]),
    st.text(max_size=12),
    st.sampled_from(["amm", "ankle", "experiment", "rk4", "adaptive", "resolved", "averaged",
                     "table_a1", "flexinol_lt_006", "bias_spring", "tabulated", "blocked", "dorsiflexion"]),
    st.booleans(),
)
values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=3)
                      | st.dictionaries(st.sampled_from(["a", "kind", "x"]), inner, max_size=2), max_leaves=4)


@st.composite
def documents(draw: st.DrawFn) -> str:
    lines: list[str] = []
    tables = draw(st.lists(st.sampled_from([*TABLES, "experiment", "extra"]), max_size=6, unique=True))
    for table in tables:
        known = TABLES.get(table, ("name", "kind"))
        repeats = draw(st.integers(1, 3)) if table == "drive" else 1
        for _ in range(repeats):
            lines.append(f"[[{table}]]" if table == "drive" else f"[{table}]")
            keys = draw(st.lists(st.one_of(st.sampled_from(known), st.sampled_from(["bogus", "Kind"])),
                                 max_size=5, unique=True))
            for key in keys:
                lines.append(f"{json.dumps(key)} = {_toml_value(draw(values))}")
    return "\n".join(lines) + "\n"


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(text=documents())
def test_fuzzed_documents_only_ever_raise_config_error(text: str) -> None:
    try:
        _load(text)
    except ConfigError:
        pass


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_mutated_examples_only_ever_raise_config_error(data: st.DataObject) -> None:
    """Shipped examples with lines dropped, duplicated or garbled."""
    examples = sorted(example_configs().items())
    _, path = data.draw(st.sampled_from(examples), label="example")
    lines = path.read_text(encoding="utf-8").splitlines()
    for _ in range(data.draw(st.integers(1, 4), label="mutations")):
        i = data.draw(st.integers(0, max(len(lines) - 1, 0)), label="line")
        how = data.draw(st.sampled_from(["drop", "duplicate", "garble", "truncate"]))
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
        else:
            lines[i] = lines[i][: len(lines[i]) // 2]
    try:
        _load("\n".join(lines) + "\n")
    except ConfigError:
        pass
