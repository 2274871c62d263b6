"""amm's total-form law (``constitutive="brinson"``) against an independent implementation of
docs/physics.md, "Two martensites" (tests/independent_brinson.py: plain scalars and brentq, written
from the specification, not from amm's source).

The drives are prescribed temperature ramps and prescribed or constant loads, so the comparison
sees the law, its memory and the SDS's balance, not the heat balance. The law is rate
independent and algebraic: both sides evaluate the same closed forms from the same anchors, the
core to its stress tolerance (1e-3 Pa) and the reference to 1e-7 Pa, so the traces agree to
root precision (XI_TOL below), not to a discretisation error; the steps only place the switches
between branches, which in these scenarios fall where the idle branches are clamped at their
band ends.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import amm
import numpy as np
import pytest
from independent_brinson import SDS, Sample

P = amm.WireParams.table_a1()
AREA = math.pi * 0.15e-3**2 / 4.0
L0 = 0.080
E_A, E_M, EPS_L = 83e9, 28e9, 0.05
S_S, S_F, C_A, C_M = 70e6, 120e6, 12e6, 10e6
A_S, A_F, M_S, M_F = 71.5, 79.7, 54.5, 41.4

#: Agreement asked of every sample. The reference moves a branch only 1e-9 rad past its
#: frontier (its roots' noise must not count as a move), up to about 5e-10 in a fraction; the
#: core solves the stress to 1e-3 Pa (3e-11 in xi_S on the detwinning plateau). Measured worst:
#: 1.8e-10 in the fractions, 0.04 Pa, 8e-13 m. The tolerances: 1e-8, 1 Pa and eps_L L0 1e-8.
#: The same inside the detwinning band below M_s, where the core's detwinning once ratcheted on
#: its stress noise (1.8e-8 high after the 10^4 steps of a cooling, more with more steps).
XI_TOL, STRESS_TOL, LENGTH_TOL = 1e-8, 1.0, 4e-11


def _run_both(
    bank: amm.WireBank,
    ref: SDS,
    segments: Sequence[tuple[float, float | Sequence[float]]],
    samples: int,
    force: Callable[[float], float] | None = None,
    x_of_t: Callable[[float], float] | None = None,
    ref_steps: int = 5,
) -> tuple[list[dict[str, np.ndarray]], list[Sample]]:
    """Drive both along temperature ramps ``(duration, T_end)``, ``samples`` readouts each."""
    ours: list[dict[str, np.ndarray]] = []
    theirs: list[Sample] = []
    for duration, t_end in segments:
        t_start = np.array(ref.T)
        t_goal = np.broadcast_to(np.asarray(t_end, dtype=float), t_start.shape)
        for m in range(1, samples + 1):
            target = t_start + (t_goal - t_start) * m / samples
            bank.advance(duration / samples, temperature=target[None, :], dt=1e-4)
            assert bank.status.tolist() == [0]
            theirs += ref.ramp(duration / samples, list(target), ref_steps, force=force, x_of_t=x_of_t)[-1:]
            ours.append({
                "xi_s": bank.detwinned_fraction[0].copy(),
                "xi_t": bank.twinned_fraction[0].copy(),
                "sigma": bank.stress[0].copy(),
                "length": L0 - bank.contraction[0],
                "taut": bank.taut[0].copy(),
            })
    return ours, theirs


def _assert_agree(
    ours: list[dict[str, np.ndarray]],
    theirs: list[Sample],
    xi_tol: float = XI_TOL,
    length_tol: float = LENGTH_TOL,
) -> dict[str, float]:
    worst = {"xi": 0.0, "sigma": 0.0, "length": 0.0}

    for a, b in zip(ours, theirs, strict=True):
        worst["xi"] = max(worst["xi"], np.abs(a["xi_s"] - b.xi_s).max(), np.abs(a["xi_t"] - b.xi_t).max())
        worst["sigma"] = max(worst["sigma"], np.abs(a["sigma"] - b.sigma).max())
        worst["length"] = max(worst["length"], np.abs(a["length"] - b.length).max())
        assert a["taut"].tolist() == b.taut
    assert worst["xi"] < xi_tol, worst
    assert worst["sigma"] < STRESS_TOL, worst
    assert worst["length"] < length_tol, worst
    return worst


def _bank(load: amm.Load, kind: str, install: float, t0: float = 25.0, **kw: object) -> amm.WireBank:
    return amm.WireBank(P, 1, load=load, constitutive="brinson", initial_martensite=kind,
                        install_stress=install, initial_temperature=t0, **kw)  # type: ignore[arg-type]


def test_cold_load_unload_detwinning_plateau_and_residual_strain() -> None:
    """A twinned wire at 25 C (below M_f) stretched 4.6 mm and released: the stress climbs
    through the plateau [s_s, s_f] on Brinson's detwinning cosine, and unloading leaves the
    transformation strain eps_L xi_S; the core follows the reference along the whole loop."""
    t, x = [0.0, 1.0, 2.0], [0.0, -4.6e-3, 0.0]
    bank = _bank(amm.Load.prescribed(t, x), "twinned", 1e6)
    ref = SDS([{}], "twinned", [25.0], 1e6)
    ours, theirs = _run_both(bank, ref, [(2.0, 25.0)], 80, x_of_t=lambda s: float(np.interp(s, t, x)))
    _assert_agree(ours, theirs)
    # the plateau: on loading, xi_S is the closed form at the stress
    peak = max(range(len(ours)), key=lambda m: ours[m]["sigma"][0])
    for a in ours[:peak]:
        sigma = a["sigma"][0]
        if S_S < sigma < S_F:
            closed = 0.5 * (1.0 + math.cos(math.pi * (S_F - sigma) / (S_F - S_S)))
            assert a["xi_s"][0] == pytest.approx(closed, abs=1e-9)
    assert ours[peak]["xi_s"][0] == 1.0 and ours[peak]["sigma"][0] > S_F
    la = L0 / (1.0 + 1e6 / E_M)
    assert ours[-1]["sigma"][0] < 1e-3  # released (to the core's stress tolerance): at its free length
    assert ours[-1]["length"][0] == pytest.approx(la * (1.0 + EPS_L), abs=1e-12)  # the residual strain


def test_superelastic_loop_above_a_f_with_stress_shifted_plateaus() -> None:
    """Austenite at 90 C stretched 5.6 mm and released: forward plateau from s_s + C_M (T - M_s)
    to s_f + C_M (T - M_s), reverse from C_A (T - A_s) down to C_A (T - A_f); back to austenite
    at its own length."""
    t, x = [0.0, 1.0, 2.0], [0.0, -5.6e-3, 0.0]
    bank = _bank(amm.Load.prescribed(t, x), "austenite", 1e6, 90.0)
    ref = SDS([{}], "austenite", [90.0], 1e6)
    ours, theirs = _run_both(bank, ref, [(2.0, 90.0)], 80, x_of_t=lambda s: float(np.interp(s, t, x)))
    _assert_agree(ours, theirs)
    fwd = [a["sigma"][0] for a in ours[:40] if 0.0 < a["xi_s"][0] < 1.0]
    rev = [a["sigma"][0] for a in ours[40:] if 0.0 < a["xi_s"][0] < 1.0]
    assert len(fwd) > 10 and len(rev) > 10
    assert S_S + C_M * (90.0 - M_S) < min(fwd) and max(fwd) < S_F + C_M * (90.0 - M_S)
    assert C_A * (90.0 - A_F) < min(rev) and max(rev) < C_A * (90.0 - A_S)
    assert ours[-1]["xi_s"][0] == 0.0 and ours[-1]["xi_t"][0] == 0.0
    assert ours[-1]["length"][0] == pytest.approx(L0, abs=1e-12)  # back at its installed 1 MPa


@pytest.mark.parametrize("sigma", [50e6, 95e6, 150e6])
def test_constant_stress_thermal_cycle_shifts_the_bands_by_sigma_over_c(sigma: float) -> None:
    """A detwinned wire under a constant stress heated to 110 C and cooled to 25 C. Heating:
    xi = (1 + cos(a_A (T - A_s - sigma/C_A)))/2. Cooling: below s_s the martensite forms twinned
    between M_s and M_f (the wire stays short); above s_f it forms detwinned between
    M_s + (sigma - s_s)/C_M and M_s + (sigma - s_f)/C_M (the full stroke back); inside the band
    part forms detwinned above M_s, and the rest below M_s in the share w(sigma)."""
    load = amm.Load.constant(sigma * AREA)
    bank = _bank(load, "detwinned", sigma)
    ref = SDS([{}], "detwinned", [25.0], sigma)
    ours, theirs = _run_both(bank, ref, [(1.0, 110.0), (1.0, 25.0)], 170, force=lambda _x: sigma * AREA)
    _assert_agree(ours, theirs)
    temps = np.concatenate([np.linspace(25.0, 110.0, 171)[1:], np.linspace(110.0, 25.0, 171)[1:]])
    a_a = math.pi / (A_F - A_S)
    for T, a in zip(temps[:170], ours[:170], strict=True):
        phi = min(max(a_a * (T - A_S - sigma / C_A), 0.0), math.pi)
        assert a["xi_s"][0] + a["xi_t"][0] == pytest.approx(0.5 * (1.0 + math.cos(phi)), abs=1e-9)
    end = ours[-1]
    la = L0 / (1.0 + EPS_L + sigma / E_M)
    if sigma < S_S:
        assert (end["xi_s"][0], end["xi_t"][0]) == (0.0, 1.0)
        assert end["length"][0] == pytest.approx(la * (1.0 + sigma / E_M), abs=1e-12)
        start = next(T for T, a in zip(temps[170:], ours[170:], strict=True) if a["xi_t"][0] > 0.0)
        assert M_S - 0.5 <= start <= M_S
    elif sigma > S_F:
        assert (end["xi_s"][0], end["xi_t"][0]) == (1.0, 0.0)
        assert end["length"][0] == pytest.approx(L0, abs=1e-12)
        band = [T for T, a in zip(temps[170:], ours[170:], strict=True) if 0.0 < a["xi_s"][0] < 1.0]
        assert M_S + (sigma - S_F) / C_M < min(band) and max(band) < M_S + (sigma - S_S) / C_M
    else:
        # half detwinned at M_s (theta = pi/2 at 95 MPa), the other half in the share w = 1/2
        u = (sigma - S_S) / (S_F - S_S)
        above = 0.5 * (1.0 + math.cos(math.pi * (1.0 - u)))
        w = 0.5 * (1.0 - math.cos(math.pi * u))
        assert end["xi_s"][0] == pytest.approx(above + w * (1.0 - above), abs=XI_TOL)
        assert end["xi_s"][0] + end["xi_t"][0] == pytest.approx(1.0, abs=1e-12)


def test_minor_loops_resume_without_jumps() -> None:
    """Under 50 MPa: heat to mid-band (79 C), cool into the gap between the bands (65 C, nothing
    moves), re-heat to 81 C (recovery resumes at its frontier, not before), cool into the
    martensite band (48 C, part turns twinned), heat through (110 C). And a superelastic minor
    loop at 90 C: into the forward plateau, back into the reverse one, and reloaded."""
    sigma = 50e6
    bank = _bank(amm.Load.constant(sigma * AREA), "detwinned", sigma)
    ref = SDS([{}], "detwinned", [25.0], sigma)
    segs = [(0.6, 79.0), (0.2, 65.0), (0.2, 81.0), (0.4, 48.0), (0.8, 110.0)]
    ours, theirs = _run_both(bank, ref, segs, 40, force=lambda _x: sigma * AREA)
    _assert_agree(ours, theirs)
    xi = np.array([a["xi_s"][0] + a["xi_t"][0] for a in ours])
    mid = xi[39]
    assert 0.2 < mid < 0.8
    assert np.all(xi[40:80] == mid)  # the gap between the bands: nothing moves
    # re-heated from 65 C: nothing moves below 79 C (its frontier), then it recovers on. At
    # 79 C itself the branch sits on its frontier, where the stress's root noise (0.1 Pa, so
    # a_A 0.1 Pa / C_A = 3e-9 rad of phi) may move it by at most that: 1e-9 allowed (measured
    # 1.2e-11 and 0).
    reheat = 65.0 + 16.0 * np.arange(1, 41) / 40
    assert np.all(xi[80:120][reheat < 79.0] == mid)
    assert np.abs(xi[80:120][reheat == 79.0] - mid).max() <= 1e-9
    assert np.all(np.diff(xi[80:120]) <= 0.0) and xi[119] < mid
    cooled = ours[159]
    assert cooled["xi_t"][0] > 0.0 and cooled["xi_s"][0] == ours[119]["xi_s"][0]  # twinned below s_s
    assert xi[-1] == 0.0

    t, x = [0.0, 0.5, 1.0, 1.5], [0.0, -3.0e-3, -1.2e-3, -4.0e-3]
    bank = _bank(amm.Load.prescribed(t, x), "austenite", 1e6, 90.0)
    ref = SDS([{}], "austenite", [90.0], 1e6)
    ours, theirs = _run_both(bank, ref, [(1.5, 90.0)], 90, x_of_t=lambda s: float(np.interp(s, t, x)))
    _assert_agree(ours, theirs)
    xs = np.array([a["xi_s"][0] for a in ours])
    assert 0.2 < xs[29] < 0.9 and xs[59] < xs[29] and xs[-1] > xs[29]
    assert np.abs(np.diff(xs)).max() < 0.1


@pytest.mark.parametrize("rule", ["linear", "reuss"])
def test_parallel_scattered_wires_under_a_spring(rule: str) -> None:
    """Three wires of one SDS with scattered diameters and transformation temperatures, against
    a pretensioned spring (150-230 MPa), heated by per-wire ramps through recovery and cooled back
    through stress-induced martensite above M_s: the load moves between the wires as each
    transforms at its own time; each wire's fractions, stress and length, and the SDS's
    contraction, follow the reference."""
    d = [0.15e-3 * f for f in (0.96, 1.0, 1.05)]
    a_s = [70.0, 71.5, 73.5]
    a_f = [78.5, 79.7, 82.0]
    over = [{"d": di, "A_s": s, "A_f": f} for di, s, f in zip(d, a_s, a_f, strict=True)]
    spring = lambda x: 8.0 + 1000.0 * x  # noqa: E731
    bank = amm.WireBank(
        P, 1, channels_per_sds=3, load=amm.Load.bias_spring(1000.0, preload=8.0), constitutive="brinson",
        initial_martensite="detwinned", install_stress=80e6, modulus_rule=rule,
        overrides={"diameter": np.array(d), "a_s": np.array(a_s), "a_f": np.array(a_f)},
    )
    ref = SDS(over, "detwinned", [25.0] * 3, 80e6, rule=rule)
    ref.settle(force=spring)
    assert bank.displacement[0, 0] == pytest.approx(ref.x, abs=1e-12)
    segs = [(1.0, [110.0, 105.0, 115.0]), (1.0, [25.0, 30.0, 20.0])]
    ours, theirs = _run_both(bank, ref, segs, 100, force=spring)
    worst = _assert_agree(ours, theirs)
    assert worst["xi"] < XI_TOL
    assert bank.displacement[0, 0] == pytest.approx(ref.x, abs=1e-12)
    stresses = np.array([a["sigma"] for a in ours])
    share = stresses[:, 0] / stresses.sum(axis=1)
    assert np.ptp(share) > 0.03  # the load moved between the wires
    assert all(a["xi_s"].max() == 0.0 for a in ours[95:100])  # all recovered
    assert ours[-1]["xi_s"].min() == 1.0  # all detwinned again, above M_s
