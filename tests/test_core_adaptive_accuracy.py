"""The adaptive solver converges to RK4's solution through the heating transformation of the
paper's SDS (the equal-accuracy workload of benches/compare.py: eight wires against the
500 N/m bias spring, 1.2 A for 0.15 s, then cooling), sampled in the middle of the band.

A long adaptive step once passed the band entry its start extrapolated beyond it (a heated
wire's temperature rises ever faster) and left the transformation it skipped out: 0.99 um of
contraction and 8.75e-3 K at t = 0.075 s, the same at every tolerance from 1e-6 to 1e-10, which
the benchmark's 1 um criterion passed by a hair.
"""

from __future__ import annotations

import amm
import numpy as np
import pytest

SAMPLES = (0.075, 0.15, 0.3)


def _samples(**solver: float | str) -> list[tuple[np.ndarray, np.ndarray]]:
    bank = amm.WireBank(amm.WireParams.table_a1(), 1, channels_per_sds=8, load=amm.Load.bias_spring(500.0))
    out, t = [], 0.0
    for s in SAMPLES:
        bank.advance(s - t, current=1.2 if s <= 0.15 else 0.0, **solver)  # type: ignore[arg-type]
        t = s
        assert bank.status.tolist() == [0]
        out.append((bank.temperature[0].copy(), bank.displacement[0].copy()))
    return out


@pytest.fixture(scope="module")
def reference() -> list[tuple[np.ndarray, np.ndarray]]:
    fine = _samples(method="rk4", dt=0.15 / 2**16)
    half = _samples(method="rk4", dt=0.15 / 2**15)
    # RK4 converged (second order where a wire crosses its band's edge between two steps)
    for (t_a, x_a), (t_b, x_b) in zip(fine, half, strict=True):
        assert np.abs(x_a - x_b).max() < 1e-10 and np.abs(t_a - t_b).max() < 1e-6
    return fine


@pytest.mark.parametrize("tol", [1e-5, 1e-7, 1e-9])
def test_adaptive_converges_to_rk4_mid_transformation(reference, tol: float) -> None:
    ours = _samples(method="adaptive", rtol=tol, atol=tol)
    dx = max(float(np.abs(a[1] - b[1]).max()) for a, b in zip(ours, reference, strict=True))
    dt = max(float(np.abs(a[0] - b[0]).max()) for a, b in zip(ours, reference, strict=True))
    # mid-band at the first sample: xi about 0.53
    assert dx < 1e-8 and dt < 1e-4, (tol, dx, dt)
