"""The held envelope of the ankle as built (`amm.ankle.selection.held_envelope`): the joint's static
balance with the driven wires held hot, checked against the simulated joint brought to the same
temperatures; its bracketing and ramp step converged; the design search on it
(`reaching_design`) returns the smallest AMM whose selection reaches the set-points."""

import numpy as np
import pytest
from amm.ankle import AnkleGeometry, held_envelope, reaching_design
from amm.ankle.geometry import DORSIFLEXION, PLANTARFLEXION
from amm.ankle.selection import HoldSettings, driving_tension, tendon_force
from amm.errors import ParameterError, SelectionError

#: A small ankle as built, bare (prescribed temperatures bypass the heat balance, so the cast
#: would change nothing here): 3 SDSs of 2 sets of 1 strand per side.
SMALL = AnkleGeometry.paper_actuator(sheath=None, sds=3, channels=2, strands=1)


def _simulated_angle(
    g: AnkleGeometry, n: int, m: int, direction: int, load: float, temperature: float
) -> float:
    """The free joint with the first `n` sets of the first `m` SDSs of `direction`'s AMM brought
    to `temperature` by a prescribed ramp over 1 s, then held there 0.5 s: the angle, deg."""
    bank = g.bank(1, load=g.load(load_torque=load))
    t_end = np.where(g.wire_mask(n, m, direction), temperature, g.wire.ambient_temperature)[None, :]
    bank.advance(1.0, temperature=t_end, method="rk4", dt=1e-3)
    bank.advance(0.5, temperature=t_end, method="rk4", dt=1e-3)
    return float(np.degrees(np.asarray(bank.angle)[0]))


def test_driving_tension_is_tendon_force_at_every_angle():
    th = np.radians(np.array([0.0, 3.0, 8.0, 15.0, 25.0]))
    for sign, load in ((1.0, 0.0), (1.0, 0.2), (-1.0, 0.0)):
        got = driving_tension(SMALL, sign * th, load)
        want = [tendon_force(SMALL, float(sign * x), load) for x in th]
        assert got == pytest.approx(want, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize(
    ("n", "m", "direction", "load"),
    [(2, 3, DORSIFLEXION, 0.0), (1, 2, DORSIFLEXION, 0.05), (2, 2, PLANTARFLEXION, 0.0)],
)
def test_held_angle_is_the_simulated_joints_above_the_band(n, m, direction, load):
    """Held well above the stress-shifted band's end (A_f + 40 K: all austenite, so the final
    state does not depend on the path) the simulated joint settles at the static balance's angle,
    to the bracketing's tolerance plus the joint's ramp."""
    hot = SMALL.wire.a_f + 40.0
    env = held_envelope(SMALL, [load], direction, temperature=hot)
    held = env.angle(load, n, m)
    sim = _simulated_angle(SMALL, n, m, direction, load, hot)
    assert held > 1.0
    assert abs(sim) == pytest.approx(held, abs=0.02), (sim, held)
    assert np.sign(sim) == (1.0 if direction == DORSIFLEXION else -1.0)


def test_held_angle_grows_with_sds_and_sets_and_falls_with_load():
    env = held_envelope(SMALL, [0.0, 0.1], DORSIFLEXION)
    a = env.angle_deg
    assert np.all(np.diff(a, axis=2) > 0)  # more SDSs in series: more stroke
    assert np.all(np.diff(a, axis=1) >= 0)  # more sets: the same stroke at a lower stress
    assert np.all(a[1] < a[0])  # a load resisting dorsiflexion


def test_held_envelope_converged_in_its_ramp_step(monkeypatch):
    from amm.ankle import selection

    coarse = held_envelope(SMALL, [0.0], DORSIFLEXION, cases=[(2, 3), (1, 1)])
    monkeypatch.setattr(selection, "HELD_RAMP_DT", selection.HELD_RAMP_DT / 10)
    fine = held_envelope(SMALL, [0.0], DORSIFLEXION, cases=[(2, 3), (1, 1)])
    assert coarse.angle(0.0, 2, 3) == pytest.approx(fine.angle(0.0, 2, 3), abs=1e-3)
    assert coarse.angle(0.0, 1, 1) == pytest.approx(fine.angle(0.0, 1, 1), abs=1e-3)
    assert np.isnan(coarse.angle(0.0, 2, 1))  # not asked for


def test_held_envelope_refuses_bad_cases_and_the_lump():
    with pytest.raises(ParameterError) as e:
        held_envelope(SMALL, [0.0], DORSIFLEXION, cases=[(3, 1)])
    assert e.value.field == "cases"
    with pytest.raises(ParameterError) as e:
        held_envelope(SMALL, [0.0], 2)
    assert e.value.field == "direction"
    with pytest.raises(ParameterError):
        driving_tension(SMALL.replace(tendon_lump=True), [0.1], 0.0)
    with pytest.raises(ParameterError):
        driving_tension(SMALL, [0.1, -0.1], 0.0)


def test_reaching_design_is_the_smallest_amm_the_selection_accepts():
    """The design search on the small ankle for +-12 deg: the design it returns has an (n, m) for
    each set-point whose held angle clears the margin, and every design with fewer wires was
    rejected for its force or its angle."""
    s = HoldSettings()
    sp, ld = [12.0, -12.0], [0.0, 0.0]
    d = reaching_design(SMALL, sp, ld, s, max_channels=3, max_sds=8)
    g = d.geometry
    for (n, m), a in zip(d.nm, sp, strict=True):
        env = d.envelopes[DORSIFLEXION if a > 0 else PLANTARFLEXION]
        assert env.angle(0.0, n, m) >= abs(a) * (1 + s.stroke_margin)
    wires = g.channels * g.sds
    assert d.rejected and all(c * k <= wires for c, k, _ in d.rejected)
    assert {(c, k) for c, k, _ in d.rejected} >= {
        (c, k) for c in range(1, 4) for k in range(1, 9) if c * k < wires
    }
    assert all(r.startswith(("force", "angle")) for *_, r in d.rejected)
    with pytest.raises(SelectionError, match="no AMM"):
        reaching_design(SMALL, [60.0], [0.0], s, max_channels=1, max_sds=2)
