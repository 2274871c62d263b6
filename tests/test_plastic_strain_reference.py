"""``bank.plastic_strain`` means the same under both laws: the wire's permanent elongation over
its installed length L0 (docs/physics.md, "Two martensites in the bank", Limits). The Brinson
step carries its unrecoverable strain from the austenite length L_A; the readout scales it."""

from __future__ import annotations

import math

import amm
import numpy as np
import pytest

P = amm.WireParams.table_a1()
SIGMA = 720e6  # above the bearing stress (679 MPa): g = trip (sigma/sigma_lim - 1) = 0.24


@pytest.mark.parametrize("law", ["liang_rogers", "brinson"])
def test_plastic_strain_is_the_elongation_over_l0_under_both_laws(law: str) -> None:
    """A wire recovered at 720 MPa (heated to 170 C, past A_f + sigma/C_A) against the same wire
    without the trip term: the difference of their lengths is L0 plastic_strain to 1e-12 m, and
    plastic_strain is eps_r g in the rate form, eps_r g L_A/L0 in the total form."""
    area = math.pi * P.diameter**2 / 4.0
    ends = {}
    for trip in (P.trip_coefficient, 0.0):
        kw: dict[str, object] = {"constitutive": law}
        if law == "brinson":
            kw["install_stress"] = SIGMA
        bank = amm.WireBank(P, 1, load=amm.Load.constant(SIGMA * area),
                            overrides={"trip_coefficient": np.array([trip])}, **kw)  # type: ignore[arg-type]
        bank.advance(1.0, temperature=170.0, dt=1e-4)
        assert bank.status.tolist() == [0] and bank.martensite_fraction[0, 0] == 0.0
        ends[trip] = (P.length - bank.contraction[0, 0], bank.plastic_strain[0, 0])
    (long, plastic), (short, none) = ends[P.trip_coefficient], ends[0.0]
    assert none == 0.0 and plastic > 0.0
    assert long - short == pytest.approx(P.length * plastic, abs=1e-12)
    g = P.trip_coefficient * (SIGMA / P.bearing_stress - 1.0)
    l_a = P.length / (1.0 + P.eps_r + SIGMA / P.e_m)
    expected = P.eps_r * g * (l_a / P.length if law == "brinson" else 1.0)
    assert plastic == pytest.approx(expected, rel=1e-6)
