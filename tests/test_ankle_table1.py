"""Table 1 / Fig. 7: the angle against the number of driven SDSs (predictions, not fits)."""

import numpy as np
import pytest
from amm import paper
from amm.experiments import ankle as ex


@pytest.fixture(scope="module")
def t1():
    return ex.table1()


def test_rows_1_to_3_within_10_percent_of_paper_simulation(t1):
    sim = np.asarray(paper.TABLE1_SIMULATION_DEG)
    ours = t1.simulation_deg
    # m = 4 is the anchor the moment arm was solved from
    assert ours[3] == pytest.approx(sim[3], abs=0.05)
    rel = np.abs(ours[:3] - sim[:3]) / sim[:3]
    assert np.all(rel < 0.10), rel


def test_monotone_in_m_both_directions(t1):
    assert np.all(np.diff(t1.dorsiflexion_deg) > 3.0)
    assert np.all(np.diff(t1.plantarflexion_deg) > 3.0)


def test_bidirectional_and_similar_magnitudes(t1):
    # both AMMs move the joint by comparable angles (within 10 %)
    assert np.all(t1.plantarflexion_deg > 0.9 * t1.dorsiflexion_deg)
    assert np.all(t1.plantarflexion_deg < 1.1 * t1.dorsiflexion_deg)
    # the trace goes both ways
    k = len(t1.sds)
    assert t1.trace.angle[:k].max() > 0 and t1.trace.angle[k:].min() < 0


def test_angle_returns_on_cooling(t1):
    # after 6 s of cooling the martensite re-forms and the tendons pull the foot back
    final = np.degrees(np.abs(t1.trace.angle[:, -1]))
    peak = np.concatenate([t1.dorsiflexion_deg, t1.plantarflexion_deg])
    assert np.all(final < 0.5 * peak)


def test_figure_and_dict(t1):
    fig = t1.figure()
    assert fig.axes[0].get_xlabel() == "time (s)"
    d = t1.to_dict()
    assert len(d["dorsiflexion_deg"]) == 4


def test_foot_plate_gravity_is_modelled_and_its_arithmetic_holds(t1):
    """The plate's weight is carried at rest by the dorsiflexion tendon; what is left of it acts
    through G (1 - cos theta), which favours the excursion that lifts the plate (report, Table 1)."""
    g = t1.gravity_asymmetry()
    diff = np.asarray(g["simulated_difference_deg"])
    hand = np.asarray(g["second_order_difference_deg"])
    assert np.all(diff > 0)
    np.testing.assert_allclose(diff, hand, rtol=0.15, atol=0.05)
    flat = np.asarray(g["no_gravity_deg"])
    # without gravity the two directions are the same; with it they straddle that value
    assert np.all(t1.plantarflexion_deg < flat) and np.all(flat < t1.dorsiflexion_deg)
    # the extra tendon force costs the dorsiflexion AMM only microns of stroke per SDS
    assert g["elastic_cost_per_sds_mm"] < 0.05
    # no gravity, no asymmetry
    sym = ex.table1(t1.geometry.replace(gravity_torque=0.0), quick=True, gravity_check=False)
    np.testing.assert_allclose(sym.dorsiflexion_deg, sym.plantarflexion_deg, atol=0.02)
    np.testing.assert_allclose(sym.dorsiflexion_deg, flat, atol=0.05)
