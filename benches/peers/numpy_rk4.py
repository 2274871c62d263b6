"""Peer: fixed-step RK4 in NumPy, vectorised over groups and wires (arrays (n_groups, 8))."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ._common import DEN_TINY, derived, initial_state, make_params, steps


class _Model:
    """Derived parameters as (n_groups, 1) columns, and the per-wire branch memory."""

    def __init__(self, p: Mapping[str, np.ndarray], state: Mapping[str, np.ndarray]) -> None:
        d = derived(p)
        self.c = {name: v[:, None] for name, v in d.items()}
        shape = state["T"].shape
        c = self.c
        # heating branch anchored at phi_r = 0, xi_r = 1: dxi/dphi = -sin(phi) / 2
        self.sgn = np.ones(shape)
        self.a = np.broadcast_to(c["a_A"], shape).copy()
        self.b = np.broadcast_to(c["b_A"], shape).copy()
        self.tb = np.broadcast_to(c["A_s"], shape).copy()
        self.cT = -0.5 * self.a
        self.cS = -0.5 * self.b

    def q(self, i2: np.ndarray, T: np.ndarray, xi: np.ndarray, eps: np.ndarray) -> np.ndarray:
        c = self.c
        rho_e = xi * c["rho_M"] * (1.0 + c["alpha_M"] * (T - c["T_ref"])) + (1.0 - xi) * c["rho_A"] * (
            1.0 + c["alpha_A"] * (T - c["T_ref"])
        )
        L = c["L0"] * (1.0 + eps - c["eps_r"])
        R = rho_e * L * L / (c["A"] * c["L0"])
        loss = (c["h0"] + c["h2"] * T * T) * c["S"] * (T - c["T0"])
        return (i2 * R - loss) / c["rcv"]

    def check_branches(self, i2: np.ndarray, T, xi, eps, sig) -> None:
        """Switch to the branch given by the sign of q, re-anchoring where it changes."""
        c = self.c
        q = self.q(i2, T, xi, eps)
        flip = self.sgn * q < 0.0
        if not flip.any():
            return
        sgn = np.where(flip, -self.sgn, self.sgn)
        heat = sgn > 0.0
        a = np.where(heat, c["a_A"], c["a_M"])
        b = np.where(heat, c["b_A"], c["b_M"])
        tb = np.where(heat, c["A_s"], c["M_f"])
        ang_r = np.clip(a * (T - tb) + b * sig, 0.0, math.pi)
        den = np.where(heat, 1.0 + np.cos(ang_r), 1.0 - np.cos(ang_r))
        w = np.where(heat, xi, 1.0 - xi)
        coef = np.where(den > DEN_TINY, -w / np.where(den > DEN_TINY, den, 1.0), 0.0)
        self.sgn = sgn
        self.a = np.where(flip, a, self.a)
        self.b = np.where(flip, b, self.b)
        self.tb = np.where(flip, tb, self.tb)
        self.cT = np.where(flip, coef * a, self.cT)
        self.cS = np.where(flip, coef * b, self.cS)

    def rates(self, i2, T, xi, eps, sig):
        c = self.c
        q = self.q(i2, T, xi, eps)
        E = c["E_A"] + xi * c["dE"]
        ang = self.a * (T - self.tb) + self.b * sig
        act = (self.sgn * q > 0.0) & (ang > 0.0) & (ang < math.pi)
        s = np.where(act, np.sin(ang), 0.0)
        lT = self.cT * s
        lS = self.cS * s
        D = 1.0 - lT * c["H_c"] + lS * E * c["eps_r"]
        g = c["A"] * E
        K = c["k"][:, 0] + np.sum(g / c["L0"] * (1.0 - c["eps_r"] * E * lS / D), axis=1)
        B = np.sum(c["eps_r"] * g * lT * q / D, axis=1)
        xdot = -B / K
        epsdot = -xdot[:, None] / c["L0"]
        xidot = (lT * q + lS * E * epsdot) / D
        return (
            q + c["H_c"] * xidot,
            xidot,
            np.broadcast_to(epsdot, T.shape),
            E * (epsdot - c["eps_r"] * xidot),
            xdot,
        )


def run(
    n_groups: int,
    duration: float,
    dt: float,
    current: float = 1.2,
    duty: float = 1.0,
    cool_after: float | None = None,
    overrides: Mapping[str, float | np.ndarray] | None = None,
) -> dict[str, np.ndarray]:
    """Integrate ``n_groups`` groups with fixed-step RK4; returns final ``T, xi, x``."""
    p = make_params(n_groups, {"current": current, "duty": duty, **(overrides or {})})
    s = initial_state(p)
    m = _Model(p, s)
    n_steps, n_on = steps(duration, dt, cool_after)
    i2_on = m.c["i2"]
    i2_off = np.zeros_like(i2_on)
    y = [s["T"], s["xi"], s["eps"], s["sigma"]]
    x = s["x"]
    h2 = 0.5 * dt
    for n in range(n_steps):
        i2 = i2_on if n < n_on else i2_off
        m.check_branches(i2, *y)
        k1 = m.rates(i2, *y)
        k2 = m.rates(i2, *[v + h2 * kv for v, kv in zip(y, k1[:4], strict=True)])
        k3 = m.rates(i2, *[v + h2 * kv for v, kv in zip(y, k2[:4], strict=True)])
        k4 = m.rates(i2, *[v + dt * kv for v, kv in zip(y, k3[:4], strict=True)])
        y = [
            v + dt / 6.0 * (a + 2.0 * b + 2.0 * c + d)
            for v, a, b, c, d in zip(y, k1[:4], k2[:4], k3[:4], k4[:4], strict=True)
        ]
        x = x + dt / 6.0 * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4])
    return {"T": y[0], "xi": y[1], "eps": y[2], "sigma": y[3], "x": x}
