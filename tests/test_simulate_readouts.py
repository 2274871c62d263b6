"""`amm.simulate` records the second-edition readouts: the two martensites and the sheath."""

import numpy as np
import pytest
from amm import Load, Sheath, WireParams, simulate
from amm.simulate import QUANTITIES, SHELL_DIM, snapshot

P = WireParams.table_a1()
#: Heat one wire under 10 N well past A_f, then let it cool (s, A).
HEAT = [(0.15, {"current": 1.2, "dt": 1e-4}), (8.0, {"current": 0.0, "dt": 1e-3})]


def test_liang_rogers_records_its_martensite_as_detwinned():
    """The rate form's martensite is always the stretched one: xi_S = xi, xi_T = 0, and a bare
    bank records no sheath."""
    tr = simulate(P, schedule=HEAT, load=Load.constant(1.0), record_every=0.05)
    assert np.array_equal(tr.detwinned_fraction, tr.martensite_fraction)
    assert np.all(tr.twinned_fraction == 0.0)
    assert tr.martensite_fraction.min() < 0.01  # it did transform
    assert "sheath_temperature" not in tr.fields() and "sheath_stored_heat" not in tr.fields()


def test_brinson_cooling_below_the_detwinning_band_forms_twinned_martensite():
    """Under 1 N (57 MPa, below `detwin_start_stress`) the heated wire goes to austenite and
    cools back into twinned martensite: xi_S falls from 1 to 0, xi_T rises from 0 to 1, and at
    every sample xi = xi_S + xi_T with both in [0, 1]."""
    assert 1.0 / P.area < P.detwin_start_stress
    tr = simulate(
        P, schedule=HEAT, load=Load.constant(1.0), record_every=0.05, bank_options={"constitutive": "brinson"}
    )
    xs, xt = tr.detwinned_fraction[:, 0], tr.twinned_fraction[:, 0]
    assert xs[0] == pytest.approx(1.0) and xt[0] == pytest.approx(0.0)
    assert xs[-1] < 1e-3 and xt[-1] > 0.999
    assert np.all((xs >= 0) & (xs <= 1) & (xt >= 0) & (xt <= 1))
    np.testing.assert_allclose(xs + xt, tr.martensite_fraction[:, 0], atol=1e-12)
    assert np.all(np.diff(xs) <= 1e-12)  # detwinned martensite only recovers here
    # Twinned martensite carries no transformation strain: the wire stays contracted.
    assert tr.contraction[-1, 0] > 0.9 * P.eps_r * P.length


def test_a_sheathed_trace_records_the_shells_and_their_heat():
    """Cast wires: the shells' temperatures (samples x wires x shells) fall outwards from the
    wire while it heats, and the heat stored in the cast closes the energy balance with the
    wire's counters."""
    sheath = Sheath.ecoflex_00_30()
    tr = simulate(
        P,
        schedule=[(0.1, {"current": 1.2, "dt": 1e-4})],
        wires=2,
        load=Load.constant(2.0),
        record_every=0.02,
        bank_options={"sheath": sheath},
    )
    shells = tr.sheath_temperature
    assert shells.ndim == 3 and shells.shape[:2] == (tr.time.size, 2) and shells.shape[2] >= 2
    end = shells[-1, 0]
    assert tr.temperature[-1, 0] > end[0] and np.all(np.diff(end) < 0)  # hottest at the wire
    assert end[-1] < end[0] and end[-1] >= P.ambient_temperature - 1e-9
    closure = (
        tr.energy_electrical - tr.energy_lost - tr.energy_latent - tr.stored_heat - tr.sheath_stored_heat
    )
    scale = tr.energy_electrical[-1].max()
    assert np.abs(closure).max() < 1e-6 * scale
    assert tr.sheath_stored_heat[-1, 0] > 0.5 * tr.energy_electrical[-1, 0]  # most heat went in the cast
    # The flat table has one column per wire and shell, with its unit.
    csv_columns = [c for c, *_ in tr._columns()]
    assert "sheath_temperature_C[1,0]" in csv_columns
    assert f"sheath_temperature_C[0,{shells.shape[2] - 1}]" in csv_columns


def test_sheath_readouts_carry_their_dimensions_into_xarray():
    pytest.importorskip("xarray")
    import amm

    tr = simulate(
        P,
        schedule=[(0.02, {"current": 1.0})],
        record_every=0.01,
        bank_options={"sheath": Sheath.ecoflex_00_30(), "constitutive": "brinson"},
    )
    ds = tr.to_xarray()
    assert ds["sheath_temperature"].dims == ("time", "wire", SHELL_DIM)
    assert ds["sheath_temperature"].attrs["units"] == QUANTITIES["sheath_temperature"][1] == "degC"
    assert ds["twinned_fraction"].dims == ("time", "wire")
    bank = amm.WireBank(P, 2, sheath=Sheath.ecoflex_00_30())
    snap = snapshot(bank)
    assert snap["sheath_temperature"].dims == ("system", "wire", SHELL_DIM)
    assert "detwinned_fraction" in snap and "sheath_temperature" not in snapshot(amm.WireBank(P, 1))
