"""Open-loop runs of the ankle: heating pulses on chosen `(n, m)` and directions, many at once.

Every case is one system of a single `WireBank`, so Table 1 (4 rows x 2 directions) or Fig. 8
(4 values of `n` x 2 drives) cost one batched integration each.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import paper
from ..errors import ParameterError
from .geometry import DIRECTIONS, AnkleGeometry


@dataclass(frozen=True)
class Pulse:
    """One open-loop case: `n` wire sets in each of `m` SDSs of the AMM driving `direction`,
    heated at `voltage` V for `heat_s` s, then left to cool."""

    n: int
    m: int
    direction: int = 0
    voltage: float = paper.TABLE1_VOLTAGE_V
    heat_s: float = paper.TABLE1_HEAT_S


@dataclass
class PulseResult:
    """Traces of a batch of pulses: one row per case.

    `angle` rad and `torque` N m (the sensor's reading, `sensor_stiffness * theta`, when blocked;
    else the net tendon torque about the rest balance) have shape `(cases, samples)`;
    `temperature` is the hottest driven wire, C; `peak_temperature` the hottest any wire got.
    """

    cases: list[Pulse]
    time: NDArray[np.float64]
    angle: NDArray[np.float64]
    torque: NDArray[np.float64]
    temperature: NDArray[np.float64]
    force: NDArray[np.float64]
    peak_temperature: NDArray[np.float64]
    plastic_strain: NDArray[np.float64]
    status: NDArray[np.int64]

    def peak_angle_deg(self) -> NDArray[np.float64]:
        """Largest excursion of each case in its own direction, deg (positive)."""
        sign = np.array([1.0 if c.direction == 0 else -1.0 for c in self.cases])
        return np.degrees(np.max(self.angle * sign[:, None], axis=1))

    def peak_torque(self) -> NDArray[np.float64]:
        """Largest torque of each case in its own direction, N m (positive)."""
        sign = np.array([1.0 if c.direction == 0 else -1.0 for c in self.cases])
        return np.max(self.torque * sign[:, None], axis=1)


def _direction(d: int | str) -> int:
    return DIRECTIONS[d] if isinstance(d, str) else int(d)


def pulse_response(
    geometry: AnkleGeometry,
    cases: Sequence[Pulse],
    *,
    cool_s: float = paper.TABLE1_COOL_S,
    blocked: bool = False,
    load_torque: float = 0.0,
    load_torque_slope: float = 0.0,
    load_scale: ArrayLike | None = None,
    heat_record: float = 2e-3,
    cool_record: float = 2e-2,
    rtol: float = 1e-6,
    atol: float = 1e-8,
    threads: int | None = None,
    progress: Callable[[float], None] | None = None,
) -> PulseResult:
    """Run every case of `cases` as one system of one bank and record it.

    `blocked`: the joint is held by the torque sensor (`AnkleGeometry.blocked_load`), else it is
    free against the tendons, the foot plate's gravity and the external torque resisting
    dorsiflexion `load_torque + load_torque_slope * theta` (N m, N m/rad; both scaled per case by
    `load_scale`). Recorded every `heat_record` s while any case heats, then every `cool_record`
    s for `cool_s` s. The solver is the law's (`WireLaw.solver`: the adaptive Dormand-Prince
    integrator with `rtol`, `atol` for `liang_rogers`).
    `progress(fraction)` is called after every record.
    """
    cases = [Pulse(c.n, c.m, _direction(c.direction), float(c.voltage), float(c.heat_s)) for c in cases]
    if not cases:
        raise ParameterError("invalid `cases`: empty (give at least one Pulse)")
    for c in cases:
        geometry.channel_mask(c.n, c.m, c.direction)  # validates n, m, direction
        if not (np.isfinite(c.heat_s) and c.heat_s >= 0):
            raise ParameterError(f"invalid `heat_s`: {c.heat_s} (allowed: finite and >= 0 s)")
    s = len(cases)
    if blocked and (load_torque != 0.0 or load_torque_slope != 0.0):
        raise ParameterError("invalid load: a blocked joint (torque test) takes no external load torque")
    load = (
        geometry.blocked_load()
        if blocked
        else geometry.load(load_torque=load_torque, load_torque_slope=load_torque_slope)
    )
    scale = None if load_scale is None else np.asarray(load_scale, dtype=float)
    if scale is not None and scale.shape != (s,):
        raise ParameterError(f"invalid `load_scale`: shape {scale.shape} (allowed: one value per case, {s})")
    bank = geometry.bank(s, load=load, load_scale=scale)
    masks = np.array([geometry.channel_mask(c.n, c.m, c.direction) for c in cases])
    wmask = np.array([geometry.wire_mask(c.n, c.m, c.direction) for c in cases])
    volts = np.array([c.voltage for c in cases])[:, None] * masks
    heat_end = np.array([c.heat_s for c in cases])
    t_heat = float(heat_end.max())
    # Record grid: fine while heating (with every heat end on it), coarse while cooling.
    n_heat = max(1, int(np.ceil(t_heat / heat_record - 1e-9))) if t_heat > 0 else 0
    grid = list(np.linspace(0.0, t_heat, n_heat + 1)) if n_heat else [0.0]
    grid = sorted(set(np.round(np.concatenate([grid, heat_end]), 12)))
    n_cool = max(1, int(np.ceil(cool_s / cool_record - 1e-9))) if cool_s > 0 else 0
    grid += list(t_heat + np.linspace(0.0, cool_s, n_cool + 1)[1:])
    times = np.array(grid)
    r = geometry.moment_arm

    def record() -> tuple[NDArray[np.float64], ...]:
        theta = np.asarray(bank.angle).copy()
        force = np.asarray(bank.force).copy()
        if blocked:
            torque = geometry.sensor_stiffness * theta
        else:
            torque = r * (force[:, 0] - force[:, 1]) - geometry.gravity_torque
        temp = np.where(wmask, np.asarray(bank.temperature), -np.inf).max(axis=1)
        return theta, torque, temp, force

    rows = [record()]
    for i in range(1, len(times)):
        t0, t1 = times[i - 1], times[i]
        on = (heat_end > t0 + 1e-12)[:, None]
        solver = geometry.law.solver(rtol, atol, cooling=not on.any())
        bank.advance(float(t1 - t0), voltage=volts * on, threads=threads, **solver)
        rows.append(record())
        if progress is not None:
            progress(i / (len(times) - 1))
    return PulseResult(
        cases=list(cases),
        time=times,
        angle=np.array([row[0] for row in rows]).T,
        torque=np.array([row[1] for row in rows]).T,
        temperature=np.array([row[2] for row in rows]).T,
        force=np.array([row[3] for row in rows]).transpose(1, 0, 2),
        peak_temperature=np.asarray(bank.peak_temperature).max(axis=1),
        plastic_strain=np.asarray(bank.plastic_strain).max(axis=1),
        status=np.asarray(bank.status).astype(np.int64),
    )


def peak_angles(
    geometry: AnkleGeometry,
    sds: Sequence[int] = paper.TABLE1_SDS,
    *,
    n: int = 4,
    directions: Sequence[int] = (0,),
    voltage: float = paper.TABLE1_VOLTAGE_V,
    heat_s: float = paper.TABLE1_HEAT_S,
    cool_s: float = 2.0,
) -> NDArray[np.float64]:
    """Peak angle, deg, for each `m` in `sds` (rows) and direction (columns) after one pulse."""
    cases = [Pulse(n, m, d, voltage, heat_s) for m in sds for d in directions]
    res = pulse_response(geometry, cases, cool_s=cool_s, cool_record=0.05)
    return res.peak_angle_deg().reshape(len(sds), len(directions))


def calibrate_moment_arm(
    geometry: AnkleGeometry | None = None,
    *,
    target_deg: float = paper.TABLE1_SIMULATION_DEG[3],
    m: int = paper.TABLE1_SDS[-1],
    n: int = paper.AMM_CHANNELS,
    tol_deg: float = 1e-3,
    max_iter: int = 30,
) -> float:
    """Solve the simulated peak angle of `m` driven SDSs (14 V, 300 ms) for the moment arm.

    The default anchors on ONE number, Table 1's simulated 32.1 deg for 4 SDSs. The angle is very
    nearly inversely proportional to `r`, so the iteration `r <- r * theta(r) / target` (a secant
    step on 1/r) converges in a few runs; it is bracketed to stay in 1-100 mm.
    """
    g = geometry or AnkleGeometry()
    r = g.moment_arm
    for _ in range(max_iter):
        theta = float(peak_angles(g.replace(moment_arm=r), [m], n=n)[0, 0])
        if abs(theta - target_deg) < tol_deg:
            return r
        r = float(np.clip(r * theta / target_deg, 1e-3, 0.1))
    raise ParameterError(f"moment arm did not converge to {target_deg} deg (last r = {r:.5f} m)")
