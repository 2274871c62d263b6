"""Fig. 13 on the actuator as built (`amm reproduce`'s `built_holding`): `brinson` wires cast in
Ecoflex, the antagonist its real wires. The design variant that reaches the unloaded set-points
holds +20 deg for the paper's 10 s; the design that takes the paper's loads lifts the heaviest
(0.3 N m) and holds its angle against it while its wires cool inside their hysteresis."""

import numpy as np
import pytest
from amm import paper
from amm.ankle import AnkleGeometry, reaching_design
from amm.ankle.selection import HoldSettings
from amm.experiments.ankle import HOLD_TOLERANCE_DEG
from amm.reproduce.cast import cast_hold
from amm.reproduce.runs import BUILT_COOL_S, BUILT_SETTLE_S
from amm.reproduce.variants import BUILT

#: The bare `holding`'s cases: +20 deg under each of the paper's loads, and -20 deg unloaded.
SETPOINTS = [20.0] * len(paper.HOLD_LOADS_NM) + [-20.0]
LOADS = [*paper.HOLD_LOADS_NM, 0.0]
#: The stated error of the unloaded variant's hold, deg: half the report's +-1 deg criterion
#: (measured 0.36 deg, the approach's undershoot as the hold begins; the rest of the hold is within
#: the encoder loop's 0.3 deg dead band).
BUILT_HOLD_ERROR_DEG = 0.5 * HOLD_TOLERANCE_DEG


def _built() -> AnkleGeometry:
    return BUILT.geometry(AnkleGeometry())


@pytest.fixture(scope="module")
def unloaded():
    """The unloaded variant (the smallest AMM pair whose selection takes +-20 deg at 0 N m)
    holding +20 deg for the paper's 10 s, as the full run does."""
    sp = [a for a, x in zip(SETPOINTS, LOADS, strict=True) if x == 0.0]
    d = reaching_design(_built(), sp, [0.0] * len(sp), HoldSettings())
    return d, cast_hold(
        d.geometry,
        [20.0],
        [0.0],
        hold_s=paper.HOLD_S,
        settle_s=BUILT_SETTLE_S,
        cool_s=BUILT_COOL_S,
        nm=d.nm[:1],
    )


@pytest.fixture(scope="module")
def loaded():
    """The design that takes every load of the bare holds, on its heaviest (+20 deg, 0.3 N m):
    heating and settling for 2 s, then a 3 s hold (the encoder loop brings it from about 16 deg
    to its set-point in the first 1.5 s)."""
    d = reaching_design(_built(), SETPOINTS, LOADS, HoldSettings())
    i = int(np.argmax(LOADS))
    return d, cast_hold(
        d.geometry, [SETPOINTS[i]], [LOADS[i]], hold_s=3.0, settle_s=2.0, cool_s=0.05, nm=[d.nm[i]]
    )


def test_unloaded_variant_holds_twenty_degrees_for_the_papers_ten_seconds(unloaded):
    """The variant reaches +20 deg and holds it for 10 s within half the report's tolerance, its
    mean within the encoder loop's dead band, its wires under the hold's thermal ceiling and far
    under the watchdog's limit, which never trips."""
    d, ch = unloaded
    h = ch.hold
    s = HoldSettings()
    assert h.hold_s == paper.HOLD_S
    assert (d.geometry.channels, d.geometry.sds) != (paper.AMM_CHANNELS, paper.AMM_SDS)
    assert h.hold_error_deg()[0] <= BUILT_HOLD_ERROR_DEG
    assert abs(h.mean_angle_deg()[0] - 20.0) <= s.deadband_deg
    # the last half of the hold: settled, no drift out of the dead band
    w = np.flatnonzero(h.window())
    late = h.angle[0, w[w.size // 2 :]]
    assert np.max(np.abs(late - 20.0)) <= s.deadband_deg
    ceiling = d.geometry.wire.a_f + s.ceiling_above_af
    assert h.peak_temperature[0] < ceiling  # measured 92.45 against 92.7 C: the ceiling's own guard
    assert ch.watchdog_limit_C is not None and ch.watchdog_peak_C is not None
    assert h.peak_temperature[0] < ch.watchdog_limit_C - 40.0
    assert ch.watchdog_peak_C[0] < ch.watchdog_limit_C
    assert not h.breaches and not h.faults
    # the hold needs less heat as it goes: the wire in the hold sits below the approach's peak
    assert h.hold_temperature()[0] < h.peak_temperature[0] - 5.0


def test_loaded_design_lifts_the_heaviest_load_to_its_set_point(loaded):
    """Under 0.3 N m (21 N on the 14.3 mm arm) the loaded design turns the joint to +20 deg
    against the load and holds it there: the self-sensing detector never confirms point A under
    this load, but the inner PD holds once it is past its reference, and the encoder loop then
    moves eps_c (the PD past its reference, the correction brings it back: no windup). Without
    that the hold stopped at 13.6 deg with eps_c never moved. The wires stay under the hold's
    ceiling and the watchdog's limit."""
    d, ch = loaded
    h = ch.hold
    s = HoldSettings()
    n, m = d.nm[int(np.argmax(LOADS))]
    assert (int(h.n[0]), int(h.m[0])) == (n, m)
    assert d.geometry.channels * d.geometry.sds > paper.AMM_CHANNELS * paper.AMM_SDS  # more wires
    w = np.flatnonzero(h.window())
    late = h.angle[0, w[w.size // 2 :]]  # the last 1.5 s of the hold
    assert np.max(np.abs(late - 20.0)) <= 0.5 * HOLD_TOLERANCE_DEG  # measured 0.17 deg
    assert abs(np.mean(late) - 20.0) <= s.deadband_deg  # measured 0.15 deg
    assert h.angle[0, w[0]] < 18.0  # it got there through the encoder loop (16.3 deg as the hold began)
    assert h.peak_temperature[0] < d.geometry.wire.a_f + s.ceiling_above_af  # measured 90.8 C
    assert ch.watchdog_limit_C is not None and ch.watchdog_peak_C is not None
    assert ch.watchdog_peak_C[0] < ch.watchdog_limit_C
    assert not h.breaches and not h.faults
