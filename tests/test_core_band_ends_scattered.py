"""The band-end invariant (docs/physics.md, Events) on scattered ensembles of thousands of wires,
for both laws, bare and cast, fixed-step and adaptive, under drawn drives and loads: no wire ever
contracts beyond its recoverable strain, and the phase fractions stay in [0, 1].

- ``liang_rogers``: SDSs in series (one wire each, so no load moves between wires, where the
  rate form's elastic drift is the documented exception): contraction <= eps_r L0.
- ``brinson``: parallel wires trading the load are fine (the law is total): a wire's length is
  never below ``L_A (1 + sigma/E_A)``, so its contraction from the installed ``L0`` is at most
  ``L0 - L_A (1 + sigma/E_A)``, with ``L_A = L0/(1 + eps_L + sigma_0/E_M)`` for a detwinned wire
  installed at ``sigma_0``; that is ``eps_L L_A`` plus the elastic recovery.
"""

from __future__ import annotations

import amm
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

P = amm.WireParams.table_a1()
INSTALL = 20e6


def _scatter(rng: np.random.Generator, n_wires: int, brinson: bool) -> dict[str, np.ndarray]:
    shift = rng.normal(0.0, 4.0, n_wires)
    out = {
        "a_s": P.a_s + shift, "a_f": P.a_f + shift + rng.uniform(-1.0, 1.0, n_wires),
        "m_s": P.m_s + shift, "m_f": P.m_f + shift,
        "diameter": P.diameter * (1.0 + rng.normal(0.0, 0.03, n_wires)),
        "h0": P.h0 * (1.0 + rng.normal(0.0, 0.1, n_wires)),
        "c_a": P.c_a * (1.0 + rng.normal(0.0, 0.05, n_wires)),
    }
    if brinson:
        start = P.detwin_start_stress * (1.0 + rng.normal(0.0, 0.1, n_wires))
        out["detwin_start_stress"] = start
        out["detwin_finish_stress"] = start + (P.detwin_finish_stress - P.detwin_start_stress) * rng.uniform(
            0.7, 1.3, n_wires)
    return out


def _load(spring: bool, newtons: float) -> amm.Load:
    if spring:
        return amm.Load.bias_spring(100.0 * newtons, preload=0.2 * newtons)
    return amm.Load.constant(newtons)


def _run(bank: amm.WireBank, rng: np.random.Generator, amps: float, solver: str | float,
         check: object) -> None:
    """Heat with scattered currents, cool, re-heat part way; ``check`` after every call."""
    n, w = bank.n_systems, bank.wires_per_system
    kw = {"method": "adaptive", "rtol": 1e-5, "atol": 1e-5} if solver == "adaptive" else {"dt": solver}
    drive = amps * rng.uniform(0.6, 1.4, (n, bank.channels_per_system))
    for duration, scale in ((0.15, 1.0), (0.1, 1.0), (0.15, 0.0), (0.1, 0.7)):
        bank.advance(duration, current=drive * scale, **kw)  # type: ignore[arg-type]
        assert (bank.status == 0).all()
        assert w == bank.martensite_fraction.shape[1]
        for a in (bank.martensite_fraction, bank.detwinned_fraction, bank.twinned_fraction):
            assert np.isfinite(a).all() and (a >= 0.0).all() and (a <= 1.0).all()
        check(bank)  # type: ignore[operator]


solvers = st.sampled_from(["adaptive", 2e-4, 5e-5])
#: Mean current per channel, A, scattered by 0.6..1.4 per channel: up to 2.24 A, about 900 C at the
#: end of `_run`'s pulses; 2.8 A takes a wire past the core's 1310 C guard (status 4), where no
#: invariant of the band is asked.
amps = st.floats(0.8, 1.6)


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), spring=st.booleans(), newtons=st.floats(0.5, 12.0),
       amps=amps, solver=solvers, cast=st.booleans())
def test_liang_rogers_ensembles_never_contract_beyond_eps_r_l0(seed: int, spring: bool, newtons: float,
                                                                amps: float, solver: str | float,
                                                                cast: bool) -> None:
    """4,000 scattered wires bare (1,000 systems of 4 SDSs in series), or 1,000 cast in Ecoflex
    (8 shells): no wire's or SDS's contraction beyond eps_r L0 (to rounding) after any call."""
    rng = np.random.default_rng(seed)
    n = 250 if cast else 1000
    load = _load(spring, newtons)
    bank = amm.WireBank(P, n, sds_per_chain=4, load=load, overrides=_scatter(rng, 4 * n, False),
                        sheath=amm.Sheath.ecoflex_00_30(shells=8) if cast else None)
    bound = P.eps_r * P.length * (1.0 + 1e-12)
    reached = []

    def check(b: amm.WireBank) -> None:
        assert b.contraction.max() <= bound
        assert b.sds_contraction.max() <= bound
        reached.append(float((b.martensite_fraction == 0.0).mean()))

    _run(bank, rng, amps * (0.5 if cast else 1.0), solver, check)
    assert max(reached) > 0.0 or cast  # the bare drive carried wires through their band end


def _brinson_ensemble(seed: int, n: int, spring: bool, newtons: float, amps: float, solver: str | float,
                      cast: bool) -> None:
    rng = np.random.default_rng(seed)
    load = _load(spring, newtons)
    bank = amm.WireBank(P, n, sds_per_chain=2, channels_per_sds=2, load=load,
                        overrides=_scatter(rng, 4 * n, True), constitutive="brinson",
                        install_stress=INSTALL,
                        sheath=amm.Sheath.ecoflex_00_30(shells=8) if cast else None)
    l_a = P.length / (1.0 + P.eps_r + INSTALL / P.e_m)

    def check(b: amm.WireBank) -> None:
        limit = P.length - l_a * (1.0 + b.stress / P.e_a)
        assert (b.contraction <= limit + 1e-15).all()
        assert (b.detwinned_fraction + b.twinned_fraction <= 1.0 + 1e-12).all()

    _run(bank, rng, amps * (0.5 if cast else 1.0), solver, check)


brinson_cases = {
    "seed": st.integers(0, 2**32 - 1), "spring": st.booleans(), "newtons": st.floats(0.5, 12.0),
    "amps": amps, "solver": solvers, "cast": st.booleans(),
}


@settings(max_examples=2, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(**brinson_cases)
def test_brinson_ensembles_never_contract_beyond_their_recoverable_strain(seed: int, spring: bool,
                                                                         newtons: float, amps: float,
                                                                         solver: str | float,
                                                                         cast: bool) -> None:
    """128 scattered wires (32 systems, 2 SDSs of 2 parallel wires that trade the load), bare or
    cast (8 shells): every wire at least ``L_A (1 + sigma/E_A)`` long, the fractions in [0, 1]
    with xi_S + xi_T <= 1, after every call. (The brinson step is scalar: the thousands are the
    slow test below.)"""
    _brinson_ensemble(seed, 32, spring, newtons, amps, solver, cast)


@pytest.mark.slow
@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(**brinson_cases)
def test_brinson_thousands_of_wires_never_contract_beyond_their_recoverable_strain(
        seed: int, spring: bool, newtons: float, amps: float, solver: str | float, cast: bool) -> None:
    """The same on 2,000 wires (500 systems)."""
    _brinson_ensemble(seed, 500, spring, newtons, amps, solver, cast)
