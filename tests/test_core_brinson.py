"""The total-form law with two martensites through the Python API (docs/physics.md, "Two
martensites in the bank"): one of three Joule-heated wires against a lone wire, no drift over a
load-transfer cycle, detwinning of a cold wire, energy closure bare and cast, invariants under
drawn drives and loads, and the refused inputs."""

from __future__ import annotations

import math

import amm
import numpy as np
import pytest
from amm.errors import ParameterError
from hypothesis import given, settings
from hypothesis import strategies as st

AREA = math.pi * 0.15e-3**2 / 4.0
L0, E_A, E_M, EPS_L = 0.080, 83e9, 28e9, 0.05


def _bank(channels: int = 1, load: amm.Load | None = None, **kw: object) -> amm.WireBank:
    return amm.WireBank(
        amm.WireParams.table_a1(),
        1,
        channels_per_sds=channels,
        load=load or amm.Load.constant(10.0),
        constitutive="brinson",
        **kw,  # type: ignore[arg-type]
    )


def test_liang_rogers_is_the_default_and_its_readouts() -> None:
    bank = amm.WireBank(amm.WireParams.table_a1(), 2, channels_per_sds=3)
    assert bank.constitutive == "liang_rogers"
    bank.advance(0.05, current=1.2)
    np.testing.assert_array_equal(bank.detwinned_fraction, bank.martensite_fraction)
    np.testing.assert_array_equal(bank.twinned_fraction, np.zeros((2, 3)))


def test_one_of_three_joule_heated_wires_strokes_like_a_lone_wire() -> None:
    """Both heated wires end in austenite at 10 N / A; the cold wires go slack, so the strokes
    differ by the cold wires' elastic stretch only (566 vs 189 MPa over E_M)."""
    lone, three = _bank(1), _bank(3)
    lone.advance(1.5, current=0.5)
    three.advance(1.5, current=[[0.5, 0.0, 0.0]])
    for b in (lone, three):
        assert b.martensite_fraction[0, 0] < 1e-12 and b.temperature[0, 0] > 140.0
    sigma = 10.0 / AREA

    def closed(installed: float) -> float:
        return L0 - L0 / (1.0 + EPS_L + installed / E_M) * (1.0 + sigma / E_A)

    assert lone.sds_contraction[0, 0] == pytest.approx(closed(sigma), abs=1e-12)
    assert three.sds_contraction[0, 0] == pytest.approx(closed(sigma / 3.0), abs=1e-12)
    assert three.taut[0].tolist() == [True, False, False]
    assert three.stress[0, 0] == pytest.approx(sigma, rel=1e-9)


def test_no_drift_over_a_load_transfer_cycle() -> None:
    """Heat one of three wires to austenite and let it cool back: every wire ends detwinned at
    the stress of the untouched bank, and at its strain to 1e-9."""
    cycled, still = _bank(3), _bank(3)
    cycled.advance(1.5, current=[[0.5, 0.0, 0.0]])
    assert cycled.martensite_fraction[0, 0] < 1e-12
    cycled.advance(30.0, current=0.0, dt=1e-3)
    assert cycled.temperature.max() < 26.0
    np.testing.assert_array_equal(cycled.detwinned_fraction, still.detwinned_fraction)
    np.testing.assert_allclose(cycled.strain, still.strain, rtol=0, atol=1e-9)
    np.testing.assert_allclose(cycled.stress, still.stress, rtol=1e-9)


def test_a_cold_twinned_wire_detwins_under_the_antagonists_pull() -> None:
    """A twinned wire installed under 5 MPa, then pulled by a spring pretensioned above the
    detwinning band: it stretches by about eps_L (the antagonist of docs/physics.md)."""
    load = amm.Load.bias_spring(0.0, preload=150e6 * AREA)
    bank = _bank(1, load, initial_martensite="twinned", install_stress=5e6)
    bank.advance(0.01, current=0.0, dt=1e-4)
    assert bank.detwinned_fraction[0, 0] == 1.0 and bank.twinned_fraction[0, 0] == 0.0
    la = L0 / (1.0 + 5e6 / E_M)
    stretch = -bank.sds_contraction[0, 0]
    assert stretch == pytest.approx(la * (1.0 + EPS_L + 150e6 / E_M) - L0, abs=1e-12)


@pytest.mark.parametrize("cast", [False, True])
def test_energy_closes_bare_and_cast(cast: bool) -> None:
    sheath = amm.Sheath.ecoflex_00_30(shells=8) if cast else None
    bank = amm.WireBank(
        amm.WireParams.table_a1(),
        1,
        strands_per_channel=2,
        load=amm.Load.constant(10e6 * AREA),
        lead_resistance=2.38,
        sheath=sheath,
        constitutive="brinson",
    )
    bank.advance(0.3, voltage=14.0)
    assert bank.martensite_fraction.max() < 0.05
    bank.advance(2.0, voltage=0.0)
    balance = bank.energy_electrical - bank.energy_lost - bank.energy_latent
    stored = bank.stored_heat + bank.sheath_stored_heat
    np.testing.assert_allclose(balance, stored, rtol=1e-6 if cast else 1e-9)
    if cast:
        assert bank.martensite_fraction.min() > 0.999


def test_copy_carries_the_phase_state() -> None:
    bank = _bank(3)
    bank.advance(0.5, current=[[0.5, 0.0, 0.0]])
    twin = bank.copy()
    for b in (bank, twin):
        b.advance(0.5, current=[[0.5, 0.0, 0.0]])
    np.testing.assert_array_equal(bank.sds_contraction, twin.sds_contraction)
    np.testing.assert_array_equal(bank.detwinned_fraction, twin.detwinned_fraction)


@settings(max_examples=25, deadline=None)
@given(
    current=st.floats(0.0, 1.2),
    off=st.floats(0.0, 0.3),
    force=st.floats(0.0, 15.0),
    spring=st.booleans(),
    twinned=st.booleans(),
)
def test_invariants_under_drawn_drives_and_loads(
    current: float, off: float, force: float, spring: bool, twinned: bool
) -> None:
    load = amm.Load.bias_spring(2000.0, preload=force) if spring else amm.Load.constant(force)
    bank = amm.WireBank(
        amm.WireParams.table_a1(),
        1,
        channels_per_sds=2,
        strands_per_channel=2,
        load=load,
        constitutive="brinson",
        initial_martensite="twinned" if twinned else "detwinned",
    )
    for duration, amps in ((0.2, current), (off, 0.0), (0.1, current / 2)):
        if duration > 0:
            bank.advance(duration, current=[[amps, 0.0]], dt=2e-4)
        xs, xt = bank.detwinned_fraction, bank.twinned_fraction
        assert bank.status.tolist() == [0]
        for a in (xs, xt, bank.temperature, bank.stress, bank.strain, bank.sds_contraction):
            assert np.isfinite(a).all()
        assert ((xs >= 0) & (xs <= 1) & (xt >= 0) & (xt <= 1)).all()
        assert (xs + xt <= 1 + 1e-12).all()
        np.testing.assert_allclose(bank.martensite_fraction, xs + xt, rtol=0, atol=1e-15)
        assert (bank.stress >= 0).all()
        balance = bank.energy_electrical - bank.energy_lost - bank.energy_latent
        np.testing.assert_allclose(balance, bank.stored_heat, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"constitutive": "brinsen"}, "constitutive"),
        ({"constitutive": "brinson", "initial_martensite": "cold"}, "initial_martensite"),
        ({"constitutive": "brinson", "modulus_rule": "voigt"}, "modulus_rule"),
        ({"constitutive": "brinson", "pre_strain": -0.01}, "pre_strain"),
        ({"constitutive": "brinson", "install_stress": float("nan")}, "install_stress"),
        ({"constitutive": "liang_rogers", "initial_martensite": "twinned"}, "constitutive"),
        (
            {"constitutive": "brinson", "overrides": {"detwin_finish_stress": np.array([60e6])}},
            "detwin_finish_stress",
        ),
        (
            {"constitutive": "brinson", "overrides": {"m_s": np.array([75.0]), "a_f": 90.0}},
            "a_s",
        ),
    ],
)
def test_bad_inputs_raise_parameter_errors(kwargs: dict[str, object], field: str) -> None:
    with pytest.raises(ParameterError) as err:
        amm.WireBank(amm.WireParams.table_a1(), 1, **kwargs)  # type: ignore[arg-type]
    assert err.value.field == field


def test_detwin_stresses_are_wire_parameters() -> None:
    p = amm.WireParams.table_a1()
    assert (p.detwin_start_stress, p.detwin_finish_stress) == (70e6, 120e6)
    with pytest.raises(ParameterError) as err:
        p.replace(detwin_finish_stress=60e6)
    assert err.value.field == "detwin_finish_stress"
    assert "detwin_start_stress" in err.value.allowed
