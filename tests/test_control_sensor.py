"""Sensor (ADC) model: resolution, noise, sampling instant, counter-based reproducibility."""

import numpy as np
import pytest
from amm.control import SamplingVoltageSensor, counter_normal
from amm.errors import ParameterError


def test_quantisation_and_clipping() -> None:
    s = SamplingVoltageSensor()
    assert s.lsb == pytest.approx(3.3 / 4095)
    ids = np.arange(2)
    v = s.convert(np.array([[1.0, 5.0], [-0.2, 1.0 + 0.4 * s.lsb]]), ids, 0)
    assert v[0, 0] == pytest.approx(1.0, abs=s.lsb / 2)
    assert v[0, 1] == pytest.approx(3.3)  # clipped at full scale
    assert v[1, 0] == 0.0
    assert np.allclose(v / s.lsb, np.round(v / s.lsb))
    amp = SamplingVoltageSensor(gain=2.5)
    assert amp.lsb == pytest.approx(s.lsb / 2.5)
    assert amp.full_scale == pytest.approx(3.3 / 2.5)


def test_noise_statistics_and_reproducibility() -> None:
    ids = np.arange(500)
    z = np.stack([counter_normal(7, ids, 4, k) for k in range(20)])
    assert abs(z.mean()) < 0.03 and z.std() == pytest.approx(1.0, rel=0.03)
    # the same (seed, AMM id, channel, index) gives the same deviate whatever the ensemble
    sub = counter_normal(7, np.array([3, 250]), 4, 5)
    np.testing.assert_array_equal(sub, z[5][[3, 250]])
    assert not np.array_equal(counter_normal(8, ids, 4, 5), z[5])
    s = SamplingVoltageSensor(noise=2e-3, seed=7)
    meas = np.stack([s.convert(np.full((500, 4), 1.2), ids, k) for k in range(20)])
    assert meas.std() == pytest.approx(np.sqrt(2e-3**2 + s.lsb**2 / 12), rel=0.05)


def test_sampling_instant_and_switch_off() -> None:
    s = SamplingVoltageSensor(sample_phase=0.5)
    ids = np.arange(1)
    v, ok = s.sample(
        np.array([[1.0, 1.0, 1.0]]), np.array([[1.1, 1.1, 1.1]]), np.array([[1.0, 0.2, 0.0]]), 1e-3, ids, 0
    )
    assert ok.tolist() == [[True, True, False]]
    assert v[0, 0] == pytest.approx(1.05, abs=s.lsb)  # middle of a full on-time
    assert v[0, 1] == pytest.approx(1.01, abs=s.lsb)  # middle of a 20 % on-time
    assert np.isnan(v[0, 2])  # switch open: no current, no sample


def test_invalid_sensor() -> None:
    with pytest.raises(ParameterError, match="bits"):
        SamplingVoltageSensor(bits=0)
    with pytest.raises(ParameterError, match="sample_phase"):
        SamplingVoltageSensor(sample_phase=1.5)
