"""Angle tracking of the antagonistic ankle, vectorised over every system of a bank.

`AngleTracker` is this package's own closed loop (it does not use the paper's eq. 9 holding of
`amm.ankle`, which holds set-points; here the reference moves). Per control period, for all
systems at once:

1. angle error `e = theta_ref - theta` (deg) into a PID `u = kp e + ki int(e) + kd de/dt` (the
   derivative on the measured angle, the integral clamped to `[-1, 1]` and frozen while the output
   saturates in the same direction: anti-windup);
2. `u > 0` heats the dorsiflexion AMM (chain 0) at duty `u`, `u < 0` the plantarflexion AMM at
   `-u`; the idle AMM gets no current and cools;
3. a thermal ceiling per channel: the duty is capped so that the heat balance of its hottest strand,
   `C dT/dt = duty p - G (T - T0)` over the next period, ends at most `margin` below the ceiling
   (latent heat, which only cools on heating, neglected: conservative). For a cast SDS, `G (T - T0)`
   is the conduction from the wire to the centre of its first silicone shell, `T0` that shell's
   temperature (`WireBank.sheath_temperature`). The ceiling is the lower of
   the temperature limit and `A_f + sigma / C_A + above_af` at the strand's stress: heat above the
   end of the transformation adds no stroke, only cooling time. Without that cap both AMMs of a
   fast reference end up hot at once (each is re-heated before it has cooled through its reverse
   band) and the joint locks in co-contraction;
4. with `stress_limit` (Pa), a stress guard per AMM: its duty falls linearly to zero as its most
   stressed wire goes from 90 % to 100 % of the limit (the wires' pull against the other AMM and
   the load is what a tendon load cell measures).

Idealisations, stated: the controller reads the true joint angle and every strand's temperature
and resistance from the simulation (on hardware: the encoder and the resistance self-sensing of
docs/model.md, "Resistance"); the PWM is cycle-averaged. One `WireBank.advance` per period for
the whole bank: the adaptive integrator for bare wires, RK4 at `sheath_dt` for a cast bank (the
core couples the sheath every 1e-4 s under the adaptive one, about 8 times the cost; at 1 ms RK4
agreed with it to 1e-3 deg and 1e-3 K on the paper's cast ankle heated for 0.5 s and reversed).

The gains are those of the paper's ankle and are scaled per system by
`reference_stroke_deg / (m eps_r L / (2 r))`: a design whose full stroke turns the joint twice as
far gets half the gains, so every design sees the same loop gain from duty to the fraction of its
stroke (without it, small moment arms limit-cycle and large ones lag).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._checks import positive
from .._core import WireBank
from ..ankle import DERIVED_MOMENT_ARM
from ..errors import ParameterError
from ..paper import SDS_EFFECTIVE_LENGTH_MM
from .model import DesignBank

#: Full-stroke angle of the paper's ankle, `m eps_r L / (2 r)` with 4 SDSs of 80 mm, 5 % and the
#: derived moment arm, deg: the reference of the gain scaling.
PAPER_STROKE_DEG = float(np.degrees(4 * 0.05 * SDS_EFFECTIVE_LENGTH_MM * 1e-3 / (2 * DERIVED_MOMENT_ARM)))


@dataclass(frozen=True)
class TrackerSettings:
    """Gains (duty per deg, per deg s, s per deg), limits and the control period (s).

    The default gains were tuned by hand on the paper's ankle at h = 100 and 1000 W/(m^2 K),
    0.1-2 Hz, +-10 deg: higher gains track better in forced air but heat both AMMs at once in still
    air, lower ones lag in forced air. Bandwidths measured with them are those of this loop.

    `temperature_limit` C is the ceiling the controller keeps every strand under (`margin` K below
    it); `stress_limit` Pa (None: no guard) the stress guard's limit; `supply_voltage` V drives
    every channel. `rtol`/`atol`: the core's adaptive integrator (bare banks); `sheath_dt` s: the
    RK4 step of a cast bank."""

    kp: float = 0.2
    ki: float = 0.5
    kd: float = 0.01
    period: float = 5e-3
    temperature_limit: float = 120.0
    margin: float = 2.0
    above_af: float | None = 5.0
    stress_limit: float | None = None
    supply_voltage: float = 14.0
    rtol: float = 1e-5
    atol: float = 1e-7
    sheath_dt: float = 1e-3

    def __post_init__(self) -> None:
        for name in ("kp", "ki", "kd", "margin"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ParameterError(
                    f"invalid `{name}`: {v!r} (allowed: finite and >= 0)", field=name, value=v, allowed=">= 0"
                )
        for name in ("period", "supply_voltage", "rtol", "atol", "sheath_dt"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ParameterError(
                    f"invalid `{name}`: {v!r} (allowed: finite and > 0)", field=name, value=v, allowed="> 0"
                )
        if self.above_af is not None and not np.isfinite(self.above_af):
            raise ParameterError(
                f"invalid `above_af`: {self.above_af!r} K (allowed: finite, or None for no cap)",
                field="above_af",
                value=self.above_af,
                allowed="finite or None",
            )
        if self.stress_limit is not None and not (np.isfinite(self.stress_limit) and self.stress_limit > 0):
            raise ParameterError(
                f"invalid `stress_limit`: {self.stress_limit!r} Pa (allowed: finite and > 0, or None)",
                field="stress_limit",
                value=self.stress_limit,
                allowed="> 0 or None",
            )
        if not np.isfinite(self.temperature_limit):
            raise ParameterError(
                f"invalid `temperature_limit`: {self.temperature_limit!r} C (allowed: finite)",
                field="temperature_limit",
                value=self.temperature_limit,
                allowed="finite",
            )


class AngleTracker:
    """The PID + thermal ceiling of the module docstring for the systems of one `DesignBank`."""

    def __init__(self, dbank: DesignBank, settings: TrackerSettings) -> None:
        self.s = settings
        bank = dbank.bank
        self.n = bank.n_systems
        self.k = dbank.geometry.strands
        w = dbank.geometry.wire
        self.dorsi = dbank.chain == 0  # (S, C)
        # per strand: heat capacity and conductance to the ambient, shape (S, W)
        dia = dbank.diameter
        length = dbank.length
        self.heat_capacity = w.density * w.specific_heat * np.pi * dia**2 / 4 * length
        self.ambient = w.ambient_temperature
        self.a_f, self.c_a = w.a_f, w.c_a
        self.conductance: NDArray[np.float64] | None = None
        self.cast = False
        g = dbank.geometry
        stroke = np.degrees(g.sds * w.eps_r * length[:, 0] / (2 * g.moment_arm))
        self.gain_scale = PAPER_STROKE_DEG / stroke
        self.integral = np.zeros(self.n)
        self.prev_angle: NDArray[np.float64] | None = None
        self.u = np.zeros(self.n)

    def set_conductance(self, h0: NDArray[np.float64], dbank: DesignBank) -> None:
        """The ceiling's heat loss per strand: bare, the convection `h0` per system (W/(m^2 K));
        cast, the conduction to the first shell's centre (the shells' faces are at
        `r_w (r_c/r_w)^(j/N)`, their temperatures at the log-centres, docs/physics.md), in series
        with the contact conductance."""
        surface = np.pi * dbank.diameter * dbank.length
        sheath = dbank.sheath
        if sheath is None:
            self.conductance = h0[:, None] * surface
            return
        shells = int(np.asarray(dbank.bank.sheath_temperature).shape[2])
        r_w = 0.5 * dbank.diameter
        g = 4 * np.pi * sheath.conductivity * dbank.length * shells / np.log(sheath.cell_radius / r_w)
        self.conductance = 1.0 / (1.0 / g + 1.0 / (sheath.contact_conductance * surface))
        self.cast = True

    def duty(
        self, bank: WireBank, reference_deg: NDArray[np.float64], angle_deg: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Duties `(systems, channels)` for the next period."""
        s = self.s
        e = reference_deg - angle_deg
        d_angle = np.zeros(self.n) if self.prev_angle is None else (angle_deg - self.prev_angle) / s.period
        self.prev_angle = angle_deg.copy()
        e = e * self.gain_scale
        d_angle = d_angle * self.gain_scale
        u_free = s.kp * e + s.ki * self.integral - s.kd * d_angle
        # anti-windup: integrate unless saturated with the error pushing further out
        push_out = ((u_free >= 1.0) & (e > 0)) | ((u_free <= -1.0) & (e < 0))
        self.integral = np.where(push_out, self.integral, np.clip(self.integral + e * s.period, -1e9, 1e9))
        if s.ki > 0:
            self.integral = np.clip(self.integral, -1.0 / s.ki, 1.0 / s.ki)
        u = np.clip(s.kp * e + s.ki * self.integral - s.kd * d_angle, -1.0, 1.0)
        self.u = u
        want = np.where(self.dorsi, np.maximum(u, 0.0)[:, None], np.maximum(-u, 0.0)[:, None])
        duty = np.minimum(want, self.ceiling(bank))
        if s.stress_limit is not None:
            stress = np.asarray(bank.stress).reshape(self.n, 2, -1).max(axis=2)  # per chain
            guard = np.clip((s.stress_limit - stress) / (0.1 * s.stress_limit), 0.0, 1.0)
            duty = duty * np.where(self.dorsi, guard[:, :1], guard[:, 1:])
        return duty

    def ceiling(self, bank: WireBank) -> NDArray[np.float64]:
        """Largest duty per channel that keeps its hottest strand under the limit next period."""
        s = self.s
        temp = np.asarray(bank.temperature)
        current = np.repeat(np.asarray(bank.channel_current(s.supply_voltage)), self.k, axis=1)
        power = current**2 * np.asarray(bank.resistance)
        g = self.conductance if self.conductance is not None else 0.0
        top = np.full_like(temp, s.temperature_limit)
        if s.above_af is not None:
            top = np.minimum(top, self.a_f + np.maximum(np.asarray(bank.stress), 0.0) / self.c_a + s.above_af)
        room = self.heat_capacity * (top - s.margin - temp) / s.period
        sink = np.asarray(bank.sheath_temperature)[:, :, 0] if self.cast else self.ambient
        with np.errstate(divide="ignore", invalid="ignore"):
            cap = (room + g * (temp - sink)) / power
        cap = np.clip(np.nan_to_num(cap, nan=0.0, posinf=1.0), 0.0, 1.0)
        return cap.reshape(self.n, -1, self.k).min(axis=2)


@dataclass
class TrackingRun:
    """Records of a tracking run, per system `(systems, samples)` at the control period.

    `angle_deg`, `reference_deg`; `temperature` hottest strand, C; `power` drawn from the supply
    (wires, leads and sampling resistor), W; `peak_temperature` C, `max_stress` Pa over the run;
    `status` the core's per-system status (0 ok)."""

    time: NDArray[np.float64]
    reference_deg: NDArray[np.float64]
    angle_deg: NDArray[np.float64]
    temperature: NDArray[np.float64]
    power: NDArray[np.float64]
    peak_temperature: NDArray[np.float64]
    max_stress: NDArray[np.float64]
    status: NDArray[np.int64]
    extras: dict[str, NDArray[np.float64]] = field(default_factory=dict)

    @staticmethod
    def stack(runs: list[TrackingRun], order: NDArray[np.int64] | None = None) -> TrackingRun:
        """The systems of `runs` (same duration and period) as one run, one after the other, or
        taken in `order` (indices into that sequence)."""
        if len(runs) == 1 and order is None:
            return runs[0]

        def cat(name: str, source: list[Any]) -> Any:
            a = np.concatenate([getattr(r, name) if name else r for r in source])
            return a if order is None else a[order]

        return TrackingRun(
            time=runs[0].time,
            reference_deg=cat("reference_deg", runs),
            angle_deg=cat("angle_deg", runs),
            temperature=cat("temperature", runs),
            power=cat("power", runs),
            peak_temperature=cat("peak_temperature", runs),
            max_stress=cat("max_stress", runs),
            status=cat("status", runs),
            extras={k: cat("", [r.extras[k] for r in runs]) for k in runs[0].extras},
        )

    def window(self, start: float | NDArray[np.float64]) -> NDArray[np.bool_]:
        """Mask `(systems, samples)` of the samples at or after `start` (s, scalar or per system)."""
        st = np.broadcast_to(np.asarray(start, dtype=float), (self.angle_deg.shape[0],))
        return self.time[None, :] >= st[:, None] - 1e-12

    def rms_error_deg(self, start: float | NDArray[np.float64] = 0.0) -> NDArray[np.float64]:
        """RMS of `angle - reference` from `start` on, deg, per system."""
        w = self.window(start)
        err = np.where(w, self.angle_deg - self.reference_deg, 0.0)
        return np.sqrt((err**2).sum(axis=1) / np.maximum(w.sum(axis=1), 1))

    def mean_power(self, start: float | NDArray[np.float64] = 0.0) -> NDArray[np.float64]:
        """Mean supply power from `start` on, W, per system."""
        w = self.window(start)
        return np.where(w, self.power, 0.0).sum(axis=1) / np.maximum(w.sum(axis=1), 1)


def run_tracking(
    dbank: DesignBank,
    reference: Callable[[float], NDArray[np.float64]],
    duration: float,
    settings: TrackerSettings,
    *,
    h0: NDArray[np.float64] | float | None = None,
    progress: Callable[[float], None] | None = None,
) -> TrackingRun:
    """Track `reference(t)` (deg, one value per system) for `duration` s with `AngleTracker`.

    `h0` (per system, W/(m^2 K)) must be what the bank was built with (default: the wire's;
    a cast bank's loss is its sheath's, and `h0` is not used)."""
    duration = positive("duration", duration)
    bank = dbank.bank
    n = bank.n_systems
    tracker = AngleTracker(dbank, settings)
    h = np.broadcast_to(np.asarray(dbank.geometry.wire.h0 if h0 is None else h0, dtype=float), (n,)).astype(
        float
    )
    tracker.set_conductance(h, dbank)
    steps = round(duration / settings.period)
    period = settings.period
    v = settings.supply_voltage
    t_rec = np.empty(steps)
    ref = np.empty((n, steps))
    ang = np.empty((n, steps))
    temp = np.empty((n, steps))
    power = np.empty((n, steps))
    u_rec = np.empty((n, steps))
    max_stress = np.asarray(bank.stress).max(axis=1)
    bank.reset_peaks()
    method: dict[str, Any] = (
        {"method": "rk4", "dt": settings.sheath_dt}
        if dbank.sheath is not None
        else {"method": "adaptive", "rtol": settings.rtol, "atol": settings.atol}
    )
    for i in range(steps):
        t = i * period
        theta = np.degrees(np.asarray(bank.angle))
        r = np.broadcast_to(np.asarray(reference(t + period), dtype=float), (n,))
        duty = tracker.duty(bank, r, theta)
        p = (duty * v * np.asarray(bank.channel_current(v))).sum(axis=1)
        bank.advance(period, voltage=v, duty=duty, **method)
        t_rec[i] = t + period
        ref[:, i] = r
        ang[:, i] = np.degrees(np.asarray(bank.angle))
        temp[:, i] = np.asarray(bank.temperature).max(axis=1)
        power[:, i] = p
        u_rec[:, i] = tracker.u
        max_stress = np.maximum(max_stress, np.asarray(bank.stress).max(axis=1))
        if progress is not None and (i % 50 == 0 or i == steps - 1):
            progress((i + 1) / steps)
    return TrackingRun(
        time=t_rec,
        reference_deg=ref,
        angle_deg=ang,
        temperature=temp,
        power=power,
        peak_temperature=np.asarray(bank.peak_temperature).max(axis=1),
        max_stress=max_stress,
        status=np.asarray(bank.status).astype(np.int64),
        extras={"u": u_rec},
    )
