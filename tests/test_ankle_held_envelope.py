"""The held envelope of the ankle as built (`amm.ankle.selection.held_envelope`): the joint's static
balance with the driven wires held hot, checked against the simulated joint brought to the same
temperatures; its bracketing and ramp step converged; the design search on it
(`reaching_design`) returns the smallest AMM whose selection reaches the set-points."""

import numpy as np
import pytest
from amm.ankle import AnkleGeometry, held_envelope, reaching_design
from amm.ankle.geometry import DORSIFLEXION, PLANTARFLEXION
from amm.ankle.selection import HoldSettings
from amm.errors import ParameterError, SelectionError

#: A small ankle as built, bare (prescribed temperatures bypass the heat balance, so the cast
#: would change nothing here): 3 SDSs of 2 sets of 1 strand per side.
SMALL = AnkleGeometry.paper_actuator(sheath=None, sds=3, channels=2, strands=1)


def _simulated_angle(
    g: AnkleGeometry, n: int, m: int, direction: int, load: float, temperature: float, ramp_s: float
) -> float:
    """The free joint with the first `n` sets of the first `m` SDSs of `direction`'s AMM brought
    to `temperature` by a prescribed ramp over `ramp_s`, then held there 0.5 s: the angle, deg."""
    bank = g.bank(1, load=g.load(load_torque=load))
    t_end = np.where(g.wire_mask(n, m, direction), temperature, g.wire.ambient_temperature)[None, :]
    bank.advance(ramp_s, temperature=t_end, method="rk4", dt=1e-3)
    bank.advance(0.5, temperature=t_end, method="rk4", dt=1e-3)
    hot = g.wire_mask(n, m, direction)
    assert np.max(np.asarray(bank.martensite_fraction)[0, hot]) < 1e-9  # all austenite: no path
    return float(np.degrees(np.asarray(bank.angle)[0]))


@pytest.mark.parametrize(
    ("n", "m", "direction", "load"),
    [(2, 3, DORSIFLEXION, 0.0), (2, 2, DORSIFLEXION, 0.05), (2, 2, PLANTARFLEXION, 0.0)],
)
def test_held_angle_is_the_quasi_static_limit_of_the_simulated_joint(n, m, direction, load):
    """Every set of the driven SDSs held well above the stress-shifted band's end (A_f + 40 K: all
    austenite, so the hot wires' state does not depend on the path) the simulated joint settles
    near the static balance's angle,
    and nearer as the heating slows: the joint (underdamped against its lines) overshoots a fast
    ramp and the idle wires' detwinning does not give that stretch back, so they pull a little less
    (measured on the first case: 0.074 deg over 1 s, 0.022 deg over 8 s)."""
    hot = SMALL.wire.a_f + 40.0
    env = held_envelope(SMALL, [load], direction, temperature=hot)
    held = env.angle(load, n, m)
    fast = _simulated_angle(SMALL, n, m, direction, load, hot, 1.0)
    slow = _simulated_angle(SMALL, n, m, direction, load, hot, 8.0)
    assert held > 1.0
    assert np.sign(slow) == (1.0 if direction == DORSIFLEXION else -1.0)
    assert abs(abs(slow) - held) < 0.04, (fast, slow, held)
    assert abs(abs(slow) - held) < 0.6 * abs(abs(fast) - held) + 1e-3, (fast, slow, held)


def test_held_angle_grows_with_sds_and_sets():
    """Unloaded: more SDSs in series recover more stroke, more sets carry the same pull at a lower
    stress (the band's end shifted less above the ceiling). Not monotone in the load: a load
    installs the driving AMM further detwinned, so it has more to recover (measured: (2, 2) holds
    6.0 deg at 0 N m, 10.5 deg at 0.02 N m)."""
    env = held_envelope(SMALL, [0.0], DORSIFLEXION)
    a = env.angle_deg[0]
    assert np.all(a > 1.0)
    assert np.all(np.diff(a, axis=1) > 0)
    assert np.all(np.diff(a, axis=0) > 0)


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
    with pytest.raises(ParameterError) as e:
        held_envelope(SMALL.replace(tendon_lump=True), [0.0], DORSIFLEXION)
    assert e.value.field == "tendon_lump"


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
