"""Fig. 8: blocked-joint torque against the number of wire sets."""

import numpy as np
import pytest
from amm import paper
from amm.experiments import ankle as ex


@pytest.fixture(scope="module")
def tq():
    return ex.torque(quick=True)


def test_non_explosive_torque_increases_with_n(tq):
    assert np.all(np.diff(tq.non_explosive_Nm) > 0)
    assert np.all(tq.non_explosive_Nm > 0.1)


def test_explosive_torque_is_bounded_by_wire_strength(tq):
    # the blocked chain cannot pull more than the bearing-capacity-limited strands allow
    # (generously: twice the 12 N bearing capacity per strand)
    g = tq.geometry
    limit = g.moment_arm * 2 * paper.BEARING_CAPACITY_N * g.strands * np.asarray(tq.n)
    assert np.all(tq.explosive_Nm < limit)
    # and is far below the published values, which need GPa stresses
    assert np.all(tq.explosive_Nm < 0.5 * np.asarray(paper.EXPLOSIVE_TORQUE_NM))


def test_implied_stresses_of_the_paper_exceed_niti_strength(tq):
    for row in tq.implied():
        assert row["stress_per_wire_GPa"] > 2.0  # NiTi breaks at about 1-1.9 GPa
    # the stated arithmetic: 16.18 N m at r gives T/r over 8 strands
    last = tq.implied()[-1]
    assert last["chain_force_N"] == pytest.approx(16.18 / tq.geometry.moment_arm)
    assert last["wires"] == 8


def test_explosive_pulse_is_hotter_than_non_explosive(tq):
    assert np.all(tq.peak_temperature_explosive > tq.peak_temperature_non_explosive)
