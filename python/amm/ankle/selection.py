"""Settings of the ankle's angle hold and the choice of its number sequence `(n, m)` (Fig. 11).

`select_nm` picks `n` wire sets per SDS from the tendon force the set-point needs and the fewest
SDSs `m` whose simulated full stroke under that load (`AnkleEnvelope`, one bank for every
`(n, m)`) exceeds the set-point by a margin; `holding_duty` and `steady_duty` are the heat-balance
feed-forwards of the hold (`amm.ankle.control`).

The force is the joint's static balance (`static_tensions`) against the idle side, stretched
from its own installed tension: on the paper's model (`liang_rogers`, whose cold wires cannot
detwin) through the lumped tendon in series with its chain's elastic give; on the actuator as
built (`brinson`, `AnkleGeometry.paper_actuator()`) the idle AMM's real wires, stretched through
the line until they detwin, solved on the core's own law and installation (through the lump
with `tendon_lump=True`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import paper
from .._core import Load, WireBank
from ..control import SamplingVoltageSensor, Watchdog, steady_power
from ..errors import ParameterError, SelectionError
from .encoder import Encoder
from .geometry import DORSIFLEXION, PLANTARFLEXION, AnkleGeometry
from .joint import Pulse, pulse_response

#: Working force per loaded strand for the choice of `n`, N: the vendor's maximum pull of the
#: 0.006 in Flexinol wire, 330 g (docs/model.md, Default parameters), well inside the 12 N bearing capacity.
FORCE_PER_STRAND = 3.24


@dataclass
class HoldSettings:
    """Settings of the outer loop and of the inner PD holding.

    `heat_voltage`: supply during heating and holding (the paper's self-sensing 12 V, section
    4.4). `pwm_period`: one duty update per period (1 kHz STM32 timer). `kp`, `kd`, `heat_duty`:
    the PD of `amm.control.PDHolder` (its probe duty is `holding_duty`). `outer_period`,
    `k_angle` (eps_c per degree per second): the encoder loop. `calibration_s`: longest
    self-sensing heating of the calibration. `ceiling_above_af`, `ceiling_band`: the thermal
    guard's limit above `A_f` and the band (K) over which its duty cap falls to zero.
    `drive_sds_together`: one PD duty per SDS from the mean error of its driven sets
    (`PDHolder(channels_per_sds=...)`; separately, ADC noise lets one set take the load).
    """

    heat_voltage: float = paper.SELF_SENSING_HEATING_V
    pwm_period: float = 1e-3
    kp: float = 2.0
    kd: float = 0.05
    heat_duty: float = 0.3
    outer_period: float = 0.02
    k_angle: float = 0.08
    calibration_s: float = 1.5
    calibration_settle_s: float = 0.6
    eps_start_offset: float = 0.1
    deadband_deg: float = 0.3
    settled_error: float = 0.05
    overshoot_deg: float = 0.8
    window_margin: float = 0.5
    ceiling_above_af: float = 13.0
    ceiling_band: float = 1.5
    drive_sds_together: bool = True
    filter_window: int = 25
    # Full stroke wanted beyond the set-point. 15 % left the 0.3 N m hold at 20 deg on (4, 3), so
    # close to the end of the band that under 2 mV ADC noise it needed ~95 C and the guard stopped
    # it at 12 deg; with 35 % it runs on (4, 4) mid-band and holds to 0.2 deg at 91 C.
    stroke_margin: float = 0.35
    force_per_strand: float = FORCE_PER_STRAND
    sensor: SamplingVoltageSensor = field(default_factory=SamplingVoltageSensor)
    encoder: Encoder = field(default_factory=Encoder)
    watchdog: Watchdog | None = None
    rtol: float = 1e-5
    atol: float = 1e-7


#: Candidate tensions per pass of `stretched_tension`'s bracketing (each pass shrinks the bracket
#: 63-fold; `STRETCH_PASSES` passes leave about 1e-9 of it).
STRETCH_GRID = 64
STRETCH_PASSES = 5


def stretched_tension(geometry: AnkleGeometry, installed: float, stretch: ArrayLike) -> NDArray[np.float64]:
    """Tension (N) of one idle side of the ankle, installed at `installed` N and cold, whose
    tendon end is pulled `stretch` m (>= 0) further: its chain of `sds` SDSs lengthens by
    `e(F)` and its tendon (`free_tendon_stiffness` `k`: the lump or the line) by
    `(F - installed) / k`, so `F` solves `e(F) + (F - installed) / k = stretch`.

    `e(F)` is the core's lengthening of the cold chain from its installed tension (the wires of
    an SDS are alike, so they share the tension evenly and the SDSs of the chain lengthen
    alike). A wire that cannot detwin (`liang_rogers`: installed fully detwinned, `xi = 1`, and
    cold, so neither band moves it) is elastic on the martensite modulus,
    `e(F) = (F - installed) / k_c` with `k_c = channels strands E_M A / (sds L0)`, and the root
    is the series spring `F = installed + stretch k k_c / (k + k_c)`. A detwinning wire
    (`brinson`) is brought to `F / wires` on the core's own law and installation
    (`install_stress` the installed tension shared over an SDS's `channels x strands` wires),
    detwinning above `detwin_start_stress`; the root is bracketed in
    `[installed, installed + k stretch]` (the wires cannot shorten cold) and narrowed on
    `STRETCH_GRID` candidates per pass."""
    g = geometry
    s = np.atleast_1d(np.asarray(stretch, dtype=float))
    k = g.free_tendon_stiffness
    wires = g.channels * g.strands
    area = np.pi * g.wire.diameter**2 / 4
    if not g.law.detwins:
        chain = wires * area * g.wire.e_m / (g.sds * g.wire.length)
        return np.asarray(float(installed) + s * (k * chain / (k + chain)))
    lo = np.full(s.shape, float(installed))
    hi = installed + k * s
    u = np.linspace(0.0, 1.0, STRETCH_GRID)
    for _ in range(STRETCH_PASSES):
        force = lo[:, None] + (hi - lo)[:, None] * u[None, :]
        wire = WireBank(
            g.wire,
            force.size,
            load=Load.constant(1.0),
            load_scale=force.ravel() / wires,
            install_stress=float(installed) / (wires * area),
            **g.law.bank_kwargs(),
        )
        lengthening = -g.sds * np.asarray(wire.displacement)[:, 0].reshape(force.shape)
        residual = lengthening + (force - installed) / k - s[:, None]
        # the first candidate at or beyond the root (the residual rises with F)
        j = np.clip(np.argmax(residual >= 0.0, axis=1), 1, STRETCH_GRID - 1)
        rows = np.arange(s.size)
        lo, hi = force[rows, j - 1], force[rows, j]
    return np.asarray(0.5 * (lo + hi))


def installed_tensions(geometry: AnkleGeometry, load_torque: float = 0.0) -> NDArray[np.float64]:
    """Tension of each chain (dorsiflexion, plantarflexion) of the ankle as the core installs it
    at rest under `load_torque`, N: the dorsiflexion chain also carries the foot plate's weight
    and the load (`F0 + (G + tau_L) / r`), the other its preload."""
    bank = geometry.bank(1, load=geometry.load(load_torque=load_torque))
    return np.asarray(bank.force)[0].astype(float)


def drive_tension(
    geometry: AnkleGeometry, direction: int, theta: ArrayLike, idle_tension: ArrayLike, load_torque: float
) -> NDArray[np.float64]:
    """Tension (N) the chain driving `direction` holds `theta` (rad) with against the idle
    side's `idle_tension` (N), the foot plate's gravity and `load_torque` (N m, resisting
    dorsiflexion): the torque balance at rest `r (F_0 - F_1) = G cos theta + tau_L`, so the
    dorsiflexion chain pulls `T + (G cos theta + tau_L) / r` and the plantarflexion chain
    `T - (G cos theta + tau_L) / r`; zero where that is negative (a tendon cannot push: the
    idle side alone turns the joint that far)."""
    g = geometry
    other = (g.gravity_torque * np.cos(np.asarray(theta, dtype=float)) + load_torque) / g.moment_arm
    pull = np.asarray(idle_tension) + other if direction == DORSIFLEXION else np.asarray(idle_tension) - other
    return np.asarray(np.maximum(0.0, pull))


def static_tensions(geometry: AnkleGeometry, theta: float, load_torque: float = 0.0) -> NDArray[np.float64]:
    """Tension of each chain (dorsiflexion, plantarflexion), N, with the joint held at rest at
    `theta` (rad) under `load_torque` (N m) by the driving chain, the other side idle and cold.

    The core's joint (`Load.joint`) pulls chain `c` through its tendon,
    `F_c = F0_c + k (X_c - X_geo,c)` with `X_geo,0 = r theta`, `X_geo,1 = -r theta`, and installs
    it at rest at `theta = 0` (`installed_tensions`): `F0_0 = F0 + max(0, N)`,
    `F0_1 = F0 + max(0, -N)`, `N = (G + tau_L) / r`. The idle side is the plantarflexion chain
    for `theta >= 0` and the dorsiflexion chain for `theta < 0`; either way its tendon end has
    moved `r |theta|` away from it, so its tension solves `e(F) + (F - F0_idle) / k = r |theta|`
    from ITS installed tension (`stretched_tension`), and the driving chain's follows from the
    torque balance (`drive_tension`). With the lump on cold `liang_rogers` wires
    (`k_s = k k_c / (k + k_c)`, `stretched_tension`) and `G + tau_L >= 0` this is

    - `theta >= 0`: `F_1 = F0 + k_s r theta`, `F_0 = F_1 + (G cos theta + tau_L) / r`;
    - `theta < 0`: `F_0 = F0 + (G + tau_L) / r + k_s r |theta|`,
      `F_1 = F_0 - (G cos theta + tau_L) / r = F0 + k_s r |theta| + G (1 - cos theta) / r`:
      the load the dorsiflexion side was installed carrying is handed back by it, so a
      plantarflexion hold needs nearly the same pull under any load.

    Each chain's tension is continuous at `theta = 0`, where both are the installed ones."""
    g = geometry
    installed = installed_tensions(g, load_torque)
    idle = PLANTARFLEXION if theta >= 0 else DORSIFLEXION
    out = installed.copy()
    if theta != 0:
        out[idle] = float(stretched_tension(g, float(installed[idle]), g.moment_arm * abs(theta))[0])
    out[1 - idle] = float(drive_tension(g, 1 - idle, theta, out[idle], load_torque))
    return out


def antagonist_tension(geometry: AnkleGeometry, theta: float, load_torque: float = 0.0) -> float:
    """Tension of the idle side's tendon with the joint held at `theta` (rad), N: the
    plantarflexion chain for `theta >= 0`, the dorsiflexion chain (installed carrying the plate
    and `load_torque`) for `theta < 0`, stretched by `r |theta|` from its installed tension
    (`static_tensions`)."""
    idle = PLANTARFLEXION if theta >= 0 else DORSIFLEXION
    return float(static_tensions(geometry, theta, load_torque)[idle])


def tendon_force(geometry: AnkleGeometry, theta: float, load_torque: float) -> float:
    """Tension the driving chain needs to hold `theta` (rad) against the idle side
    (`antagonist_tension`), the foot plate's gravity and `load_torque` (N m, resisting
    dorsiflexion), N (the static balance, `static_tensions`)."""
    drive = DORSIFLEXION if theta >= 0 else PLANTARFLEXION
    return float(static_tensions(geometry, theta, load_torque)[drive])


def holding_duty(geometry: AnkleGeometry, settings: HoldSettings, force_per_strand: float) -> float:
    """Duty that keeps a driven wire, at steady state, inside its hysteresis window.

    Between `M_s + sigma/C_M` (reverse transformation starts below) and `A_s + sigma/C_A`
    (forward transformation starts above) the martensite fraction is frozen, so a wire parked
    there holds its contraction. The target is `window_margin` of the way up the window
    (`sigma` from the force per strand at the set-point); the duty follows from the heat balance
    `duty * i^2 R = h S (T - T0)` (cast: the series thermal resistance, `steady_duty`) with the
    cold set current at the hold voltage. It is the PD's lower limit (its probe duty), a
    feedforward from the wire's data sheet.
    """
    return steady_duty(geometry, settings, parking_temperature(geometry, settings, force_per_strand))


def parking_temperature(geometry: AnkleGeometry, settings: HoldSettings, force_per_strand: float) -> float:
    """The temperature `holding_duty` parks a wire at, C: `window_margin` of the way up its
    hysteresis window `[M_s + sigma/C_M, A_s + sigma/C_A]` under `force_per_strand` (N)."""
    w = geometry.wire
    area = np.pi * w.diameter**2 / 4
    sigma = force_per_strand / area
    lo = w.m_s + sigma / w.c_m
    hi = w.a_s + sigma / w.c_a
    return float(lo + settings.window_margin * (hi - lo))


def steady_duty(geometry: AnkleGeometry, settings: HoldSettings, temperature: float) -> float:
    """Duty whose steady state holds a driven wire at `temperature` (C): `duty i^2 R = h S (T - T0)`
    bare, `duty i^2 R = (T - T0) / R_th` cast in the ankle's sheath (the series thermal
    resistance, `amm.control.thermal_resistance`), with the cold set current at the hold voltage
    (the hot wire's lower resistance draws a little less power, so the real steady temperature is
    a little lower). Cast, the steady state takes minutes (the sheet's time constant): during a
    hold the cast still soaks up heat and needs more than this."""
    w = geometry.wire
    surface = np.pi * w.diameter * w.length
    r_strand = w.resistance_per_length * w.length
    i = settings.heat_voltage / (
        geometry.strands * r_strand + geometry.lead_resistance + geometry.sampling_resistance
    )
    p_on = i**2 * r_strand
    if geometry.sheath is not None:
        return float(np.clip(steady_power(w, geometry.sheath, temperature) / p_on, 0.0, 1.0))
    return float(np.clip(w.h0 * surface * (temperature - w.ambient_temperature) / p_on, 0.0, 1.0))


@dataclass
class AnkleEnvelope:
    """Simulated full-stroke angle (deg) of every `(n, m)` under each load (one pulse at the
    hold voltage until well past the transformation): `angle_deg[load, n - 1, m - 1]`."""

    geometry: AnkleGeometry
    loads: NDArray[np.float64]
    direction: int
    angle_deg: NDArray[np.float64]

    @staticmethod
    def compute(
        geometry: AnkleGeometry,
        loads: ArrayLike,
        direction: int = 0,
        voltage: float = paper.SELF_SENSING_HEATING_V,
        heat_s: float = 0.3,
    ) -> AnkleEnvelope:
        """One bank of `len(loads) * channels * sds` ankles."""
        loads_a = np.atleast_1d(np.asarray(loads, dtype=float))
        ns, ms = geometry.channels, geometry.sds
        cases = [
            Pulse(n, m, direction, voltage, heat_s)
            for _ in loads_a
            for n in range(1, ns + 1)
            for m in range(1, ms + 1)
        ]
        lmax = float(np.max(np.abs(loads_a))) if loads_a.size else 0.0
        scale = np.repeat(loads_a / lmax if lmax > 0 else np.zeros_like(loads_a), ns * ms)
        res = pulse_response(
            geometry, cases, cool_s=1.0, load_torque=lmax, load_scale=scale, cool_record=0.05
        )
        return AnkleEnvelope(geometry, loads_a, direction, res.peak_angle_deg().reshape(loads_a.size, ns, ms))

    def angle(self, load: float, n: int, m: int) -> float:
        """Full-stroke angle of `(n, m)` at `load` (linear between the computed loads), deg."""
        col = self.angle_deg[:, n - 1, m - 1]
        if self.loads.size == 1:
            return float(col[0])
        return float(np.interp(load, self.loads, col))


#: Candidate angles per pass of `held_envelope`'s bracketing and its passes (each pass shrinks
#: the bracket (HELD_GRID - 1)-fold: 47^3, about 1e-5 of the first bracket, under 1e-3 deg).
HELD_GRID = 48
HELD_PASSES = 3
#: The prescribed heating of `held_envelope`'s wires from ambient: its duration and the law's
#: implicit step, s (a rate-independent law: the ramp's pace does not matter; the step is checked
#: against one ten times finer in tests/test_ankle_held_envelope.py).
HELD_RAMP_S = 1.0
HELD_RAMP_DT = 1e-2


def _wire_contraction(
    geometry: AnkleGeometry, stress: NDArray[np.float64], installed_stress: float, temperature: float | None
) -> NDArray[np.float64]:
    """Contraction (m) of one wire of `geometry` installed at `installed_stress` (Pa) and cold,
    loaded to each `stress` (Pa) and, with a `temperature`, heated to it (C) by a prescribed ramp
    under that stress; negative: lengthened (a cold wire detwinning)."""
    g = geometry
    flat = np.asarray(stress, dtype=float).ravel()
    bank = WireBank(
        g.wire,
        flat.size,
        load=Load.constant(1.0),
        load_scale=flat * g.wire.area,
        install_stress=float(installed_stress),
        **g.law.bank_kwargs(),
    )
    if temperature is not None:
        bank.advance(HELD_RAMP_S, temperature=float(temperature), method="rk4", dt=HELD_RAMP_DT)
    return np.asarray(bank.displacement)[:, 0].reshape(np.shape(stress))


def held_envelope(
    geometry: AnkleGeometry,
    loads: ArrayLike,
    direction: int = DORSIFLEXION,
    settings: HoldSettings | None = None,
    temperature: float | None = None,
    cases: Sequence[tuple[int, int]] | None = None,
) -> AnkleEnvelope:
    """The angle every `(n, m)` holds when its driven wires are held at `temperature` (C;
    default the hold's thermal ceiling `A_f + settings.ceiling_above_af`, the hottest the hold
    lets a wire be), from the joint's static balance instead of a simulated pulse: for an ankle
    whose antagonist is its real wires (`brinson`), whose pulse does not finish the
    transformation in the cast and whose simulated envelope would cost a `brinson` ankle pulse
    per `(n, m)`. Parametrised by the idle side's tension `T` (installed at `T0`): its chain
    lengthens by `sds e(T)` and its line by `(T - T0) / k_line`, which is `r theta`; the driving
    chain then pulls `F = T +- (G cos theta + tau_L) / r` (`drive_tension`); its `n` hot sets
    of each of the `m` driven SDSs carry `F` alone (the cold sets beside them slack), its
    `sds - m` idle SDSs carry it on all their sets, cold, and its line stretches by
    `(F - F0) / k_line` from the installed `F0`. The balance is
    `m c_hot(F / (n k A)) + (sds - m) c_cold(F / (channels k A)) - (F - F0) / k_line = r theta`,
    each `c` the core's contraction of one wire of the law and installation
    (`_wire_contraction`; `e = -c_cold` of the idle side), bracketed in `T` on `HELD_GRID`
    candidates per pass. The angles are magnitudes, as `AnkleEnvelope.compute`'s, so
    `select_nm` takes either. `cases`: only these `(n, m)` (the others NaN, which `select_nm`
    never picks). With every set of the driven SDSs hot (`n = channels`) and above its band the
    hot wires' end state is free of the path; with cold sets beside them the hot ones carry more
    stress and may end inside their band, where the path matters and this static balance
    overestimates the angle (docs/experiments.md). A `ParameterError` for a lumped antagonist
    (the paper's model: its simulated envelope is `AnkleEnvelope.compute`)."""
    g = geometry
    s = settings or HoldSettings()
    hot = g.wire.a_f + s.ceiling_above_af if temperature is None else float(temperature)
    if g.lumped:
        raise ParameterError(
            "held_envelope needs an ankle whose antagonist is its real wires (got a lumped tendon; "
            "allowed: AnkleGeometry.paper_actuator() or tendon_lump=False on a brinson ankle)",
            field="tendon_lump",
            value=g.tendon_lump,
            allowed="False (brinson)",
        )
    if direction not in (DORSIFLEXION, PLANTARFLEXION):
        raise ParameterError(
            f"invalid `direction`: {direction!r} (allowed: 0 dorsiflexion, 1 plantarflexion)",
            field="direction",
            value=direction,
            allowed="0, 1",
        )
    if cases is None:
        cases = [(a, b) for a in range(1, g.channels + 1) for b in range(1, g.sds + 1)]
    nm = np.array([(int(a), int(b)) for a, b in cases], dtype=np.int64).reshape(-1, 2)
    if nm.size == 0 or np.any(nm < 1) or np.any(nm[:, 0] > g.channels) or np.any(nm[:, 1] > g.sds):
        raise ParameterError(
            f"invalid `cases`: {nm.tolist()} (allowed: (n, m) with 1 <= n <= {g.channels}, "
            f"1 <= m <= {g.sds})",
            field="cases",
            value=nm.tolist(),
            allowed=f"1 <= n <= {g.channels}, 1 <= m <= {g.sds}",
        )
    loads_a = np.atleast_1d(np.asarray(loads, dtype=float))
    idle = PLANTARFLEXION if direction == DORSIFLEXION else DORSIFLEXION
    side = g.channels * g.strands * g.wire.area  # the wire section an SDS's tension spreads over
    n, m = nm[:, 0].astype(float)[:, None], nm[:, 1].astype(float)[:, None]
    r, k = g.moment_arm, g.line_stiffness
    out = np.full((loads_a.size, g.channels, g.sds), np.nan)
    u = np.linspace(0.0, 1.0, HELD_GRID)
    rows = np.arange(nm.shape[0])
    for i, load in enumerate(loads_a):
        installed = installed_tensions(g, float(load))
        f0, t0 = float(installed[direction]), float(installed[idle])
        s0, s_idle = f0 / side, t0 / side
        # past the top the line alone has stretched further than m SDSs can recover
        lo = np.full(nm.shape[0], t0)
        hi = t0 + k * nm[:, 1] * g.wire.eps_r * g.wire.length
        for _ in range(HELD_PASSES):
            tension = lo[:, None] + (hi - lo)[:, None] * u[None, :]
            theta = (-g.sds * _wire_contraction(g, tension / side, s_idle, None) + (tension - t0) / k) / r
            force = drive_tension(g, direction, theta, tension, float(load))
            c_hot = _wire_contraction(g, force / (n * g.strands * g.wire.area), s0, hot)
            c_cold = _wire_contraction(g, force / side, s0, None)
            chain = m * c_hot + (g.sds - m) * c_cold
            residual = chain - (force - f0) / k - r * theta
            # the first candidate at or beyond the balance (the residual falls with the tension)
            j = np.clip(np.argmax(residual <= 0.0, axis=1), 1, HELD_GRID - 1)
            lo, hi = tension[rows, j - 1], tension[rows, j]
            stuck = residual[:, 0] <= 0.0  # not even the rest angle: the sets cannot lift it
            lo, hi = np.where(stuck, t0, lo), np.where(stuck, t0, hi)
        mid = 0.5 * (lo + hi)
        theta = (-g.sds * _wire_contraction(g, mid / side, s_idle, None) + (mid - t0) / k) / r
        out[i, nm[:, 0] - 1, nm[:, 1] - 1] = np.where(stuck, 0.0, np.degrees(theta))
    return AnkleEnvelope(g, loads_a, direction, out)


def direction_of(setpoint_deg: float) -> int:
    """The AMM that drives a signed set-point: `DORSIFLEXION` for a positive angle, else
    `PLANTARFLEXION`."""
    return DORSIFLEXION if setpoint_deg > 0 else PLANTARFLEXION


@dataclass
class ReachingDesign:
    """The result of `reaching_design`: the ankle `geometry` with its AMMs resized, the `(n, m)`
    of each set-point (`nm`) chosen on its `envelopes` (per direction, `held_envelope`), and
    every smaller AMM tried with why it fails (`rejected`: `(channels, sds, reason)`)."""

    geometry: AnkleGeometry
    nm: list[tuple[int, int]]
    envelopes: dict[int, AnkleEnvelope]
    rejected: list[tuple[int, int, str]]


def reaching_design(
    base: AnkleGeometry,
    setpoints_deg: Sequence[float],
    loads_Nm: Sequence[float],
    settings: HoldSettings | None = None,
    *,
    max_channels: int = 8,
    max_sds: int = 16,
) -> ReachingDesign:
    """The smallest AMM pair for `base`'s ankle (its joint, moment arm, wires, law and cast
    kept; `channels` sets per SDS and `sds` SDSs per side resized) on which the matrix selection
    finds an `(n, m)` for every set-point (deg, signed) under its load (N m): `select_nm` with the
    settings' force per strand and stroke margin, on `held_envelope`. Candidates in order of
    wires (`channels x sds`), then SDSs; each is checked first on the force (`tendon_force`), then
    on the angle of its full drive, then selected. Raises `SelectionError` if none within
    `max_channels` x `max_sds`."""
    s = settings or HoldSettings()
    sp = [float(a) for a in setpoints_deg]
    ld = [float(x) for x in loads_Nm]
    if len(sp) != len(ld) or not sp or any(a == 0 for a in sp):
        raise ParameterError(
            f"invalid set-points/loads: {sp} / {ld} (allowed: two equally long non-empty sequences, "
            "no zero angle)",
            field="setpoints_deg",
            value=sp,
            allowed="non-zero angles, one load each",
        )
    candidates = sorted(
        ((c, k) for c in range(1, max_channels + 1) for k in range(1, max_sds + 1)),
        key=lambda ck: (ck[0] * ck[1], ck[1], ck[0]),
    )
    rejected: list[tuple[int, int, str]] = []
    directions = sorted({direction_of(a) for a in sp})
    for channels, sds in candidates:
        g = base.replace(channels=channels, sds=sds)
        per_set = s.force_per_strand * g.strands
        need = [tendon_force(g, float(np.radians(a)), lo) for a, lo in zip(sp, ld, strict=True)]
        if max(need) > channels * per_set:
            rejected.append((channels, sds, f"force: {max(need):.1f} N > {channels * per_set:.1f} N"))
            continue
        full = {
            d: held_envelope(g, sorted(set(ld)), d, s, cases=[(channels, sds)]) for d in directions
        }
        short = [
            (a, lo, got)
            for a, lo in zip(sp, ld, strict=True)
            if (got := full[direction_of(a)].angle(lo, channels, sds)) < abs(a) * (1.0 + s.stroke_margin)
        ]
        if short:
            a, lo, got = short[0]
            rejected.append((channels, sds, f"angle: {got:.1f} deg at {a:+g} deg, {lo:g} N m"))
            continue
        envs = {d: held_envelope(g, sorted(set(ld)), d, s) for d in directions}
        nm = [
            select_nm(
                g,
                a,
                lo,
                envs[direction_of(a)],
                force_per_strand=s.force_per_strand,
                stroke_margin=s.stroke_margin,
            )
            for a, lo in zip(sp, ld, strict=True)
        ]
        return ReachingDesign(g, nm, envs, rejected)
    raise SelectionError(
        f"no AMM of up to {max_channels} sets x {max_sds} SDSs reaches {sp} deg under {ld} N m "
        f"(the largest failed on {rejected[-1][2] if rejected else 'nothing'})"
    )


def select_nm(
    geometry: AnkleGeometry,
    theta_d_deg: float,
    load_torque: float,
    envelope: AnkleEnvelope,
    *,
    force_per_strand: float = FORCE_PER_STRAND,
    stroke_margin: float = HoldSettings.stroke_margin,
) -> tuple[int, int]:
    """The number sequence `(n, m)` for a set-point (Fig. 11): `n` from the force, `m` from the
    angle. Raises `SelectionError` when the force or the angle is beyond the ankle."""
    theta = np.radians(theta_d_deg)
    f = tendon_force(geometry, float(theta), load_torque)
    n_need = int(np.ceil(f / (force_per_strand * geometry.strands) - 1e-9))
    n = max(1, n_need)
    if n > geometry.channels:
        raise SelectionError(
            f"force beyond the ankle: holding {theta_d_deg:.1f} deg under {load_torque:.2f} N m needs "
            f"{f:.1f} N, more than {geometry.channels} sets x {geometry.strands} strands x "
            f"{force_per_strand:.2f} N"
        )
    want = abs(theta_d_deg) * (1.0 + stroke_margin)
    for nn in range(n, geometry.channels + 1):
        for m in range(1, geometry.sds + 1):
            if envelope.angle(load_torque, nn, m) >= want:
                return nn, m
    best = envelope.angle(load_torque, geometry.channels, geometry.sds)
    raise SelectionError(
        f"angle beyond the ankle: {theta_d_deg:.1f} deg (+{stroke_margin:.0%} margin) under "
        f"{load_torque:.2f} N m, but all {geometry.sds} SDSs give {best:.1f} deg"
    )
