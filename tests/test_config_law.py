"""Scenario files choose the wires' law (`[law]`), their cast (`[sheath]`) and the surface's
convection (`[convection]`): the bank a file builds is the one the API builds from the same
values, and every bad value is refused naming its key, its line, the value and what is allowed."""

import numpy as np
import pytest
from amm import Convection, Load, Sheath, WireBank, WireParams
from amm.ankle import AnkleGeometry
from amm.config import load_config, parse_config, run_config
from amm.config.run import build_system
from amm.errors import ConfigError
from amm.matrix import WireLaw

SDS = """\
[scenario]
kind = "amm"
name = "t"

[amm]
channels = 3

[load]
kind = "constant"
force = 10.0

[[drive]]
duration = 0.05
current = 1.0
n = 1

[solver]
method = "rk4"
dt = 2e-4
"""


def _with(extra: str) -> str:
    return SDS.replace("[amm]\n", extra + "\n[amm]\n")


def test_brinson_from_a_file_is_the_api_bank_bit_for_bit():
    """One of three wires under 10 N heated: the file's bank and the API's end in the same state
    bit for bit, and the rate form is still the default."""
    cfg = parse_config(_with('[law]\nconstitutive = "brinson"\n'))
    assert cfg.law == WireLaw("brinson")
    res = run_config(cfg)
    api = WireBank(
        WireParams.table_a1(), 1, channels_per_sds=3, load=Load.constant(10.0), constitutive="brinson"
    )
    for _ in range(5):
        api.advance(0.01, current=np.array([[1.0, 0.0, 0.0]]), method="rk4", dt=2e-4)
    assert res.columns["displacement_mm"][-1] == float(np.asarray(api.displacement)[0, 0]) * 1e3
    assert res.columns["temperature_max_C"][-1] == float(np.asarray(api.temperature).max())
    assert parse_config(SDS).law == WireLaw()  # no [law]: the paper's rate form


def test_installation_and_the_antagonist_choice():
    law = '[law]\nconstitutive = "brinson"\ninitial_martensite = "twinned"\npre_strain = 0.03\n'
    cfg = parse_config(_with(law))
    assert cfg.law == WireLaw("brinson", "twinned", 0.03)
    ankle = """\
[scenario]
kind = "ankle"

[law]
constitutive = "brinson"
antagonist = true

[[drive]]
duration = 0.01
"""
    cfg = parse_config(ankle)
    assert cfg.law == WireLaw.antagonist(WireParams.table_a1())
    bank, _mask, geo = build_system(cfg)
    assert geo.law == cfg.law and not geo.lumped  # the antagonist is its real wires on the line
    twin = AnkleGeometry(law=cfg.law).bank(1)
    assert np.array_equal(np.asarray(bank.detwinned_fraction), np.asarray(twin.detwinned_fraction))
    assert np.array_equal(np.asarray(bank.force), np.asarray(twin.force))
    lump = "antagonist = true\n\n[ankle]\ntendon_lump = true\n"
    cfg = parse_config(ankle.replace("antagonist = true\n", lump))
    assert build_system(cfg)[2].lumped


def test_sheath_and_convection_reach_the_bank():
    """The paper's cast with natural convection and radiation from its sheet: the same state as
    the API's bank after the same drive, bit for bit."""
    text = _with(
        '[law]\nconstitutive = "brinson"\n\n[sheath]\npreset = "ecoflex_00_30"\n\n'
        '[convection]\nkind = "natural"\norientation = "vertical"\nemissivity = 0.9\n'
    )
    cfg = parse_config(text)
    assert cfg.sheath == Sheath.ecoflex_00_30() and cfg.convection == Convection.natural("vertical")
    res = run_config(cfg)
    api = WireBank(
        WireParams.table_a1(),
        1,
        channels_per_sds=3,
        load=Load.constant(10.0),
        constitutive="brinson",
        sheath=Sheath.ecoflex_00_30(),
        convection=Convection.natural("vertical"),
        emissivity=0.9,
    )
    for _ in range(5):
        api.advance(0.01, current=np.array([[1.0, 0.0, 0.0]]), method="rk4", dt=2e-4)
    assert res.columns["temperature_max_C"][-1] == float(np.asarray(api.temperature).max())
    const = parse_config(_with('[convection]\nkind = "constant"\nh = 40.0\n'))
    assert const.convection == Convection.constant(40.0)


@pytest.mark.parametrize(
    ("extra", "key", "fragment", "line"),
    [
        ('[law]\nconstitutive = "rate"\n', "law.constitutive", "'liang_rogers', 'brinson'", 6),
        ('[law]\ninitial_martensite = "twinned"\n', "law.initial_martensite", "liang_rogers", 6),
        (
            '[law]\nconstitutive = "brinson"\ninitial_martensite = "cold"\n',
            "law.initial_martensite",
            "'detwinned', 'twinned', 'austenite'",
            7,
        ),
        ('[law]\nconstitutive = "brinson"\npre_strain = 0.5\n', "law.pre_strain", "0.2", 7),
        ("[law]\nantagonist = true\n", "law.antagonist", "brinson", 6),
        (
            '[law]\nconstitutive = "brinson"\nantagonist = true\npre_strain = 0.01\n',
            "law.pre_strain",
            "antagonist = true",
            8,
        ),
        ('[convection]\nkind = "forced"\n', "convection.kind", "'constant', 'natural'", 6),
        ('[convection]\nkind = "constant"\n', "convection", "needs `h`", 5),
        ('[convection]\nkind = "natural"\nh = 10.0\n', "convection.h", "kind = 'constant'", 7),
        ('[convection]\nkind = "constant"\nh = 10.0\nemissivity = 1.5\n', "convection.emissivity", "1", 8),
        ('[convection]\nkind = "constant"\nh = -1.0\n', "convection.h", "> 0", 7),
        ('[sheath]\npreset = "ecoflex_00_30"\nconductivity = 0.2\n', "sheath.conductivity", "custom", 7),
    ],
)
def test_bad_values_name_the_key_the_line_and_what_is_allowed(extra, key, fragment, line):
    with pytest.raises(ConfigError) as exc:
        parse_config(_with(extra), "s.toml")
    err = exc.value
    assert err.key == key and err.line == line, (err.key, err.line, str(err))
    assert str(err).startswith(f"s.toml:{line}:") and fragment in str(err), str(err)


def test_a_data_file_is_data():
    """Nothing in a scenario runs as code: a string where a law belongs is refused as a value."""
    with pytest.raises(ConfigError) as exc:
        parse_config(_with("[law]\nconstitutive = \"__import__('os').system('true')\"\n"), "s.toml")
    assert exc.value.key == "law.constitutive" and exc.value.allowed == "one of 'liang_rogers', 'brinson'"


def test_the_shipped_actuator_scenarios_are_the_paper_actuator():
    cfg = load_config("fig07_actuator_m4_dorsiflexion")
    built = AnkleGeometry.paper_actuator()
    geo = build_system(cfg)[2]
    assert geo.law == built.law and geo.sheath == built.sheath and geo.moment_arm == built.moment_arm
    assert geo.lumped == built.lumped is False
    sds = load_config("fig15_actuator_pulse")
    assert sds.law == WireLaw("brinson") and sds.sheath == Sheath.ecoflex_00_30()
    assert sds.convection == Convection.natural()
