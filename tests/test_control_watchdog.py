"""Watchdog: cut-offs and breach records, switched on and off."""

import amm
import numpy as np
import pytest
from amm.control import ClosedLoop, OpenLoop, SamplingVoltageSensor, Watchdog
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
