"""The ensemble controller: 1,000 AMMs in one loop equal 1,000 separate runs, with as many
core calls as one AMM."""

from typing import Any

import amm
import numpy as np
import pytest
from amm.control import (
    ClosedLoop,
    PDHolder,
    SamplingVoltageSensor,
    SelfSensingHeater,
    TransformationDetector,
    Watchdog,
)
from amm.matrix import AMM

A = AMM(n=2, m=1)
N = 1000
LOADS = np.linspace(1.0, 10.0, N)
DIAMETER = 0.15e-3 * (1.0 + 0.03 * np.sin(np.arange(N)))  # per-AMM scatter of the wire


class CountingBank:
    """Forwards to a WireBank and counts `advance` calls."""

    def __init__(self, bank: Any) -> None:
        self._bank = bank
        self.advance_calls = 0

    def advance(self, *args: Any, **kwargs: Any) -> None:
        self.advance_calls += 1
        self._bank.advance(*args, **kwargs)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._bank, name)


def _bank(ids: np.ndarray) -> CountingBank:
    per_wire = np.repeat(DIAMETER[ids], A.wires)
    return CountingBank(
        A.build(
            ids.size, load=amm.Load.constant(1.0), load_scale=LOADS[ids], overrides={"diameter": per_wire}
        )
    )


def _run(ids: np.ndarray, duration: float = 0.25):  # type: ignore[no-untyped-def]
    bank = _bank(ids)
    sensor = SamplingVoltageSensor(noise=2e-3, seed=11)
    loop = ClosedLoop(A, bank, sensor, Watchdog(temperature_limit=A.params.a_f + 20), amm_ids=ids)  # type: ignore[arg-type]
    det = TransformationDetector.for_sensor(sensor.noise, sensor.lsb)
    res = loop.run(SelfSensingHeater(True, det), duration, record=("duty", "voltage", "temperature"))
    pd = PDHolder(True, eps_c=0.5, v_min=det.v_min, v_max=det.v_max, bias_duty=0.03, channels_per_sds=2)
    res2 = loop.run(pd, 0.1, record=("duty", "voltage"))
    return bank, det, res, res2


@pytest.fixture(scope="module")
def ensemble():  # type: ignore[no-untyped-def]
    return _run(np.arange(N))


def _check_same(ensemble, ids: np.ndarray) -> None:  # type: ignore[no-untyped-def]
    bank, det, res, res2 = ensemble
    b1, d1, r1, s1 = _run(ids)
    for name in ("a_time", "b_time", "b_detected_at", "v_min", "v_max"):
        np.testing.assert_array_equal(getattr(d1, name), getattr(det, name)[ids], err_msg=name)
    np.testing.assert_array_equal(r1.duty, res.duty[:, ids])
    np.testing.assert_array_equal(r1.voltage, res.voltage[:, ids])
    np.testing.assert_array_equal(r1.temperature, res.temperature[:, ids])
    np.testing.assert_array_equal(s1.duty, res2.duty[:, ids])
    np.testing.assert_array_equal(np.asarray(b1.temperature), np.asarray(bank.temperature)[ids])
    assert b1.advance_calls == bank.advance_calls


def test_ensemble_equals_separate_runs_sample(ensemble) -> None:  # type: ignore[no-untyped-def]
    bank, det, _, _ = ensemble
    # one core call per control period, whatever the number of AMMs
    assert bank.advance_calls == round(0.25 / A.drive.pwm_period) + round(0.1 / A.drive.pwm_period)
    assert det.b_found.all()
    # the AMMs differ (loads, diameters), so the check is not trivial
    assert np.unique(det.b_detected_at).size > 10
    for ids in (np.array([0]), np.array([17]), np.array([999]), np.array([3, 500, 998])):
        _check_same(ensemble, ids)


@pytest.mark.slow
def test_ensemble_equals_1000_separate_runs(ensemble) -> None:  # type: ignore[no-untyped-def]
    for k in range(N):
        _check_same(ensemble, np.array([k]))
