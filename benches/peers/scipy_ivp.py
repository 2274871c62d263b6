"""Peer: ``scipy.integrate.solve_ivp`` once per group (the slow baseline).

The right-hand side is vectorised over the group's 8 wires with NumPy. Branch changes
(sign changes of the net heating rate ``q``) and band entries (an adaptive step could
otherwise jump over the whole transformation band) are located with terminal events;
the drive edge (current off at ``cool_after``) splits the integration. ``run`` forces a
fixed step (RK45 with ``first_step = max_step = dt`` and tolerances so loose that every
step is accepted, i.e. fixed-step Dormand-Prince 5(4), as solve_ivp has no plain RK4);
``run_adaptive`` uses RK45 with error control.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from scipy.integrate import solve_ivp

from ._common import DEN_TINY, N_WIRES, derived, initial_state, make_params

_NW = N_WIRES


class _Group:
    """One group: scalar parameters, branch memory of its wires, the right-hand side."""

    def __init__(self, c: Mapping[str, float]) -> None:
        self.c = c
        self.sgn = np.ones(_NW)
        self.cT = np.full(_NW, -0.5 * c["a_A"])
        self.cS = np.full(_NW, -0.5 * c["b_A"])

    def q(self, i2: float, T, xi, eps):
        c = self.c
        rho_e = xi * c["rho_M"] * (1.0 + c["alpha_M"] * (T - c["T_ref"])) + (1.0 - xi) * c["rho_A"] * (
            1.0 + c["alpha_A"] * (T - c["T_ref"])
        )
        L = c["L0"] * (1.0 + eps - c["eps_r"])
        R = rho_e * L * L / (c["A"] * c["L0"])
        return (i2 * R - (c["h0"] + c["h2"] * T * T) * c["S"] * (T - c["T0"])) / c["rcv"]

    def angle(self, T, sig, heat):
        c = self.c
        return np.where(
            heat, c["a_A"] * (T - c["A_s"]) + c["b_A"] * sig, c["a_M"] * (T - c["M_f"]) + c["b_M"] * sig
        )

    def check_branches(self, i2: float, y: np.ndarray, force=()) -> None:
        c = self.c
        T, xi, eps, sig = y[1:].reshape(4, _NW)
        q = self.q(i2, T, xi, eps)
        flip = self.sgn * q < 0.0
        flip[list(force)] = True
        if not flip.any():
            return
        self.sgn = np.where(flip, -self.sgn, self.sgn)
        heat = self.sgn > 0.0
        ang_r = np.clip(self.angle(T, sig, heat), 0.0, math.pi)
        den = np.where(heat, 1.0 + np.cos(ang_r), 1.0 - np.cos(ang_r))
        w = np.where(heat, xi, 1.0 - xi)
        coef = np.where(den > DEN_TINY, -w / np.where(den > DEN_TINY, den, 1.0), 0.0)
        self.cT = np.where(flip, coef * np.where(heat, c["a_A"], c["a_M"]), self.cT)
        self.cS = np.where(flip, coef * np.where(heat, c["b_A"], c["b_M"]), self.cS)

    def rhs(self, i2: float, y: np.ndarray) -> np.ndarray:
        c = self.c
        T, xi, eps, sig = y[1:].reshape(4, _NW)
        q = self.q(i2, T, xi, eps)
        E = c["E_A"] + xi * c["dE"]
        ang = self.angle(T, sig, self.sgn > 0.0)
        act = (self.sgn * q > 0.0) & (ang > 0.0) & (ang < math.pi)
        s = np.where(act, np.sin(ang), 0.0)
        lT = self.cT * s
        lS = self.cS * s
        D = 1.0 - lT * c["H_c"] + lS * E * c["eps_r"]
        g = c["A"] * E
        K = c["k"] + np.sum(g / c["L0"] * (1.0 - c["eps_r"] * E * lS / D))
        B = np.sum(c["eps_r"] * g * lT * q / D)
        xdot = -B / K
        epsdot = -xdot / c["L0"]
        xidot = (lT * q + lS * E * epsdot) / D
        return np.concatenate(
            ([xdot], q + c["H_c"] * xidot, xidot, np.full(_NW, epsdot), E * (epsdot - c["eps_r"] * xidot))
        )


def _integrate_group(c, y0, segments, solver_kw) -> np.ndarray:
    grp = _Group(c)
    y = y0.copy()
    for t_a, t_b, i2 in segments:
        grp.check_branches(i2, y)
        t = t_a
        skip: set[int] = set()  # band-entry events sitting at zero at the restart point
        while t < t_b:
            events = []
            for j in range(_NW):

                def ev_q(_t, yy, j=j, i2=i2):
                    return grp.q(i2, yy[1 + j], yy[1 + _NW + j], yy[1 + 2 * _NW + j])

                ev_q.terminal = True
                ev_q.direction = -grp.sgn[j]
                events.append(ev_q)
            for j in range(_NW):
                heat = grp.sgn[j] > 0.0
                edge = 0.0 if heat else math.pi  # where the active branch's band is entered

                def ev_band(_t, yy, j=j, heat=heat, edge=edge):
                    return float(grp.angle(yy[1 + j], yy[1 + 3 * _NW + j], heat)) - edge

                ev_band.terminal = _NW + j not in skip
                ev_band.direction = 1.0 if heat else -1.0
                events.append(ev_band)
            sol = solve_ivp(lambda _t, yy, i2=i2: grp.rhs(i2, yy), (t, t_b), y, events=events, **solver_kw)
            if sol.status < 0:
                raise RuntimeError(sol.message)
            y = sol.y[:, -1].copy()
            if sol.status == 1:
                t = float(sol.t[-1])
                fired = [m for m, te in enumerate(sol.t_events) if len(te)]
                flips = [m for m in fired if m < _NW]
                if flips:
                    grp.check_branches(i2, y, force=flips)
                g = np.array([ev(t, y) for ev in events])
                skip = {m for m in range(_NW, 2 * _NW) if abs(g[m]) < 1e-9}
            else:
                t = t_b
    return y


def _run(n_groups, duration, current, duty, cool_after, overrides, solver_kw):
    p = make_params(n_groups, {"current": current, "duty": duty, **(overrides or {})})
    d = derived(p)
    s = initial_state(p)
    out_T = np.empty((n_groups, _NW))
    out_xi = np.empty((n_groups, _NW))
    out_x = np.empty(n_groups)
    for g in range(n_groups):
        c = {name: float(v[g]) for name, v in d.items()}
        if cool_after is None or cool_after >= duration:
            segments = [(0.0, duration, c["i2"])]
        else:
            segments = [(0.0, cool_after, c["i2"]), (cool_after, duration, 0.0)]
        y0 = np.concatenate(([s["x"][g]], s["T"][g], s["xi"][g], s["eps"][g], s["sigma"][g]))
        y = _integrate_group(c, y0, segments, solver_kw)
        out_x[g] = y[0]
        out_T[g] = y[1 : 1 + _NW]
        out_xi[g] = y[1 + _NW : 1 + 2 * _NW]
    return {"T": out_T, "xi": out_xi, "x": out_x}


def run(
    n_groups: int,
    duration: float,
    dt: float,
    current: float = 1.2,
    duty: float = 1.0,
    cool_after: float | None = None,
    overrides: Mapping[str, float | np.ndarray] | None = None,
) -> dict[str, np.ndarray]:
    """Fixed step ``dt`` (every RK45 step accepted); returns final ``T, xi, x``."""
    kw = {"method": "RK45", "first_step": dt, "max_step": dt, "rtol": 1e3, "atol": 1e3}
    return _run(n_groups, duration, current, duty, cool_after, overrides, kw)


def run_adaptive(
    n_groups: int,
    duration: float,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    current: float = 1.2,
    duty: float = 1.0,
    cool_after: float | None = None,
    overrides: Mapping[str, float | np.ndarray] | None = None,
) -> dict[str, np.ndarray]:
    """Adaptive RK45 (Dormand-Prince 5(4)); ``atol`` is scaled per component."""
    c0 = derived(make_params(1))
    # component scales: x ~ 4 mm, T ~ 100 C, xi ~ 1, eps ~ 0.05, sigma ~ 1e7 Pa
    scale = np.concatenate(
        ([4e-3], np.full(_NW, 100.0), np.ones(_NW), np.full(_NW, float(c0["eps_r"][0])), np.full(_NW, 1e7))
    )
    kw = {"method": "RK45", "rtol": rtol, "atol": atol * scale}
    return _run(n_groups, duration, current, duty, cool_after, overrides, kw)
