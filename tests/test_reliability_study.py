"""Monte Carlo studies (`amm montecarlo STUDY.toml`): a bad study file is a
`ConfigError` naming the key, never a TypeError, OverflowError, UnicodeDecodeError or a hang, and
a fuzz test of the loader where only `ConfigError` ever escapes."""

from __future__ import annotations

import copy
import json
import math
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

import pytest
from _mc_helpers import names_key
from _toml_helpers import set_at, toml_value
from amm import ConfigError
from amm.montecarlo.study import Study
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

STUDIES = resources.files("amm") / "montecarlo" / "studies"
BASE = tomllib.loads((STUDIES / "quick_pulse_vs_self_sensing.toml").read_text(encoding="utf-8"))


def _set(path: str, value: Any) -> dict[str, Any]:
    """BASE with `value` at the dotted `path` (`strategies.0.voltage` indexes the list)."""
    return set_at(copy.deepcopy(BASE), path, value)


BAD = [
    ("amm", 3, "amm"),  # was a TypeError: 'int' object is not iterable
    ("amm.load", "spring", "amm.load"),  # was a ValueError from dict("spring")
    ("study", [1], "study"),
    ("wire", "h0 = 3", "wire"),
    ("life", 1.0, "life"),
    ("inputs.h0", 3, "inputs.h0"),  # was a TypeError
    ("strategies", ["paper_pulse"], "strategies[0]"),  # was a ValueError
    ("amm.sampling_resistance", 10**400, "amm.sampling_resistance"),  # was a TypeError from np.isfinite
    ("inputs.h0.mean", 10**400, "inputs.h0"),  # was an OverflowError
    ("amm.sds", 5000, "amm.sds"),  # above the core's 4096
    ("amm.channels", 10**20, "amm.channels"),
    ("study.samples", 10**12, "study.samples"),  # would hang listing 10^11 chunks
    ("study.chunk_size", 1, "study.chunk_size"),  # with samples 10^6 below: 10^6 chunks
    ("study.cycles", 10**9, "study.cycles"),
    ("study.name", "a\x00b", "study.name"),  # was a ValueError (embedded null byte) at run time
    ("study.name", "../../x", "study.name"),
    ("study.name", 3, "study.name"),
    ("study.output", 3, "study.output"),
    ("life.stress1", -1.0, "life.stress1"),  # was accepted: NaN Basquin exponent, NaN lives
    ("life.stress2", 172e6, "life"),  # equal anchors: a division by zero
    ("life.endurance_limit", -1.0, "life.endurance_limit"),
    ("wire.h0", math.nan, "wire.h0"),
    ("wire.m_f", 60.0, "m_f"),
]


@pytest.mark.parametrize(("path", "value", "key"), BAD, ids=[f"{p}={str(v)[:10]}" for p, v, _ in BAD])
def test_bad_studies_are_config_errors_naming_the_key(path: str, value: Any, key: str) -> None:
    data = _set(path, value)
    if path == "study.chunk_size":
        data["study"]["samples"] = 10**6
    with pytest.raises(ConfigError) as info:
        Study.from_dict(data)
    assert names_key(info.value, key), (info.value.key, str(info.value))
    assert len(str(info.value)) < 400


def test_the_shipped_studies_load() -> None:
    for name in ("quick_pulse_vs_self_sensing", "paper_strategies_4x4"):
        Study.from_toml(Path(str(STUDIES / f"{name}.toml")))


def test_unreadable_study_files_are_config_errors(tmp_path: Path) -> None:
    from amm.cli import main

    (tmp_path / "bin.toml").write_bytes(b"\xff\xfe garbage")
    (tmp_path / "dir.toml").mkdir()
    (tmp_path / "deep.toml").write_text("a = " + "[" * 5000 + "]" * 5000 + "\n", encoding="utf-8")
    for name, fragment in (("bin.toml", "invalid TOML"), ("dir.toml", "cannot read"),
                           ("deep.toml", "nested too deeply")):
        with pytest.raises(ConfigError, match=fragment):
            Study.from_toml(tmp_path / name)
        assert main(["montecarlo", str(tmp_path / name)]) == 2


# ----- fuzzing: only ConfigError may escape ---------------------------------------------------------

leaves = st.one_of(
    st.integers(-(2**63), 2**63 - 1), st.integers(-(10**400), 10**400), st.floats(),
    st.sampled_from([0, 1, -1, 4096, 4097, 0.0, 1e-3, 0.5, 14.0, 1e300, -273.15]),
    st.text(max_size=8), st.booleans(),
    st.sampled_from(["paper_pulse", "explosive", "self_sensing", "pd_hold", "normal", "uniform", "lognormal",
                     "wire", "sample", "lot", "bias_spring", "constant", "x\x00y", "../out"]),
)
values = st.recursive(leaves, lambda inner: st.lists(inner, max_size=3)
                      | st.dictionaries(st.sampled_from(["sd", "rel_sd", "kind", "preset", "x"]), inner,
                                        max_size=2), max_leaves=5)


def _paths(data: Any, prefix: str = "") -> list[str]:
    """Every dotted path of a nested study (lists indexed)."""
    out = []
    items = enumerate(data) if isinstance(data, list) else data.items() if isinstance(data, dict) else []
    for k, v in items:
        path = f"{prefix}{k}"
        out.append(path)
        out += _paths(v, path + ".")
    return out


PATHS = sorted(set(_paths(BASE)) | {"bogus", "amm.bogus", "inputs.colour", "inputs.h0.bogus", "life.stress1",
                                    "watchdog.max_on_time", "sensor.bits", "solver.rtol", "thresholds.x",
                                    "strategies.0.voltage", "strategies.1.kind", "study.output"})


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(changes=st.lists(st.tuples(st.sampled_from(PATHS), values), min_size=1, max_size=4))
def test_fuzzed_studies_only_ever_raise_config_error(changes: list[tuple[str, Any]]) -> None:
    data = copy.deepcopy(BASE)
    for path, value in changes:
        try:
            data = set_at(data, path, value)
        except (AttributeError, IndexError, KeyError, TypeError, ValueError):
            continue  # a path through a value a previous change replaced
    text = "\n".join(f"{json.dumps(k)} = {toml_value(v)}" for k, v in data.items()) + "\n"
    try:
        Study.from_dict(tomllib.loads(text))
    except ConfigError:
        pass


def test_a_callable_named_in_a_study_file_is_not_imported_while_parsing() -> None:
    """`callable = "module:factory"` is data when the file is read: the module is imported when the
    study runs (`Strategy.prepare`), so reading a file never runs code it names."""
    import sys

    data = copy.deepcopy(BASE)
    data["strategies"] = [{"kind": "user", "name": "mine", "callable": "amm_test_not_a_module:factory"}]
    study = Study.from_dict(data)
    assert study.strategy("mine").callable == "amm_test_not_a_module:factory"
    assert "amm_test_not_a_module" not in sys.modules
    with pytest.raises(ConfigError) as info:
        Study.from_dict({**data, "strategies": [{"kind": "user", "name": "mine", "callable": "no_colon"}]})
    assert info.value.key == "strategies.mine.callable"
    with pytest.raises(ConfigError, match="cannot import"):
        study.strategy("mine").prepare(study.hardware(study.strategy("mine")))


def test_study_errors_give_the_file_and_line(tmp_path: Path) -> None:
    text = (STUDIES / "quick_pulse_vs_self_sensing.toml").read_text(encoding="utf-8")
    lines = text.splitlines()
    i = next(i for i, s in enumerate(lines) if s.startswith("sds"))
    lines[i] = "sds = 5000"
    p = tmp_path / "s.toml"
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    with pytest.raises(ConfigError) as info:
        Study.from_toml(p)
    err = info.value
    assert (err.file, err.line, err.key, err.value) == (str(p), i + 1, "amm.sds", 5000)
    assert err.allowed == "an integer in 1..4096"
    assert str(err).startswith(f"{p}:{i + 1}: [amm] `sds`: expected an integer in 1..4096, got 5000")
