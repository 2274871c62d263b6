"""The hold's thermal models on a wire cast in silicone: the steady series resistance (closed
form) against a long run of the core's sheathed bank, the observer's reduced-order cast model
against the core, and the bare path unchanged."""

import amm
import numpy as np
import pytest
from amm import Load
from amm.ankle import AnkleGeometry
from amm.ankle.control import HoldSettings, ThermalObserver, ankle_loop, steady_duty
from amm.control import (
    CastThermalModel,
    OpenLoop,
    SelfSensingHeater,
    TransformationDetector,
    nominal_bias_duty,
    steady_power,
    thermal_resistance,
)
from amm.matrix import AMM

SHEATH = amm.Sheath.ecoflex_00_30()
P = amm.WireParams.table_a1()


def test_series_resistance_is_the_sum_of_contact_shell_and_face():
    r_w, r_c, L = P.diameter / 2, SHEATH.cell_radius, P.length
    shell = np.log(r_c / r_w) / (2 * np.pi * SHEATH.conductivity * L)
    face = 1 / (SHEATH.outer_h * 2 * (25e-3 / 8) * L)  # the sheet's two faces over the wire
    assert thermal_resistance(P, SHEATH) == pytest.approx(shell + face, rel=1e-12)
    bonded = amm.Sheath(r_c, SHEATH.conductivity, SHEATH.density, SHEATH.specific_heat, SHEATH.outer_h,
                        outer_area_ratio=SHEATH.outer_area_ratio, contact_conductance=2000.0)  # fmt: skip
    contact = 1 / (2000.0 * 2 * np.pi * r_w * L)
    assert thermal_resistance(P, bonded) - thermal_resistance(P, SHEATH) == pytest.approx(contact, rel=1e-9)
    assert thermal_resistance(P) == pytest.approx(1 / (P.h0 * np.pi * P.diameter * L), rel=1e-12)


@pytest.mark.parametrize("target", [50.0, 66.5])
def test_cast_bias_duty_against_a_long_run_of_the_core(target):
    """The closed-form duty held for 3000 s (over ten of the sheet's time constants, C R ~ 220 s):
    the simulated steady state obeys the series resistances to 1e-3 K, and the duty brings the
    wire to its target up to the cold-current approximation (the warm wire's higher resistance
    lowers the set current more than it raises the strand's share: a little less power)."""
    a = AMM(n=1, m=1, sheath=SHEATH)
    duty = nominal_bias_duty(a, target)
    bank = a.build(1, load=Load.constant(4.0))
    bank.advance(3000.0, voltage=a.drive.supply_voltage, duty=duty, method="rk4", dt=0.05)
    e0, t0 = np.asarray(bank.energy_electrical)[0].copy(), np.asarray(bank.temperature)[0].copy()
    bank.advance(100.0, voltage=a.drive.supply_voltage, duty=duty, method="rk4", dt=0.05)
    t = np.asarray(bank.temperature)[0]
    assert np.all(bank.status == 0)
    assert np.max(np.abs(t - t0)) < 2e-3  # steady
    power = (np.asarray(bank.energy_electrical)[0] - e0) / 100.0
    rise = power * thermal_resistance(P, SHEATH)
    np.testing.assert_allclose(t - P.ambient_temperature, rise, atol=1e-3)
    # the duty's only approximation: the on-power at the cold resistance
    cold_power = duty * a.cold_current**2 * P.resistance
    assert cold_power == pytest.approx(steady_power(P, SHEATH, target), rel=1e-12)
    shortfall = (target - P.ambient_temperature) * (1 - power / cold_power)
    np.testing.assert_allclose(t, target - shortfall, atol=1e-3)
    assert np.all(np.abs(t - target) < 0.04 * (target - P.ambient_temperature))
    # the bare wire's duty for the same target is another number (the resistances differ by 13 %)
    assert nominal_bias_duty(AMM(n=1, m=1), target) == pytest.approx(
        duty * thermal_resistance(P, SHEATH) / thermal_resistance(P), rel=1e-12
    )


def test_bare_duties_are_the_lumped_balance_bit_for_bit():
    a = AMM()
    t = P.a_s - 5.0
    area = np.pi * P.diameter * P.length
    loss = (P.h0 + P.h2 * t**2) * area * (t - P.ambient_temperature)
    assert nominal_bias_duty(a, t) == float(np.clip(loss / (a.cold_current**2 * P.resistance), 0.0, 1.0))
    g, s = AnkleGeometry(), HoldSettings()
    w = g.wire
    r = w.resistance_per_length * w.length
    i = s.heat_voltage / (g.strands * r + g.lead_resistance + g.sampling_resistance)
    old = float(
        np.clip(w.h0 * np.pi * w.diameter * w.length * (92.7 - w.ambient_temperature) / (i**2 * r), 0, 1)
    )
    assert steady_duty(g, s, 92.7) == old
    assert ThermalObserver(g, s, (1, 2)).cast is None


def _core_step(shells: int, steps: int = 2000) -> list[tuple[float, float]]:
    """The relative error of the model's wire rise against the core's (16 shells) under a constant
    current below A_s, at 10 ms, 30 ms, 0.1 s, 0.3 s, 1 s and 2 s."""
    bank = amm.WireBank(P, 1, load=Load.constant(1.0), sheath=SHEATH)
    model = CastThermalModel(P, SHEATH, 1e-3, (1,), shells=shells)
    out = []
    for k in range(steps):
        e = float(np.asarray(bank.energy_electrical)[0, 0])
        bank.advance(1e-3, current=0.5, method="rk4", dt=1e-4)
        model.advance((float(np.asarray(bank.energy_electrical)[0, 0]) - e) / 1e-3)
        if k + 1 in (10, 30, 100, 300, 1000, 2000):
            core = float(np.asarray(bank.temperature)[0, 0])
            out.append(((k + 1) * 1e-3, (float(model.wire[0]) - core) / (core - P.ambient_temperature)))
    return out


def test_observer_cast_model_against_the_core():
    """6 shells (the observer's): within 4 % of the core's rise at 10 ms and 1 % from 0.1 s on;
    the error falls with the shell count (second order in the shell width)."""
    six = _core_step(6)
    assert abs(six[0][1]) < 0.04
    assert all(abs(e) < 0.01 for t, e in six if t >= 0.1), six
    four, eight = _core_step(4, 10), _core_step(8, 10)
    assert abs(eight[0][1]) < abs(six[0][1]) < abs(four[0][1])
    assert abs(four[0][1]) / abs(eight[0][1]) > 3.0


def test_cast_model_steady_state_is_the_closed_form():
    m = CastThermalModel(P, SHEATH, 1.0, (), shells=3)
    for _ in range(5000):
        m.advance(0.1)
    assert float(m.wire) - P.ambient_temperature == pytest.approx(
        0.1 * thermal_resistance(P, SHEATH), rel=1e-9
    )
    assert float(m.holding_power()) == pytest.approx(0.1, rel=1e-9)


def test_cast_model_rejects_bad_input():
    with pytest.raises(amm.ParameterError, match="period"):
        CastThermalModel(P, SHEATH, 0.0, (1,))
    with pytest.raises(amm.ParameterError, match="shells"):
        CastThermalModel(P, SHEATH, 1e-3, (1,), shells=0)


@pytest.fixture(scope="module")
def observed():
    """One cast set of the ankle heated through its transformation and held at a lower duty,
    open loop, with the observer (calibrated V_min/V_max) and the bare observer beside it."""
    g = AnkleGeometry(sds=1, channels=1, sheath=SHEATH)
    s = HoldSettings()
    masks = (g.channel_mask(1, 1, 0) > 0.5)[None, :]
    volts = s.heat_voltage * masks.astype(float)
    bank = g.bank(1)
    cal_loop = ankle_loop(g, bank.copy(), s)
    heater = SelfSensingHeater(
        masks, TransformationDetector.for_sensor(s.sensor.noise, s.sensor.lsb, window=25)
    )
    heater.reset(masks.shape)
    for _ in range(1500):
        cal_loop.step(heater, supply_voltage=volts)
    det = heater.detector
    assert det.b_found[masks].all()
    v = (np.where(masks, det.v_min, 0.0), np.where(masks, det.v_max, 1.0))
    obs = ThermalObserver(g, s, masks.shape, *v)
    bare = ThermalObserver(g.replace(sheath=None), s, masks.shape, *v)
    loop = ankle_loop(g, bank, s)
    wmask = np.repeat(masks, g.strands, axis=1)
    rows = []
    for k in range(2500):  # 1.2 s at 0.75 (through the transformation), then 1.3 s at 0.3
        out = loop.step(OpenLoop(masks, duty=0.75 if k < 1200 else 0.3), supply_voltage=volts)
        obs.update(out.duty, out.measurement, s.pwm_period)
        bare.update(out.duty, out.measurement, s.pwm_period)
        true = float(np.asarray(bank.temperature)[wmask].max())
        xi = float(np.asarray(bank.martensite_fraction)[wmask].mean())
        rows.append((true, float(obs.estimate[masks][0]), float(bare.estimate[masks][0]), xi))
    return np.array(rows)


def test_observer_error_bound_on_the_cast(observed):
    """From measured signals only, the cast observer stays within 2 K of the core's wire through
    the heating, the transformation (its latent heat read from the sampling voltage) and the lower
    duty; the bare observer's lumped balance on the same signals is hundreds of kelvin off."""
    true, est, bare, xi = observed.T
    assert xi.min() < 0.5 < xi[0]  # the run crosses the transformation
    assert np.max(np.abs(est - true)) < 2.0, np.max(np.abs(est - true))
    assert np.max(np.abs(bare - true)) > 100.0
