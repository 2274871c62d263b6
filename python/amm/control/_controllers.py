"""Controllers: duty laws that see only the measured sampling voltage, vectorised over AMMs.

Every controller works on arrays of shape `(n_amms, channels)`. `mask` (broadcastable to that
shape, e.g. `AMM.selection_mask(n, m)`) selects the driven channels; the others get duty 0.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParameterError
from ..matrix import AMM
from ._selfsensing import TransformationDetector
from ._thermal import steady_power


@dataclass
class Measurement:
    """What the controller sees after a PWM period: measured sampling voltage (V, NaN where the
    switch was not on long enough to sample) and the sample's index and time."""

    time: float
    index: int
    voltage: NDArray[np.float64]
    valid: NDArray[np.bool_]


class Controller(ABC):
    """A duty law over an ensemble. `reset(shape)` before a run, `duty(m)` once per period
    (with the previous period's measurement; `None` before the first sample)."""

    mask: NDArray[np.bool_]

    def __init__(self, mask: ArrayLike = True) -> None:
        self._mask_in = np.asarray(mask, dtype=bool)
        self.mask = self._mask_in

    def reset(self, shape: tuple[int, int]) -> None:
        """Prepare for arrays of `shape`."""
        self.mask = np.broadcast_to(self._mask_in, shape).copy()

    @abstractmethod
    def duty(self, t: float, measurement: Measurement | None) -> NDArray[np.float64]:
        """Duty of every channel for the next period, in [0, 1]."""


class OpenLoop(Controller):
    """Fixed duty on the masked channels for `on_time` seconds from the start, then 0."""

    def __init__(self, mask: ArrayLike = True, duty: ArrayLike = 1.0, on_time: float = np.inf) -> None:
        super().__init__(mask)
        self.level = np.asarray(duty, dtype=float)
        self.on_time = on_time
        self._t0: float | None = None

    def reset(self, shape: tuple[int, int]) -> None:
        super().reset(shape)
        self._t0 = None

    def duty(self, t: float, measurement: Measurement | None) -> NDArray[np.float64]:
        if self._t0 is None:
            self._t0 = t
        on = (t - self._t0) < self.on_time - 1e-12
        return np.where(self.mask & on, self.level, 0.0)


class SelfSensingHeater(Controller):
    """Resistance self-feedback heating (paper 4.4): full duty on the masked channels until the
    detector confirms point B, then off (per channel). `detector` holds A and B afterwards.
    `cut_at_b=False` keeps heating while detecting (the Fig. 9 experiment)."""

    def __init__(
        self,
        mask: ArrayLike = True,
        detector: TransformationDetector | None = None,
        heat_duty: float = 1.0,
        cut_at_b: bool = True,
    ) -> None:
        super().__init__(mask)
        self.detector = detector or TransformationDetector()
        self.heat_duty = heat_duty
        self.cut_at_b = cut_at_b

    def reset(self, shape: tuple[int, int]) -> None:
        super().reset(shape)
        self.detector.reset(shape)

    def duty(self, t: float, measurement: Measurement | None) -> NDArray[np.float64]:
        if measurement is not None:
            self.detector.update(measurement.time, measurement.voltage, measurement.valid)
        on = self.mask & ~self.detector.b_found if self.cut_at_b else self.mask
        return np.where(on, self.heat_duty, 0.0)


class PDHolder(Controller):
    """Holding by PD on the PWM duty (paper eq. 9 and Fig. 11-12).

    `V_d = V_max - eps_c (V_max - V_min)` from a calibration (`v_min`, `v_max`: per channel or
    scalars, e.g. a `SelfSensingHeater`'s detector after one heating). The set heats at
    `heat_duty` until the detector confirms point A (before A the sampling voltage falls while
    the martensite warms, so a PD on it would not start), then

        e = (V_d - V_f) / (V_max - V_min),   duty = clip(kp e + kd de/dt, probe_duty, 1)

    with `V_f` and its slope from the detector's least-squares filter. The error is normalised
    by the swing, so the gains do not depend on the supply or the ADC gain. Without an integral
    term the loop settles with a small steady error; with a feed-forward `bias_duty` a little
    short of the need (as `hold` sets it) that error stays below `V_d`, as in Fig. 12. `probe_duty` is
    the minimum on-time that keeps the ADC sampling (a channel with the switch open has no
    sampling voltage); a scalar, or an array broadcastable to `(n_amms, channels)` (e.g. one
    value per AMM as a column `(n_amms, 1)`), and it may be changed between periods.

    The set-point (read and move it at any time, also while running, vectorised over AMMs):

    * `eps_c` / `v_desired`: eq. 9's coefficient and the reference `V_d` (V) of every channel,
      `(n_amms, channels)` once `reset` (before, as given, broadcast against the calibration);
    * `set_eps_c(eps_c, amms=None)`: a new `eps_c` for all AMMs or only the AMMs `amms`
      (indices or a boolean mask); `V_d` follows from eq. 9;
    * `set_v_desired(v_d, amms=None)`: the reference voltage directly; `eps_c` follows;
    * `eps_c_per_amm()` / `v_desired_per_amm()`: the mean over each AMM's held channels;
    * `holding`: the channels whose duty the PD sets, `(n_amms, channels)` (point A confirmed,
      or already past the reference); the others heat at `heat_duty`.

    In `set_eps_c`/`set_v_desired` a scalar applies to every selected channel, a 1-D array
    holds one value per selected AMM, and a 2-D array `(selected AMMs, channels)` one value per
    channel. An outer loop (e.g. the ankle's encoder loop, Fig. 11) moves the set-point this way.

    `channels_per_sds=n` drives the channels of each SDS together: one duty per SDS from the
    mean normalised error of its driven channels (they share the SDS's displacement; driving
    them separately lets one set take the load while the others go slack and are over-driven).
    `bias_duty` is a feed-forward duty (e.g. `nominal_bias_duty`), 0 for the paper's pure PD.
    The proportional gain must stay below about `h S (V_max - V_min) / (P_el dV/dT)` (~0.2 for
    the defaults; 0.05 by default leaves a margin of
    about 3): where the phase fraction is frozen the sampling voltage falls as the wire
    warms (positive temperature coefficient), which is positive feedback for this loop.
    """

    def __init__(
        self,
        mask: ArrayLike = True,
        *,
        eps_c: ArrayLike = 0.5,
        v_min: ArrayLike,
        v_max: ArrayLike,
        kp: float = 0.05,
        kd: float = 0.02,
        bias_duty: ArrayLike = 0.0,
        probe_duty: ArrayLike = 0.01,
        heat_duty: float = 1.0,
        detector: TransformationDetector | None = None,
        channels_per_sds: int | None = None,
    ) -> None:
        super().__init__(mask)
        self.channels_per_sds = channels_per_sds
        self.v_min_cal = np.asarray(v_min, dtype=float)
        self.v_max_cal = np.asarray(v_max, dtype=float)
        self._eps = _check_eps(eps_c)
        self._vd: NDArray[np.float64] | None = None
        with np.errstate(invalid="ignore"):
            both = np.isfinite(self.v_min_cal) & np.isfinite(self.v_max_cal)
            inverted = both & (self.v_max_cal < self.v_min_cal)
        if np.any(inverted):
            raise ParameterError(
                f"invalid `v_max`: {self.v_max_cal.tolist()} below `v_min` {self.v_min_cal.tolist()} "
                "(allowed: v_max >= v_min, the sampling voltages at points B and A of Fig. 9)"
            )
        for name, gain in (("kp", kp), ("kd", kd)):
            if not np.isfinite(gain):
                raise ParameterError(f"invalid `{name}`: {gain} (allowed: a finite gain per volt)")
        if not 0.0 <= heat_duty <= 1.0:
            raise ParameterError(f"invalid `heat_duty`: {heat_duty} (allowed: [0, 1])")
        self.kp, self.kd = float(kp), float(kd)
        self.bias_duty = np.asarray(bias_duty, dtype=float)
        self.probe_duty = probe_duty  # validated by the setter
        self.heat_duty = float(heat_duty)
        self.detector = detector or TransformationDetector()

    # ----- set-point (eq. 9) ------------------------------------------------------------------
    @property
    def probe_duty(self) -> NDArray[np.float64]:
        """Lowest duty while holding (keeps the ADC sampling), broadcastable to the channels."""
        return self._probe

    @probe_duty.setter
    def probe_duty(self, value: ArrayLike) -> None:
        v = np.asarray(value, dtype=float)
        if np.isnan(v).any() or np.any((v < 0.0) | (v > 1.0)):
            raise ParameterError(f"invalid `probe_duty`: {v.tolist()} (allowed: [0, 1])")
        self._probe = v

    @property
    def eps_c(self) -> NDArray[np.float64]:
        """eq. 9's `eps_c` of every channel (`(n_amms, channels)` after `reset`)."""
        return self._eps

    @eps_c.setter
    def eps_c(self, value: ArrayLike) -> None:
        if self._vd is None:
            self._eps = _check_eps(value)
        else:
            self.set_eps_c(value)

    @property
    def v_desired(self) -> NDArray[np.float64]:
        """The reference `V_d` of every channel (eq. 9), V (`(n_amms, channels)` after `reset`)."""
        if self._vd is not None:
            return self._vd
        return self.v_max_cal - self._eps * (self.v_max_cal - self.v_min_cal)

    def _selection(self, amms: ArrayLike | None) -> NDArray[np.int64]:
        if self._vd is None:
            raise ParameterError("set-point of a PDHolder that was not reset: call `reset(shape)` first")
        n = self._vd.shape[0]
        if amms is None:
            return np.arange(n)
        a = np.asarray(amms)
        if a.dtype == bool:
            if a.shape != (n,):
                raise ParameterError(f"invalid `amms` mask: shape {a.shape} (allowed: ({n},))")
            return np.flatnonzero(a)
        idx = a.astype(np.int64).ravel()
        if np.any((idx < 0) | (idx >= n)) or not np.array_equal(idx, a.ravel()):
            raise ParameterError(f"invalid `amms`: {a.tolist()} (allowed: integers 0..{n - 1})")
        return idx

    def _per_selected(self, value: ArrayLike, rows: NDArray[np.int64], name: str) -> NDArray[np.float64]:
        v = np.asarray(value, dtype=float)
        c = self.mask.shape[1]
        if v.ndim == 1:
            if v.size != rows.size:
                raise ParameterError(
                    f"invalid `{name}`: {v.size} values for {rows.size} AMMs (a 1-D array holds one per AMM)"
                )
            v = v[:, None]
        try:
            return np.broadcast_to(v, (rows.size, c)).astype(float)
        except ValueError:
            raise ParameterError(
                f"invalid `{name}`: shape {v.shape} (allowed: scalar, ({rows.size},) or ({rows.size}, {c}))"
            ) from None

    def set_eps_c(self, eps_c: ArrayLike, amms: ArrayLike | None = None) -> None:
        """Move the set-point: a new `eps_c` in [0, 1] for every AMM or only for `amms` (indices
        or a boolean mask over the AMMs); `V_d` is recomputed from eq. 9 with the calibration.
        Takes effect with the next `duty` call."""
        rows = self._selection(amms)
        eps = _check_eps(self._per_selected(eps_c, rows, "eps_c"))
        assert self._vd is not None
        shape = self._vd.shape
        vmax = np.broadcast_to(self.v_max_cal, shape)[rows]
        vmin = np.broadcast_to(self.v_min_cal, shape)[rows]
        self._eps[rows] = eps
        self._vd[rows] = vmax - eps * (vmax - vmin)

    def set_v_desired(self, v_desired: ArrayLike, amms: ArrayLike | None = None) -> None:
        """Set the reference sampling voltage `V_d` (V) directly, for every AMM or only `amms`;
        `eps_c = (V_max - V_d) / (V_max - V_min)` is updated (it may leave [0, 1] when `V_d`
        is outside the calibrated swing). Takes effect with the next `duty` call."""
        rows = self._selection(amms)
        vd = self._per_selected(v_desired, rows, "v_desired")
        if not np.all(np.isfinite(vd)):
            raise ParameterError("invalid `v_desired`: not finite (allowed: finite volts)")
        assert self._vd is not None
        self._vd[rows] = vd
        vmax = np.broadcast_to(self.v_max_cal, self._vd.shape)[rows]
        self._eps[rows] = (vmax - vd) / self._swing[rows]

    def eps_c_per_amm(self) -> NDArray[np.float64]:
        """Mean `eps_c` over each AMM's held channels, `(n_amms,)` (NaN for an AMM without any)."""
        return self._amm_mean(self._eps)

    def v_desired_per_amm(self) -> NDArray[np.float64]:
        """Mean `V_d` over each AMM's held channels, V, `(n_amms,)` (NaN without any)."""
        return self._amm_mean(self.v_desired)

    def _amm_mean(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        if self._vd is None:
            raise ParameterError("per-AMM set-point of a PDHolder that was not reset: call `reset(shape)`")
        m = self.mask
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(m, a, 0.0).sum(axis=1) / m.sum(axis=1)

    # ----- control -----------------------------------------------------------------------------
    def reset(self, shape: tuple[int, int]) -> None:
        super().reset(shape)
        self.detector.reset(shape)
        swing = np.broadcast_to(self.v_max_cal - self.v_min_cal, shape)
        usable = self.mask & np.isfinite(swing) & (swing > 0)
        self.mask = usable
        self._swing = np.where(usable, swing, 1.0)
        try:
            eps = np.broadcast_to(self._eps, shape).copy()
        except ValueError:
            raise ParameterError(
                f"invalid `eps_c`: shape {self._eps.shape} does not broadcast to {shape}"
            ) from None
        self._vd = np.broadcast_to(self.v_max_cal - eps * (self.v_max_cal - self.v_min_cal), shape).copy()
        self._eps = eps
        self.error = np.full(shape, np.nan)
        self.holding = np.zeros(shape, dtype=bool)

    def _group_mean(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """Mean over the driven channels of each SDS, broadcast back to the channels."""
        k = self.channels_per_sds
        if k is None:
            return a
        n, c = a.shape
        w = self.mask.reshape(n, c // k, k)
        g = np.where(w, a.reshape(n, c // k, k), 0.0).sum(axis=2) / np.maximum(w.sum(axis=2), 1)
        return np.repeat(g, k, axis=1)

    def duty(self, t: float, measurement: Measurement | None) -> NDArray[np.float64]:
        if self._vd is None:
            raise ParameterError("PDHolder.duty before reset: call `reset(shape)` first")
        if measurement is not None:
            self.detector.update(measurement.time, measurement.voltage, measurement.valid)
        det = self.detector
        e = self._group_mean((self._vd - det.smoothed) / self._swing)
        self.error = np.where(self.mask, e, np.nan)
        de = self._group_mean(-det.slope / self._swing)
        u = self.bias_duty + self.kp * e + self.kd * np.nan_to_num(de)
        started = det.a_found
        if self.channels_per_sds is not None:
            started = self._group_mean(started.astype(float)) >= 0.5
        holding = (started | (e <= 0)) & np.isfinite(e)
        self.holding = holding & self.mask
        u = np.where(holding, np.clip(u, self._probe, 1.0), self.heat_duty)
        return np.where(self.mask, u, 0.0)


def _check_eps(eps_c: ArrayLike) -> NDArray[np.float64]:
    eps = np.array(eps_c, dtype=float)
    if np.isnan(eps).any() or np.any((eps < 0) | (eps > 1)):
        raise ParameterError(f"invalid `eps_c`: {eps.tolist()} (allowed: [0, 1], paper eq. 9)")
    return eps


def nominal_bias_duty(amm: AMM, temperature: float | None = None) -> float:
    """Feed-forward duty that balances the steady heat loss of a strand at `temperature`
    (default `A_s`, the low end of the heating band) with the cold channel current:
    `P(T) / (i^2 R_strand)`, where `P(T) = (h0 + h2 T^2) S (T - T0)` for a bare wire and
    `(T - T0) / R_th` for a wire cast in the AMM's `sheath`, `R_th` the series thermal
    resistance wire -> contact -> silicone shell -> the sheet's free surface
    (`amm.control.steady_power`, `thermal_resistance`). It uses the design values of the wire
    parameters, not the simulated (possibly scattered) ones; the PD corrects the rest. Cast, the
    steady state is minutes away (the sheet's time constant), so during a short hold the cast
    still soaks up heat and the PD supplies the difference."""
    p = amm.params
    t = p.a_s if temperature is None else temperature
    loss = steady_power(p, amm.sheath, t)
    return float(np.clip(loss / (amm.cold_current**2 * p.resistance), 0.0, 1.0))
