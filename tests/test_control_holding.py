"""PD holding on the duty (eq. 9): steady contraction for 10 s without overheating."""

import numpy as np
import pytest
from amm.control import PDHolder, hold, nominal_bias_duty
from amm.errors import ParameterError
from amm.matrix import AMM, DriveElectronics

#: A 2 ms PWM / control period halves the Python work of the 10 s holds; the 1 ms default is
#: exercised by the slow test below.
FAST = AMM(drive=DriveElectronics(pwm_period=2e-3))


@pytest.fixture(scope="module")
def held():  # type: ignore[no-untyped-def]
    return hold(FAST, eps_c=[0.2, 0.5, 0.8], duration=10.0)


def test_holds_contraction_for_10_s_without_overheating(held) -> None:  # type: ignore[no-untyped-def]
    p = AMM().params
    assert held.hold.time[-1] - held.hold.time[0] == pytest.approx(10.0, abs=0.02)
    # contraction steady within 0.2 mm over the last 5 s, at every eps_c
    assert np.all(held.contraction_band < 0.2e-3)
    # the approach does not overshoot (Fig. 12): the contraction never falls back by more than
    # 0.05 mm, and it is within 15 % of its final value after 4 s
    x = held.hold.displacement[:, :, 0]
    t = held.hold.time - held.hold.time[0]
    assert np.all(np.maximum.accumulate(x, axis=0) - x < 0.05e-3)
    assert np.all(x[np.searchsorted(t, 4.0)] > 0.85 * x[-1])
    assert np.all(held.peak_temperature < p.a_f + 15.0)
    # temperature settles inside the hysteresis, near A_s..A_f, neither cold nor overheated
    assert np.all(held.settled_temperature > p.m_s + 5.0)
    assert np.all(held.settled_temperature < p.a_f + 5.0)


def test_set_point_orders_the_held_contraction(held) -> None:  # type: ignore[no-untyped-def]
    # eq. 9: smaller eps_c -> V_d nearer V_max -> more of the transformation -> more contraction
    c = held.contraction
    assert c[0] > c[1] > c[2] > 1e-3
    full = 4 * 4.0e-3
    assert c[0] < full
    # the contraction fraction follows 1 - eps_c roughly (within 0.15)
    np.testing.assert_allclose(c / full, 1 - np.array([0.2, 0.5, 0.8]), atol=0.15)


def test_tracking_error_is_small_and_steady(held) -> None:  # type: ignore[no-untyped-def]
    assert np.all(np.abs(held.tracking_error) < 0.15)
    assert np.all(held.tracking_std < 0.05)


def test_voltage_approaches_the_reference_from_below(held) -> None:  # type: ignore[no-untyped-def]
    # Fig. 12: no overshoot; the measured voltage rises towards V_d and stays a steady gap under it
    pd = held.controller
    v = np.nanmean(np.where(pd.mask, held.hold.voltage, np.nan), axis=2)  # (samples, amms)
    k = 25  # 0.5 s blocks (records every 10 periods of 2 ms) average out the 2 mV ADC noise
    blocks = v[: v.shape[0] // k * k].reshape(-1, k, v.shape[1]).mean(axis=1)
    gap = blocks - pd.v_desired_per_amm()
    assert np.all(gap < 1e-3), gap.max(axis=0)
    assert np.all(held.tracking_error > 0.0)  # settled below V_d


def test_pd_holder_validates() -> None:
    with pytest.raises(ParameterError, match="eps_c"):
        PDHolder(True, eps_c=1.5, v_min=1.0, v_max=1.2)
    b = nominal_bias_duty(AMM())
    assert 0.0 < b < 0.1


@pytest.mark.slow
def test_hold_at_default_1_ms_period() -> None:
    r = hold(eps_c=[0.3, 0.6], duration=12.0)
    p = AMM().params
    assert np.all(r.contraction_band < 0.3e-3)  # a slow creep of the partly transformed wire
    assert np.all(r.peak_temperature < p.a_f + 15.0)
    assert r.contraction[0] > r.contraction[1]
