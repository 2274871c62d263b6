"""Peer: JAX (float64) with ``vmap`` over groups; diffrax solvers.

* ``run``: diffrax, fixed-step classic RK4 (a custom Butcher tableau; diffrax ships none).
* ``run_adaptive``: diffrax ``Dopri5`` with a ``PIDController``.
* ``run_scan``: hand-written RK4 in ``lax.scan``, the branch re-checked every step
  exactly like the NumPy and Numba peers.

diffrax cannot change the branch memory (a discrete state) inside a solve, so the diffrax
variants integrate in chunks of ``check_dt`` (0.5 ms; aligned with the drive edge) in a
``lax.scan`` and re-check the branches between chunks. Within a chunk a wire whose ``q``
changes sign is inactive (rates zero), as within one step of the other peers. The chunk
also caps the adaptive step, so that it cannot jump over a transformation band.

Importing this module enables ``jax_enable_x64``. Without JAX, ``AVAILABLE`` is False
and the entry points raise ``RuntimeError``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from ._common import DEN_TINY, derived, initial_state, make_params, steps

try:
    import diffrax
    import jax
    import jax.numpy as jnp

    jax.config.update("jax_enable_x64", True)
    AVAILABLE = True
except ImportError:  # pragma: no cover - depends on the environment
    AVAILABLE = False

_PI = math.pi


def _require() -> None:
    if not AVAILABLE:
        raise RuntimeError("jax and diffrax are not installed")


if AVAILABLE:

    class _RK4(diffrax.AbstractERK):
        """Classic fourth-order Runge-Kutta (no error estimate: fixed steps only)."""

        tableau: ClassVar[diffrax.ButcherTableau] = diffrax.ButcherTableau(
            a_lower=(np.array([0.5]), np.array([0.0, 0.5]), np.array([0.0, 0.0, 1.0])),
            b_sol=np.array([1 / 6, 1 / 3, 1 / 3, 1 / 6]),
            b_error=np.array([1 / 6, 1 / 3 - 1.0, 1 / 3, 1 / 6]),  # unused placeholder
            c=np.array([0.5, 0.5, 1.0]),
        )
        interpolation_cls: ClassVar[Any] = diffrax.ThirdOrderHermitePolynomialInterpolation.from_k

        def order(self, terms):
            del terms
            return 4

    def _q(c, i2, T, xi, eps):
        rho_e = xi * c["rho_M"] * (1.0 + c["alpha_M"] * (T - c["T_ref"])) + (1.0 - xi) * c["rho_A"] * (
            1.0 + c["alpha_A"] * (T - c["T_ref"])
        )
        L = c["L0"] * (1.0 + eps - c["eps_r"])
        R = rho_e * L * L / (c["A"] * c["L0"])
        return (i2 * R - (c["h0"] + c["h2"] * T * T) * c["S"] * (T - c["T0"])) / c["rcv"]

    def _initial_anchor(c, shape):
        ones = jnp.ones(shape)
        return {
            "sgn": ones,
            "a": c["a_A"] * ones,
            "b": c["b_A"] * ones,
            "tb": c["A_s"] * ones,
            "cT": -0.5 * c["a_A"] * ones,
            "cS": -0.5 * c["b_A"] * ones,
        }

    def _check_branches(c, i2, y, anc):
        T, xi, eps, sig, _ = y
        q = _q(c, i2, T, xi, eps)
        flip = anc["sgn"] * q < 0.0
        sgn = jnp.where(flip, -anc["sgn"], anc["sgn"])
        heat = sgn > 0.0
        a = jnp.where(heat, c["a_A"], c["a_M"])
        b = jnp.where(heat, c["b_A"], c["b_M"])
        tb = jnp.where(heat, c["A_s"], c["M_f"])
        cr = jnp.cos(jnp.clip(a * (T - tb) + b * sig, 0.0, _PI))
        den = jnp.where(heat, 1.0 + cr, 1.0 - cr)
        ok = den > DEN_TINY
        coef = jnp.where(ok, -jnp.where(heat, xi, 1.0 - xi) / jnp.where(ok, den, 1.0), 0.0)
        return {
            "sgn": sgn,
            "a": jnp.where(flip, a, anc["a"]),
            "b": jnp.where(flip, b, anc["b"]),
            "tb": jnp.where(flip, tb, anc["tb"]),
            "cT": jnp.where(flip, coef * a, anc["cT"]),
            "cS": jnp.where(flip, coef * b, anc["cS"]),
        }

    def _vf(t, y, args):
        del t
        c, anc, i2 = args
        T, xi, eps, sig, _ = y
        q = _q(c, i2, T, xi, eps)
        E = c["E_A"] + xi * c["dE"]
        ang = anc["a"] * (T - anc["tb"]) + anc["b"] * sig
        act = (anc["sgn"] * q > 0.0) & (ang > 0.0) & (ang < _PI)
        s = jnp.where(act, jnp.sin(ang), 0.0)
        lT = anc["cT"] * s
        lS = anc["cS"] * s
        D = 1.0 - lT * c["H_c"] + lS * E * c["eps_r"]
        g = c["A"] * E
        K = c["k"] + jnp.sum(g / c["L0"] * (1.0 - c["eps_r"] * E * lS / D))
        B = jnp.sum(c["eps_r"] * g * lT * q / D)
        xdot = -B / K
        epsdot = -xdot / c["L0"]
        xidot = (lT * q + lS * E * epsdot) / D
        return (
            q + c["H_c"] * xidot,
            xidot,
            jnp.full_like(T, epsdot),
            E * (epsdot - c["eps_r"] * xidot),
            xdot,
        )


def _inputs(n_groups, current, duty, overrides):
    p = make_params(n_groups, {"current": current, "duty": duty, **(overrides or {})})
    c = {k: jnp.asarray(v) for k, v in derived(p).items()}
    s = initial_state(p)
    y0 = tuple(jnp.asarray(s[n]) for n in ("T", "xi", "eps", "sigma", "x"))
    return c, y0


def _out(y) -> dict[str, np.ndarray]:
    T, xi, eps, sig, x = (np.asarray(v) for v in y)
    return {"T": T, "xi": xi, "eps": eps, "sigma": sig, "x": x}


def _chunking(duration: float, dt: float, cool_after: float | None, check_dt: float):
    """Steps per chunk (<= check_dt, dividing the on-phase), chunks, chunks with current on."""
    n_steps, n_on = steps(duration, dt, cool_after)
    spc = max(1, round(check_dt / dt))
    while n_steps % spc or n_on % spc:
        spc -= 1
    return spc, n_steps // spc, n_on // spc


def _solve_chunks(c, y0, n_chunks, n_on_chunks, chunk, method, dt0, rtol, atol, max_steps):
    if method == "rk4":
        solver, controller = _RK4(), diffrax.ConstantStepSize()
    else:
        solver, controller = diffrax.Dopri5(), diffrax.PIDController(rtol=rtol, atol=atol)

    def group(cg, yg):
        anc0 = _initial_anchor(cg, yg[0].shape)

        def body(carry, k):
            y, anc = carry
            i2 = jnp.where(k < n_on_chunks, cg["i2"], 0.0)
            anc = _check_branches(cg, i2, y, anc)
            sol = diffrax.diffeqsolve(
                diffrax.ODETerm(_vf),
                solver,
                0.0,  # local time: the model is autonomous, and ConstantStepSize takes
                chunk,  # ceil((t1 - t0) / dt0) steps, which absolute times can round up
                dt0,
                y,
                args=(cg, anc, i2),
                saveat=diffrax.SaveAt(t1=True),
                stepsize_controller=controller,
                max_steps=max_steps,
            )
            y1 = jax.tree_util.tree_map(lambda v: v[-1], sol.ys)
            return (y1, anc), sol.stats["num_steps"]

        (y, _), n = jax.lax.scan(body, (yg, anc0), jnp.arange(n_chunks))
        return y, jnp.sum(n)

    return jax.vmap(group)(c, y0)


def _scan_rk4(c, y0, n_steps, n_on, dt):
    def group(cg, yg):
        def add(y, k, h):
            return tuple(v + h * kv for v, kv in zip(y, k, strict=True))

        def body(carry, n):
            y, anc = carry
            i2 = jnp.where(n < n_on, cg["i2"], 0.0)
            anc = _check_branches(cg, i2, y, anc)
            args = (cg, anc, i2)
            k1 = _vf(0.0, y, args)
            k2 = _vf(0.0, add(y, k1, 0.5 * dt), args)
            k3 = _vf(0.0, add(y, k2, 0.5 * dt), args)
            k4 = _vf(0.0, add(y, k3, dt), args)
            y = tuple(
                v + dt / 6.0 * (a + 2.0 * b + 2.0 * cc + d)
                for v, a, b, cc, d in zip(y, k1, k2, k3, k4, strict=True)
            )
            return (y, anc), None

        (y, _), _ = jax.lax.scan(body, (yg, _initial_anchor(cg, yg[0].shape)), jnp.arange(n_steps))
        return y

    return jax.vmap(group)(c, y0)


if AVAILABLE:  # compiled once per shape and static configuration
    _solve_chunks_jit = jax.jit(
        _solve_chunks,
        static_argnames=("n_chunks", "n_on_chunks", "chunk", "method", "dt0", "rtol", "atol", "max_steps"),
    )
    _scan_rk4_jit = jax.jit(_scan_rk4, static_argnames=("n_steps", "n_on", "dt"))


def run(
    n_groups: int,
    duration: float,
    dt: float,
    current: float = 1.2,
    duty: float = 1.0,
    cool_after: float | None = None,
    overrides: Mapping[str, float | np.ndarray] | None = None,
    check_dt: float = 0.5e-3,
) -> dict[str, np.ndarray]:
    """diffrax fixed-step RK4; returns final ``T, xi, x`` (and ``eps, sigma``)."""
    _require()
    c, y0 = _inputs(n_groups, current, duty, overrides)
    spc, n_chunks, n_on_chunks = _chunking(duration, dt, cool_after, check_dt)
    y, _ = _solve_chunks_jit(
        c, y0, n_chunks=n_chunks, n_on_chunks=n_on_chunks, chunk=spc * dt, method="rk4",
        dt0=dt, rtol=None, atol=None, max_steps=spc + 2,
    )  # fmt: skip
    return _out(jax.block_until_ready(y))


def run_adaptive(
    n_groups: int,
    duration: float,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    current: float = 1.2,
    duty: float = 1.0,
    cool_after: float | None = None,
    overrides: Mapping[str, float | np.ndarray] | None = None,
    check_dt: float = 0.5e-3,
) -> dict[str, np.ndarray]:
    """diffrax Dopri5 with a PID controller; also returns the total step count ``steps``."""
    _require()
    c, y0 = _inputs(n_groups, current, duty, overrides)
    base = 1e-6  # chunk grid resolution (s)
    spc, n_chunks, n_on_chunks = _chunking(duration, base, cool_after, check_dt)
    y, n = _solve_chunks_jit(
        c, y0, n_chunks=n_chunks, n_on_chunks=n_on_chunks, chunk=spc * base, method="dopri5",
        dt0=None, rtol=rtol, atol=atol, max_steps=100_000,
    )  # fmt: skip
    out = _out(jax.block_until_ready(y))
    out["steps"] = np.asarray(n)
    return out


def run_scan(
    n_groups: int,
    duration: float,
    dt: float,
    current: float = 1.2,
    duty: float = 1.0,
    cool_after: float | None = None,
    overrides: Mapping[str, float | np.ndarray] | None = None,
) -> dict[str, np.ndarray]:
    """Hand-written RK4 in ``lax.scan``, branches re-checked every step."""
    _require()
    c, y0 = _inputs(n_groups, current, duty, overrides)
    n_steps, n_on = steps(duration, dt, cool_after)
    y = _scan_rk4_jit(c, y0, n_steps=n_steps, n_on=n_on, dt=dt)
    return _out(jax.block_until_ready(y))
