"""Self-sensing heating: points A and B of the sampling voltage (Jia et al. 4.4, Fig. 9).

While a set heats at constant supply voltage, its resistance first rises (martensite warming),
falls through the transformation and rises slowly again (austenite warming), so the sampling
voltage `V = V_s R_samp / (R_set + R_samp)` passes a minimum at the start of transformation
(point A, `V_min`) and a maximum at its finish (point B, `V_max`).

Detection under noise, vectorised over every channel of every AMM (arrays of any shape):

* Filter: a least-squares line through the last `window` valid samples gives the window mean
  (time-stamped at the window centre, used for the extrema), a lag-free value at the newest
  sample (`smoothed`, used by the PD holder) and a slope.
* Point A: the running minimum of the window mean is tracked; A is confirmed once the mean has
  risen `hysteresis` above it while the slope is significantly positive (it climbs more than
  `hysteresis` across the window). `a_time` is where the rising line meets `V_min` (the kink
  of the curve: less biased under noise than the argmin, which is kept as `a_time_min`);
  `v_min` is the minimum. Both are retrospective estimates of the transformation start.
* Point B: after A, the running maximum and the peak slope are tracked; B is confirmed when the
  slope has fallen below `slope_fraction` of its peak (the transformation rate collapses as the
  martensite runs out: with the cosine kinetics this happens at xi ~ 0.02) or, as a fallback,
  when the smoothed value has dropped `hysteresis` below its maximum. The slope test must hold
  for `confirm` consecutive samples and needs a peak slope above four times the slope noise
  (`noise`, V rms per sample, set by `for_sensor`), so noise early in the rise cannot end it.
  `b_time`/`v_max` are the time and value of the maximum; `b_detected_at` is when the
  detector knew (heating is cut then).

`TransformationDetector.for_sensor` sets `hysteresis = max(5 noise / sqrt(window), 3 LSB)`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ParameterError

#: Detector phases.
SEEKING_A = 0
SEEKING_B = 1
DONE = 2


@dataclass
class TransformationDetector:
    """Online detector of points A and B (see the module docstring)."""

    window: int = 7
    slope_fraction: float = 0.25
    hysteresis: float = 3e-3
    min_peak_slope: float = 0.0
    noise: float = 0.0
    confirm: int = 3
    # state (set by `reset`)
    phase: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64), repr=False)

    def __post_init__(self) -> None:
        if int(self.window) != self.window or self.window < 3:
            raise ParameterError(f"invalid `window`: {self.window} (allowed: integer >= 3)")
        if not 0.0 < self.slope_fraction < 1.0:
            raise ParameterError(f"invalid `slope_fraction`: {self.slope_fraction} (allowed: (0, 1))")
        if not (np.isfinite(self.hysteresis) and self.hysteresis > 0):
            raise ParameterError(f"invalid `hysteresis`: {self.hysteresis} (allowed: > 0 V)")
        self._shape: tuple[int, ...] | None = None

    @staticmethod
    def for_sensor(noise: float, lsb: float, window: int = 7, **kwargs: float) -> TransformationDetector:
        """A detector whose hysteresis suits a sensor: `max(5 noise / sqrt(window), 3 lsb)`."""
        hyst = max(5.0 * noise / np.sqrt(window), 3.0 * lsb)
        return TransformationDetector(window=window, hysteresis=hyst, noise=noise, **kwargs)  # type: ignore[arg-type]

    def reset(self, shape: tuple[int, ...]) -> None:
        """Start detecting afresh for arrays of `shape` (e.g. `(n_amms, channels)`)."""
        self._shape = tuple(shape)
        w = self.window
        self._v = np.full((w, *shape), np.nan)
        self._t = np.full((w, *shape), np.nan)
        self.count = np.zeros(shape, dtype=np.int64)
        self.phase = np.zeros(shape, dtype=np.int64)
        self.smoothed = np.full(shape, np.nan)
        self.slope = np.full(shape, np.nan)
        self.v_min = np.full(shape, np.inf)
        self.a_time = np.full(shape, np.nan)
        self.a_detected_at = np.full(shape, np.nan)
        self.v_max = np.full(shape, -np.inf)
        self.b_time = np.full(shape, np.nan)
        self.b_detected_at = np.full(shape, np.nan)
        self.peak_slope = np.zeros(shape)
        self.a_time_min = np.full(shape, np.nan)
        self._below = np.zeros(shape, dtype=np.int64)

    @property
    def a_found(self) -> NDArray[np.bool_]:
        """Point A confirmed."""
        return self.phase >= SEEKING_B

    @property
    def b_found(self) -> NDArray[np.bool_]:
        """Point B confirmed."""
        return self.phase >= DONE

    def update(self, t: float, voltage: ArrayLike, valid: ArrayLike | None = None) -> NDArray[np.bool_]:
        """Feed one sample per element (NaN or `valid=False` skips it); returns `b_found`."""
        v = np.asarray(voltage, dtype=float)
        if self._shape is None or v.shape != self._shape:
            self.reset(v.shape)
        ok = np.isfinite(v) if valid is None else (np.asarray(valid, dtype=bool) & np.isfinite(v))
        # shift the ring buffers where a new sample arrives
        self._v = np.where(ok, np.concatenate([self._v[1:], v[None]]), self._v)
        self._t = np.where(ok, np.concatenate([self._t[1:], np.full((1, *v.shape), t)]), self._t)
        self.count = self.count + ok
        full = ok & (self.count >= self.window)
        tm = self._t.mean(axis=0)
        vm = self._v.mean(axis=0)
        dt_ = self._t - tm
        with np.errstate(invalid="ignore", divide="ignore"):
            slope = (dt_ * (self._v - vm)).sum(axis=0) / (dt_**2).sum(axis=0)
        smooth = vm + slope * (self._t[-1] - tm)
        self.smoothed = np.where(full, smooth, self.smoothed)
        self.slope = np.where(full, slope, self.slope)

        centre = np.where(full, vm, np.nan)
        t_c = tm
        sig_slope = (slope > self.hysteresis / (self._t[-1] - self._t[0] + 1e-300)) & full

        # phase 0: seek the minimum (A) of the window mean (time stamped at the window centre)
        seek_a = full & (self.phase == SEEKING_A)
        new_min = seek_a & (centre < self.v_min)
        self.v_min = np.where(new_min, centre, self.v_min)
        self.a_time = np.where(new_min, t_c, self.a_time)
        got_a = seek_a & (centre > self.v_min + self.hysteresis) & sig_slope
        self.a_detected_at = np.where(got_a, t, self.a_detected_at)
        with np.errstate(invalid="ignore", divide="ignore"):
            kink = t_c - (centre - self.v_min) / slope
        self.a_time_min = np.where(got_a, self.a_time, self.a_time_min)
        self.a_time = np.where(got_a & np.isfinite(kink), np.maximum(kink, self.a_time), self.a_time)
        self.phase = np.where(got_a, SEEKING_B, self.phase)
        # entering phase 1: start the maximum at the current value
        self.v_max = np.where(got_a, centre, self.v_max)
        self.b_time = np.where(got_a, t_c, self.b_time)

        # phase 1: seek the maximum (B)
        seek_b = full & (self.phase == SEEKING_B) & ~got_a
        new_max = seek_b & (centre > self.v_max)
        self.v_max = np.where(new_max, centre, self.v_max)
        self.b_time = np.where(new_max, t_c, self.b_time)
        self.peak_slope = np.where(seek_b, np.maximum(self.peak_slope, slope), self.peak_slope)
        w = self.window
        span = self._t[-1] - self._t[0]
        with np.errstate(invalid="ignore", divide="ignore"):
            slope_noise = self.noise * np.sqrt(12.0 / (w * (w * w - 1.0))) * (w - 1) / span
        below = seek_b & (slope < self.slope_fraction * self.peak_slope)
        self._below = np.where(below, self._below + 1, np.where(seek_b, 0, self._below))
        slope_done = (
            seek_b
            & (self._below >= self.confirm)
            & (self.peak_slope > np.maximum(self.min_peak_slope, 4.0 * slope_noise))
            & (self.v_max > self.v_min + 2.0 * self.hysteresis)
        )
        drop_done = seek_b & (centre < self.v_max - self.hysteresis)
        got_b = slope_done | drop_done
        self.b_detected_at = np.where(got_b, t, self.b_detected_at)
        self.phase = np.where(got_b, DONE, self.phase)
        return self.b_found

    @property
    def swing(self) -> NDArray[np.float64]:
        """`V_max - V_min` where both points are known, else NaN."""
        return np.where(self.b_found, self.v_max - self.v_min, np.nan)
