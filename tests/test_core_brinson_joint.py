"""The total-form law on the ankle joint and with the error-controlled step, through the Python
API (docs/physics.md, "Two martensites in the bank"): the cold antagonist detwins on Brinson's
branch through a stiff line, the adaptive step converges to the fine fixed step, and bad joint
inputs name their parameter."""

from __future__ import annotations

import math

import amm
import numpy as np
import pytest
from amm.errors import ParameterError

AREA = math.pi * 0.15e-3**2 / 4.0
S_S, S_F = 70e6, 120e6


def _joint(tendon_stiffness: float = 1e5, **kw: float) -> amm.Load:
    args = dict(
        moment_arm=0.014,
        inertia=1.7e-4,
        damping=0.02,
        tendon_stiffness=tendon_stiffness,
        tendon_preload=0.5,
        gravity_torque=0.025,
    )
    args.update(kw)
    return amm.Load.joint(**args)


def _bank(load: amm.Load, initial_martensite: str = "twinned") -> amm.WireBank:
    return amm.WireBank(
        amm.WireParams.table_a1(),
        1,
        load=load,
        constitutive="brinson",
        initial_martensite=initial_martensite,
    )


def test_stiff_line_antagonist_detwins_on_brinsons_branch() -> None:
    bank = _bank(_joint(1e5))
    np.testing.assert_array_equal(bank.twinned_fraction, [[0.0, 1.0]])
    bank.advance(0.5, current=np.array([[0.6, 0.0]]), dt=1e-4)
    assert bank.angle[0] > 0.15 and bank.angular_velocity[0] > 0.0
    sigma = bank.stress[0, 1]
    u = min(1.0, (sigma - S_S) / (S_F - S_S))
    closed = 0.5 * (1.0 - math.cos(math.pi * u))
    assert sigma > S_S
    assert abs(bank.detwinned_fraction[0, 1] - closed) < 1e-9
    assert closed > 0.5


def test_adaptive_converges_to_the_fine_fixed_step() -> None:
    def run(**method: object) -> float:
        bank = amm.WireBank(
            amm.WireParams.table_a1(), 1, load=amm.Load.constant(10e6 * AREA), constitutive="brinson"
        )
        bank.advance(0.3, current=0.9, duty=0.5, **method)  # type: ignore[arg-type]
        return float(bank.temperature[0, 0])

    reference = run(dt=1.25e-5)
    errors = [abs(run(method="adaptive", rtol=tol, atol=tol) - reference) for tol in (1e-6, 1e-8)]
    assert errors[1] < 0.3 * errors[0] and errors[1] < 1e-5, errors


@pytest.mark.parametrize(
    ("kw", "field"),
    [({"moment_arm": 0.0}, "joint.moment_arm"), ({"inertia": -1.0}, "joint.inertia")],
)
def test_bad_joint_inputs_name_the_parameter(kw: dict[str, float], field: str) -> None:
    with pytest.raises(ParameterError) as err:
        _bank(_joint(1e4, **kw))
    assert err.value.field == field
