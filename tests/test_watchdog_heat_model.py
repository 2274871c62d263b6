"""The watchdog's on-time check made physical for a wire cast in silicone
(`Watchdog(overheat_temperature=...)`, `Watchdog.with_heat_model`): its heat model against closed
forms and the core, and both directions on a cast AMM: a stuck-on heater and a heater whose sensor
fails are cut before the wire overheats, and (tests/test_ankle_cast_hold.py, the reproduce's
cast hold) a healthy cast hold is not."""

from __future__ import annotations

import amm
import numpy as np
import pytest
from _watchdog_helpers import ALL_BUT_ON_TIME_OFF
from amm.control import (
    SAFE_TEMPERATURE,
    ClosedLoop,
    JouleHeatModel,
    SamplingVoltageSensor,
    SensorFault,
    Watchdog,
    self_sensing_heating,
    thermal_resistance,
)
from amm.control._thermal import wire_heat_capacity, wire_surface
from amm.errors import ParameterError
from amm.matrix import AMM, DriveElectronics

pytest.importorskip("scipy")  # the cast's heat model

P = amm.WireParams.table_a1()
CAST = amm.Sheath.ecoflex_00_30()
SUPPLY_V = 12.0
PERIOD_S = 0.01


def _cast_loop(watchdog: Watchdog, fault: SensorFault | None = None, n: int = 1) -> ClosedLoop:
    """One set of two strands cast in the paper's Ecoflex sheet, under 4 N, at 12 V."""
    a = AMM(n=1, m=1, strands_per_channel=2, drive=DriveElectronics(supply_voltage=SUPPLY_V), sheath=CAST)
    sensor = SamplingVoltageSensor(noise=2e-3, seed=1, fault=fault)
    return ClosedLoop(a, a.build(n, load=amm.Load.constant(4.0)), sensor, watchdog, method="adaptive")


def _on_power(loop: ClosedLoop, band: float) -> float:
    """Joule power per strand at full duty with the set's wires at `band` times their cold
    resistance (the loop's plant model: call before heating), W."""
    plant = loop.plant_model()
    rw = float(np.asarray(plant.wire_resistance)[0, 0])
    lead = float(np.asarray(plant.cold_resistance)[0, 0]) - rw
    rs = plant.sampling_resistance
    return SUPPLY_V**2 * band * rw / (band * rw + lead + rs) ** 2 / loop.amm.strands_per_channel


def test_bare_heat_model_is_the_leaky_on_time_integral_in_kelvin() -> None:
    """Bare, the model is the lumped wire: its rise is the leaky duty integral of the default
    check (with the wire's own time constant `C / (h0 S)`) times `P / C`, the rise per second of
    full power into a wire that keeps its heat."""
    c = wire_heat_capacity(P)
    tau = c / (P.h0 * wire_surface(P))
    assert tau == pytest.approx(2.0, rel=0.02)  # the default `on_time_tau` is this wire's
    model = JouleHeatModel(P, None, (3,))
    duty = np.array([1.0, 0.3, 0.05])
    power, dt = 4.2, 1e-3
    q = np.zeros(3)
    for k in range(2000):
        d = duty * (k % 7 != 0)  # a few off periods
        model.step(d * power, dt)
        q = q * np.exp(-dt / tau) + d * tau * (1 - np.exp(-dt / tau))
    np.testing.assert_allclose(model.wire - P.ambient_temperature, q * power / c, rtol=1e-12)


def test_cast_heat_model_is_the_observers_network_with_its_steady_state() -> None:
    """Cast, the model is the observer's radial conduction (the same network, stepped exactly):
    step by step equal to `CastThermalModel`, and its steady rise is the power times the series
    thermal resistance of contact, shell and the sheet's face (closed form)."""
    from amm.control import CastThermalModel

    heat, observer = JouleHeatModel(P, CAST, (2,)), CastThermalModel(P, CAST, 1e-3, (2,))
    power = np.array([4.2, 0.7])
    for _ in range(500):
        heat.step(power, 1e-3)
        observer.advance(power)
    np.testing.assert_allclose(heat.wire, observer.wire, rtol=1e-12)
    heat.step(power, 1e5)  # minutes of time constant: 1e5 s is steady
    np.testing.assert_allclose(
        heat.wire - P.ambient_temperature, power * thermal_resistance(P, CAST), rtol=1e-9
    )
    # a step of 0 s changes nothing; a negative one is refused
    before = heat.rise.copy()
    heat.step(power, 0.0)
    assert np.array_equal(heat.rise, before)
    with pytest.raises(ParameterError) as e:
        heat.step(power, -1.0)
    assert e.value.field == "seconds"


def test_stuck_on_heater_on_a_cast_wire_is_cut_before_it_overheats() -> None:
    """A heater stuck at full duty on a cast set. The heat model cuts it when its wire passes
    the overheat temperature: not earlier than the model fed the most power of the range band
    predicts, not later than fed the cold power; the core's wire is then below the limit (the
    model has no latent heat and the band's most power). The bare-wire limit (0.4 s of full
    power) cuts this heater within 0.6 s (and a healthy cast hold too); without a watchdog the
    same drive takes the wire past the limit."""
    wd = Watchdog.with_heat_model(**ALL_BUT_ON_TIME_OFF)
    loop = _cast_loop(wd)
    # the band's most power is at its low end here (the wires are most of the set's resistance)
    earliest = JouleHeatModel(P, CAST, ()).time_to(SAFE_TEMPERATURE, _on_power(loop, 0.75))
    latest = JouleHeatModel(P, CAST, ()).time_to(SAFE_TEMPERATURE, _on_power(loop, 1.0))
    cut = None
    while loop.time < 10.0 and cut is None:
        loop.step(1.0, period=PERIOD_S)
        cut = loop.time if wd.tripped.all() else None
    assert cut is not None
    assert [b.kind for b in wd.breaches()] == ["on_time"] and not wd.faults()
    assert earliest - PERIOD_S <= cut <= latest + PERIOD_S
    assert 1.0 < earliest  # seconds, not the bare wire's fraction of one
    peak = float(np.asarray(loop.bank.peak_temperature).max())
    assert P.a_f < peak < SAFE_TEMPERATURE
    bare_leaky = Watchdog(**ALL_BUT_ON_TIME_OFF)
    loop = _cast_loop(bare_leaky)
    while loop.time < 0.6:
        loop.step(1.0, period=PERIOD_S)
    assert bare_leaky.breached("on_time").all()  # the bare heuristic cuts the cast within 0.6 s
    free = _cast_loop(Watchdog.with_heat_model(enforce=False, **ALL_BUT_ON_TIME_OFF))
    while free.time < 1.5 * latest:
        free.step(1.0, period=PERIOD_S)
    assert float(np.asarray(free.bank.peak_temperature).max()) > SAFE_TEMPERATURE


def test_heat_model_stays_above_the_cast_wire_it_guards() -> None:
    """Recording only, under a duty that heats through the transformation, holds and cools:
    while the set is driven the model (the band's most power, no latent heat) is never below the
    core's wire, and not far above it (the band's extra power and the latent heat); switched off,
    the martensite re-forming releases its latent heat into the wire, which is then warmer than
    the model, by less than that heat."""
    wd = Watchdog.with_heat_model(enforce=False, **ALL_BUT_ON_TIME_OFF)
    loop = _cast_loop(wd)
    latent_kelvin = P.latent_heat / P.specific_heat
    gaps: dict[bool, list[float]] = {True: [], False: []}
    for duty, seconds in ((1.0, 1.5), (0.35, 3.0), (0.0, 2.0)):
        for _ in range(round(seconds / PERIOD_S)):
            loop.step(duty, period=PERIOD_S)
            assert wd.heat_temperature is not None
            gaps[duty > 0].append(float((wd.heat_temperature - loop.channel_temperature()).min()))
    assert 0.0 < min(gaps[True]) and max(gaps[True]) < latent_kelvin
    assert -latent_kelvin < min(gaps[False]) < -1.0  # the re-forming martensite's heat
    assert wd.heat_peak is not None and P.a_f < float(wd.heat_peak.max()) < SAFE_TEMPERATURE
    assert not wd.breaches()


def test_self_sensing_heater_with_a_failed_sensor_is_cut_on_a_cast_wire() -> None:
    """The self-sensing heater runs at full power until it sees point B; with the sensor stuck
    it never does (a runaway), and with every sensor check off only the on-time check is left to
    cut it: it does, before the wire overheats. The run ends two periods after the heat model fed
    the cold power reaches the limit: the cut must have come by then (as for the stuck heater)."""
    wd = Watchdog.with_heat_model(**ALL_BUT_ON_TIME_OFF)
    loop = _cast_loop(wd, SensorFault.stuck_at(0.3, 0.0))
    latest = JouleHeatModel(P, CAST, ()).time_to(SAFE_TEMPERATURE, _on_power(loop, 1.0))
    det, res = self_sensing_heating(loop, np.ones((1, 1), dtype=bool), duration=latest + 2 * PERIOD_S)
    assert not det.b_found.any()
    assert wd.breached("on_time").all() and wd.tripped.all()
    assert P.a_f < float(res.peak_temperature.max()) < SAFE_TEMPERATURE


def test_heat_model_settings_are_checked() -> None:
    with pytest.raises(ParameterError) as e:
        Watchdog(overheat_temperature=150.0)  # and the default max_on_time
    assert e.value.field == "max_on_time"
    with pytest.raises(ParameterError):
        Watchdog(max_on_time=None, overheat_temperature=float("nan"))
    wd = Watchdog.with_heat_model()
    assert wd.max_on_time is None and wd.overheat_temperature == SAFE_TEMPERATURE
    wd.reset(1, 1)
    assert wd.heat_temperature is None
    with pytest.raises(ParameterError) as e:  # no plant model: nothing to model the heat of
        wd.check(1e-3, 1e-3, np.ones((1, 1)), np.full((1, 1), 1.0), 1.0, 12.0, None)
    assert e.value.field == "overheat_temperature"


def test_hold_plan_takes_given_number_sequences() -> None:
    """`select_holds(..., nm=...)` builds the plan on the given `(n, m)` without simulating
    envelopes, and refuses pairs outside the ankle."""
    from amm.ankle import AnkleGeometry
    from amm.ankle.control import select_holds

    g = AnkleGeometry()
    plan = select_holds(g, [10.0, -5.0], [0.0, 0.0], nm=[(2, 3), (1, 1)])
    assert plan.nm == [(2, 3), (1, 1)]
    assert plan.masks.sum(axis=1).tolist() == [6, 1]
    for bad in ([(2, 3)], [(0, 1), (1, 1)], [(1, 1), (1, g.sds + 1)]):
        with pytest.raises(ParameterError) as e:
            select_holds(g, [10.0, -5.0], [0.0, 0.0], nm=bad)
        assert e.value.field == "nm"
