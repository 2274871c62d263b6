"""Fig. 13 / Fig. 15: holding set-points for 10 s under load with the outer angle loop."""

import amm
import numpy as np
import pytest
from amm import paper
from amm.ankle import AnkleGeometry
from amm.ankle.control import AnkleEnvelope, select_nm
from amm.experiments import ankle as ex


@pytest.fixture(scope="module")
def hold():
    return ex.holding(setpoint_deg=20.0, hold_s=paper.HOLD_S)


def test_angle_within_one_degree_for_ten_seconds_under_each_load(hold):
    h = hold.hold
    assert h.hold_s == paper.HOLD_S
    assert np.all(h.hold_error_deg() <= 1.0), h.hold_error_deg()
    assert sorted(set(h.load_Nm.tolist())) == sorted(paper.HOLD_LOADS_NM)


def test_peak_temperature_below_af_plus_15(hold):
    a_f = hold.geometry.wire.a_f
    assert np.all(hold.hold.peak_temperature < a_f + 15.0), hold.hold.peak_temperature


def test_temperature_settles_near_af(hold):
    # Fig. 15: the held wire sits near the austenite finish temperature
    t = hold.hold.hold_temperature()
    assert np.all(np.abs(t - hold.geometry.wire.a_f) < 15.0), t


def test_bidirectional_hold(hold):
    h = hold.hold
    neg = h.setpoint_deg < 0
    assert neg.any()
    assert np.all(h.mean_angle_deg()[neg] < -19.0)


def test_heavier_load_smaller_angle_at_same_drive(hold):
    a = hold.same_drive_angle_deg
    assert np.all(np.diff(a) < 0), a


def test_heavier_load_needs_more_wire_sets(hold):
    h = hold.hold
    dorsi = h.setpoint_deg > 0
    n = h.n[dorsi][np.argsort(h.load_Nm[dorsi])]
    assert np.all(np.diff(n) >= 0) and n[-1] > n[0]


def test_selection_rejects_impossible_demands():
    g = AnkleGeometry()
    env = AnkleEnvelope.compute(g, [0.0])
    with pytest.raises(amm.SelectionError, match="angle beyond"):
        select_nm(g, 45.0, 0.0, env)
    with pytest.raises(amm.SelectionError, match="force beyond"):
        select_nm(g, 10.0, 2.0, env)


@pytest.fixture(scope="module")
def noisy_hold():
    from amm.ankle.control import HoldSettings, hold_angles
    from amm.control import SamplingVoltageSensor

    g = AnkleGeometry()
    s = HoldSettings(sensor=SamplingVoltageSensor(noise=2e-3, seed=1))
    return hold_angles(g, [20.0, 20.0, 20.0, -20.0], [0.0, 0.15, 0.3, 0.0], hold_s=10.0, settings=s)


@pytest.mark.slow
def test_holding_under_adc_noise_does_not_overheat(noisy_hold):
    r = noisy_hold
    assert np.all(r.peak_temperature < AnkleGeometry().wire.a_f + 15.0)
    light = r.load_Nm < 0.3
    assert np.all(r.hold_error_deg()[light] < 1.0)
    assert np.all(np.abs(r.mean_angle_deg() - r.setpoint_deg)[light] < 1.0)


@pytest.mark.slow
def test_holding_heaviest_load_under_adc_noise(noisy_hold):
    r = noisy_hold
    heavy = r.load_Nm == 0.3
    assert np.all(r.hold_error_deg()[heavy] < 1.0)
