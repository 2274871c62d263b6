"""The closed-loop runner: PWM modes, sampling while the switch is on, argument checks."""

import amm
import numpy as np
import pytest
from amm.control import ClosedLoop, OpenLoop, SamplingVoltageSensor
from amm.errors import ParameterError
from amm.matrix import AMM, DriveElectronics


def _heat(pwm: str, duty: float = 0.3, duration: float = 0.4):  # type: ignore[no-untyped-def]
    a = AMM(n=1, m=1, drive=DriveElectronics(pwm=pwm))  # type: ignore[arg-type]
    loop = ClosedLoop(a, a.build(1, load=amm.Load.constant(2.0)), SamplingVoltageSensor())
    return loop.run(OpenLoop(True, duty), duration)


def test_resolved_and_averaged_pwm_agree() -> None:
    avg, res = _heat("averaged"), _heat("resolved")
    # 1 ms period against a ~2 s thermal time constant: the same heating
    np.testing.assert_allclose(res.temperature, avg.temperature, atol=1.0)
    np.testing.assert_allclose(res.voltage, avg.voltage, atol=8e-3)
    assert np.abs(res.voltage - avg.voltage).mean() < 2e-3
    assert avg.temperature[-1].max() > 60.0  # it did heat


def test_no_sample_while_switch_is_open() -> None:
    r = _heat("averaged", duty=0.0, duration=0.01)
    assert np.isnan(r.voltage).all()
    assert np.all(r.temperature == pytest.approx(25.0, abs=0.01))


def test_runner_checks_arguments_and_continues_in_time() -> None:
    a = AMM(n=1, m=1)
    bank = a.build(2, load=amm.Load.constant(2.0))
    with pytest.raises(ParameterError, match="amm_ids"):
        ClosedLoop(a, bank, amm_ids=np.arange(3))
    loop = ClosedLoop(a, bank)
    with pytest.raises(ParameterError, match="record"):
        loop.run(OpenLoop(), 0.01, record=("nonsense",))
    r1 = loop.run(OpenLoop(True, 0.5), 0.02)
    r2 = loop.run(OpenLoop(True, 0.5), 0.02)
    assert r1.time[-1] == pytest.approx(0.02) and r2.time[0] == pytest.approx(0.021)
    assert r2.periods == 20 and r1.duty.shape == (20, 2, 1)
