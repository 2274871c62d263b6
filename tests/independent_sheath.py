"""Independent reference of a wire cast in a silicone cell (radial conduction).

Written from the specification (``docs/physics.md``: "Silicone sheath", its equations, and
"The sheath in the bank"; ``docs/model.md``: "Heat balance", "Resistance"), not from the ``amm``
source. The core divides the cell into a few geometric shells joined by exact cylindrical
resistances and steps them with TR-BDF2; this reference uses a different discretisation:

- ``cells`` finite volumes of equal width ``dr`` from ``r_w`` to ``r_c`` (thousands), the flux
  through a face at ``r_f`` being ``2 pi r_f L k (T_i - T_{i+1})/dr`` (second order in ``dr``);
- the wire one node, joined to the first cell centre through the contact ``G_c 2 pi r_w L`` and
  half a cell of silicone ``2 pi r_w L k/(dr/2)`` in series;
- the last cell joined to the air through half a cell, ``2 pi r_c L k/(dr/2)``, and the face,
  ``h_out S_out`` with ``S_out = outer_area_ratio 2 pi r_c L``, in series;
- time by ``scipy.integrate.solve_ivp`` (BDF, rtol 1e-10, with the tridiagonal Jacobian).

The wire (below ``A_s``, so all martensite and no latent heat) gains ``i^2 R(T)`` with
``R = R_25 (1 + alpha_M (T - T_ref))`` (docs/model.md, "Resistance", at ``xi = 1`` and its
installed length).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.sparse import bmat, csr_matrix, diags


@dataclass(frozen=True)
class Cell:
    wire_diameter: float = 0.15e-3
    length: float = 0.080
    wire_density: float = 6450.0
    wire_specific_heat: float = 837.0
    resistance_25: float = 57.0 * 0.080  # ohm, martensite at T_ref
    alpha_m: float = 1.0e-3
    t_ref: float = 25.0
    cell_radius: float = 1.5469e-3
    conductivity: float = 0.2
    density: float = 1070.0
    specific_heat: float = 1500.0
    outer_h: float = 10.0
    outer_area_ratio: float = 1.0
    contact_conductance: float = math.inf
    ambient: float = 25.0


class RadialReference:
    def __init__(self, cell: Cell, cells: int = 3000) -> None:
        self.c = cell
        rw = cell.wire_diameter / 2.0
        L = cell.length
        k = cell.conductivity
        self.faces = np.linspace(rw, cell.cell_radius, cells + 1)
        self.centres = 0.5 * (self.faces[1:] + self.faces[:-1])
        dr = self.faces[1] - self.faces[0]
        vol = math.pi * (self.faces[1:] ** 2 - self.faces[:-1] ** 2) * L
        self.cap = np.concatenate([[cell.wire_density * cell.wire_specific_heat * math.pi * rw**2 * L],
                                   cell.density * cell.specific_heat * vol])
        inner = 2.0 * math.pi * rw * L * k / (0.5 * dr)
        if math.isfinite(cell.contact_conductance):
            inner = 1.0 / (1.0 / inner + 1.0 / (cell.contact_conductance * 2.0 * math.pi * rw * L))
        g = 2.0 * math.pi * self.faces[1:-1] * L * k / dr  # between cells
        self.g = np.concatenate([[inner], g])  # g[i]: between node i and node i + 1
        s_out = cell.outer_area_ratio * 2.0 * math.pi * cell.cell_radius * L
        half = 2.0 * math.pi * cell.cell_radius * L * k / (0.5 * dr)
        self.g_out = 1.0 / (1.0 / half + 1.0 / (cell.outer_h * s_out))
        n = cells + 1
        diag = np.zeros(n)
        diag[:-1] -= self.g
        diag[1:] -= self.g
        diag[-1] -= self.g_out
        self.K = diags([self.g, diag, self.g], [-1, 0, 1], format="csr")  # conduction, W/K
        self.n = n

    def resistance(self, T: float) -> float:
        return self.c.resistance_25 * (1.0 + self.c.alpha_m * (T - self.c.t_ref))

    def run(self, schedule: list[tuple[float, float]], times: np.ndarray) -> dict[str, np.ndarray]:
        """``schedule``: (duration, current) pieces; ``times``: sample times (from 0, each in a
        piece). Returns the wire's temperature, the cell temperatures (samples, cells), the
        Joule energy, the heat given to the air and the heat stored in the silicone."""
        c = self.c
        y = np.zeros(self.n + 2)  # node rises over ambient, then E_el and E_out
        rows = []
        t0 = 0.0
        marks = np.asarray(times, dtype=float)
        for duration, current in schedule:
            i2 = current * current
            dp = i2 * c.resistance_25 * c.alpha_m  # d(i^2 R)/dT
            cond = self.K.tolil()
            cond[0, 0] += dp
            counters = np.zeros((2, self.n))
            counters[0, 0], counters[1, -1] = dp, self.g_out
            jac = bmat([[diags(1.0 / self.cap) @ cond.tocsr(), None],
                        [csr_matrix(counters), csr_matrix((2, 2))]], format="csr")

            def rhs(_t: float, yy: np.ndarray, i2: float = i2) -> np.ndarray:
                u = yy[: self.n]
                p = i2 * self.resistance(c.ambient + u[0])
                du = self.K @ u
                du[0] += p
                return np.concatenate([du / self.cap, [p, self.g_out * u[-1]]])

            t1 = t0 + duration
            here = marks[(marks > t0 + 1e-12) & (marks <= t1 + 1e-12)]
            t_eval = np.unique(np.concatenate([here, [t1]]))
            sol = solve_ivp(rhs, (t0, t1), y, method="BDF", rtol=1e-10, atol=1e-10,
                            t_eval=t_eval, jac=jac)
            if sol.status != 0:
                raise RuntimeError(sol.message)
            rows.extend(sol.y[:, : len(here)].T)
            y = sol.y[:, -1].copy()
            t0 = t1
        arr = np.array(rows)
        u = arr[:, : self.n]
        return {
            "t": marks,
            "wire": c.ambient + u[:, 0],
            "cells": c.ambient + u[:, 1:],
            "energy_electrical": arr[:, self.n],
            "energy_out": arr[:, self.n + 1],
            "sheath_stored": (u[:, 1:] * self.cap[1:]).sum(axis=1),
            "wire_stored": u[:, 0] * self.cap[0],
        }

    def steady_rise_per_watt(self) -> float:
        """The series resistance wire -> air of this discretisation (K/W)."""
        return float(np.sum(1.0 / self.g) + 1.0 / self.g_out)

    def shell_values(self, cells: np.ndarray, radii: np.ndarray) -> np.ndarray:
        """Cell temperatures interpolated at ``radii`` (linear in ln r)."""
        return np.array([np.interp(np.log(radii), np.log(self.centres), row) for row in cells])


def series_resistance(cell: Cell) -> float:
    """Wire to air in steady state: contact + cylinder + face (docs/physics.md)."""
    rw = cell.wire_diameter / 2.0
    L = cell.length
    r = math.log(cell.cell_radius / rw) / (2.0 * math.pi * cell.conductivity * L)
    r += 1.0 / (cell.outer_h * cell.outer_area_ratio * 2.0 * math.pi * cell.cell_radius * L)
    if math.isfinite(cell.contact_conductance):
        r += 1.0 / (cell.contact_conductance * 2.0 * math.pi * rw * L)
    return r
