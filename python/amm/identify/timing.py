"""Response times as fit targets: the "contraction time at a current" and "relaxation (cooling)
time" that wire vendors tabulate per diameter, computed by the model for a whole table and a
population of candidate values in one bank, and a one-parameter fit (typically the convection
`h0`) on one row of such a table with the other rows predicted.

Protocol per row (one wire, constant stress): from rest at ambient the row's current flows until
the contraction reaches `fraction` of the full stroke (eps_r x length); that is the contraction
time. The current then stops, and the relaxation time is how long the contraction takes to fall
back below `1 - fraction` of the stroke. A row's wire has the table's `resistance_per_length`
when the table gives one, else the nominal wire's scaled by (d0/d)^2 (the same resistivity).

The fitted field can vary with the diameter as `value x (d_ref/d)^n` (`diameter_exponent` n,
`d_ref` the first calibrated row's): n = 0 is one coefficient for every wire, n = 1 a constant
Nusselt number `h d / k_air` (the conduction limit of natural convection around a thin wire).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._core import Convection, Load, WireBank, WireParams
from ..errors import ParameterError
from ._deps import require

#: Columns of a timing table (SI): diameter m, current A, the two times s, stress Pa.
TIMING_COLUMNS = ("diameter", "current", "contraction_time", "relaxation_time", "stress")
#: Optional column: the row's resistance per metre (ohm/m, at the reference temperature).
RESISTANCE_COLUMN = "resistance_per_length"
#: The two times a fit may target.
TIMES = ("contraction_time", "relaxation_time")


def _positive(column: str, v: NDArray[np.float64]) -> None:
    if not np.all(np.isfinite(v)) or np.any(v <= 0):
        raise ParameterError(
            f"timing table: column `{column}` needs finite values > 0",
            field=column,
            value=v.tolist(),
            allowed="finite numbers > 0",
        )


def _rows(table: Any) -> Any:
    pd = require("pandas")
    df = table if isinstance(table, pd.DataFrame) else pd.DataFrame(table)
    for c in TIMING_COLUMNS:
        if c not in df.columns:
            raise ParameterError(
                f"timing table: column `{c}` missing (allowed: {', '.join(TIMING_COLUMNS)})",
                field=c,
                value=None,
                allowed=", ".join(TIMING_COLUMNS),
            )
        _positive(c, np.asarray(df[c], dtype=np.float64))
    if RESISTANCE_COLUMN in df.columns:
        _positive(RESISTANCE_COLUMN, np.asarray(df[RESISTANCE_COLUMN], dtype=np.float64))
    if np.any(np.asarray(df["diameter"]) > 0.005):
        raise ParameterError(
            "timing table: column `diameter` above 5 mm (in inches or mm? give metres)",
            field="diameter",
            value=df["diameter"].tolist(),
            allowed="metres",
        )
    return df.reset_index(drop=True)


def response_times(
    params: WireParams,
    table: Any,
    values: Mapping[str, NDArray[np.float64]] | None = None,
    *,
    row_scale: Mapping[str, NDArray[np.float64]] | None = None,
    fraction: float = 0.9,
    step: float = 5e-3,
    max_time: float = 60.0,
    threads: int | None = None,
    convection: Convection | None = None,
    emissivity: float = 0.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Model contraction and relaxation times, each of shape (candidates, rows): every row of
    `table` for every candidate of `values` (field -> (candidates,) array; none: `params`
    alone), all in one bank. `row_scale` (field -> (rows,) factors) multiplies a field's value
    (the candidate's, else `params`'s) row by row. `convection` and `emissivity` are the bank's
    (`WireBank`; None: the wires' `h0`). NaN where the wire never got there within
    `max_time`."""
    df = _rows(table)
    if not 0.5 < fraction < 1.0:
        raise ParameterError(
            f"invalid `fraction`: {fraction!r} (allowed: 0.5 < fraction < 1)",
            field="fraction",
            value=fraction,
            allowed="0.5 < fraction < 1",
        )
    vals = {k: np.atleast_1d(np.asarray(v, dtype=np.float64)) for k, v in (values or {}).items()}
    n_cand = max((v.size for v in vals.values()), default=1)
    n_rows = len(df)
    n = n_cand * n_rows
    d = np.tile(np.asarray(df["diameter"], dtype=np.float64), n_cand)
    overrides: dict[str, Any] = {k: np.repeat(v, n_rows)[:, None] for k, v in vals.items()}
    for k, factors in (row_scale or {}).items():
        f = np.asarray(factors, dtype=np.float64)
        if k not in WireParams.fields() or f.shape != (n_rows,) or not np.all(np.isfinite(f) & (f > 0)):
            raise ParameterError(
                f"invalid `row_scale` entry `{k}` (allowed: a WireParams field -> {n_rows} factors > 0)",
                field=f"row_scale.{k}",
                value=f.tolist(),
                allowed=f"{n_rows} finite factors > 0",
            )
        value = overrides.get(k, np.full((n, 1), float(getattr(params, k))))
        overrides[k] = value * np.tile(f, n_cand)[:, None]
    overrides["diameter"] = d[:, None]
    if RESISTANCE_COLUMN in df.columns and RESISTANCE_COLUMN not in vals:
        overrides[RESISTANCE_COLUMN] = np.tile(np.asarray(df[RESISTANCE_COLUMN], dtype=np.float64), n_cand)[
            :, None
        ]
    else:
        rpl = overrides.pop(RESISTANCE_COLUMN, np.full((n, 1), float(params.resistance_per_length)))
        overrides[RESISTANCE_COLUMN] = rpl * (params.diameter / d[:, None]) ** 2
    stress = np.tile(np.asarray(df["stress"], dtype=np.float64), n_cand)
    current = np.tile(np.asarray(df["current"], dtype=np.float64), n_cand)
    bank = WireBank(
        params,
        n,
        load=Load.constant(1.0),
        load_scale=stress * math.pi * d * d / 4.0,
        overrides=overrides,
        convection=convection,
        emissivity=emissivity,
    )
    stroke = params.eps_r * params.length
    heating = np.ones(n, dtype=bool)
    t_contract = np.full(n, math.nan)
    t_relax = np.full(n, math.nan)
    t_off = np.zeros(n)
    failed = np.zeros(n, dtype=bool)
    t = 0.0
    x_prev = np.zeros(n)
    while t < max_time and not np.all(failed | ~np.isnan(t_relax)):
        drive = np.where(heating, current, 0.0)[:, None]
        bank.advance(step, current=drive, method="rk4", dt=min(step, 1e-3), threads=threads)
        t += step
        x = np.asarray(bank.displacement)[:, 0]
        # crossing times interpolated inside the step (the drive switches off at the step's end)
        up, down = fraction * stroke, (1.0 - fraction) * stroke
        with np.errstate(divide="ignore", invalid="ignore"):
            s_up = np.clip((up - x_prev) / (x - x_prev), 0.0, 1.0)
            s_down = np.clip((x_prev - down) / (x_prev - x), 0.0, 1.0)
        reached = heating & (x >= up)
        t_contract[reached] = t - step + step * s_up[reached]
        t_off[reached] = t
        heating &= ~reached
        back = ~heating & np.isnan(t_relax) & ~reached & (x <= down)
        t_relax[back] = t - step + step * s_down[back] - t_off[back]
        x_prev = x
        failed |= np.asarray(bank.status) != 0
        heating &= ~failed
    t_contract[failed], t_relax[failed] = math.nan, math.nan
    return t_contract.reshape(n_cand, n_rows), t_relax.reshape(n_cand, n_rows)


def fit_timing(
    table: Any,
    params: WireParams,
    *,
    calibrate: int | Sequence[int] = 0,
    field: str = "h0",
    bounds: tuple[float, float] = (5.0, 500.0),
    diameter_exponent: float = 0.0,
    targets: Sequence[str] = TIMES,
    fraction: float = 0.9,
    grid: int = 32,
    threads: int | None = None,
) -> tuple[float, Any]:
    """Fit `field` to the `targets` times (default both) of the `calibrate` row(s) (least
    squares in log time, two batched grids, the second around the first's best), then predict
    every row, the field varying as `value x (d_ref/d)^diameter_exponent` (`d_ref`: the first
    calibrated row's diameter; the fitted value is the field at `d_ref`). Returns the fitted
    value and a DataFrame per row: the table's and the model's times, their relative errors,
    the field's value on that row (`model_<field>`) and `calibrated`, the fitted rows."""
    pd = require("pandas")
    df = _rows(table)
    cal = [calibrate] if isinstance(calibrate, int) else list(calibrate)
    if not cal or any(not 0 <= i < len(df) for i in cal):
        raise ParameterError(
            f"invalid `calibrate`: {calibrate!r} (allowed: row indices 0..{len(df) - 1})",
            field="calibrate",
            value=calibrate,
            allowed=f"0..{len(df) - 1}",
        )
    if field not in WireParams.fields():
        raise ParameterError(
            f"invalid `field`: {field!r}", field="field", value=field, allowed=", ".join(WireParams.fields())
        )
    lo, hi = float(bounds[0]), float(bounds[1])
    if not (0 < lo < hi and math.isfinite(hi)):
        raise ParameterError(
            f"invalid `bounds`: {bounds!r} (allowed: 0 < lo < hi)",
            field="bounds",
            value=bounds,
            allowed="0 < lo < hi",
        )
    if not math.isfinite(diameter_exponent):
        raise ParameterError(
            f"invalid `diameter_exponent`: {diameter_exponent!r} (allowed: a finite number)",
            field="diameter_exponent",
            value=diameter_exponent,
            allowed="a finite number",
        )
    goals = [targets] if isinstance(targets, str) else list(targets)
    if not goals or any(g not in TIMES for g in goals) or len(set(goals)) != len(goals):
        raise ParameterError(
            f"invalid `targets`: {targets!r} (allowed: one or both of {', '.join(TIMES)})",
            field="targets",
            value=targets,
            allowed=", ".join(TIMES),
        )
    d_ref = float(df["diameter"].iloc[cal[0]])
    scale = (d_ref / np.asarray(df["diameter"], dtype=np.float64)) ** float(diameter_exponent)
    rows = df.iloc[cal]
    target = np.log(np.concatenate([rows[g] for g in goals]))

    def cost(cands: NDArray[np.float64]) -> NDArray[np.float64]:
        tc, tr = response_times(
            params, rows, {field: cands}, row_scale={field: scale[cal]}, fraction=fraction, threads=threads
        )
        times = {"contraction_time": tc, "relaxation_time": tr}
        model = np.log(np.concatenate([times[g] for g in goals], axis=1))
        c = np.sum((model - target[None, :]) ** 2, axis=1)
        return np.where(np.isfinite(c), c, np.inf)

    cands = np.geomspace(lo, hi, grid)
    best = int(np.argmin(cost(cands)))
    fine = np.geomspace(cands[max(best - 1, 0)], cands[min(best + 1, grid - 1)], grid)
    costs = cost(fine)
    value = float(fine[int(np.argmin(costs))])
    tc, tr = response_times(
        params, df, {field: np.array([value])}, row_scale={field: scale}, fraction=fraction, threads=threads
    )
    out = df.copy()
    out[f"model_{field}"] = value * scale
    out["model_contraction_time"] = tc[0]
    out["model_relaxation_time"] = tr[0]
    out["contraction_error"] = tc[0] / df["contraction_time"] - 1.0
    out["relaxation_error"] = tr[0] / df["relaxation_time"] - 1.0
    out["calibrated"] = [i in cal for i in range(len(df))]
    return value, pd.DataFrame(out)
