"""The static balance of the antagonistic ankle (`amm.ankle.selection.static_tensions`).

On the paper's model (cold `liang_rogers` wires, the 500 N/m lump) it is checked against the
closed form derived by hand from the core's joint for both signs of the angle, with and without
load: the idle side stretches from ITS installed tension (for a plantarflexion hold the
dorsiflexion chain, installed carrying the plate and the load), through the lump in series
with its cold chain's elastic give. Each chain's tension is continuous at `theta = 0`, and the
simulated joint, settled at rest under a constant drive, pulls what the balance says.
"""

import numpy as np
import pytest
from amm.ankle import AnkleGeometry
from amm.ankle.geometry import DORSIFLEXION, PLANTARFLEXION
from amm.ankle.selection import (
    antagonist_tension,
    installed_tensions,
    static_tensions,
    tendon_force,
)
from hypothesis import given, settings
from hypothesis import strategies as st

PAPER = AnkleGeometry()


def _series_stiffness(g: AnkleGeometry) -> float:
    """The lump in series with the idle chain's cold wires: `sds` SDSs of `channels x strands`
    fully detwinned martensite wires, each `E_M A / L0`."""
    w = g.wire
    chain = g.channels * g.strands * w.e_m * (np.pi * w.diameter**2 / 4) / (g.sds * w.length)
    return 1.0 / (1.0 / g.tendon_stiffness + 1.0 / chain)


def _closed_form(g: AnkleGeometry, theta: float, load: float) -> tuple[float, float]:
    """(driving, idle) tension, N, for `G + tau_L >= 0`, by hand (the docstring of
    `static_tensions`)."""
    r, f0, grav = g.moment_arm, g.tendon_preload, g.gravity_torque
    ks = _series_stiffness(g)
    if theta >= 0:
        idle = f0 + ks * r * theta
        return idle + (grav * np.cos(theta) + load) / r, idle
    idle = f0 + (grav + load) / r + ks * r * abs(theta)
    return f0 + ks * r * abs(theta) + grav * (1.0 - np.cos(theta)) / r, idle


def _old_formula(g: AnkleGeometry, theta: float, load: float) -> float:
    """The lumped drive tension as it was: the idle side stretched from the bare preload."""
    r = g.moment_arm
    ant = g.tendon_preload + g.tendon_stiffness * r * abs(theta)
    other = (g.gravity_torque * np.cos(theta) + load) / r
    return ant + other if theta >= 0 else max(0.0, ant - other)


@pytest.mark.parametrize("deg", [30.0, 20.0, 5.0, -5.0, -20.0, -30.0])
@pytest.mark.parametrize("load", [0.0, 0.15, 0.3])
def test_lumped_balance_is_the_closed_form(deg, load):
    g = PAPER
    assert g.lumped
    th = float(np.radians(deg))
    drive, idle = _closed_form(g, th, load)
    assert tendon_force(g, th, load) == pytest.approx(drive, rel=1e-12, abs=1e-12)
    assert antagonist_tension(g, th, load) == pytest.approx(idle, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("load", [0.0, 0.15, 0.3])
def test_a_plantarflexion_hold_counts_the_installed_pretension(load):
    """At -20 deg the dorsiflexion side, installed at `F0 + (G + tau_L)/r`, holds that on top
    of its stretch: the plantarflexion chain pulls `F0 + k_s r |theta| + G (1 - cos)/r`, the same
    under every load, 1.59 N more than the bare preload made it unloaded (and, under load, more
    than the nothing it gave)."""
    g = PAPER
    th = float(np.radians(-20.0))
    need = tendon_force(g, th, load)
    assert need == pytest.approx(tendon_force(g, th, 0.0), abs=1e-12)
    assert need > g.tendon_preload + 2.0
    assert need - _old_formula(g, th, load) > 1.5


@pytest.mark.parametrize("load", [0.0, 0.15, 0.3, -0.05])
def test_each_chain_is_continuous_at_zero(load):
    """Either side of `theta = 0` both chains' tensions tend to the installed ones (under
    -0.05 N m the load outweighs the plate and the plantarflexion chain carries the rest)."""
    g = PAPER
    inst = installed_tensions(g, load)
    net = (g.gravity_torque + load) / g.moment_arm
    want = [g.tendon_preload + max(0.0, net), g.tendon_preload + max(0.0, -net)]
    assert inst == pytest.approx(want, abs=1e-12)
    for th in (1e-7, -1e-7):
        assert static_tensions(g, th, load) == pytest.approx(inst, abs=1e-5)
    assert (static_tensions(g, 0.0, load) == inst).all()


@settings(max_examples=40, deadline=None)
@given(
    theta=st.floats(-0.6, 0.6, allow_nan=False),
    load=st.floats(-0.1, 0.4, allow_nan=False),
)
def test_balance_invariants(theta, load):
    """Wherever the driving chain pulls, the torques balance at rest,
    `r (F_0 - F_1) = G cos theta + tau_L`; the idle side never carries less than it was
    installed with, and turning further needs at least as much pull."""
    g = PAPER
    f = static_tensions(g, theta, load)
    inst = installed_tensions(g, load)
    drive, idle = (DORSIFLEXION, PLANTARFLEXION) if theta >= 0 else (PLANTARFLEXION, DORSIFLEXION)
    assert f[idle] >= inst[idle] - 1e-12
    if f[drive] > 0:
        torque = g.moment_arm * (f[0] - f[1])
        assert torque == pytest.approx(g.gravity_torque * np.cos(theta) + load, abs=1e-12)
    further = static_tensions(g, theta * 1.1, load)
    assert further[drive] >= f[drive] - 1e-12


def test_the_settled_joint_pulls_what_the_balance_says():
    """The paper's ankle driven steadily (3 sets of `m` SDSs at 12 V, duty 0.1) comes to rest at
    `m` SDSs' stroke either way, loaded or not; there both chains' simulated tensions are
    `static_tensions` of the simulated angle to 1e-6 N (the simulation agrees within 2e-10 N),
    where the old lumped formula missed the plantarflexion side's pull by more than 1 N."""
    g = PAPER
    cases = [(m, d, lo) for m in (1, 2, 4) for d in (DORSIFLEXION, PLANTARFLEXION) for lo in (0.0, 0.15)]
    lmax = 0.15
    scale = np.array([c[2] / lmax for c in cases])
    bank = g.bank(len(cases), load=g.load(load_torque=lmax), load_scale=scale)
    mask = np.array([g.channel_mask(3, m, d) for m, d, _ in cases])
    bank.advance(6.0, voltage=12.0 * mask, duty=0.1 * mask, method="adaptive", rtol=1e-7, atol=1e-9)
    assert (np.asarray(bank.status) == 0).all()
    assert np.abs(bank.angular_velocity).max() < 1e-6
    force = np.asarray(bank.force)
    angle = np.asarray(bank.angle)
    for i, (m, d, lo) in enumerate(cases):
        th = float(angle[i])
        assert np.sign(th) == (1 if d == DORSIFLEXION else -1)
        assert abs(np.degrees(th)) > 6.0 * m  # about 7.6 deg per SDS: the hold is m SDSs' stroke
        assert force[i] == pytest.approx(static_tensions(g, th, lo), abs=1e-6)
        if d == PLANTARFLEXION:
            assert abs(force[i, d] - _old_formula(g, th, lo)) > 1.0
