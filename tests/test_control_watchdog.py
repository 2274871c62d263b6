"""Watchdog: cut-offs and breach records, switched on and off."""

import amm
import numpy as np
import pytest
from _watchdog_helpers import with_only
from amm import control, paper
from amm.control import ClosedLoop, OpenLoop, SamplingVoltageSensor, Watchdog
from amm.control._watchdog import RESISTANCE_BAND
from amm.matrix import AMM

A = AMM(n=2, m=1)
A_F = A.params.a_f


def _run(watchdog: Watchdog, duration: float = 0.5, supply: float | None = None, n_amms: int = 3):  # type: ignore[no-untyped-def]
    bank = A.build(n_amms, load=amm.Load.constant(1.0), load_scale=np.linspace(2.0, 6.0, n_amms))
    loop = ClosedLoop(A, bank, SamplingVoltageSensor(noise=2e-3, seed=2), watchdog)
    res = loop.run(OpenLoop(True, 1.0), duration, supply_voltage=supply)
    return loop, res


def test_aggressive_open_loop_is_reported_as_overheating_without_watchdog() -> None:
    wd = Watchdog(enforce=False, temperature_limit=A_F + 15.0)
    _, res = _run(wd)
    assert res.peak_temperature.min() > A_F + 15.0
    records = [b for b in wd.breaches() if b.kind == "temperature"]
    assert sorted(b.amm for b in records) == [0, 1, 2]
    for b in records:
        assert b.peak == pytest.approx(res.peak_temperature[b.amm], abs=1.0)
        assert 0.1 < b.first_time < 0.3 and b.duration > 0.1
    # switched off: nothing was cut
    assert np.all(res.duty == 1.0)


def test_temperature_watchdog_prevents_overheating() -> None:
    wd = Watchdog(temperature_limit=A_F + 10.0)
    _, res = _run(wd)
    assert res.peak_temperature.max() < A_F + 15.0
    assert wd.tripped.all()
    kinds = {(b.amm, b.kind) for b in wd.breaches()}
    assert {(i, "temperature") for i in range(3)} <= kinds
    assert np.all(res.duty[-1] == 0.0)


def test_resistance_watchdog_uses_only_measured_voltage() -> None:
    wd = Watchdog(max_on_time=None, current_limit=None, resistance_rise=0.002)
    _, res = _run(wd)
    _, res_off = _run(Watchdog.off())
    assert wd.breached("resistance").all()
    assert res.martensite_fraction[-1].max() < 0.05  # it let the transformation finish
    assert res.peak_temperature.max() < res_off.peak_temperature.min() - 100.0
    assert res.peak_temperature.max() < A_F + 45.0  # coarser than the B detector


def test_on_time_and_current_limits() -> None:
    wd = Watchdog(max_on_time=0.05, resistance_rise=None, current_limit=None)
    _, res = _run(wd)
    first = [b.first_time for b in wd.breaches() if b.kind == "on_time"]
    assert len(first) == 3 and np.allclose(first, 0.05, atol=2e-3)
    assert res.martensite_fraction[-1].min() > 0.99  # cut before the transformation
    # 40 V (the paper's explosive drive) breaks a 1.6 A current limit at once
    wd2 = Watchdog(enforce=False, max_on_time=None, resistance_rise=None, current_limit=1.6)
    _run(wd2, duration=0.01, supply=40.0)
    cur = [b for b in wd2.breaches() if b.kind == "current"]
    assert len(cur) == 3 and cur[0].peak == pytest.approx(40.0 / 12.5, rel=0.02)
    assert cur[0].first_time == pytest.approx(1e-3)


# ----- sensor checks -------------------------------------------------------------------------------
def _checked(watchdog: Watchdog, readings: np.ndarray, duty: float = 0.5, period: float = 1e-3) -> Watchdog:
    """Feed `readings` (samples, channels) of one AMM of the 2 x 1 AMM to `watchdog`."""
    loop = ClosedLoop(A, A.build(1), SamplingVoltageSensor(), watchdog)
    assert loop.watchdog is watchdog
    vs = A.drive.supply_voltage
    for k, v in enumerate(readings):
        watchdog.check(
            (k + 1) * period,
            period,
            np.full((1, 2), duty),
            v[None, :],
            A.drive.sampling_resistance,
            vs,
            None,
            valid=np.ones((1, 2), dtype=bool),
        )
    return watchdog


def _reading(ratio: float) -> float:
    """The sampling voltage of a set at `ratio` times its cold resistance."""
    r0 = A.build(1).channel_resistance[0, 0] + A.build(1).lead_resistance
    rs = A.drive.sampling_resistance
    return A.drive.supply_voltage * rs / (ratio * r0 + rs)


def test_missing_readings_trip_when_they_are_not_isolated() -> None:
    v = np.full((400, 2), _reading(1.0))
    every_10th, every_5th = v.copy(), v.copy()
    every_10th[::10, 0] = np.nan  # leaky count peaks at 1 ms / (1 - e^-0.5) = 2.5 ms < 3 ms
    every_5th[::5, 0] = np.nan  # 1 ms / (1 - e^-0.25) = 4.5 ms > 3 ms
    assert not _checked(with_only(missing_limit=3e-3), every_10th).faulted().any()
    wd = _checked(with_only(missing_limit=3e-3), every_5th)
    assert wd.tripped[0].tolist() == [True, False] and [f.kind for f in wd.faults()] == ["missing"]
    nan = v.copy()
    nan[100:, 1] = np.nan
    wd = _checked(with_only(missing_limit=3e-3), nan)
    assert wd.faults()[0].first_time == pytest.approx(0.104)  # the 4th missing ms passes 3 ms


def test_a_healthy_wire_reads_inside_the_range_band_from_minus_40_to_400_c() -> None:
    """The range check's band (+-25 % of the cold value) must hold every healthy reading. A bare
    Table A1 wire, unloaded, taken from its cold martensite at 25 C down to -40 C, through its
    transformation up to 400 C and back: at the held points its resistance is the closed form of
    docs/model.md (Resistance) against the cold value, `rho/rho_M (1 + alpha (T - T_ref)) (L/L0)^2`
    with `L = L0 (1 - eps_r)` in austenite; the whole sweep reads -15.6 % (austenite at M_s) to
    +4.7 % (martensite at A_s)."""
    p = amm.WireParams.table_a1()
    bank = amm.WireBank(p, n_systems=1, load=amm.Load.constant(0.0))
    cold = float(bank.resistance[0, 0])
    t_ref = p.resistivity_reference_temperature

    def martensite(t: float) -> float:
        return (1 + p.alpha_m * (t - t_ref)) / (1 + p.alpha_m * (p.ambient_temperature - t_ref))

    def austenite(t: float) -> float:
        return p.austenite_resistivity_ratio * (1 - p.eps_r) ** 2 * (1 + p.alpha_a * (t - t_ref)) / (
            1 + p.alpha_m * (p.ambient_temperature - t_ref)
        )

    ratios = []
    for target, closed_form in (
        (-40.0, martensite), (p.a_s, martensite), (400.0, austenite), (p.m_s, austenite), (-40.0, martensite)
    ):
        start = float(bank.temperature[0, 0])
        for t in np.linspace(start, target, 1 + int(abs(target - start)))[1:]:
            bank.advance(0.01, temperature=float(t))
            ratios.append(float(bank.resistance[0, 0]) / cold)
        # 1e-6: the core leaves up to 2e-7 of strain off the closed form's (re-equilibration)
        assert ratios[-1] == pytest.approx(closed_form(target), rel=1e-6), target
    assert min(ratios) == pytest.approx(austenite(p.m_s), rel=1e-6)
    assert max(ratios) == pytest.approx(martensite(p.a_s), rel=1e-6)
    assert 1 - RESISTANCE_BAND < min(ratios) and max(ratios) < 1 + RESISTANCE_BAND


def test_readings_outside_the_circuits_range_trip_at_once() -> None:
    for ratio, trips in ((0.7, True), (0.8, False), (1.2, False), (1.3, True)):
        v = np.full((20, 2), _reading(1.0))
        v[10:, 1] = _reading(ratio)
        wd = _checked(with_only(range_margin=0.25), v)
        assert wd.tripped[0].tolist() == [False, trips], ratio
        if trips:
            (f,) = wd.faults()
            assert f.kind == "out_of_range" and f.first_time == pytest.approx(0.011)
            assert f.peak == pytest.approx(abs(ratio - 1.0), rel=1e-6)


def test_noise_trips_above_its_limit_but_a_smooth_ramp_does_not() -> None:
    rng = np.random.default_rng(0)
    base = np.full((300, 2), _reading(1.0))
    ramp = base + np.arange(300)[:, None] * 2e-3 * np.array([1.0, -1.0])  # 2 mV per ms each way
    assert not _checked(with_only(noise_limit=0.02), ramp).faulted().any()
    quiet = base + 0.01 * rng.standard_normal(base.shape)
    assert not _checked(with_only(noise_limit=0.02), quiet).faulted().any()
    loud = base + 0.03 * rng.standard_normal(base.shape)
    wd = _checked(with_only(noise_limit=0.02), loud)
    assert wd.tripped.all() and {f.kind for f in wd.faults()} == {"noise"}


def test_a_reading_that_does_not_drop_while_the_energy_says_transformed_is_implausible() -> None:
    """Full duty, a constant cold reading: the lower bound of the temperature
    `T(t) = T_inf + (T0 - T_inf) exp(-t / tau)` passes `A_f + margin + L/c` at a closed-form time,
    and the check trips there; a reading that has dropped 2 % is not flagged."""
    wd = _checked(with_only(implausible_margin=10.0), np.full((600, 2), _reading(1.0)), duty=1.0)
    plant = wd.plant
    assert plant is not None
    rw = np.asarray(plant.wire_resistance)[0, 0]
    lead = np.asarray(plant.cold_resistance)[0, 0] - rw
    vs, rs = A.drive.supply_voltage, plant.sampling_resistance
    power = min(vs**2 * f * rw / (f * rw + lead + rs) ** 2 for f in (0.75, 1.0))
    loss = wd.implausible_h_factor * plant.h * plant.surface
    t_inf, tau = plant.ambient + power / loss, plant.heat_capacity / loss
    threshold = plant.a_f + 10.0 + plant.latent_kelvin
    expected = -tau * np.log((t_inf - threshold) / (t_inf - plant.ambient))
    (f,) = {(f.kind, round(f.first_time, 6)) for f in wd.faults()}
    assert f[0] == "implausible" and f[1] == pytest.approx(expected, abs=1e-3)
    dropped = np.full((600, 2), _reading(0.98))
    dropped[:5] = _reading(1.0)
    assert not _checked(with_only(implausible_margin=10.0), dropped, duty=1.0).faulted().any()


@pytest.mark.parametrize("noise", [0.0, 2e-3])
def test_fault_free_holds_never_trip_the_default_watchdog(noise: float) -> None:
    wd = Watchdog()
    r = control.hold(
        A, [0.2, 0.5, 0.8], duration=3.0, watchdog=wd, sensor=SamplingVoltageSensor(noise=noise, seed=1)
    )
    assert wd.breaches() == [] and wd.faults() == [] and not wd.tripped.any()
    # and it did hold: the sets are driven to the end, the wire inside its transformation band
    assert (r.hold.duty[-1][np.broadcast_to(r.controller.mask, r.hold.duty.shape[1:])] > 0).all()
    assert np.all((r.settled_temperature > A.params.a_s - 5.0) & (r.settled_temperature < A_F + 10.0))


@pytest.mark.slow
@pytest.mark.parametrize("noise", [0.0, 2e-3])
def test_the_papers_long_holds_never_trip_the_default_watchdog(noise: float) -> None:
    wd = Watchdog()
    r = control.hold(
        AMM(),
        [0.2, 0.5, 0.8],
        duration=paper.HOLD_S,
        watchdog=wd,
        sensor=SamplingVoltageSensor(noise=noise, seed=1),
    )
    assert wd.breaches() == [] and wd.faults() == [] and not wd.tripped.any()
    assert (r.hold.duty[-1][np.broadcast_to(r.controller.mask, r.hold.duty.shape[1:])] > 0).all()
    assert np.all((r.settled_temperature > A.params.a_s - 5.0) & (r.settled_temperature < A_F + 10.0))
