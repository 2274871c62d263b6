"""Peer: fixed-step RK4 in Numba, ``prange`` over groups, an inner loop over the wires.

What a capable user would write: one compiled kernel, the time loop inside the group
loop (each group's state stays in cache, no synchronisation between steps), branch-free
rate evaluation (band and branch activity as selects), per-group scratch allocated once
before the time loop, nothing allocated in a step, ``fastmath`` off. ``error_model="numpy"``
(IEEE division, no Python ZeroDivisionError check per division: about 1.2x) and the re-anchoring
of a branch only for the wires that flip (a rare, well-predicted branch instead of a ``cos`` per
wire and step) are what a user tuning the kernel does first; the results are unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numba
import numpy as np
from numba import njit, prange

from ._common import COL, DEN_TINY, N_WIRES, initial_state, make_params, packed, steps

_PI = math.pi
_A, _L0, _S, _RCV, _HC, _EPSR, _EA, _DE = (
    COL[n] for n in ("A", "L0", "S", "rcv", "H_c", "eps_r", "E_A", "dE")
)
_AA, _BA, _AS, _AM, _BM, _MF = (COL[n] for n in ("a_A", "b_A", "A_s", "a_M", "b_M", "M_f"))
_T0, _H0, _H2, _RM, _RA, _ALM, _ALA, _TREF = (
    COL[n] for n in ("T0", "h0", "h2", "rho_M", "rho_A", "alpha_M", "alpha_A", "T_ref")
)
_K, _I2 = COL["k"], COL["i2"]

# rows of the per-group scratch matrix
_SGN, _BR_A, _BR_B, _BR_TB, _CT, _CS = 0, 1, 2, 3, 4, 5  # branch memory
_YT, _YXI, _YEPS, _YSIG = 6, 7, 8, 9  # stage state
_AT, _AXI, _AEPS, _ASIG = 10, 11, 12, 13  # RK4 accumulators
_FT, _FXI, _FEPS, _FSIG = 14, 15, 16, 17  # stage rates
_Q, _LT, _LS, _E, _ID = 18, 19, 20, 21, 22  # stage temporaries
_NROW = 23


@njit(fastmath=False, error_model="numpy", cache=True)
def _q(p, i2, T, xi, eps):
    rho_e = xi * p[_RM] * (1.0 + p[_ALM] * (T - p[_TREF])) + (1.0 - xi) * p[_RA] * (
        1.0 + p[_ALA] * (T - p[_TREF])
    )
    L = p[_L0] * (1.0 + eps - p[_EPSR])
    R = rho_e * L * L / (p[_A] * p[_L0])
    loss = (p[_H0] + p[_H2] * T * T) * p[_S] * (T - p[_T0])
    return (i2 * R - loss) / p[_RCV]


@njit(fastmath=False, error_model="numpy", cache=True)
def _check_branches(p, i2, T, xi, eps, sig, w):
    """Switch to the branch of sign(q), re-anchoring the wires that flip (rare: a branch)."""
    for j in range(T.shape[0]):
        q = _q(p, i2, T[j], xi[j], eps[j])
        if w[_SGN, j] * q < 0.0:
            sgn = -w[_SGN, j]
            heat = sgn > 0.0
            a = p[_AA] if heat else p[_AM]
            b = p[_BA] if heat else p[_BM]
            tb = p[_AS] if heat else p[_MF]
            ang = min(max(a * (T[j] - tb) + b * sig[j], 0.0), _PI)
            cr = math.cos(ang)
            den = 1.0 + cr if heat else 1.0 - cr
            wt = xi[j] if heat else 1.0 - xi[j]
            ok = den > DEN_TINY
            coef = -wt / (den if ok else 1.0) if ok else 0.0
            w[_SGN, j] = sgn
            w[_BR_A, j] = a
            w[_BR_B, j] = b
            w[_BR_TB, j] = tb
            w[_CT, j] = coef * a
            w[_CS, j] = coef * b


@njit(fastmath=False, error_model="numpy", cache=True)
def _rates(p, i2, w):
    """Rates at the stage state (rows _Y*) into rows _F*; returns xdot."""
    nw = w.shape[1]
    K = p[_K]
    B = 0.0
    for j in range(nw):
        T = w[_YT, j]
        xi = w[_YXI, j]
        sig = w[_YSIG, j]
        q = _q(p, i2, T, xi, w[_YEPS, j])
        E = p[_EA] + xi * p[_DE]
        ang = w[_BR_A, j] * (T - w[_BR_TB, j]) + w[_BR_B, j] * sig
        act = (w[_SGN, j] * q > 0.0) & (ang > 0.0) & (ang < _PI)
        s = math.sin(ang) if act else 0.0
        lT = w[_CT, j] * s
        lS = w[_CS, j] * s
        inv_d = 1.0 / (1.0 - lT * p[_HC] + lS * E * p[_EPSR])
        g = p[_A] * E
        K += g / p[_L0] * (1.0 - p[_EPSR] * E * lS * inv_d)
        B += p[_EPSR] * g * lT * q * inv_d
        w[_Q, j] = q
        w[_LT, j] = lT
        w[_LS, j] = lS
        w[_E, j] = E
        w[_ID, j] = inv_d
    xdot = -B / K
    epsdot = -xdot / p[_L0]
    for j in range(nw):
        E = w[_E, j]
        xidot = (w[_LT, j] * w[_Q, j] + w[_LS, j] * E * epsdot) * w[_ID, j]
        w[_FT, j] = w[_Q, j] + p[_HC] * xidot
        w[_FXI, j] = xidot
        w[_FEPS, j] = epsdot
        w[_FSIG, j] = E * (epsdot - p[_EPSR] * xidot)
    return xdot


@njit(fastmath=False, error_model="numpy", cache=True)
def _stage(T, xi, eps, sig, w, h, weight):
    """Accumulate weight * rates, and set the next stage state y + h * rates."""
    for j in range(T.shape[0]):
        w[_AT, j] += weight * w[_FT, j]
        w[_AXI, j] += weight * w[_FXI, j]
        w[_AEPS, j] += weight * w[_FEPS, j]
        w[_ASIG, j] += weight * w[_FSIG, j]
        w[_YT, j] = T[j] + h * w[_FT, j]
        w[_YXI, j] = xi[j] + h * w[_FXI, j]
        w[_YEPS, j] = eps[j] + h * w[_FEPS, j]
        w[_YSIG, j] = sig[j] + h * w[_FSIG, j]


@njit(parallel=True, fastmath=False, error_model="numpy", cache=True)
def _integrate(P, T, xi, eps, sig, x, n_steps, n_on, dt):
    n_groups, nw = T.shape
    for g in prange(n_groups):
        p = P[g]
        Tg, xig, epsg, sigg = T[g], xi[g], eps[g], sig[g]
        w = np.zeros((_NROW, nw))
        for j in range(nw):  # heating branch anchored at phi_r = 0, xi_r = 1
            w[_SGN, j] = 1.0
            w[_BR_A, j] = p[_AA]
            w[_BR_B, j] = p[_BA]
            w[_BR_TB, j] = p[_AS]
            w[_CT, j] = -0.5 * p[_AA]
            w[_CS, j] = -0.5 * p[_BA]
        xg = x[g]
        h2 = 0.5 * dt
        for n in range(n_steps):
            i2 = p[_I2] if n < n_on else 0.0
            _check_branches(p, i2, Tg, xig, epsg, sigg, w)
            for j in range(nw):
                w[_AT, j] = 0.0
                w[_AXI, j] = 0.0
                w[_AEPS, j] = 0.0
                w[_ASIG, j] = 0.0
                w[_YT, j] = Tg[j]
                w[_YXI, j] = xig[j]
                w[_YEPS, j] = epsg[j]
                w[_YSIG, j] = sigg[j]
            k1 = _rates(p, i2, w)
            _stage(Tg, xig, epsg, sigg, w, h2, 1.0)
            k2 = _rates(p, i2, w)
            _stage(Tg, xig, epsg, sigg, w, h2, 2.0)
            k3 = _rates(p, i2, w)
            _stage(Tg, xig, epsg, sigg, w, dt, 2.0)
            k4 = _rates(p, i2, w)
            c = dt / 6.0
            for j in range(nw):
                Tg[j] += c * (w[_AT, j] + w[_FT, j])
                xig[j] += c * (w[_AXI, j] + w[_FXI, j])
                epsg[j] += c * (w[_AEPS, j] + w[_FEPS, j])
                sigg[j] += c * (w[_ASIG, j] + w[_FSIG, j])
            xg += c * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        x[g] = xg


def run(
    n_groups: int,
    duration: float,
    dt: float,
    current: float = 1.2,
    duty: float = 1.0,
    cool_after: float | None = None,
    overrides: Mapping[str, float | np.ndarray] | None = None,
    threads: int | None = None,
) -> dict[str, np.ndarray]:
    """Integrate ``n_groups`` groups with fixed-step RK4; returns final ``T, xi, x``."""
    p = make_params(n_groups, {"current": current, "duty": duty, **(overrides or {})})
    s = initial_state(p)
    n_steps, n_on = steps(duration, dt, cool_after)
    if threads is not None:
        numba.set_num_threads(threads)
    P = packed(p)
    T, xi, eps, sig, x = (np.ascontiguousarray(s[n]) for n in ("T", "xi", "eps", "sigma", "x"))
    assert T.shape[1] == N_WIRES
    _integrate(P, T, xi, eps, sig, x, n_steps, n_on, dt)
    return {"T": T, "xi": xi, "eps": eps, "sigma": sig, "x": x}


def warmup() -> None:
    """Compile (or load from cache) the kernel."""
    run(2, 1e-4, 1e-5)
