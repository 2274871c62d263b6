"""The AMM figures as code: data and figures, with the paper's headline numbers."""

import numpy as np
import pytest
from amm.experiments import matrix as ex
from amm.matrix import AMM, DriveElectronics


def test_fig2_sds_contracts_about_4_mm() -> None:
    r = ex.fig2_sds_contraction()
    assert r.data["contraction"] == pytest.approx(4.0e-3, rel=0.05)
    assert 0.03 < r.data["start_time"] < r.data["finish_time"] < 0.15
    assert r.figure.axes


def test_fig4_recoverable_up_to_about_12_n() -> None:
    r = ex.fig4_bearing_capacity(loads=[2.0, 6.0, 10.0, 11.5, 14.0, 18.0, 22.0])
    stroke, change = r.data["stroke"], r.data["length_change"]
    assert np.all(stroke[:4] > 3.8e-3)
    assert np.all(np.abs(change[1:4]) < 0.1e-3)  # recoverable: same length after the cycle
    assert stroke[4] < 0.6 * stroke[0] and stroke[-1] < 0.2e-3
    assert np.all(change[4:] > 1.0e-3)  # unrecoverable: longer after the cycle


def test_fig5_gradients_in_force_and_displacement() -> None:
    r = ex.fig5_series_parallel(loads=[1.0, 10.0, 20.0, 30.0])
    s = r.data["stroke"]  # (n, m, loads)
    assert s.shape == (3, 4, 4)
    # displacement gradient with sections in series
    np.testing.assert_allclose(s[:, :, 0] / s[:, :1, 0], np.broadcast_to([1, 2, 3, 4], (3, 4)), rtol=0.02)
    # force gradient with wires in parallel: at 20 N one wire has lost its stroke, three have not
    assert s[0, 0, 2] < 0.3 * s[0, 0, 0] and s[2, 0, 2] > 3.5e-3


def test_fig9_points_a_and_b() -> None:
    r = ex.fig9_self_sensing()
    d = r.data
    assert d["time"][-1] == pytest.approx(0.8)
    assert abs(d["a_time"] - d["true_start"]) < 0.006
    assert abs(d["b_time"] - d["true_finish"]) < 0.006
    ratio = d["resistance_ratio"]
    # resistance rises, falls through the transformation by >10 %, then rises again
    k_max, k_min = int(np.argmax(ratio[:300])), int(np.argmin(ratio))
    assert k_max < k_min < len(ratio) - 1
    assert ratio[k_max] - ratio[k_min] > 0.1 and ratio[-1] > ratio[k_min]
    assert d["v_max"] > d["v_min"]


def test_fig10_selection_matches_paper_examples() -> None:
    r = ex.fig10_envelope()
    assert r.data["selection"][0] == (1, 4)  # constant load, like point A
    assert r.data["selection"][1] == (3, 3)  # linear load, like point B
    assert r.figure.axes[0].get_xlabel() == "load (N)"


def test_fig12_holding_short() -> None:
    r = ex.fig12_holding(duration=3.0, amm=AMM(drive=DriveElectronics(pwm_period=2e-3)))
    d = r.data
    assert d["peak_temperature"] < d["a_f"] + 15.0
    assert 0.0 < d["tracking_error"] < 0.2
    # Fig. 12: the voltage rises towards V_d and stays a steady gap below it (no overshoot)
    gap = d["v_desired"] - np.nanmean(d["voltage"][-20:])
    assert 0.0 < gap < 0.035
