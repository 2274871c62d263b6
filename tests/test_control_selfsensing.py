"""Self-sensing heating: points A and B against the simulated transformation (Fig. 9)."""

import amm
import numpy as np
import pytest
from amm.control import (
    ClosedLoop,
    SamplingVoltageSensor,
    TransformationDetector,
    Watchdog,
    self_sensing_heating,
)
from amm.matrix import AMM


def _true_start_finish(res):  # type: ignore[no-untyped-def]
    xi = res.martensite_fraction
    t = res.time
    start = t[np.argmax(xi < 0.999, axis=0)]
    finish = t[np.argmax(xi < 0.01, axis=0)]
    return start, finish


@pytest.mark.parametrize("noise", [0.0, 2e-3, 4e-3])
def test_points_a_and_b_match_true_transformation(noise: float) -> None:
    a = AMM(n=2, m=2)
    n_amms = 6
    loads = np.linspace(2.0, 12.0, n_amms)
    bank = a.build(n_amms, load=amm.Load.constant(1.0), load_scale=loads)
    sensor = SamplingVoltageSensor(noise=noise, seed=3)
    loop = ClosedLoop(a, bank, sensor, Watchdog.off())
    det, res = self_sensing_heating(loop, True, 0.35, supply_voltage=12.0, cut_at_b=False)
    start, finish = _true_start_finish(res)
    assert det.b_found.all()
    assert np.abs(det.a_time - start).max() <= 0.006 + 1e-9
    assert np.abs(det.b_time - finish).max() <= 0.006 + 1e-9
    # heating would be cut within a few ms after the true finish, never before it
    lag = det.b_detected_at - finish
    assert lag.min() >= 0.0 and lag.max() <= 0.010 + 1e-9
    assert np.all(det.v_max > det.v_min)


def test_cut_at_b_stops_heating_before_overheating() -> None:
    a = AMM()
    bank = a.build(2, load=amm.Load.constant(4.0))
    loop = ClosedLoop(a, bank, SamplingVoltageSensor(noise=2e-3, seed=1), Watchdog.off())
    det, res = self_sensing_heating(loop, a.selection_mask(4, 4), 0.4)
    assert det.b_found.all()
    # fully transformed, then switched off: no overheating
    assert res.martensite_fraction[-1].max() < 0.05
    assert res.peak_temperature.max() < a.params.a_f + 15.0
    after = res.time[:, None, None] > det.b_detected_at[None] + 1e-9
    assert np.all(res.duty[after] == 0.0)
    # without the cut, the same drive overheats far past A_f + 15
    bank2 = a.build(2, load=amm.Load.constant(4.0))
    loop2 = ClosedLoop(a, bank2, SamplingVoltageSensor(noise=2e-3, seed=1), Watchdog.off())
    _, res2 = self_sensing_heating(loop2, True, 0.4, cut_at_b=False)
    assert res2.peak_temperature.min() > a.params.a_f + 50.0


def test_detector_ignores_noise_on_monotone_signal() -> None:
    det = TransformationDetector.for_sensor(noise=3e-3, lsb=3.3 / 4095)
    rng = np.random.default_rng(0)
    t = np.arange(400) * 1e-3
    v = 1.2 - 0.5 * t[:, None] + 3e-3 * rng.standard_normal((400, 200))
    for k in range(400):
        det.update(float(t[k]), v[k])
    assert not det.a_found.any()


def test_detector_on_synthetic_minimum_and_maximum() -> None:
    det = TransformationDetector.for_sensor(noise=2e-3, lsb=3.3 / 4095)
    rng = np.random.default_rng(1)
    t = np.arange(300) * 1e-3
    # falls to a minimum at 100 ms, rises steeply to a kink at 160 ms, then falls slowly
    base = np.where(t < 0.1, 1.0 - 0.5 * t, 0.95 + 2.5 * (t - 0.1))
    base = np.where(t > 0.16, 0.95 + 2.5 * 0.06 - 0.15 * (t - 0.16), base)
    v = base[:, None] + 2e-3 * rng.standard_normal((300, 50))
    for k in range(300):
        det.update(float(t[k]), v[k])
    assert det.b_found.all()
    assert np.abs(det.a_time - 0.1).max() <= 0.006 + 1e-9
    assert np.abs(det.b_time - 0.16).max() <= 0.005 + 1e-9
