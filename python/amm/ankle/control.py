"""The outer angle loop of the bionic ankle (paper Fig. 11), vectorised over an ensemble.

From a desired angle `theta_d` (positive: dorsiflexion, negative: plantarflexion) and the load:

1. **Choose `(n, m)`** (`select_nm`): `n` wire sets per SDS from the tendon force the set-point
   needs (at most `force_per_strand` per loaded strand), then the fewest SDSs `m` whose simulated
   full stroke under that load exceeds `theta_d` by `stroke_margin` (an ankle envelope computed by
   the simulator, one bank for every `(n, m)`).
2. **Calibrate** eq. 9's `V_min` and `V_max` (points A and B of Fig. 9) with the self-sensing
   heater of `amm.control` on a copy of the ankle (heating a copy to B does not disturb the real
   one); the encoder angle at B gives the starting `eps_c = 1 - theta_d / theta_B`.
3. **Heat and hold** with `amm.control.PDHolder` (eq. 9, PD on the PWM duty, seeing only the
   measured sampling voltage), while the outer loop reads the encoder every `outer_period` and
   corrects `eps_c` by an integral law `eps_c += k_angle * (theta_enc - theta_d) * T`, so the
   angle, not the voltage, is what is held.

Only measured signals are used: the ADC model of `amm.control.SamplingVoltageSensor` and the
1000-count encoder. A `ThermalObserver` (heat balance driven by the measured current; on a cast
ankle with the silicone's radial conduction, which also feeds the PD the heat the cast soaks) caps the
duty once a wire's estimate reaches `A_f + 13 C` (the steady duty of that temperature, tapering to
zero `ceiling_band` above it): `ThermalCeiling`, the duty filter of the hold's
`amm.control.ClosedLoop`, which advances the core one PWM period per `step` for the whole
ensemble (`ankle_loop`). The three steps are `select_holds`, `calibrate_holds` and
`hold_calibrated`; `hold_angles` runs them in turn. The settings and the choice of `(n, m)` live
in `amm.ankle.selection`.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import paper
from .._core import WireBank
from ..control import (
    CastThermalModel,
    ClosedLoop,
    Measurement,
    PDHolder,
    SelfSensingHeater,
    TransformationDetector,
)
from ..errors import ParameterError, SelectionError
from .geometry import AnkleGeometry
from .selection import (
    FORCE_PER_STRAND,
    AnkleEnvelope,
    HoldSettings,
    holding_duty,
    parking_temperature,
    select_nm,
    steady_duty,
    tendon_force,
)

__all__ = [
    "FORCE_PER_STRAND",
    "AnkleEnvelope",
    "Calibration",
    "HoldPlan",
    "HoldResult",
    "HoldSettings",
    "ThermalCeiling",
    "ThermalObserver",
    "ankle_loop",
    "calibrate_holds",
    "hold_angles",
    "hold_calibrated",
    "holding_duty",
    "select_holds",
    "select_nm",
    "steady_duty",
    "tendon_force",
]


@dataclass
class HoldResult:
    """Traces of an ensemble of holds. Per-system arrays `(systems, samples)`: `angle` (true, deg),
    `measured_angle` (encoder, deg), `temperature` (hottest driven wire, C), `duty` (mean over
    driven channels), `voltage` (measured sampling voltage, mean over driven channels, V),
    `v_desired` (V), `eps_c`. `hold_start` is when the PD holding began (s) per system."""

    setpoint_deg: NDArray[np.float64]
    load_Nm: NDArray[np.float64]
    n: NDArray[np.int64]
    m: NDArray[np.int64]
    time: NDArray[np.float64]
    angle: NDArray[np.float64]
    measured_angle: NDArray[np.float64]
    temperature: NDArray[np.float64]
    duty: NDArray[np.float64]
    voltage: NDArray[np.float64]
    v_desired: NDArray[np.float64]
    eps_c: NDArray[np.float64]
    v_min: NDArray[np.float64]
    v_max: NDArray[np.float64]
    theta_b_deg: NDArray[np.float64]
    peak_temperature: NDArray[np.float64]
    settle_s: float
    hold_s: float
    breaches: list[Any] = field(default_factory=list)
    #: the watchdog's sensor-fault records (`amm.control.Watchdog.faults`), one per system and check.
    faults: list[Any] = field(default_factory=list)

    def window(self) -> NDArray[np.bool_]:
        """Samples of the hold window: the last `hold_s` seconds."""
        return self.time >= self.time[-1] - self.hold_s - 1e-9

    def hold_error_deg(self) -> NDArray[np.float64]:
        """Largest |angle - set-point| over the hold window, deg, per system."""
        w = self.window()
        return np.max(np.abs(self.angle[:, w] - self.setpoint_deg[:, None]), axis=1)

    def mean_angle_deg(self) -> NDArray[np.float64]:
        """Mean angle over the hold window, deg."""
        return self.angle[:, self.window()].mean(axis=1)

    def hold_temperature(self) -> NDArray[np.float64]:
        """Mean temperature of the hottest driven wire over the hold window, C."""
        return self.temperature[:, self.window()].mean(axis=1)


class ThermalObserver:
    """Temperature estimate of every set from what the controller measures, vectorised.

    The current follows from the sampling voltage (`i = V_samp / R_samp`), the strand power from
    `i^2 (R_set - R_lead) / strands` (the set resistance from `V_s / i - R_samp`), and the heat
    balance of one bare strand, `rho c V dT/dt = duty P - h S (T - T0)`, is integrated once per
    period with the wire's data-sheet values. The latent heat absorbed by the transformation is
    subtracted with the transformed fraction read from the filtered sampling voltage between the
    calibration's `V_min` and `V_max` (`1 - xi ~ (V - V_min) / (V_max - V_min)`, clipped, so it
    is never over-corrected beyond full transformation).

    Cast in silicone (`geometry.sheath`), the lumped balance is replaced by the reduced-order
    radial conduction of `amm.control.CastThermalModel` (the wire and `OBSERVER_SHELLS` shells
    of silicone, exact over a period) driven by the same measured power, and the latent heat
    enters it as a sink at the wire, `C_w L/c d(1 - xi)/dt`, so the cast carries it away as it
    does the Joule heat; the fraction is read from the voltage only from the moment the estimate
    reaches `A_s` until it falls to `M_f` (a cold martensite also reads above `V_min`)
    (docs/physics.md, "Holding on the cast")."""

    def __init__(
        self,
        geometry: AnkleGeometry,
        settings: HoldSettings,
        shape: tuple[int, int],
        v_min: NDArray[np.float64] | None = None,
        v_max: NDArray[np.float64] | None = None,
        filter_s: float = 0.01,
    ) -> None:
        w = geometry.wire
        self.latent_kelvin = w.latent_heat / w.specific_heat
        self.v_min = v_min
        self.v_max = v_max
        self.filter_s = filter_s
        self._v = np.full(shape, np.nan)
        self.sensible = np.full(shape, w.ambient_temperature)
        self.g, self.s = geometry, settings
        self.heat_capacity = w.density * w.specific_heat * np.pi * w.diameter**2 / 4 * w.length
        self.conductance = w.h0 * np.pi * w.diameter * w.length
        self.ambient = w.ambient_temperature
        self.estimate = self.sensible.copy()
        r_strand = w.resistance_per_length * w.length
        cold = geometry.strands * r_strand + geometry.lead_resistance
        self._r_set = np.full(shape, cold)
        self.cast = (
            None
            if geometry.sheath is None
            else CastThermalModel(w, geometry.sheath, settings.pwm_period, tuple(shape))
        )
        self._transformed = np.zeros(shape)
        self._in_band = np.zeros(shape, dtype=bool)

    def update(self, duty: NDArray[np.float64], meas: Measurement | None, period: float) -> None:
        """Advance the estimate over one period at `duty` with the latest measurement."""
        g, s = self.g, self.s
        if meas is not None:
            with np.errstate(divide="ignore", invalid="ignore"):
                i_meas = meas.voltage / g.sampling_resistance
                r_set = s.heat_voltage / i_meas - g.sampling_resistance
            ok = meas.valid & np.isfinite(r_set) & (r_set > g.lead_resistance)
            self._r_set = np.where(ok, r_set, self._r_set)
            a = min(1.0, period / self.filter_s)
            v = np.where(np.isnan(self._v), meas.voltage, self._v + a * (meas.voltage - self._v))
            self._v = np.where(ok, v, self._v)
        i = s.heat_voltage / (self._r_set + g.sampling_resistance)
        p = duty * i**2 * (self._r_set - g.lead_resistance) / g.strands
        if self.cast is not None:
            if not np.isclose(period, self.cast.period, rtol=1e-9, atol=0.0):
                raise ParameterError(
                    f"invalid `period`: {period} s (allowed: the cast model's {self.cast.period} s, "
                    "the settings' PWM period)",
                    field="period",
                    value=period,
                    allowed=f"{self.cast.period} s",
                )
            # the voltage maps to the transformed fraction only once the wire has been in the
            # band (a cold martensite reads above V_min too), until it is martensite again
            w = self.g.wire
            self._in_band = (self._in_band | (self.estimate >= w.a_s)) & (self.estimate > w.m_f)
            transformed = np.where(self._in_band, self._transformed_fraction(), 0.0)
            latent = self.heat_capacity * self.latent_kelvin * (transformed - self._transformed) / period
            self._transformed = transformed
            self.cast.advance(p - latent)
            self.estimate = self.cast.wire
            return
        loss = self.conductance * (self.estimate - self.ambient)
        self.sensible = self.sensible + period * (p - loss) / self.heat_capacity
        self.estimate = self.sensible - self.latent_kelvin * self._transformed_fraction()

    def holding_duty(self, temperature: ArrayLike | None = None) -> NDArray[np.float64]:
        """Cast only: the duty that holds every set's wire at `temperature` (C, broadcast to the
        sets; default the estimate) with the cast as the observer has it
        (`CastThermalModel.holding_power` over the on-power of the measured set resistance),
        clipped to [0, 1]."""
        if self.cast is None:
            raise ParameterError(
                "ThermalObserver.holding_duty needs a cast ankle (geometry.sheath); a bare wire's "
                "steady duty is `steady_duty`",
                field="sheath",
                value=None,
                allowed="an amm.Sheath",
            )
        g, s = self.g, self.s
        i = s.heat_voltage / (self._r_set + g.sampling_resistance)
        p_on = i**2 * (self._r_set - g.lead_resistance) / g.strands
        return np.clip(self.cast.holding_power(temperature) / p_on, 0.0, 1.0)

    def _transformed_fraction(self) -> NDArray[np.float64]:
        """`1 - xi` read from the filtered sampling voltage between the calibration's `V_min`
        and `V_max`, clipped to [0, 1] (0 without a calibration)."""
        if self.v_min is None or self.v_max is None:
            return np.zeros_like(self.sensible)
        with np.errstate(invalid="ignore", divide="ignore"):
            frac = (self._v - self.v_min) / (self.v_max - self.v_min)
        return np.clip(np.nan_to_num(frac, nan=0.0), 0.0, 1.0)


class ThermalCeiling:
    """The hold's duty filter (a `ClosedLoop.duty_filter`): the duty clipped to [0, 1] and,
    where the `observer`'s estimate is above `limit` (C), capped at `ceiling` (the steady duty
    of the limit) tapering to zero over `band` K: the steady duty alone lets a loaded wire creep
    past the limit. Without an observer it only clips (the calibration's heating)."""

    def __init__(
        self,
        observer: ThermalObserver | None = None,
        limit: float = np.inf,
        ceiling: float = 1.0,
        band: float = 1.0,
    ) -> None:
        self.observer, self.limit, self.ceiling, self.band = observer, limit, ceiling, band

    def __call__(self, duty: NDArray[np.float64]) -> NDArray[np.float64]:
        duty = np.clip(duty, 0.0, 1.0)
        if self.observer is None:
            return duty
        over = self.observer.estimate - self.limit
        cap = self.ceiling * np.clip(1.0 - over / self.band, 0.0, 1.0)
        return np.where(over >= 0.0, np.minimum(duty, cap), duty)


def ankle_loop(
    geometry: AnkleGeometry,
    bank: WireBank,
    settings: HoldSettings,
    duty_filter: ThermalCeiling | None = None,
) -> ClosedLoop:
    """The closed-loop stepper of `amm.control` over a bank of ankles: one PWM period per
    `step` at the hold voltage, the solver of the ankle's law (`WireLaw.solver`: adaptive at the
    settings' `rtol`, `atol` for `liang_rogers`; for `brinson`, whose adaptive form is step
    doubling on the scalar path, its implicit step of `BRINSON_DT`, five per 1 ms period), the
    settings' sensor and watchdog, the duty clipped (not rounded to the timer) and filtered by
    `duty_filter`. Step it with `supply_voltage` = the hold voltage on the driven channels only."""
    s = settings
    return ClosedLoop(
        geometry.amm(s.heat_voltage, s.pwm_period),
        bank,
        s.sensor,
        s.watchdog,
        **geometry.law.solver(rtol=s.rtol, atol=s.atol),
        quantise=False,
        duty_filter=duty_filter or ThermalCeiling(),
    )


@dataclass
class HoldPlan:
    """The selection step of `hold_angles`: the set-points (deg) and loads (N m), the `(n, m)`
    of each, the driven channels `masks` `(systems, channels)` and the bank of all ankles."""

    setpoint_deg: NDArray[np.float64]
    load_Nm: NDArray[np.float64]
    nm: list[tuple[int, int]]
    masks: NDArray[np.bool_]
    wire_masks: NDArray[np.bool_]
    bank: WireBank
    volts: NDArray[np.float64]

    @property
    def sign(self) -> NDArray[np.float64]:
        """+1 for dorsiflexion, -1 for plantarflexion (the encoder angle in the set-point's sense)."""
        return np.where(self.setpoint_deg > 0, 1.0, -1.0)


@dataclass
class Calibration:
    """The calibration step of `hold_angles`, per system: eq. 9's `v_min`, `v_max` per channel
    (NaN where not driven), the encoder angle at B `theta_b_deg` and the starting `eps_c`."""

    v_min: NDArray[np.float64]
    v_max: NDArray[np.float64]
    theta_b_deg: NDArray[np.float64]
    eps_c: NDArray[np.float64]


def select_holds(
    geometry: AnkleGeometry,
    setpoints_deg: Sequence[float],
    loads_Nm: Sequence[float],
    settings: HoldSettings | None = None,
    envelope_geometry: AnkleGeometry | None = None,
    nm: Sequence[tuple[int, int]] | None = None,
) -> HoldPlan:
    """Step 1 of `hold_angles`: check the set-points, choose each `(n, m)` from simulated
    envelopes (one per direction present) and build the bank of all ankles. The envelopes are
    simulated on `envelope_geometry`, by default `geometry` itself if bare and its bare twin if
    cast: the envelope's short pulse completes the transformation on the bare wire but not in
    the cast, and the full stroke is the wires' mechanics (the sheath changes how long the
    heating takes, not where it ends). `nm`: the `(n, m)` of each set-point given instead (no
    envelope is simulated)."""
    s = settings or HoldSettings()
    sp = np.asarray(setpoints_deg, dtype=float)
    ld = np.asarray(loads_Nm, dtype=float)
    if sp.shape != ld.shape or sp.ndim != 1 or sp.size == 0:
        raise ParameterError(
            "invalid set-points/loads: give two equally long non-empty sequences",
            field="setpoints_deg",
            value=(sp.shape, ld.shape),
            allowed="two equally long non-empty sequences",
        )
    if np.any(sp == 0):
        raise ParameterError(
            "invalid set-point: 0 deg (the ankle rests there; give a non-zero angle)",
            field="setpoints_deg",
            value=0.0,
            allowed="non-zero angles, deg",
        )
    direction = np.where(sp > 0, 0, 1)
    lmax = float(np.max(np.abs(ld)))
    if nm is not None:
        nm = [(int(n), int(m)) for n, m in nm]
        if len(nm) != sp.size or not all(
            1 <= n <= geometry.channels and 1 <= m <= geometry.sds for n, m in nm
        ):
            raise ParameterError(
                f"invalid `nm`: {nm} (allowed: one (n, m) per set-point, 1 <= n <= "
                f"{geometry.channels}, 1 <= m <= {geometry.sds})",
                field="nm",
                value=nm,
                allowed=f"{sp.size} pairs (n, m)",
            )
    else:
        env_g = envelope_geometry or (geometry if geometry.sheath is None else geometry.replace(sheath=None))
        envs = {
            d: AnkleEnvelope.compute(env_g, np.unique(np.concatenate([[0.0], ld])), d, s.heat_voltage)
            for d in sorted(set(direction.tolist()))
        }
        nm = [
            select_nm(
                geometry,
                float(a),
                float(lo),
                envs[int(d)],
                force_per_strand=s.force_per_strand,
                stroke_margin=s.stroke_margin,
            )
            for a, lo, d in zip(sp, ld, direction, strict=True)
        ]
    masks = (
        np.array([geometry.channel_mask(n, m, int(d)) for (n, m), d in zip(nm, direction, strict=True)]) > 0.5
    )
    scale = ld / lmax if lmax > 0 else np.zeros(sp.size)
    bank = geometry.bank(sp.size, load=geometry.load(load_torque=lmax), load_scale=scale)
    wire_masks = np.repeat(masks, geometry.strands, axis=1)
    return HoldPlan(sp, ld, nm, masks, wire_masks, bank, s.heat_voltage * masks.astype(float))


def calibrate_holds(
    geometry: AnkleGeometry, plan: HoldPlan, settings: HoldSettings | None = None
) -> Calibration:
    """Step 2 of `hold_angles`: self-sensing heating to point B on a copy of the bank (heating a
    copy does not disturb the real ankles), then let the joint settle; eq. 9's `V_min`, `V_max`
    and the encoder angle at B. Raises `SelectionError` for a system without point B."""
    s = settings or HoldSettings()
    masks, sign = plan.masks, plan.sign
    loop = ankle_loop(geometry, plan.bank.copy(), s)
    heater = SelfSensingHeater(
        masks, TransformationDetector.for_sensor(s.sensor.noise, s.sensor.lsb, window=s.filter_window)
    )
    heater.reset(masks.shape)
    theta_b = np.zeros(masks.shape[0])
    done_at: float | None = None
    for _ in range(round((s.calibration_s + s.calibration_settle_s) / s.pwm_period)):
        loop.step(heater, supply_voltage=plan.volts)
        theta_b = np.maximum(theta_b, np.degrees(s.encoder.read(np.asarray(loop.bank.angle))) * sign)
        if done_at is None and np.all(heater.detector.b_found | ~masks):
            done_at = loop.time
        if done_at is not None and loop.time - done_at >= s.calibration_settle_s:
            break
    det = heater.detector
    ok = np.all(det.b_found | ~masks, axis=1)
    if not np.all(ok):
        raise SelectionError(
            f"self-sensing calibration found no point B for systems {np.flatnonzero(~ok).tolist()}"
        )
    # start below the set-point: the angle is approached from below (no overshoot, Fig. 12)
    eps = np.clip(1.0 - np.abs(plan.setpoint_deg) / theta_b + s.eps_start_offset, 0.02, 0.98)
    return Calibration(np.where(masks, det.v_min, np.nan), np.where(masks, det.v_max, np.nan), theta_b, eps)


def _pd_holder(
    geometry: AnkleGeometry, plan: HoldPlan, cal: Calibration, probe: NDArray[np.float64], s: HoldSettings
) -> PDHolder:
    """Eq. 9's PD on the calibration's `V_min`, `V_max`; its floor (probe duty) is the duty that
    parks each system's wire inside its hysteresis window."""
    masks = plan.masks
    holder = PDHolder(
        masks,
        eps_c=np.repeat(cal.eps_c[:, None], masks.shape[1], axis=1) * masks,
        v_min=np.nan_to_num(cal.v_min, nan=0.0),
        v_max=np.nan_to_num(cal.v_max, nan=1.0),
        kp=s.kp,
        kd=s.kd,
        probe_duty=0.0,
        heat_duty=s.heat_duty,
        detector=TransformationDetector.for_sensor(s.sensor.noise, s.sensor.lsb, window=s.filter_window),
        channels_per_sds=geometry.channels if s.drive_sds_together else None,
    )
    holder.reset(masks.shape)
    holder.mask = masks.copy()
    holder.probe_duty = probe[:, None]
    return holder


def _probe_duties(geometry: AnkleGeometry, plan: HoldPlan, s: HoldSettings) -> NDArray[np.float64]:
    """Per system, the duty that parks a driven wire inside its hysteresis window (`holding_duty`)."""
    return np.array([steady_duty(geometry, s, t) for t in _parking_temperatures(geometry, plan, s)])


def _parking_temperatures(geometry: AnkleGeometry, plan: HoldPlan, s: HoldSettings) -> NDArray[np.float64]:
    """Per system, the temperature `_probe_duties` parks a driven wire at, C."""
    return np.array(
        [
            parking_temperature(
                geometry, s, tendon_force(geometry, float(np.radians(a)), float(lo)) / (n * geometry.strands)
            )
            for a, lo, (n, _m) in zip(plan.setpoint_deg, plan.load_Nm, plan.nm, strict=True)
        ]
    )


def _cast_feed_forward(
    holder: PDHolder, outer: _AngleLoop, observer: ThermalObserver, park: NDArray[np.float64]
) -> None:
    """Cast: the heat the silicone soaks during a hold is many times the steady loss, so the PD
    gets it as feed-forward from the observer (docs/physics.md, "Holding on the cast"): its bias
    is the duty that holds each wire where the observer has it (the PD then moves the wire, and
    settles without the large steady error a pure P would need for the cast's duty), and its
    floor the duty that parks the wire at its parking temperature. Both fall to the bare-like
    steady duties as the cast warms."""
    masks = outer.plan.masks
    holder.bias_duty = np.where(masks, observer.holding_duty(), 0.0)
    floor = np.where(masks, observer.holding_duty(park[:, None]), np.nan)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a system without driven sets
        outer.probe = np.nan_to_num(np.nanmean(floor, axis=1), nan=0.0)
    holder.probe_duty = np.where(outer.cooling, 0.0, outer.probe)[:, None]


class _AngleLoop:
    """The outer encoder loop (Fig. 11): an integral law on `eps_c`, with anti-windup and a
    cool-down when the angle overshoots the hysteresis window."""

    def __init__(
        self, plan: HoldPlan, cal: Calibration, holder: PDHolder, probe: NDArray[np.float64], s: HoldSettings
    ) -> None:
        self.plan, self.holder, self.probe, self.s = plan, holder, probe, s
        self.eps = cal.eps_c
        self.cooling = np.zeros(plan.masks.shape[0], dtype=bool)

    def update(self) -> None:
        s, masks, holder = self.s, self.plan.masks, self.holder
        target = np.abs(self.plan.setpoint_deg)
        enc = np.degrees(s.encoder.read(np.asarray(self.plan.bank.angle))) * self.plan.sign
        # the inner PD sets every driven channel's duty (A confirmed, or already past its
        # reference: under a heavy load A may never show)
        holding = np.all(holder.holding | ~masks, axis=1)
        err = enc - target
        err = np.where(np.abs(err) <= s.deadband_deg, 0.0, err)
        step = s.k_angle * err * s.outer_period
        # Anti-windup by conditional integration: correct eps_c once the inner PD has reached
        # its reference, or where the correction brings every driven channel's PD error
        # towards zero (a step in eps_c moves the normalised error e = (V_d - V_f)/swing by
        # -step, so towards zero where e has the step's sign). A PD held past its reference
        # (its duty at the floor, the fraction frozen in the hysteresis window) otherwise never
        # settles and the angle's error is never corrected.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN before the first sample
            pd_err = np.nanmax(np.where(masks, np.abs(holder.error), np.nan), axis=1)
        settled = np.nan_to_num(pd_err, nan=1.0) < s.settled_error
        towards = np.all(~masks | (holder.error * step[:, None] > 0.0), axis=1)
        correct = holding & (settled | towards)
        self.eps = np.clip(self.eps + np.where(correct, step, 0.0), 0.0, 1.0)
        holder.set_eps_c(self.eps[:, None] * masks)  # eq. 9's set-point, one eps_c per ankle
        # overshoot: the fraction is frozen in the hysteresis window, so cool below it
        over = holding & (enc > target + s.overshoot_deg)
        back = enc <= target + s.deadband_deg
        self.cooling = (self.cooling | over) & ~back
        holder.probe_duty = np.where(self.cooling, 0.0, self.probe)[:, None]


class _HoldRecord:
    """The traces of `HoldResult`, one column per record point."""

    KEYS = ("t", "angle", "enc", "temp", "duty", "v", "vd", "eps")

    def __init__(self, plan: HoldPlan, s: HoldSettings) -> None:
        self.plan, self.s = plan, s
        self.wmask = plan.wire_masks
        self.cols: dict[str, list[NDArray[np.float64]]] = {key: [] for key in self.KEYS}

    def add(
        self, loop: ClosedLoop, duty: NDArray[np.float64], holder: PDHolder, eps: NDArray[np.float64]
    ) -> None:
        bank, masks, cols = loop.bank, self.plan.masks, self.cols
        theta = np.degrees(np.asarray(bank.angle))
        meas = loop.measurement.voltage if loop.measurement is not None else np.full(masks.shape, np.nan)
        cols["t"].append(np.array(loop.time))
        cols["angle"].append(theta.copy())
        cols["enc"].append(np.degrees(self.s.encoder.read(np.radians(theta))))
        cols["temp"].append(np.where(self.wmask, np.asarray(bank.temperature), -np.inf).max(axis=1))
        cols["duty"].append(np.where(masks, duty, np.nan))
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # no sample while the switch is open
            cols["v"].append(np.nanmean(np.where(masks, meas, np.nan), axis=1))
        cols["vd"].append(holder.v_desired_per_amm())
        cols["eps"].append(eps.copy())

    def result(self, cal: Calibration, settle_s: float, hold_s: float) -> HoldResult:
        plan, cols, s = self.plan, self.cols, self.s
        peak = np.where(self.wmask, np.asarray(plan.bank.peak_temperature), -np.inf).max(axis=1)
        return HoldResult(
            setpoint_deg=plan.setpoint_deg,
            load_Nm=plan.load_Nm,
            n=np.array([a for a, _ in plan.nm], dtype=np.int64),
            m=np.array([b for _, b in plan.nm], dtype=np.int64),
            time=np.array(cols["t"]),
            angle=np.array(cols["angle"]).T,
            measured_angle=np.array(cols["enc"]).T,
            temperature=np.array(cols["temp"]).T,
            duty=np.array([np.nanmean(d, axis=1) for d in cols["duty"]]).T,
            voltage=np.array(cols["v"]).T,
            v_desired=np.array(cols["vd"]).T,
            eps_c=np.array(cols["eps"]).T,
            v_min=np.nanmean(cal.v_min, axis=1),
            v_max=np.nanmean(cal.v_max, axis=1),
            theta_b_deg=cal.theta_b_deg,
            peak_temperature=peak,
            settle_s=settle_s,
            hold_s=hold_s,
            breaches=list(s.watchdog.breaches()) if s.watchdog is not None else [],
            faults=list(s.watchdog.faults()) if s.watchdog is not None else [],
        )


def hold_calibrated(
    geometry: AnkleGeometry,
    plan: HoldPlan,
    cal: Calibration,
    *,
    hold_s: float = paper.HOLD_S,
    settle_s: float = 1.5,
    settings: HoldSettings | None = None,
    record_every: float = 0.01,
    progress: Callable[[float], None] | None = None,
    on_record: Callable[[ClosedLoop, ThermalObserver], None] | None = None,
) -> HoldResult:
    """Step 3 of `hold_angles`: heat and hold by eq. 9's PD under the thermal ceiling, with the
    encoder loop correcting `eps_c` every `outer_period`, for `settle_s + hold_s` seconds.
    `on_record(loop, observer)` is called at every record point (e.g. to read the cast's
    shells or the observer's estimate beside the traces)."""
    s = settings or HoldSettings()
    probe = _probe_duties(geometry, plan, s)
    holder = _pd_holder(geometry, plan, cal, probe, s)
    outer = _AngleLoop(plan, cal, holder, probe, s)
    limit = geometry.wire.a_f + s.ceiling_above_af
    observer = ThermalObserver(
        geometry, s, plan.masks.shape, np.nan_to_num(cal.v_min, nan=0.0), np.nan_to_num(cal.v_max, nan=1.0)
    )
    ceiling = ThermalCeiling(observer, limit, steady_duty(geometry, s, limit), s.ceiling_band)
    loop = ankle_loop(geometry, plan.bank, s, ceiling)
    n_periods = round((settle_s + hold_s) / s.pwm_period)
    outer_every = max(1, round(s.outer_period / s.pwm_period))
    rec_every = max(1, round(record_every / s.pwm_period))
    record = _HoldRecord(plan, s)
    park = _parking_temperatures(geometry, plan, s) if observer.cast is not None else None
    plan.bank.reset_peaks()
    for p in range(n_periods):
        out = loop.step(holder, supply_voltage=plan.volts)
        observer.update(out.duty, out.measurement, s.pwm_period)
        if park is not None:
            _cast_feed_forward(holder, outer, observer, park)
        if (p + 1) % outer_every == 0:
            outer.update()
        if (p + 1) % rec_every == 0:
            record.add(loop, out.duty, holder, outer.eps)
            if on_record is not None:
                on_record(loop, observer)
            if progress is not None:
                progress((p + 1) / n_periods)
    return record.result(cal, settle_s, hold_s)


def hold_angles(
    geometry: AnkleGeometry,
    setpoints_deg: Sequence[float],
    loads_Nm: Sequence[float],
    *,
    hold_s: float = paper.HOLD_S,
    settle_s: float = 1.5,
    settings: HoldSettings | None = None,
    record_every: float = 0.01,
    progress: Callable[[float], None] | None = None,
) -> HoldResult:
    """Reach and hold each set-point (deg, sign = direction) under its load (N m) for `hold_s`
    seconds after `settle_s` of heating and settling; all systems in one bank. The three steps
    of the module docstring: `select_holds`, `calibrate_holds`, `hold_calibrated`."""
    s = settings or HoldSettings()
    plan = select_holds(geometry, setpoints_deg, loads_Nm, s)
    cal = calibrate_holds(geometry, plan, s)
    return hold_calibrated(
        geometry,
        plan,
        cal,
        hold_s=hold_s,
        settle_s=settle_s,
        settings=s,
        record_every=record_every,
        progress=progress,
    )
