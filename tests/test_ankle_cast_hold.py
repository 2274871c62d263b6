"""Fig. 13 / Fig. 15 on the ankle cast in silicone: the eq. 9 hold with the cast-aware observer
and feed-forward holds the angle under load, and the thermocouple reads below the wire."""

import amm
import numpy as np
import pytest
from amm import paper
from amm.ankle import AnkleGeometry
from amm.ankle.control import HoldSettings
from amm.control import SAFE_TEMPERATURE
from amm.experiments.ankle import HOLD_TOLERANCE_DEG, OVERHEAT_MARGIN_K
from amm.reproduce.cast import cast_hold


@pytest.fixture(scope="module")
def held():
    g = AnkleGeometry(sheath=amm.Sheath.ecoflex_00_30())
    # the heaviest load of Fig. 13, the slowest to reach its angle (the other cases run in
    # `amm reproduce`'s cast_holding: largest errors 0.01, 0.16 and 0.05 deg for 0, 0.15 N m and
    # the plantarflexion)
    return g, cast_hold(g, [20.0], [max(paper.HOLD_LOADS_NM)], hold_s=paper.HOLD_S, cool_s=2.0)


#: The cast hold's stated error, deg: half the report's +-1 deg criterion (measured 0.12 deg under
#: the heaviest load; with the bare hold's encoder gain it was 0.88 deg, parked in the loop's dead
#: zone after an overshoot).
CAST_HOLD_ERROR_DEG = 0.5


def test_cast_hold_holds_the_angle_for_ten_seconds(held):
    """Under the heaviest load the angle stays within +-0.5 deg of 20 deg for the paper's 10 s,
    its mean within the encoder loop's deadband."""
    _, r = held
    h = r.hold
    assert h.hold_s == paper.HOLD_S
    assert CAST_HOLD_ERROR_DEG < HOLD_TOLERANCE_DEG
    assert np.all(h.hold_error_deg() <= CAST_HOLD_ERROR_DEG), h.hold_error_deg()
    assert np.all(np.abs(h.mean_angle_deg() - h.setpoint_deg) <= HoldSettings().deadband_deg)


def test_cast_hold_stays_below_the_overheat_limit_and_the_observer_tracks(held):
    """The wires stay under the overheat margin, the observer within 2 K, and the armed watchdog
    (its on-time check on the cast's heat model) records nothing: its model, fed the commanded
    duty at the set's most power without latent heat, stays above the wires and under its limit."""
    g, r = held
    assert np.all(r.hold.peak_temperature < g.wire.a_f + OVERHEAT_MARGIN_K), r.hold.peak_temperature
    assert np.all(r.observer_error_K() < 2.0), r.observer_error_K()
    assert r.hold.breaches == [] and r.hold.faults == []
    assert r.watchdog_limit_C == SAFE_TEMPERATURE and r.watchdog_peak_C is not None
    assert np.all((r.hold.peak_temperature < r.watchdog_peak_C) & (r.watchdog_peak_C < r.watchdog_limit_C))


def test_cast_thermocouple_reads_below_the_held_wire_and_both_cool(held):
    """While the cast still soaks up heat the bead's centre sits kelvins under the wire; with the
    switches open both fall and the joint returns towards rest."""
    _, r = held
    gap = r.reading_gap_K()
    assert np.all((gap > 2.0) & (gap < 20.0)), gap
    k = r.hold_end
    assert np.all(r.wire_C[:, -1] < r.wire_C[:, k] - 15.0)
    assert np.all(r.reading_C[:, -1] < r.reading_C[:, k])
    assert np.all(np.abs(r.angle_deg[:, -1]) < 0.25 * np.abs(r.angle_deg[:, k]))


def test_cast_hold_needs_a_sheath():
    with pytest.raises(amm.ParameterError, match="sheath"):
        cast_hold(AnkleGeometry(), [20.0], [0.0])
