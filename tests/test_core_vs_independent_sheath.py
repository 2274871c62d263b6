"""amm's silicone sheath against an independent reference of docs/physics.md, "Silicone sheath"
(tests/independent_sheath.py: 3000 equal-width finite volumes and scipy's BDF at rtol 1e-10,
where the core uses a few geometric shells with exact cylindrical resistances and TR-BDF2).

The wire stays below A_s (all martensite, no latent heat), so the comparison sees conduction,
contact, the face's loss and the Joule power only. The reference's own error: halving its cells
changes the wire's rise by 1.1e-5 K at 10 ms of a 0.43 K rise (second order, so 4e-6 K left at
3000 cells), far below the core's shell-count error, which is what the tolerances here are:
MODEL's accuracy target for the automatic count (0.5 % of the rise), and its second-order fall
with the shell count.
"""

from __future__ import annotations

import math

import amm
import numpy as np
import pytest
from independent_sheath import Cell, RadialReference, series_resistance

P = amm.WireParams.table_a1()
T0 = 25.0
TIMES = np.array([0.01, 0.03, 0.1, 0.3, 1.0, 1.01, 1.03, 1.1, 1.5, 3.0])
CURRENT, ON = 0.6, 1.0


def _cell(sheath: amm.Sheath) -> Cell:
    return Cell(
        cell_radius=sheath.cell_radius, conductivity=sheath.conductivity, density=sheath.density,
        specific_heat=sheath.specific_heat, outer_h=sheath.outer_h, outer_area_ratio=sheath.outer_area_ratio,
        contact_conductance=sheath.contact_conductance,
    )


def _core(sheath: amm.Sheath, times: np.ndarray, schedule: list[tuple[float, float]], dt: float = 1e-4
          ) -> dict[str, np.ndarray]:
    bank = amm.WireBank(P, 1, load=amm.Load.constant(1.0), sheath=sheath)
    edges = np.cumsum([d for d, _ in schedule])
    rows: dict[str, list[np.ndarray]] = {k: [] for k in ("wire", "shells", "e_el", "e_out", "stored")}
    for t in times:
        current = next(c for e, (_, c) in zip(edges, schedule, strict=True) if t <= e + 1e-12)
        bank.advance(t - bank.time[0], current=current, dt=dt)
        assert bank.status.tolist() == [0]
        assert bank.martensite_fraction[0, 0] == 1.0  # below A_s throughout
        rows["wire"].append(bank.temperature[0, 0])
        rows["shells"].append(bank.sheath_temperature[0, 0].copy())
        rows["e_el"].append(bank.energy_electrical[0, 0])
        rows["e_out"].append(bank.energy_lost[0, 0])
        rows["stored"].append(bank.sheath_stored_heat[0, 0])
    return {k: np.array(v) for k, v in rows.items()}


def _shell_centres(sheath: amm.Sheath, n: int) -> np.ndarray:
    """Log-centres of the core's geometric shells (docs/physics.md, "Equations and discretisation")."""
    rw = P.diameter / 2.0
    faces = rw * (sheath.cell_radius / rw) ** (np.arange(n + 1) / n)
    return np.sqrt(faces[1:] * faces[:-1])


@pytest.fixture(scope="module")
def preset_reference() -> dict[str, np.ndarray]:
    ref = RadialReference(_cell(amm.Sheath.ecoflex_00_30()), cells=3000)
    out = ref.run([(ON, CURRENT), (TIMES[-1] - ON, 0.0)], TIMES)
    out["centres"] = ref.centres
    return out


def test_wire_temperature_under_a_current_step_and_in_cooling(
    preset_reference: dict[str, np.ndarray],
) -> None:
    """The paper's cell (Ecoflex 00-30, 16 shells chosen automatically): 0.6 A for 1 s, then 2 s
    without current. The wire's rise is within MODEL's 0.5 % of the reference at every time
    (measured: 4.3e-3 at 10 ms, the documented worst case, below 1.3e-3 from 0.1 s on); with
    64 shells within 4e-4 (measured 2.6e-4), the error falling as the square of the shell width
    (16x from 16 to 64 shells; asserted above 10x)."""
    ref = preset_reference
    rise_ref = ref["wire"] - T0
    errors = {}
    for shells in (None, 64):
        ours = _core(amm.Sheath.ecoflex_00_30(shells=shells), TIMES, [(ON, CURRENT), (TIMES[-1] - ON, 0.0)])
        errors[shells] = np.abs((ours["wire"] - T0) / rise_ref - 1.0)
    assert errors[None].max() < 5e-3
    assert errors[None][TIMES >= 0.1].max() < 2e-3
    assert errors[64].max() < 4e-4
    assert (errors[None] / errors[64]).min() > 10.0


def test_shell_temperatures_follow_the_radial_profile(preset_reference: dict[str, np.ndarray]) -> None:
    """Each of the core's shells (at its log-centre) against the reference's profile there, as a
    share of the wire's rise. 16 shells (automatic): 1.4e-2 at 10 ms (the first shell, 75-90 um,
    spans half the 35 um diffusion length there), at most 4.7e-3 from 30 ms on, heated and
    cooling; 32 shells: four times less (second order). The profile falls outwards while heated."""
    ref = preset_reference
    worst = {}
    for shells in (None, 32):
        sheath = amm.Sheath.ecoflex_00_30(shells=shells)
        ours = _core(sheath, TIMES, [(ON, CURRENT), (TIMES[-1] - ON, 0.0)])
        n = ours["shells"].shape[1]
        theirs = np.array([np.interp(_shell_centres(sheath, n), ref["centres"], row) for row in ref["cells"]])
        worst[n] = (np.abs(ours["shells"] - theirs) / (ref["wire"] - T0)[:, None]).max(axis=1)
        heated = ours["shells"][TIMES <= ON]
        # (far shells still at ambient, to TR-BDF2's 2e-12 K undershoot at 10 ms)
        assert np.all(np.diff(heated, axis=1) <= 1e-9) and np.all(heated[:, 0] > heated[:, 1])
    assert worst[16][0] < 2e-2 and worst[16][1:].max() < 6e-3
    assert (worst[16] / worst[32]).min() > 3.0


def test_energy_counters_against_the_reference(preset_reference: dict[str, np.ndarray]) -> None:
    """The Joule energy agrees to 1e-4 of it (measured 2e-5), the heat held by the cast to 1e-3 of
    it from 0.1 s on (at 10 ms, when it is a few mJ in the first shells, to 2e-2); the heat
    through the sheet's faces, a small quantity carried by
    the coarse outer shells, converges to the reference as the shells' square (16 -> 64 shells)."""
    ref = preset_reference
    sched = [(ON, CURRENT), (TIMES[-1] - ON, 0.0)]
    ours = _core(amm.Sheath.ecoflex_00_30(), TIMES, sched)
    fine = _core(amm.Sheath.ecoflex_00_30(shells=64), TIMES, sched)
    np.testing.assert_allclose(ours["e_el"], ref["energy_electrical"], rtol=1e-4)
    stored = np.abs(ours["stored"] / ref["sheath_stored"] - 1.0)
    assert stored[0] < 2e-2 and stored[TIMES >= 0.1].max() < 1e-3  # measured 1.7e-2, 3.6e-4
    coarse = abs(ours["e_out"][-1] / ref["energy_out"][-1] - 1.0)
    finer = abs(fine["e_out"][-1] / ref["energy_out"][-1] - 1.0)
    assert finer < 1e-2 and coarse / finer > 10.0


def test_finite_contact_and_a_custom_cell() -> None:
    """A custom cell (1 mm radius, k 0.25, c 1300, h 20 on its whole surface) with an imperfect
    bond G_c = 2000 W/(m^2 K) and 32 shells: the contact's jump between the wire and the first
    shell and the wire's rise agree with the reference (1e-3 of the rise, the shell count's
    error at 32 shells being about 1e-3 at 10 ms)."""
    sheath = amm.Sheath(1.0e-3, 0.25, 1100.0, 1300.0, 20.0, shells=32, contact_conductance=2000.0)
    times = np.array([0.01, 0.05, 0.2, 0.5, 0.51, 0.6, 1.0])
    sched = [(0.5, 0.5), (0.5, 0.0)]
    ref_model = RadialReference(_cell(sheath), cells=3000)
    ref = ref_model.run(sched, times)
    ours = _core(sheath, times, sched)
    rise = ref["wire"] - T0
    assert np.abs((ours["wire"] - T0) / rise - 1.0).max() < 2e-3
    inner = _shell_centres(sheath, 32)[0]
    first = np.array([np.interp(inner, ref_model.centres, row) for row in ref["cells"]])
    jump_ref = ref["wire"] - first
    jump = ours["wire"] - ours["shells"][:, 0]
    assert np.all(jump_ref[:4] > 0.2 * rise[:4])  # the bond holds back a good part of the rise
    np.testing.assert_allclose(jump, jump_ref, rtol=5e-3, atol=1e-3 * rise.max())


def test_steady_state_against_the_series_resistances() -> None:
    """A small cell (0.4 mm radius, h 50: C R about 8 s) driven at 0.25 A for 120 s: the wire
    settles at T0 + i^2 R(T) R_series (docs/physics.md: contact + ln(r_c/r_w)/(2 pi k L) +
    1/(h S_out)) to 1e-4 of the rise, and so does the reference; the heat leaving through the
    face then equals the Joule power."""
    sheath = amm.Sheath(0.4e-3, 0.2, 1070.0, 1500.0, 50.0, shells=16)
    cell = _cell(sheath)
    ref_model = RadialReference(cell, cells=200)
    r_series = series_resistance(cell)
    r25, alpha = 57.0 * 0.080, 1.0e-3
    i2 = 0.25**2
    rise = i2 * r25 * r_series / (1.0 - i2 * r25 * alpha * r_series)  # T - T0 = i^2 R(T) R_series
    times = np.array([60.0, 120.0])
    ref = ref_model.run([(120.0, 0.25)], times)
    ours = _core(sheath, times, [(120.0, 0.25)], dt=2e-3)
    assert abs(ref["wire"][-1] - T0 - rise) < 1e-4 * rise
    assert abs(ours["wire"][-1] - T0 - rise) < 1e-4 * rise
    rw = P.diameter / 2.0
    closed = math.log(0.4e-3 / rw) / (2 * math.pi * 0.2 * 0.08) + 1.0 / (50.0 * 2 * math.pi * 0.4e-3 * 0.08)
    assert r_series == pytest.approx(closed, rel=1e-12)
    assert ref_model.steady_rise_per_watt() == pytest.approx(closed, rel=1e-5)  # 200 volumes: 3e-6
