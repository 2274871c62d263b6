"""Loads and drive of the core: equivalent load laws agree, the series circuit and PWM."""

from __future__ import annotations

import math

import amm
import numpy as np
import pytest

P = amm.WireParams.table_a1()


def _heat(load: amm.Load, **kw: object) -> amm.WireBank:
    bank = amm.WireBank(P, 1, channels_per_sds=2, load=load, **kw)  # type: ignore[arg-type]
    bank.advance(0.2, current=1.2, dt=5e-5)
    return bank


def test_linear_table_equals_spring() -> None:
    spring = _heat(amm.Load.bias_spring(800.0, preload=0.3))
    table = _heat(amm.Load.tabulated([0.0, 0.002, 0.01], [0.3, 0.3 + 1.6, 0.3 + 8.0]))
    assert table.displacement[0, 0] == pytest.approx(spring.displacement[0, 0], rel=1e-9)
    assert table.force[0, 0] == pytest.approx(spring.force[0, 0], rel=1e-9)


def test_nonlinear_table_force_follows_the_law() -> None:
    x = np.linspace(0, 0.006, 7)
    f = 0.2 + 2e5 * x**2
    bank = _heat(amm.Load.tabulated(x, f))
    stroke = bank.displacement[0, 0]
    assert bank.force[0, 0] == pytest.approx(np.interp(stroke, x, f), rel=1e-3)


def test_blocked_equals_a_very_stiff_spring_and_keeps_its_length() -> None:
    blocked = _heat(amm.Load.blocked())
    stiff = _heat(amm.Load.bias_spring(1e8))
    assert abs(blocked.displacement[0, 0]) < 1e-12
    assert blocked.force[0, 0] == pytest.approx(stiff.force[0, 0], rel=5e-3)
    assert blocked.force[0, 0] > 10.0  # it builds a large isometric force


def test_prescribed_displacement_stretches_a_cold_wire_elastically() -> None:
    """Pulling a cold wire by -X (negative contraction) gives F = A E_M (-X) / L0; pushing it
    shorter than its length makes it slack (a wire never pushes)."""
    t = [0.0, 0.1, 0.2, 0.3]
    x = [0.0, -2e-5, -1e-5, 3e-5]
    bank = amm.WireBank(P, 1, load=amm.Load.prescribed(t, x))
    area = math.pi * P.diameter**2 / 4
    for t_end, x_expected in [(0.05, -1e-5), (0.1, -2e-5), (0.15, -1.5e-5), (0.2, -1e-5)]:
        bank.advance(t_end - bank.time[0], dt=1e-4)
        assert bank.displacement[0, 0] == pytest.approx(x_expected, rel=1e-9)
        assert bank.force[0, 0] == pytest.approx(area * P.e_m * -x_expected / P.length, rel=1e-9)
    bank.advance(0.1, dt=1e-4)
    assert bank.force[0, 0] == 0.0
    assert bank.stress[0, 0] == 0.0
    assert bank.displacement[0, 0] == pytest.approx(0.0, abs=1e-9)  # the free wire's own length


def test_constant_force_sets_the_stress() -> None:
    bank = amm.WireBank(P, 1, channels_per_sds=3, load=amm.Load.constant(6.0))
    area = math.pi * P.diameter**2 / 4
    assert bank.stress[0] == pytest.approx(np.full(3, 2.0 / area))
    bank.advance(0.3, current=1.0, dt=1e-4)
    assert bank.stress[0] == pytest.approx(np.full(3, 2.0 / area), rel=1e-9)


def test_voltage_drive_through_the_series_circuit() -> None:
    """i = V / (sum of strand resistances + sampling + lead), V_samp = i * R_samp."""
    bank = amm.WireBank(P, 2, channels_per_sds=2, strands_per_channel=2, sampling_resistance=1.0,
                        lead_resistance=2.38)
    r_strand = P.resistance_per_length * P.length
    expected_r = 2 * r_strand
    assert bank.channel_resistance == pytest.approx(np.full((2, 2), expected_r))
    i = bank.channel_current(14.0)
    assert i == pytest.approx(np.full((2, 2), 14.0 / (expected_r + 1.0 + 2.38)))
    assert bank.sampling_voltage(14.0) == pytest.approx(i * 1.0)
    # A short pulse from cold: the Joule energy of each strand is i^2 R dt (R changes little).
    bank.advance(1e-3, voltage=np.array([[14.0, 0.0], [7.0, 7.0]]), dt=1e-5)
    e = bank.energy_electrical
    assert e[0, 2:] == pytest.approx([0.0, 0.0])
    expected = (14.0 / (expected_r + 3.38)) ** 2 * r_strand * 1e-3
    assert e[0, 0] == pytest.approx(expected, rel=2e-3)
    assert e[1, 0] == pytest.approx(expected / 4, rel=2e-3)


def test_resolved_pwm_energy_is_duty_times_full_on() -> None:
    """Below A_s (constant resistance up to the tempco) the Joule energy of a resolved PWM is the
    duty fraction of the always-on energy, per period."""
    p = P.replace(alpha_m=0.0, alpha_a=0.0)
    on = amm.WireBank(p, 1)
    on.advance(0.05, current=0.5, dt=1e-4)
    pwm = amm.WireBank(p, 1)
    pwm.advance(0.05, current=0.5, duty=0.3, pwm="resolved", pwm_period=5e-3, dt=1e-4)
    assert pwm.energy_electrical[0, 0] == pytest.approx(0.3 * on.energy_electrical[0, 0], rel=1e-9)
    averaged = amm.WireBank(p, 1)
    averaged.advance(0.05, current=0.5, duty=0.3, dt=1e-4)
    assert averaged.energy_electrical[0, 0] == pytest.approx(pwm.energy_electrical[0, 0], rel=1e-9)


def test_per_wire_parameters_scatter_inside_one_bank() -> None:
    h = np.array([50.0, 100.0, 200.0])
    bank = amm.WireBank(P.replace(alpha_m=0.0), 3, overrides={"h0": h})
    bank.advance(80.0, current=0.1, dt=2e-2)
    _, surface = math.pi * P.diameter**2 / 4, math.pi * P.diameter * P.length
    rise = 0.1**2 * P.resistance_per_length * P.length / (h * surface)
    assert bank.temperature[:, 0] == pytest.approx(P.ambient_temperature + rise, rel=1e-3)


def test_failed_system_does_not_affect_the_others() -> None:
    bank = amm.WireBank(P, 3, channels_per_sds=8, load=amm.Load.bias_spring(500.0))
    bank.advance(0.2, current=1.2, method="adaptive", max_steps=5)
    assert (bank.status == 1).all()
    good = amm.WireBank(P, 3, channels_per_sds=8, load=amm.Load.bias_spring(500.0))
    good.advance(0.2, current=1.2, method="adaptive")
    assert (good.status == 0).all()
    with pytest.raises(amm.SolverError, match="step budget"):
        amm.WireBank(P, 1).advance(0.2, current=1.2, method="adaptive", max_steps=3, strict=True)
