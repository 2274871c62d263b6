"""Parameters, derived constants and workloads shared by the peer implementations.

Every peer integrates the same model as ``tests/independent_model.py`` (see that file's
docstring for the equations) for a batch of independent groups of ``N_WIRES`` wires.
Parameters are per group (arrays of shape ``(n_groups,)``); the wires of one group are
identical, but every wire keeps its own state and branch memory.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

N_WIRES = 8

#: Per-group parameters: paper Table A1 plus the MODEL.md choices. ``current`` is the
#: current through each wire (A) while on, ``duty`` the cycle-averaged PWM duty.
DEFAULTS: dict[str, float] = {
    "d": 0.15e-3,
    "L0": 0.08,
    "rho": 6450.0,
    "c": 837.0,
    "H": 24.2e3,
    "A_s": 71.5,
    "A_f": 79.7,
    "M_s": 54.5,
    "M_f": 41.4,
    "E_A": 83e9,
    "E_M": 28e9,
    "eps_r": 0.05,
    "C_A": 12e6,
    "C_M": 10e6,
    "T0": 25.0,
    "h0": 100.0,
    "h2": 0.0,
    "r_per_m": 57.0,
    "rho_A_ratio": 0.93,
    "alpha_M": 1.0e-3,
    "alpha_A": 2.0e-4,
    "T_ref": 25.0,
    "k": 500.0,
    "F0": 0.0,
    "current": 1.2,
    "duty": 1.0,
}

#: Columns of the packed parameter matrix used by the compiled kernels.
COLUMNS = (
    "A", "L0", "S", "rcv", "H_c", "eps_r", "E_A", "dE",
    "a_A", "b_A", "A_s", "a_M", "b_M", "M_f",
    "T0", "h0", "h2", "rho_M", "rho_A", "alpha_M", "alpha_A", "T_ref",
    "k", "F0", "i2",
)  # fmt: skip
COL = {name: i for i, name in enumerate(COLUMNS)}

#: Anchor denominators below this make a branch inert (as in the reference).
DEN_TINY = 1e-12

#: Workload A: a 1.2 A heating pulse for 0.15 s, then 0.35 s of cooling (current off).
#: Workload B: PWM-held at 1.2 A with a cycle-averaged duty of 0.3, for 1 s.
WORKLOADS: dict[str, dict[str, float | None]] = {
    "A": {"duration": 0.5, "current": 1.2, "duty": 1.0, "cool_after": 0.15},
    "B": {"duration": 1.0, "current": 1.2, "duty": 0.3, "cool_after": None},
}


def make_params(
    n_groups: int, overrides: Mapping[str, float | np.ndarray] | None = None
) -> dict[str, np.ndarray]:
    """Per-group parameter arrays (shape ``(n_groups,)``) from defaults and overrides."""
    over = dict(overrides or {})
    unknown = set(over) - set(DEFAULTS)
    if unknown:
        raise ValueError(f"unknown parameters: {sorted(unknown)}")
    return {
        name: np.broadcast_to(np.asarray(over.get(name, v), dtype=np.float64), (n_groups,)).copy()
        for name, v in DEFAULTS.items()
    }


def derived(p: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Derived constants per group (all arrays of shape ``(n_groups,)``)."""
    A = math.pi * p["d"] ** 2 / 4.0
    a_A = math.pi / (p["A_f"] - p["A_s"])
    a_M = math.pi / (p["M_s"] - p["M_f"])
    rho_M = p["r_per_m"] * A
    return {
        "A": A,
        "L0": p["L0"],
        "S": math.pi * p["d"] * p["L0"],
        "rcv": p["rho"] * p["c"] * A * p["L0"],
        "H_c": p["H"] / p["c"],
        "eps_r": p["eps_r"],
        "E_A": p["E_A"],
        "dE": p["E_M"] - p["E_A"],
        "a_A": a_A,
        "b_A": -a_A / p["C_A"],
        "A_s": p["A_s"],
        "a_M": a_M,
        "b_M": -a_M / p["C_M"],
        "M_f": p["M_f"],
        "T0": p["T0"],
        "h0": p["h0"],
        "h2": p["h2"],
        "rho_M": rho_M,
        "rho_A": p["rho_A_ratio"] * rho_M,
        "alpha_M": p["alpha_M"],
        "alpha_A": p["alpha_A"],
        "T_ref": p["T_ref"],
        "k": p["k"],
        "F0": p["F0"],
        "i2": p["current"] ** 2 * p["duty"],
    }


def packed(p: Mapping[str, np.ndarray]) -> np.ndarray:
    """Derived constants as a C-contiguous ``(n_groups, len(COLUMNS))`` matrix."""
    d = derived(p)
    return np.ascontiguousarray(np.stack([d[name] for name in COLUMNS], axis=1))


def initial_state(p: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """State at t = 0: martensite at ambient, on the heating branch anchored at (0, 1)."""
    n = p["d"].shape[0]
    d = derived(p)
    ones = np.ones((n, N_WIRES))
    return {
        "T": p["T0"][:, None] * ones,
        "xi": ones.copy(),
        "eps": p["eps_r"][:, None] * ones,
        "sigma": (p["F0"] / (N_WIRES * d["A"]))[:, None] * ones,
        "x": np.zeros(n),
    }


def steps(duration: float, dt: float, cool_after: float | None) -> tuple[int, int]:
    """Number of steps, and the number of them with the current on."""
    n_steps = round(duration / dt)
    if abs(n_steps * dt - duration) > 1e-9 * max(duration, 1.0):
        raise ValueError(f"duration {duration} is not a multiple of dt {dt}")
    if cool_after is None:
        return n_steps, n_steps
    n_on = round(cool_after / dt)
    if abs(n_on * dt - cool_after) > 1e-9 * max(cool_after, 1.0):
        raise ValueError(f"cool_after {cool_after} is not a multiple of dt {dt}")
    return n_steps, min(n_on, n_steps)
