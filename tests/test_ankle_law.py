"""The wires' law and installed state on the AMM and the ankle (`amm.matrix.WireLaw`)."""

import numpy as np
import pytest
from amm import ParameterError, WireParams
from amm.ankle.geometry import AnkleGeometry, assumptions
from amm.matrix import AMM, WireLaw, half_detwinning_pre_strain

P = WireParams.table_a1()


def test_the_default_law_is_the_paper_rate_form_and_adds_nothing_to_the_bank():
    law = WireLaw()
    assert law.constitutive == "liang_rogers" and not law.detwins
    assert law.bank_kwargs() == {}  # the default path of the core, bit for bit
    assert AMM().build(1).constitutive == "liang_rogers"
    assert law.solver() == {"method": "adaptive", "rtol": 1e-6, "atol": 1e-8}


def test_the_antagonist_is_installed_half_detwinned():
    """Pre-stretched to eps_L / 2 plus the elastic strain at the middle of the detwinning band,
    a twinned wire is exactly half detwinned (the cosine kinetics' midpoint), then unloaded."""
    pre = half_detwinning_pre_strain(P)
    assert pre == pytest.approx(
        P.eps_r / 2 + (P.detwin_start_stress + P.detwin_finish_stress) / (2 * P.e_m), rel=1e-15
    )
    law = WireLaw.antagonist(P)
    bank = AMM(law=law).build(1)
    assert bank.constitutive == "brinson"
    np.testing.assert_allclose(np.asarray(bank.detwinned_fraction), 0.5, atol=1e-9)
    np.testing.assert_allclose(np.asarray(bank.twinned_fraction), 0.5, atol=1e-9)
    assert law.solver()["method"] == "rk4" and law.solver(cooling=True)["dt"] > law.solver()["dt"]


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"constitutive": "rate"}, "constitutive"),
        ({"constitutive": "brinson", "initial_martensite": "stretched"}, "initial_martensite"),
        ({"constitutive": "brinson", "pre_strain": -0.01}, "pre_strain"),
        ({"constitutive": "brinson", "pre_strain": float("nan")}, "pre_strain"),
        ({"pre_strain": 0.02}, "initial_martensite"),  # the rate form has no installed state
        ({"initial_martensite": "twinned"}, "initial_martensite"),
    ],
)
def test_bad_laws_are_refused_naming_the_field(kwargs, field):
    with pytest.raises(ParameterError) as err:
        WireLaw(**kwargs)
    assert err.value.field == field and field in str(err.value)


def test_the_tendons_are_the_lump_for_the_rate_form_and_the_line_for_detwinning_wires():
    bare = AnkleGeometry()
    assert bare.lumped and bare.free_tendon_stiffness == bare.tendon_stiffness == 500.0
    built = AnkleGeometry.paper_actuator()
    assert built.law.detwins and built.sheath is not None
    assert not built.lumped and built.free_tendon_stiffness == built.line_stiffness
    assert built.moment_arm != bare.moment_arm  # solved on its own ankle
    lump = built.replace(tendon_lump=True)
    assert lump.lumped and lump.free_tendon_stiffness == 500.0
    assert AnkleGeometry(tendon_lump=False).free_tendon_stiffness == bare.line_stiffness
    with pytest.raises(ParameterError, match="tendon_lump"):
        AnkleGeometry(tendon_lump=1)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="law"):
        AnkleGeometry(law="brinson")  # type: ignore[arg-type]


def test_the_default_geometry_reports_as_before_and_the_actuator_states_its_choices():
    """The default geometry's plain parameters carry no law (results.json unchanged); the
    actuator's carry it, and its assumptions say the antagonist is real wires on the line."""
    assert "law" not in AnkleGeometry().to_dict() and "tendon_lump" not in AnkleGeometry().to_dict()
    built = AnkleGeometry.paper_actuator()
    d = built.to_dict()
    assert d["law"]["constitutive"] == "brinson" and d["law"]["initial_martensite"] == "twinned"
    text = assumptions(built)
    assert "real wires" in text["antagonist"] and f"{built.line_stiffness:.0f} N/m" in text["antagonist"]
    assert "0.50" in text["moment arm"]  # the installed detwinned fraction
    assert "lumped into its tendon" in assumptions(AnkleGeometry())["antagonist"]
