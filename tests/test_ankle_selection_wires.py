"""The matrix selection on the actuator as built: the antagonist is the idle AMM's real wires.

The idle side's tension is solved on the core's Brinson law (`antagonist_tension`); it is checked
against Brinson's detwinning closed form, against the tension the simulated joint shows while it
turns, and the choice of `(n, m)` against the simulated pulse of the ankle it selects. The lump
on these wires stretches them through the lump instead of the line (the paper's model:
tests/test_ankle_static_balance.py).
"""

import numpy as np
import pytest
from amm import paper
from amm.ankle import AnkleEnvelope, AnkleGeometry, Pulse, pulse_response, select_nm
from amm.ankle.selection import FORCE_PER_STRAND, antagonist_tension, tendon_force


def _brinson_angle(g: AnkleGeometry, force: float, installed: float, tendon: float | None = None) -> float:
    """Joint angle (rad) at which the idle side, installed at `installed` N, pulls `force` N:
    Brinson's detwinning branch of the installed twinned wire pre-stretched half way through the
    band (`xi_S = 1/2` until the stress passes the band's middle, then
    `1 - xi_S = (1 - cos(pi (s_f - sigma)/(s_f - s_s)))/2`, all martensite so `E = E_M`), its
    strain `sigma/E_M + eps_L xi_S` from the austenite length `L_A = L0 / (1 + eps_install)`,
    `sds` such SDSs in series with the line (or a `tendon` of that stiffness, N/m)."""
    w = g.wire
    wires = g.channels * g.strands
    area = np.pi * w.diameter**2 / 4
    s_i, s = installed / (wires * area), force / (wires * area)
    ss, sf = w.detwin_start_stress, w.detwin_finish_stress

    def xi_s(sigma: float) -> float:
        angle = np.pi * (sf - np.clip(sigma, ss, sf)) / (sf - ss)
        return max(0.5, 1.0 - 0.5 * (1.0 - np.cos(angle)))

    x0 = xi_s(s_i)
    l_a = w.length / (1.0 + s_i / w.e_m + w.eps_r * x0)
    wires_stretch = g.sds * l_a * ((s - s_i) / w.e_m + w.eps_r * (xi_s(s) - x0))
    k = g.line_stiffness if tendon is None else tendon
    return (wires_stretch + (force - installed) / k) / g.moment_arm


@pytest.mark.parametrize("force", [1.0, 6.0, 12.0, 13.5, 14.5, 15.5, 16.5, 17.0, 25.0])
def test_antagonist_tension_is_brinsons_detwinning_closed_form(force):
    """Below the band's middle the idle side stretches elastically (E_M and the line), across the
    band's upper half it detwins (a plateau: the angle runs on at nearly constant tension), above
    it it is elastic again; the solved tension gives the closed form's force back to 1e-7 N."""
    g = AnkleGeometry.paper_actuator()
    theta = _brinson_angle(g, force, g.tendon_preload)
    assert antagonist_tension(g, theta) == pytest.approx(force, abs=1e-7)


def test_plantarflexion_stretches_the_dorsiflexion_side_as_installed_under_load():
    """For theta < 0 the idle side is the dorsiflexion AMM, installed carrying the plate and the
    load, `F0 + (G + tau_L)/r`: under 0.3 N m that is beyond the detwinning band, so it was
    installed fully detwinned and now stretches elastically."""
    g = AnkleGeometry.paper_actuator()
    for load, force in ((0.0, 5.0), (0.0, 15.0), (0.3, 30.0)):
        installed = g.tendon_preload + (g.gravity_torque + load) / g.moment_arm
        w = g.wire
        wires = g.channels * g.strands
        s_i = installed / (wires * np.pi * w.diameter**2 / 4)
        if s_i > w.detwin_finish_stress:  # detwinned at installation: elastic from there on
            l_a = w.length / (1.0 + s_i / w.e_m + w.eps_r)
            theta = (
                g.sds * l_a * (force - installed) / (wires * np.pi * w.diameter**2 / 4) / w.e_m
                + (force - installed) / g.line_stiffness
            ) / g.moment_arm
        else:
            theta = _brinson_angle(g, force, installed)
        assert antagonist_tension(g, -theta, load) == pytest.approx(force, abs=1e-7)
        gravity = (g.gravity_torque * np.cos(theta) + load) / g.moment_arm
        assert tendon_force(g, -theta, load) == pytest.approx(max(0.0, force - gravity), abs=1e-7)


@pytest.mark.parametrize("force", [2.0, 6.0, 14.5, 16.5])
def test_the_lump_on_detwinning_wires_stretches_them_through_the_lump(force):
    """`tendon_lump=True` on the actuator as built: the idle side is still its real wires, in
    series with the lump instead of the line, for both signs of the angle (for theta < 0 from
    the dorsiflexion side's installed tension)."""
    g = AnkleGeometry.paper_actuator(tendon_lump=True)
    assert g.lumped
    theta = _brinson_angle(g, force, g.tendon_preload, tendon=g.tendon_stiffness)
    assert antagonist_tension(g, theta) == pytest.approx(force, abs=1e-7)
    installed = g.tendon_preload + g.gravity_torque / g.moment_arm
    if force > installed:
        theta = _brinson_angle(g, force, installed, tendon=g.tendon_stiffness)
        assert antagonist_tension(g, -theta) == pytest.approx(force, abs=1e-7)


#: A small bare ankle as built (2 SDSs of 2 single-strand sets a side): cheap to simulate.
SMALL = AnkleGeometry.paper_actuator(sheath=None, sds=2, channels=2, strands=1)


@pytest.fixture(scope="module")
def envelope():
    return AnkleEnvelope.compute(SMALL, [0.0])


def test_the_simulated_antagonist_pulls_what_the_selection_solves(envelope):
    """The selected `(n, m)` simulated: it reaches the set-point, and while the joint turns the
    idle side's tension in the simulation is `antagonist_tension` of the angle (the chain is
    massless, so its tension is a function of its stretch alone) to 1e-6 N; that tension lies on
    the detwinning plateau, which the lump (500 N/m) misses several-fold."""
    g = SMALL
    fps = 3.0  # N per strand: makes the force, not the angle, decide n here
    target = 8.0
    n, m = select_nm(g, target, 0.0, envelope, force_per_strand=fps, stroke_margin=0.2)
    need = tendon_force(g, float(np.radians(target)), 0.0)
    assert (n - 1) * g.strands * fps < need <= n * g.strands * fps
    assert envelope.angle(0.0, n, m) >= 1.2 * target
    if m > 1:
        assert envelope.angle(0.0, n, m - 1) < 1.2 * target
    # the envelope's pulse (`AnkleEnvelope.compute`: its voltage, 0.3 s, the same records)
    pulse = Pulse(n, m, 0, paper.SELF_SENSING_HEATING_V, 0.3)
    res = pulse_response(g, [pulse], cool_s=0.05, cool_record=0.05)
    theta, force = res.angle[0], res.force[0]
    peak = int(np.argmax(theta))
    assert np.degrees(theta[peak]) == pytest.approx(envelope.angle(0.0, n, m), rel=1e-6)
    # the samples where the joint is still turning: the peak sample is left out, because the
    # turn may fall between two samples and then the idle chain is already unloading along its
    # steep elastic line (measured: the peak sample 5e-4 N below the loading curve, the rising
    # ones within 2e-8 N of it)
    rising = [i for i in range(1, peak) if theta[i] > theta[i - 1] and theta[i] > 0]
    assert len(rising) >= 20
    for i in rising[::5]:
        assert force[i, 1] == pytest.approx(antagonist_tension(g, float(theta[i])), abs=1e-6)
    w = g.wire
    area = np.pi * w.diameter**2 / 4 * g.channels * g.strands
    at_target = antagonist_tension(g, float(np.radians(target)))
    assert w.detwin_start_stress < at_target / area < w.detwin_finish_stress
    lump = AnkleGeometry.paper_actuator(sheath=None, sds=2, channels=2, strands=1, tendon_lump=True)
    assert antagonist_tension(lump, float(np.radians(target))) < 0.5 * at_target


def test_real_wires_need_more_sets_than_the_lump_on_the_ankle_as_built():
    """On the full ankle as built, holding 20 deg stretches the idle AMM onto its detwinning
    plateau (about 14 N): three sets at the vendor's working pull, where the lump asks one."""
    g = AnkleGeometry.paper_actuator()
    th = float(np.radians(20.0))
    real = tendon_force(g, th, 0.0)
    lump = tendon_force(g.replace(tendon_lump=True), th, 0.0)
    per_set = g.strands * FORCE_PER_STRAND
    assert int(np.ceil(real / per_set)) == 3 and int(np.ceil(lump / per_set)) == 1
