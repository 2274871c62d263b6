"""`fit`: identify wire parameters from measured traces, globally then locally, with honest
uncertainty.

The search runs in the unit box `u = (x - lo) / (hi - lo)` of the bounds. Global:
`scipy.optimize.differential_evolution(vectorized=True, updating="deferred")`, so a generation
is one batched evaluation (one bank per experiment, one system per candidate). Local:
`scipy.optimize.least_squares` (trust-region reflective) whose Jacobian is central finite
differences evaluated as one bank of `2p` systems. Residuals are weighted by each column's noise.
The covariance is `s^2 (J^T J)^-1` at the optimum (`s^2` the reduced chi-square when some noise
was estimated, 1 when all were given); parameters whose columns of the equilibrated Jacobian are
(nearly) linearly dependent (SVD) are refused or held fixed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._checks import entries, keys
from .._core import Sheath, WireParams
from ..errors import ParameterError
from ..progress import Progress
from ._deps import require
from .data import Experiment, check_rig, highpass_noise
from .model import (
    SHEATH,
    SHEATH_FIELDS,
    Replay,
    feasible,
    is_sheath,
    resolved_sheath,
    sheath_with,
    simulate_population,
    value_of,
)
from .result import FitResult

#: Relative step of the finite-difference Jacobian in the unit box.
FD_STEP = 1e-3
#: Default bounds: +-20 K around the start for temperatures, x/2..2x for the other fields.
TEMPERATURE_HALF_WIDTH = 20.0
#: Wire parameters that are temperatures (C): bounded by a width, not a ratio.
TEMPERATURE_FIELDS = frozenset(
    {"ambient_temperature", "a_s", "a_f", "m_s", "m_f", "resistivity_reference_temperature"}
)
#: Weighted residual given to a candidate the core refuses or that fails to integrate.
PENALTY = 1e6


def default_bounds(
    params: WireParams, names: Sequence[str], sheath: Sheath | None = None
) -> dict[str, tuple[float, float]]:
    """Search bounds around `params` (and `sheath` for `sheath.<field>` names), inside each
    field's allowed range: x/2..2x for a sheath field, its cell no thinner than the wire."""
    fields = WireParams.fields()
    out = {}
    for n in names:
        if is_sheath(n):
            v = value_of(params, sheath, n)
            if not (math.isfinite(v) and v > 0):
                raise ParameterError(
                    f"invalid start of `{n}`: {v!r} (allowed: a finite value > 0 to fit it; "
                    "perfect contact is contact_conductance = inf)",
                    field=n,
                    value=v,
                    allowed="finite > 0",
                )
            lo = max(v / 2, params.diameter / 2) if n == SHEATH + "cell_radius" else v / 2
            out[n] = (lo, v * 2)
            continue
        v = float(getattr(params, n))
        lo, hi = (
            (v - TEMPERATURE_HALF_WIDTH, v + TEMPERATURE_HALF_WIDTH)
            if n in TEMPERATURE_FIELDS
            else ((v / 2, v * 2) if v > 0 else (v * 2, v / 2) if v < 0 else (0.0, 1.0))
        )
        out[n] = (max(lo, fields[n][2]), min(hi, fields[n][3]))
    return out


class Problem:
    """The weighted least-squares problem in the unit box, evaluated in batches."""

    def __init__(
        self,
        replays: list[Replay],
        base: WireParams,
        names: list[str],
        lo: NDArray[np.float64],
        hi: NDArray[np.float64],
        solver: Mapping[str, Any] | None,
        threads: int | None,
    ) -> None:
        self.replays, self.base, self.names = replays, base, names
        self.lo, self.hi = lo, hi
        self.solver, self.threads = solver, threads
        self.data = [{c: rp.experiment.columns[c] for c in rp.measured} for rp in replays]
        self.sigma: list[dict[str, float]] = [{} for _ in replays]
        self.best_cost = math.inf
        self.best_u: NDArray[np.float64] | None = None
        self.evaluations = 0

    def x(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.lo + np.asarray(u) * (self.hi - self.lo)

    def predict(
        self, u: NDArray[np.float64]
    ) -> tuple[list[dict[str, NDArray[np.float64]]], NDArray[np.bool_]]:
        u = np.atleast_2d(u)
        self.evaluations += len(u)
        return simulate_population(
            self.replays, self.base, self.names, self.x(u), solver=self.solver, threads=self.threads
        )

    def residuals(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """Weighted residuals (n, n_residuals); rows the model refused get PENALTY."""
        preds, ok = self.predict(u)
        blocks = [
            (p[c] - d[c][None, :]) / s[c]
            for p, d, s in zip(preds, self.data, self.sigma, strict=True)
            for c in d
        ]
        r = np.concatenate(blocks, axis=1)
        r[~ok] = PENALTY
        cost = np.sum(r * r, axis=1)
        i = int(np.argmin(cost))
        if cost[i] < self.best_cost:
            self.best_cost, self.best_u = float(cost[i]), np.atleast_2d(u)[i].copy()
        return r

    def jacobian(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """Central-difference Jacobian of the weighted residuals in the unit box, one batch of 2p
        points (one-sided at a bound)."""
        p = len(u)
        hp = np.minimum(FD_STEP, 1.0 - u)
        hm = np.minimum(FD_STEP, u)
        pts = np.repeat(u[None, :], 2 * p, axis=0)
        for j in range(p):
            pts[2 * j, j] += hp[j]
            pts[2 * j + 1, j] -= hm[j]
        r = self.residuals(pts)
        width = np.where(hp + hm > 0, hp + hm, 1.0)
        return ((r[0::2] - r[1::2]) / width[:, None]).T

    def column_slices(self) -> list[tuple[int, str, slice]]:
        out, k = [], 0
        for e, d in enumerate(self.data):
            for c, y in d.items():
                out.append((e, c, slice(k, k + y.size)))
                k += y.size
        return out


def _check_names(params: WireParams, fit: Sequence[str]) -> list[str]:
    fields = {**WireParams.fields(), **{SHEATH + f: u for f, u in SHEATH_FIELDS.items()}}
    names = [fit] if isinstance(fit, str) else list(fit)
    if not names:
        raise ParameterError(
            "invalid `fit`: empty (allowed: wire parameter names)",
            field="fit",
            value=names,
            allowed=", ".join(fields),
        )
    entries("fit", names, fields)
    if len(set(names)) != len(names):
        raise ParameterError(
            f"invalid `fit`: {names} names a parameter twice",
            field="fit",
            value=names,
            allowed="distinct names",
        )
    return names


def _bounds(
    params: WireParams,
    names: list[str],
    bounds: Mapping[str, tuple[float, float]] | None,
    sheath: Sheath | None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    given = dict(bounds or {})
    keys("bounds", given, names, what="the fitted names")
    b = {**default_bounds(params, [n for n in names if n not in given], sheath), **given}
    lo = np.array([float(b[n][0]) for n in names])
    hi = np.array([float(b[n][1]) for n in names])
    for n, a, z in zip(names, lo, hi, strict=True):
        v = value_of(params, sheath, n)
        if not (math.isfinite(a) and math.isfinite(z) and a < z and a <= v <= z):
            raise ParameterError(
                f"invalid `bounds.{n}`: ({a!r}, {z!r}) (allowed: finite lo < hi around the "
                f"start value {v!r})",
                field=f"bounds.{n}",
                value=(a, z),
                allowed=f"lo <= {v!r} <= hi",
            )
    return lo, hi


def _experiments(experiments: Any) -> list[Experiment]:
    pd = require("pandas")
    if isinstance(experiments, pd.DataFrame | Experiment):
        experiments = [experiments]
    out = []
    for i, e in enumerate(experiments):
        exp = e if isinstance(e, Experiment) else Experiment(e, name=f"experiment {i + 1}")
        if exp.name == "experiment":
            exp.name = f"experiment {i + 1}"
        out.append(exp)
    if not out:
        raise ParameterError(
            "invalid `experiments`: none given",
            field="experiments",
            value=[],
            allowed="a list of DataFrames or Experiments",
        )
    return out


def weak_directions(
    jac_x: NDArray[np.float64], names: list[str], tolerance: float
) -> tuple[NDArray[np.float64], list[list[str]]]:
    """Singular values of the column-equilibrated Jacobian (relative to the largest) and, for
    each below `tolerance`, the parameters that make up its direction (largest share first)."""
    norms = np.linalg.norm(jac_x, axis=0)
    groups: list[list[str]] = [[names[j]] for j in np.flatnonzero(norms == 0)]
    js = jac_x / np.where(norms > 0, norms, 1.0)
    _, sv, vt = np.linalg.svd(js, full_matrices=False)
    rel = sv / sv[0] if sv[0] > 0 else np.zeros_like(sv)
    for k in np.flatnonzero(rel < tolerance):
        comp = np.abs(vt[k])
        order = np.argsort(-comp)  # largest share of the direction first
        members = [names[j] for j in order if comp[j] > 0.25 * comp.max() and norms[j] > 0]
        if members and members not in groups:
            groups.append(members)
    return rel, groups


def fit(
    experiments: Any,
    *,
    params: WireParams,
    fit: Sequence[str],
    rig: Mapping[str, Any] | None = None,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    global_search: bool = True,
    popsize: int = 10,
    maxiter: int = 40,
    seed: int | None = 0,
    bootstrap: int = 0,
    hold_unidentifiable: bool = False,
    identifiability_tolerance: float = 1e-3,
    solver: Mapping[str, Any] | None = None,
    threads: int | None = None,
    progress: bool = True,
) -> FitResult:
    """Fit the wire parameters `fit` (field names of `WireParams`) to `experiments`.

    `experiments`: DataFrames (the short form for electrical drives) or `Experiment`s. `params`:
    the start, and the values of everything not fitted. `rig`: `WireBank` keywords (topology,
    `load`, `sampling_resistance`, `lead_resistance`, `silicone_stiffness`) shared by every
    experiment (an `Experiment.rig` overrides it). `bounds`: name -> (lo, hi) (default
    `default_bounds`). `global_search`: differential evolution over the bounds before the
    least-squares polish (`popsize` x p candidates per generation, at most `maxiter`
    generations; `seed` for reproducibility); False polishes from `params` alone. `bootstrap`:
    number of residual-resampling replicates (batched Gauss-Newton refits) for percentile
    intervals. Unidentifiable parameters (singular values of the equilibrated Jacobian below
    `identifiability_tolerance` of the largest) raise a `ParameterError` naming them, or with
    `hold_unidentifiable=True` are held at their start values (`FitResult.held`). `solver`:
    `WireBank.advance` keywords (default RK4, dt = 1 ms); `threads`: the core's worker threads.
    Ctrl-C returns the best parameters so far with `interrupted=True`.
    """
    optimize = require("scipy.optimize")
    names = _check_names(params, fit)
    exps = _experiments(experiments)
    base_rig = check_rig(rig)
    if any(is_sheath(n) for n in names):
        own = [e.name for e in exps if "sheath" in (e.rig or {})]
        if "sheath" not in base_rig or own:
            raise ParameterError(
                "fitting sheath fields needs the sheath on the shared `rig` "
                + (f"(experiments with their own: {', '.join(map(str, own))})" if own else "(none given)")
                + " (allowed: rig={'sheath': amm.Sheath(...)})",
                field="rig.sheath",
                value=[n for n in names if is_sheath(n)],
                allowed="a sheath on the fit's rig",
            )
        base_rig["sheath"] = resolved_sheath(params, base_rig)
    replays = [Replay(e, {**base_rig, **(e.rig or {})}) for e in exps]
    for rp in replays:
        rp.experiment.check_plausible(params, rp.rig)
    sheath = base_rig.get("sheath")
    lo, hi = _bounds(params, names, bounds, sheath)
    prob = Problem(replays, params, names, lo, hi, solver, threads)
    noise_source: dict[tuple[int, str], str] = {}
    for e, (rp, d) in enumerate(zip(replays, prob.data, strict=True)):
        for c, y in d.items():
            given = (rp.experiment.noise or {}).get(c)
            if given is not None:
                prob.sigma[e][c], noise_source[(e, c)] = float(given), "given"
            else:
                s = highpass_noise(y)
                floor = 1e-6 * max(float(np.ptp(y)), float(np.max(np.abs(y))), 1e-30)
                prob.sigma[e][c], noise_source[(e, c)] = max(s, floor), "high-pass of the data"
    u0 = (np.array([value_of(params, sheath, n) for n in names]) - lo) / (hi - lo)
    if not feasible(params, names, prob.x(u0)[None, :])[0]:
        raise ParameterError(
            "invalid `params`: the start is outside the model's allowed values",
            field="params",
            value=params.to_dict(),
            allowed="a valid WireParams",
        )
    interrupted = False
    generations = 0
    u = u0.copy()
    bar = Progress(maxiter if global_search else 0, desc="identify", unit="generations", enabled=progress)
    try:
        if global_search:

            def energy(us: NDArray[np.float64]) -> NDArray[np.float64]:
                r = prob.residuals(np.asarray(us).T)
                return np.sum(r * r, axis=1)

            def step(intermediate_result: Any) -> None:
                nonlocal generations
                generations += 1
                bar.update(1)
                bar.set_postfix(f"cost {prob.best_cost:.4g}")

            de = optimize.differential_evolution(
                energy,
                [(0.0, 1.0)] * len(names),
                vectorized=True,
                updating="deferred",
                popsize=popsize,
                maxiter=maxiter,
                seed=seed,
                polish=False,
                x0=u0,
                callback=step,
                tol=1e-6,
            )
            u = np.asarray(de.x)
        u = _polish(optimize, prob, u)
        # Estimated noise levels from the residuals, then polish again with those weights.
        for _ in range(3):
            if not _reweight(prob, u, noise_source, len(names)):
                break
            u = _polish(optimize, prob, u)
    except KeyboardInterrupt:
        interrupted = True
        if prob.best_u is not None:
            u = prob.best_u
    finally:
        bar.close()
    held: list[str] = []
    jac = prob.jacobian(u) / (hi - lo)[None, :]
    rel, groups = weak_directions(jac, names, identifiability_tolerance)
    while groups:
        if not hold_unidentifiable:
            flat = sorted({n for g in groups for n in g})
            desc = "; ".join(" + ".join(g) for g in groups)
            raise ParameterError(
                f"the data cannot identify {desc} (singular values of the equilibrated Jacobian down to "
                f"{rel[-1]:.2g} of the largest, below identifiability_tolerance = "
                f"{identifiability_tolerance:g}): "
                "fit fewer of them, add experiments that separate them, or pass hold_unidentifiable=True",
                field="fit",
                value=tuple(flat),
                allowed="parameters the data determine",
            )
        drop = groups[0][0]  # the largest share of the weakest direction
        held.append(drop)
        keep = [i for i, n in enumerate(names) if n != drop]
        names = [names[i] for i in keep]
        u, lo, hi = u[keep], lo[keep], hi[keep]
        if not names:
            raise ParameterError(
                "no fitted parameter is identifiable from these data",
                field="fit",
                value=tuple(held),
                allowed="parameters the data determine",
            )
        prob = _subproblem(prob, params, names, lo, hi)
        u = _polish(optimize, prob, u)
        jac = prob.jacobian(u) / (hi - lo)[None, :]
        rel, groups = weak_directions(jac, names, identifiability_tolerance)
    return _result(
        prob, u, jac, names, held, noise_source, interrupted, generations, bootstrap, seed, exps, base_rig
    )


def _subproblem(
    prob: Problem, params: WireParams, names: list[str], lo: NDArray[np.float64], hi: NDArray[np.float64]
) -> Problem:
    sub = Problem(prob.replays, params, names, lo, hi, prob.solver, prob.threads)
    sub.sigma = prob.sigma
    sub.evaluations = prob.evaluations
    return sub


def _polish(optimize: Any, prob: Problem, u: NDArray[np.float64]) -> NDArray[np.float64]:
    cache: dict[bytes, NDArray[np.float64]] = {}

    def fun(v: NDArray[np.float64]) -> NDArray[np.float64]:
        key = np.asarray(v).tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = prob.residuals(v[None, :])[0]
        return cache[key]

    res = optimize.least_squares(
        fun,
        np.clip(u, 0.0, 1.0),
        jac=lambda v: prob.jacobian(np.asarray(v)),
        bounds=(0.0, 1.0),
        method="trf",
        x_scale="jac",
        max_nfev=60,
        xtol=1e-10,
        ftol=1e-10,
        gtol=1e-10,
    )
    return np.asarray(res.x)


def _reweight(prob: Problem, u: NDArray[np.float64], source: dict[tuple[int, str], str], p: int) -> bool:
    """Estimated noise levels from the residual RMS of each column; True if one moved > 10 %."""
    r = prob.residuals(u[None, :])[0]
    n_total = r.size
    moved = False
    for e, c, sl in prob.column_slices():
        if source[(e, c)] == "given":
            continue
        raw = r[sl] * prob.sigma[e][c]
        dof = max(raw.size - p * raw.size / n_total, 1.0)
        s = float(np.sqrt(np.sum(raw * raw) / dof))
        if s > 0 and abs(s / prob.sigma[e][c] - 1.0) > 0.1:
            moved = True
        if s > 0:
            prob.sigma[e][c] = s
        source[(e, c)] = "residuals of the fit"
    return moved


def _result(
    prob: Problem,
    u: NDArray[np.float64],
    jac: NDArray[np.float64],
    names: list[str],
    held: list[str],
    noise_source: dict[tuple[int, str], str],
    interrupted: bool,
    generations: int,
    bootstrap: int,
    seed: int | None,
    exps: list[Experiment],
    rig: dict[str, Any],
) -> FitResult:
    pd = require("pandas")
    stats = require("scipy.stats")
    r = prob.residuals(u[None, :])[0]
    n, p = r.size, len(names)
    chi2 = float(np.sum(r * r))
    dof = max(n - p, 1)
    all_given = all(v == "given" for v in noise_source.values())
    s2 = 1.0 if all_given else chi2 / dof
    jtj = jac.T @ jac
    cov = s2 * np.linalg.pinv(jtj)
    x = prob.x(u)
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    corr = cov / np.outer(se, se) if np.all(se > 0) else np.full_like(cov, math.nan)
    tq = float(stats.t.ppf(0.975, dof))
    fitted = prob.base.replace(**{nm: float(v) for nm, v in zip(names, x, strict=True) if not is_sheath(nm)})
    fitted_sheath = rig.get("sheath")
    if any(is_sheath(nm) for nm in names):
        fitted_sheath = sheath_with(
            rig["sheath"],
            {nm[len(SHEATH) :]: float(v) for nm, v in zip(names, x, strict=True) if is_sheath(nm)},
            rig["sheath"].shells,
        )
        rig = {**rig, "sheath": fitted_sheath}
    residuals = []
    preds, _ = prob.predict(u[None, :])
    for e, (pred, d) in enumerate(zip(preds, prob.data, strict=True)):
        cols = {"time": exps[e].time}
        for c, y in d.items():
            cols[c] = y - pred[c][0]
        residuals.append(pd.DataFrame(cols))
    boot = _bootstrap(prob, u, r, bootstrap, seed) if bootstrap and not interrupted else None
    return FitResult(
        params=fitted,
        sheath=fitted_sheath,
        names=list(names),
        values={nm: float(v) for nm, v in zip(names, x, strict=True)},
        stderr={nm: float(s) for nm, s in zip(names, se, strict=True)},
        covariance=pd.DataFrame(cov, index=names, columns=names),
        correlation=pd.DataFrame(corr, index=names, columns=names),
        interval={nm: (float(v - tq * s), float(v + tq * s)) for nm, v, s in zip(names, x, se, strict=True)},
        bounds={nm: (float(a), float(b)) for nm, a, b in zip(names, prob.lo, prob.hi, strict=True)},
        held=held,
        at_bound=[nm for nm, v in zip(names, u, strict=True) if v < 1e-6 or v > 1.0 - 1e-6],
        residuals=residuals,
        noise={(exps[e].name or str(e), c): prob.sigma[e][c] for e, c, _ in prob.column_slices()},
        noise_source={(exps[e].name or str(e), c): noise_source[(e, c)] for e, c, _ in prob.column_slices()},
        chi2=chi2,
        dof=dof,
        scale=s2,
        interrupted=interrupted,
        generations=generations,
        evaluations=prob.evaluations,
        experiments=exps,
        rig=rig,
        solver=dict(prob.solver or {}),
        bootstrap=boot,
    )


def _bootstrap(
    prob: Problem, u_hat: NDArray[np.float64], r_hat: NDArray[np.float64], replicates: int, seed: int | None
) -> dict[str, Any]:
    """Residual resampling: `replicates` synthetic data sets (the fitted trace plus residuals
    drawn with replacement within each column), all refitted together by damped Gauss-Newton,
    each iteration one batched Jacobian (`replicates x 2p` systems) and one batched trial."""
    rng = np.random.default_rng(seed)
    p = len(u_hat)
    targets = np.empty((replicates, r_hat.size))
    for _, _, sl in prob.column_slices():
        seg = r_hat[sl]
        targets[:, sl] = seg[rng.integers(0, seg.size, size=(replicates, seg.size))]
    # replicate b's data are the fitted trace plus drawn residuals, so its weighted residual at u
    # is r(u) - r_hat + d_b with d_b drawn from r_hat
    shift = targets - r_hat[None, :]
    U = np.repeat(u_hat[None, :], replicates, axis=0)
    lam = np.full(replicates, 1e-3)
    r_now = np.repeat(r_hat[None, :], replicates, axis=0) + shift
    cost = np.sum(r_now**2, axis=1)
    for _ in range(12):
        pts = np.repeat(U, 2 * p, axis=0)
        hp = np.minimum(FD_STEP, 1.0 - pts)
        hm = np.minimum(FD_STEP, pts)
        idx = np.arange(len(pts))
        j = np.tile(np.repeat(np.arange(p), 2), replicates)
        plus = idx % 2 == 0
        pts[idx[plus], j[plus]] += hp[idx[plus], j[plus]]
        pts[idx[~plus], j[~plus]] -= hm[idx[~plus], j[~plus]]
        rr = prob.residuals(pts).reshape(replicates, 2 * p, -1)
        width = (hp + hm)[idx[plus], j[plus]].reshape(replicates, p)
        J = ((rr[:, 0::2] - rr[:, 1::2]) / width[:, :, None]).transpose(0, 2, 1)
        trial = U.copy()
        for b in range(replicates):
            jtj = J[b].T @ J[b]
            g = J[b].T @ r_now[b]
            a = jtj + lam[b] * np.diag(np.diag(jtj) + 1e-12)
            trial[b] = np.clip(U[b] - np.linalg.lstsq(a, g, rcond=None)[0], 0.0, 1.0)
        r_trial = prob.residuals(trial) + shift
        c_trial = np.sum(r_trial**2, axis=1)
        better = c_trial < cost
        U[better], r_now[better], cost[better] = trial[better], r_trial[better], c_trial[better]
        lam = np.where(better, lam / 3.0, lam * 10.0)
    X = prob.x(U)
    return {
        "samples": X,
        "stderr": dict(zip(prob.names, X.std(axis=0, ddof=1), strict=True)),
        "interval": {
            n: (float(np.percentile(X[:, k], 2.5)), float(np.percentile(X[:, k], 97.5)))
            for k, n in enumerate(prob.names)
        },
    }
