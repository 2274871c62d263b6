"""The thermocouple's bead as a sensor model (`amm.reproduce.cast`): its first-order lag against
closed-form responses, its convergence in the record step, its time constant, and what it does to
a cast pulse's reading."""

import amm
import numpy as np
import pytest
from amm.reproduce.cast import TYPE_T_HEAT_CAPACITY, Thermocouple, awg_diameter, first_order_lag

TAU = 0.023


def test_lag_is_exact_on_a_ramp_sampled_unevenly():
    """u = a t from equilibrium: y = a (t - tau (1 - e^(-t/tau))), whatever the record steps
    (the update is exact for a signal linear between records)."""
    rng = np.random.default_rng(7)
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(1e-4, 3e-2, 400))])
    a = 250.0
    y = first_order_lag(t, a * t, TAU)
    exact = a * (t - TAU * (1.0 - np.exp(-t / TAU)))
    assert np.max(np.abs(y - exact)) < 1e-10 * a * t[-1]
    # the steady offset of a ramp is the rate times tau
    assert y[-1] - a * t[-1] == pytest.approx(-a * TAU, rel=1e-9)


@pytest.mark.parametrize("rise", [1e-3, 1e-6])
def test_step_response_is_the_closed_form(rise):
    """A unit step rising over `rise` s, then held: after the rise the bead follows
    1 - (tau / rise)(e^(rise/tau) - 1) e^(-t/tau) exactly, which tends to the ideal step's
    1 - e^(-t/tau); 63.2 % of the step is reached one tau after it."""
    t = np.concatenate([[0.0, rise], np.linspace(rise, 10 * TAU, 2001)[1:]])
    u = np.minimum(t / rise, 1.0)
    y = first_order_lag(t, u, TAU)
    after = t >= rise
    exact = 1.0 - TAU / rise * np.expm1(rise / TAU) * np.exp(-t[after] / TAU)
    assert np.max(np.abs(y[after] - exact)) < 1e-12
    ideal = 1.0 - np.exp(-(t[after] - rise / 2) / TAU)
    assert np.max(np.abs(y[after] - ideal)) < (rise / TAU) ** 2 / 20 + 1e-12  # x^2 / 24 to leading order
    k = int(np.argmax(y >= 1.0 - np.exp(-1.0)))
    assert t[k] - rise / 2 == pytest.approx(TAU, abs=(t[1 + 1] - t[1]) + rise)


def test_sine_response_converges_second_order_in_the_record_step():
    """A sine sampled every h: the lag's steady amplitude and phase approach 1/sqrt(1 + (w tau)^2)
    and -atan(w tau), the error (the signal's curvature between records) falling 4x per halving."""
    w = 2 * np.pi * 10.0
    errors = []
    for h in (4e-3, 2e-3, 1e-3):
        t = np.arange(0.0, 1.0 + h / 2, h)
        y = first_order_lag(t, np.sin(w * t), TAU)
        exact_ss = np.sin(w * t - np.arctan(w * TAU)) / np.hypot(1.0, w * TAU)
        late = t > 0.5  # the transient (e^(-t/tau)) gone
        errors.append(np.max(np.abs(y[late] - exact_ss[late])))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((ratios > 3.6) & (ratios < 4.4)), (errors, ratios)
    assert errors[-1] < 1e-3


def test_lag_runs_along_the_last_axis_and_zero_tau_is_the_signal():
    t = np.linspace(0.0, 0.2, 51)
    u = np.stack([np.sin(30 * t), 20.0 + 50.0 * t])
    y = first_order_lag(t, u, TAU)
    for row in range(2):
        assert np.array_equal(y[row], first_order_lag(t, u[row], TAU))
    assert np.array_equal(first_order_lag(t, u, 0.0), u)


def test_time_constant_of_the_papers_bead_in_ecoflex():
    """A 36 AWG bead (0.127 mm) of type T's rho c (3.43 MJ/(m3 K)) in Ecoflex 00-30
    (k = 0.2 W/(m K)): tau = rho c d^2 / (12 k) = 23.1 ms; the energy balance of the lumped sphere
    rho c (pi d^3 / 6) dT/dt = 2 pi k d (T_s - T) gives the same; tau scales with d^2 / k."""
    tc = Thermocouple()
    k = amm.Sheath.ecoflex_00_30().conductivity
    d = awg_diameter(36)
    assert tc.bead_diameter == pytest.approx(0.127e-3, rel=1e-6)
    assert TYPE_T_HEAT_CAPACITY == pytest.approx(3.432e6, rel=1e-3)
    tau = tc.time_constant(k)
    assert tau == pytest.approx(TYPE_T_HEAT_CAPACITY * np.pi * d**3 / 6 / (2 * np.pi * k * d), rel=1e-12)
    assert tau == pytest.approx(0.02307, abs=5e-5)
    big = Thermocouple(bead_diameter=2 * d, span=2 * d)
    assert big.time_constant(k) == pytest.approx(4 * tau, rel=1e-12)
    assert tc.time_constant(2 * k) == pytest.approx(tau / 2, rel=1e-12)


def test_bead_refuses_what_it_cannot_be():
    with pytest.raises(amm.ParameterError, match="bead_diameter") as e:
        Thermocouple(bead_diameter=0.0)
    assert e.value.field == "bead_diameter"
    with pytest.raises(amm.ParameterError, match="bead_heat_capacity"):
        Thermocouple(bead_heat_capacity=float("nan"))
    with pytest.raises(amm.ParameterError, match="conductivity"):
        Thermocouple().time_constant(-0.2)
    with pytest.raises(amm.ParameterError, match="tau"):
        first_order_lag([0.0, 1.0], [0.0, 1.0], -1.0)
    with pytest.raises(amm.ParameterError, match="time"):
        first_order_lag([0.0, 0.0, 1.0], [0.0, 1.0, 2.0], TAU)
    with pytest.raises(amm.ParameterError, match="time"):
        first_order_lag([0.0, 1.0], [0.0, 1.0, 2.0], TAU)
