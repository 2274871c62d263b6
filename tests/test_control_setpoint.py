"""PDHolder's public set-point (eq. 9): read and move eps_c / V_d per AMM, also while running."""

import amm
import numpy as np
import pytest
from amm.control import (
    ClosedLoop,
    PDHolder,
    SamplingVoltageSensor,
    TransformationDetector,
    Watchdog,
    nominal_bias_duty,
    self_sensing_heating,
)
from amm.errors import ParameterError
from amm.matrix import AMM, DriveElectronics

A = AMM(n=2, m=1, drive=DriveElectronics(pwm_period=2e-3))


def _holder(n_amms: int = 3) -> PDHolder:
    v_min = np.full((n_amms, 2), 1.0)
    v_max = np.full((n_amms, 2), 1.2)
    pd = PDHolder(True, eps_c=0.5, v_min=v_min, v_max=v_max)
    pd.reset((n_amms, 2))
    return pd


def test_read_and_set_eps_c_per_amm() -> None:
    pd = _holder()
    np.testing.assert_allclose(pd.v_desired, 1.1)
    np.testing.assert_allclose(pd.eps_c_per_amm(), 0.5)
    pd.set_eps_c([0.0, 0.25, 1.0])  # one value per AMM
    np.testing.assert_allclose(pd.v_desired_per_amm(), [1.2, 1.15, 1.0])
    np.testing.assert_allclose(pd.eps_c, np.repeat([[0.0], [0.25], [1.0]], 2, axis=1))
    pd.set_eps_c(0.75, amms=[1])  # only AMM 1
    np.testing.assert_allclose(pd.eps_c_per_amm(), [0.0, 0.75, 1.0])
    pd.set_eps_c([[0.1, 0.2]], amms=np.array([True, False, False]))  # per channel of AMM 0
    np.testing.assert_allclose(pd.v_desired[0], [1.18, 1.16])
    # eq. 9 the other way round
    pd.set_v_desired([1.05, 1.1], amms=[0, 2])
    np.testing.assert_allclose(pd.eps_c_per_amm(), [0.75, 0.75, 0.5])
    # the property setter is the same operation
    pd.eps_c = 0.4
    np.testing.assert_allclose(pd.v_desired, 1.12)


def test_set_point_errors_are_clear() -> None:
    pd = _holder()
    with pytest.raises(ParameterError, match="eps_c"):
        pd.set_eps_c(1.5)
    with pytest.raises(ParameterError, match="one per AMM"):
        pd.set_eps_c([0.1, 0.2])
    with pytest.raises(ParameterError, match="amms"):
        pd.set_eps_c(0.2, amms=[3])
    with pytest.raises(ParameterError, match="v_desired"):
        pd.set_v_desired(np.nan)
    with pytest.raises(ParameterError, match="probe_duty"):
        pd.probe_duty = 1.5
    fresh = PDHolder(True, eps_c=0.5, v_min=1.0, v_max=1.2)
    with pytest.raises(ParameterError, match="reset"):
        fresh.set_eps_c(0.3)
    fresh.eps_c = 0.3  # before reset: stored, used by reset
    fresh.reset((2, 2))
    np.testing.assert_allclose(fresh.v_desired, 1.14)


def _calibrated_loop(n_amms: int):  # type: ignore[no-untyped-def]
    bank = A.build(n_amms, load=amm.Load.constant(4.0))
    sensor = SamplingVoltageSensor(noise=2e-3, seed=5)
    loop = ClosedLoop(A, bank, sensor, Watchdog.off())
    cal, _ = self_sensing_heating(loop, True, 0.3)
    bank.advance(3.0, method="adaptive")
    pd = PDHolder(
        True,
        eps_c=0.8,
        v_min=cal.v_min,
        v_max=cal.v_max,
        bias_duty=nominal_bias_duty(A),
        heat_duty=0.25,
        detector=TransformationDetector.for_sensor(sensor.noise, sensor.lsb),
        channels_per_sds=A.n,
    )
    return loop, pd


def test_outer_loop_moves_one_amms_set_point_while_running() -> None:
    switch_at = 3.0

    def supervisor(loop: ClosedLoop, t: float, meas: object) -> None:
        if abs(t - start - switch_at) < 1e-9:
            pd.set_eps_c(0.3, amms=[1])

    loop, pd = _calibrated_loop(2)
    start = float(loop.bank.time[0])
    res = loop.run(pd, 6.0, record=("displacement",), record_every=5, supervisor=supervisor)
    x = res.displacement[:, :, 0]
    t = res.time - start
    before = x[np.searchsorted(t, switch_at) - 1]
    # AMM 1 was moved towards V_max (more of the transformation): it contracts further (the
    # other way needs cooling below the hysteresis, as the ankle's loop does); AMM 0 keeps its hold
    assert x[-1, 1] > before[1] + 1e-3
    assert abs(x[-1, 0] - before[0]) < 0.2e-3
    np.testing.assert_allclose(pd.eps_c_per_amm(), [0.8, 0.3])
    # AMM 0 is exactly what it would have been without the outer loop
    loop2, pd2 = _calibrated_loop(2)
    res2 = loop2.run(pd2, 6.0, record=("displacement",), record_every=5)
    np.testing.assert_array_equal(res2.displacement[:, 0], res.displacement[:, 0])
    with pytest.raises(ParameterError, match="supervisor_every"):
        loop2.run(pd2, 0.01, supervisor=supervisor, supervisor_every=0)
