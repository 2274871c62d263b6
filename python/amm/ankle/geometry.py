"""Geometry and mechanical parameters of the bionic ankle.

Sources: paper section 4.1, Fig. 6; docs/model.md, Bionic ankle.

Two AMMs (4 SDSs in series, 4 channels of 2 strands each) pull on either side of a revolute joint
through tendons. The core's `Load.joint` integrates the joint; this module holds our choices for
the quantities the paper does not state and lowers them to that load.

Choices (each a parameter; `ASSUMPTIONS` explains them for the report):

- moment arm `r`: not in the paper. Derived from ONE stated number, Table 1's simulated 32.1 deg
  for 4 driven SDSs, by solving the simulated peak angle for `r` (`calibrate_moment_arm`); the
  result is stored in `DERIVED_MOMENT_ARM` and a test re-derives it.
- foot plate: a 3D-printed plate of about 50 g, 100 mm long, pivoting at one end:
  `J = m L^2 / 3 = 1.7e-4 kg m^2`, gravity torque at the horizontal `m g L/2 = 0.025 N m`.
- viscous damping 0.02 N m s/rad (bearing and silicone friction; overdamped against the tendons).
- the antagonist. With `liang_rogers` wires (the default `law`) a cold wire cannot be
  stretched past `eps_r` (no detwinning), so the antagonist's give is lumped into its tendon:
  500 N/m with 0.5 N pretension, the paper's bias spring per SDS model (Table A1). With `brinson`
  wires (`law=WireLaw.antagonist(...)`, as `AnkleGeometry.paper_actuator()`) the antagonist is
  the other AMM's real wires, which detwin when stretched, and the tendon is only the line
  (`line_stiffness`); the lump stays available (`tendon_lump=True`).
- the line (`line_stiffness` = 1e4 N/m): cord, printed frame and sensor mount in series with the
  wires. Not in the paper. A 0.5 mm nylon monofilament (E about 3 GPa) over 0.1 m is 5.9e3 N/m, a
  braided PE line of the same size several times stiffer, a printed PLA lever of a few mm section
  of the order of 1e5 N/m; 1e4 N/m lies within, and its sensitivity is reported (Fig. 8).
- blocked-joint torque tests (Fig. 8): the joint is held by the force sensor (a rotational
  stiffness of 200 N m/rad, i.e. under 0.5 deg at 1.5 N m) and, as the joint does not move, the
  antagonist is not stretched: only the line is in series with the wires.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import paper
from .._core import Load, Sheath, WireBank, WireParams
from ..errors import ParameterError
from ..matrix import AMM, DriveElectronics, WireLaw
from ..matrix._topology import check_sheath

#: Moment arm derived from Table 1 (4 SDSs -> 32.1 deg), m; see `calibrate_moment_arm`.
DERIVED_MOMENT_ARM = 0.01482

#: Chains of the joint: chain 0 dorsiflexes (positive angle), chain 1 plantarflexes.
DORSIFLEXION = 0
PLANTARFLEXION = 1
DIRECTIONS = {"dorsiflexion": DORSIFLEXION, "plantarflexion": PLANTARFLEXION}


def _wire_default() -> WireParams:
    return WireParams.table_a1()


@dataclass(frozen=True)
class AnkleGeometry:
    """The bionic ankle's mechanics and electrics. SI units.

    `sds`, `channels`, `strands`: the AMM on each side (4 x 4, two 80 mm strands per channel in
    series electrically, 8 wires per SDS as in Table A1). `lead_resistance` 2.38 ohm makes a set
    (one channel: 2 x 4.56 ohm of wire + leads) 11.5 ohm at room temperature (section 4.1).
    `sheath`: the silicone cast around every wire of both AMMs (an `amm.Sheath`;
    `Sheath.ecoflex_00_30()` is the paper's SDS, docs/physics.md "Silicone sheath"); None, the
    default, leaves the wires bare in air (`wire.h0`). `law`: the wires' constitutive law and
    installed state (`amm.matrix.WireLaw`; default the paper's `liang_rogers`). `tendon_lump`:
    whether the free joint's tendons are the lumped `tendon_stiffness` (the antagonist's give)
    or only the line (`line_stiffness`, the antagonist being its real wires); None: the lump for
    `liang_rogers`, whose cold wires cannot be stretched, the line for `brinson`.
    """

    moment_arm: float = DERIVED_MOMENT_ARM
    inertia: float = 1.7e-4
    damping: float = 0.02
    tendon_stiffness: float = paper.BIAS_SPRING_N_PER_M
    tendon_preload: float = 0.5
    gravity_torque: float = 0.025
    line_stiffness: float = 1.0e4
    sensor_stiffness: float = 200.0
    sds: int = 4
    channels: int = 4
    strands: int = 2
    sampling_resistance: float = 1.0
    lead_resistance: float = 2.38
    wire: WireParams = field(default_factory=_wire_default)
    sheath: Sheath | None = None
    law: WireLaw = field(default_factory=WireLaw)
    tendon_lump: bool | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.law, WireLaw):
            raise ParameterError(f"invalid `law`: {self.law!r} (allowed: an amm.matrix.WireLaw)")
        if self.tendon_lump is not None and not isinstance(self.tendon_lump, bool):
            raise ParameterError(f"invalid `tendon_lump`: {self.tendon_lump!r} (allowed: None, True, False)")
        for name in ("moment_arm", "inertia", "tendon_stiffness", "line_stiffness", "sensor_stiffness"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ParameterError(f"invalid `{name}`: {v} (allowed: finite and > 0)")
        for name in ("damping", "tendon_preload", "gravity_torque", "sampling_resistance", "lead_resistance"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ParameterError(f"invalid `{name}`: {v} (allowed: finite and >= 0)")
        for name in ("sds", "channels", "strands"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                raise ParameterError(f"invalid `{name}`: {v} (allowed: integer >= 1)")
        check_sheath(self.sheath)

    @classmethod
    def paper_actuator(cls, **changes: Any) -> AnkleGeometry:
        """The paper's actuator as built: every wire cast in Ecoflex 00-30
        (`Sheath.ecoflex_00_30()`), the total-form law with the antagonist's real wires
        (`WireLaw.antagonist`), tendons that are only the line, and the moment arm of a rigid
        lever on the installed stroke (`rigid_lever_moment_arm`); `changes` replace any field."""
        wire = changes.get("wire", _wire_default())
        law = changes.get("law", WireLaw.antagonist(wire))
        base = {
            "sheath": Sheath.ecoflex_00_30(),
            "law": law,
            "moment_arm": rigid_lever_moment_arm(wire, law),
        }
        return cls(**(base | changes))

    def replace(self, **changes: Any) -> AnkleGeometry:
        """A validated copy with `changes`."""
        return replace(self, **changes)

    @property
    def lumped(self) -> bool:
        """Whether the free joint's tendons are the lump (`tendon_lump`, resolved)."""
        return (not self.law.detwins) if self.tendon_lump is None else self.tendon_lump

    @property
    def free_tendon_stiffness(self) -> float:
        """Stiffness of each tendon of the free joint, N/m: the lump or the line (`lumped`)."""
        return self.tendon_stiffness if self.lumped else self.line_stiffness

    def to_dict(self) -> dict[str, Any]:
        """Plain parameters (the wire as its dict; a sheath, only when there is one, as its repr;
        the law and `tendon_lump` only when they are not the defaults)."""
        skip = {"sheath", "law", "tendon_lump"}
        d = {k: getattr(self, k) for k in self.__dataclass_fields__ if k not in skip}
        d["wire"] = self.wire.to_dict()
        if self.sheath is not None:
            d["sheath"] = repr(self.sheath)
        if self.law != WireLaw():
            d["law"] = asdict(self.law)
        if self.tendon_lump is not None:
            d["tendon_lump"] = self.tendon_lump
        return d

    @property
    def channels_per_system(self) -> int:
        """Channels of one ankle (both AMMs)."""
        return 2 * self.sds * self.channels

    @property
    def wires_per_system(self) -> int:
        """Wires of one ankle (both AMMs)."""
        return self.channels_per_system * self.strands

    @property
    def set_resistance(self) -> float:
        """Resistance of one set (channel) at room temperature with its leads, ohm (section 4.1)."""
        r_strand = self.wire.resistance_per_length * self.wire.length
        return self.strands * r_strand + self.lead_resistance

    def load(self, load_torque: float = 0.0, load_torque_slope: float = 0.0) -> Load:
        """The free joint: tendons, foot-plate gravity, external load torque resisting dorsiflexion
        `load_torque + load_torque_slope * theta` (N m, N m/rad)."""
        return Load.joint(
            moment_arm=self.moment_arm,
            inertia=self.inertia,
            damping=self.damping,
            tendon_stiffness=self.free_tendon_stiffness,
            tendon_preload=self.tendon_preload,
            gravity_torque=self.gravity_torque,
            load_torque=load_torque,
            load_torque_slope=load_torque_slope,
        )

    def blocked_load(self) -> Load:
        """The joint held by the torque sensor (Fig. 8): the sensor is a rotational spring of
        `sensor_stiffness`, the line in series with the wires has `line_stiffness`."""
        return Load.joint(
            moment_arm=self.moment_arm,
            inertia=self.inertia,
            damping=self.damping,
            tendon_stiffness=self.line_stiffness,
            tendon_preload=self.tendon_preload,
            gravity_torque=self.gravity_torque,
            load_torque=0.0,
            load_torque_slope=self.sensor_stiffness,
        )

    def amm(self, supply_voltage: float = 14.0, pwm_period: float = 1e-3) -> AMM:
        """One side of the ankle as an `amm.matrix.AMM` (both sides are alike): `sds` SDSs of
        `channels` sets of `strands` strands, these leads and this sampling resistor, driven at
        `supply_voltage` (V) with one duty update per `pwm_period` (s), cast in `sheath` if the
        ankle has one. Its `build` with
        `Load.joint` makes the two-chain ankle bank; `amm.control.ClosedLoop` drives it."""
        return AMM(
            n=self.channels,
            m=self.sds,
            strands_per_channel=self.strands,
            params=self.wire,
            drive=DriveElectronics(
                supply_voltage=supply_voltage,
                sampling_resistance=self.sampling_resistance,
                pwm_period=pwm_period,
            ),
            lead_resistance=self.lead_resistance,
            sheath=self.sheath,
            law=self.law,
        )

    def bank(
        self,
        n_systems: int,
        load: Load | None = None,
        load_scale: NDArray[np.float64] | None = None,
        overrides: dict[str, NDArray[np.float64]] | None = None,
    ) -> WireBank:
        """A bank of `n_systems` ankles (default: the free joint without external load), built
        by `AMM.build` (the one builder of a bank), with the ankle's `sheath` if it has one."""
        return self.amm().build(
            int(n_systems),
            load=self.load() if load is None else load,
            load_scale=load_scale,
            overrides=overrides,
        )

    def channel_mask(self, n: int, m: int, direction: int | str = DORSIFLEXION) -> NDArray[np.float64]:
        """0/1 mask over one ankle's channels: the first `n` channels of the first `m` SDSs of
        the AMM that drives `direction` (0 or "dorsiflexion", 1 or "plantarflexion")."""
        ch = DIRECTIONS.get(direction, -1) if isinstance(direction, str) else int(direction)
        if ch not in (0, 1):
            raise ParameterError(
                f"invalid `direction`: {direction!r} (allowed: dorsiflexion, plantarflexion)"
            )
        if not (0 <= n <= self.channels):
            raise ParameterError(f"invalid `n`: {n} (allowed: 0..{self.channels} wire sets per SDS)")
        if not (0 <= m <= self.sds):
            raise ParameterError(f"invalid `m`: {m} (allowed: 0..{self.sds} SDSs)")
        mask = np.zeros(self.channels_per_system)
        for s in range(m):
            base = (ch * self.sds + s) * self.channels
            mask[base : base + n] = 1.0
        return mask

    def wire_mask(self, n: int, m: int, direction: int | str = DORSIFLEXION) -> NDArray[np.bool_]:
        """Boolean mask over one ankle's wires of the channels `channel_mask` selects."""
        return np.repeat(self.channel_mask(n, m, direction) > 0.5, self.strands)


def _heat_transfer(g: AnkleGeometry) -> str:
    if g.sheath is None:
        return (
            f"h = {g.wire.h0:g} W/(m^2 K), bare wire in still air (docs/model.md, Default "
            "parameters; not in the paper). The silicone casting is not modelled thermally, so "
            "cooling is faster and heating hotter than in the cast SDS."
        )
    s = g.sheath
    return (
        f"Every wire cast in silicone ({s!r}): a cell of radius {s.cell_radius * 1e3:.3g} mm, "
        f"k = {s.conductivity:g} W/(m K), rho c = {s.density * s.specific_heat / 1e6:.3g} MJ/(m^3 K), "
        f"its free surface losing heat with h = {s.outer_h:g} W/(m^2 K) (docs/physics.md, "
        '"Silicone sheath"); the wire\'s own convection is replaced by conduction into the cast.'
    )


def installed_detwinned(wire: WireParams, law: WireLaw) -> float:
    """The detwinned fraction a wire of `law` is installed with (unloaded)."""
    bank = WireBank(wire, 1, load=Load.constant(0.0), **law.bank_kwargs())
    return float(np.asarray(bank.detwinned_fraction)[0, 0])


def rigid_lever_moment_arm(
    wire: WireParams,
    law: WireLaw,
    *,
    target_deg: float = paper.TABLE1_SIMULATION_DEG[-1],
    m: int = paper.TABLE1_SDS[-1],
) -> float:
    """The moment arm, m, at which `m` SDSs recovering their installed stroke (the installed
    detwinned fraction of `eps_L L0` each) turn a rigid lever by `target_deg` (Table 1's
    simulated 32.1 deg for 4 SDSs): `r = m xi_S0 eps_L L0 / theta`. The derivation for detwinning
    wires, whose antagonist takes the agonist's contraction up instead of a lumped tendon; not
    solved on a simulation (the steps we ran did not reach the target: docs/experiments.md)."""
    stroke = installed_detwinned(wire, law) * wire.eps_r * wire.length
    return float(m * stroke / np.radians(target_deg))


def assumptions(g: AnkleGeometry) -> dict[str, str]:
    """The assumptions the report states, with why, every number from `amm.paper` or `g`."""
    target_deg = paper.TABLE1_SIMULATION_DEG[-1]
    m = paper.TABLE1_SDS[-1]
    # A rigid lever turns m SDS contractions into target_deg: r_rigid = X / theta.
    rigid_mm = m * paper.SDS_CONTRACTION_MM / np.radians(target_deg)
    r_strand = g.wire.resistance_per_length * g.wire.length
    cold_current = paper.TABLE1_VOLTAGE_V / (g.set_resistance + g.sampling_resistance)
    if g.lumped:
        arm = (
            f"Not given in the paper. Derived from one stated number, Table 1's simulated "
            f"{target_deg:g} deg for {m} driven SDSs ({paper.TABLE1_VOLTAGE_V:g} V, "
            f"{paper.TABLE1_HEAT_S * 1e3:.0f} ms), by solving the simulated peak angle for r "
            "(secant iteration); the other Table 1 rows are predictions. In the antagonistic model "
            "the agonist's tendon and the antagonist's lumped give stretch alike, so "
            f"theta = X / (2 r) and r = {g.moment_arm * 1e3:.1f} mm is about half of the "
            f"X / theta = {rigid_mm:.1f} mm a rigid lever would imply ({m} SDSs of "
            f"{paper.SDS_CONTRACTION_MM:g} mm, section 3.1)."
        )
        antagonist = (
            "The cold antagonist wires cannot be stretched past eps_r in the core's Liang-Rogers "
            "model (no detwinning), so the antagonist's give is lumped into its tendon: "
            f"{g.tendon_stiffness:g} N/m (the paper's bias spring, Table A1), "
            f"{g.tendon_preload:g} N pretension."
        )
    else:
        law = g.law
        xs = installed_detwinned(g.wire, law)
        stroke_mm = xs * g.wire.eps_r * g.wire.length * 1e3
        arm = (
            f"Not given in the paper. Derived from Table 1's simulated {target_deg:g} deg for {m} "
            "driven SDSs and the installed state, not from a lump: the antagonist takes the agonist's "
            "contraction up by detwinning, so the joint is a lever on that contraction, which the "
            f"installed detwinned fraction ({xs:.2f}) bounds to {stroke_mm:.2f} mm of transformation "
            f"strain per SDS: r = {m} x {stroke_mm:.2f} mm / {np.radians(target_deg):.3f} rad = "
            f"{g.moment_arm * 1e3:.2f} mm, the rigid lever that recovers it all. Every Table 1 row of "
            "the ankle as built is then a prediction (solving its simulated angle for r as on the bare "
            "wire did not reach the target in the steps we ran; docs/experiments.md)."
        )
        antagonist = (
            f"The antagonist is the other AMM's real wires ({law.describe()}; the paper does not say "
            "how its wires were installed, so both AMMs start half detwinned: each can recover half "
            "its transformation strain on heating and be stretched as far by the other side). A cold "
            f"wire stretches by detwinning between {g.wire.detwin_start_stress / 1e6:.0f} and "
            f"{g.wire.detwin_finish_stress / 1e6:.0f} MPa (docs/physics.md, 'Parameters and "
            f"installation'). The tendons are the line, {g.line_stiffness:.0f} N/m (a 0.5 mm nylon "
            "line over 0.1 m is 5.9e3 N/m, a braided PE line several times stiffer), pretensioned to "
            f"{g.tendon_preload:g} N, {g.tendon_preload / (g.channels * g.strands * g.wire.area) / 1e6:.1f} "
            "MPa per wire: taut, far below the detwinning band. The lumped tendon of the bare model "
            f"({g.tendon_stiffness:g} N/m) stays available (`tendon_lump=True`)."
        )
    return {
        "moment arm": arm,
        "antagonist": antagonist,
        "foot plate": (
            f"50 g printed plate, 100 mm, pivot at one end: J = {g.inertia:.1e} kg m^2, gravity "
            f"{g.gravity_torque:g} N m at the horizontal; damping {g.damping:g} N m s/rad. The joint "
            "rests with the plate horizontal (theta = 0): the dorsiflexion tendon carries its weight "
            "there (the core's gravity term is -G cos(theta), pre-balanced at theta = 0), so gravity "
            "acts on the two directions only through G (1 - cos theta) and through the extra "
            "tension of the dorsiflexion AMM (see Table 1)."
        ),
        "electrics": (
            f"A set (channel) is {g.strands} strands of {g.wire.length * 1e3:g} mm in series: "
            f"{g.strands} x {r_strand:.2f} ohm + {g.lead_resistance:g} ohm leads = "
            f"{g.set_resistance:.1f} ohm (section 4.1: {paper.SET_RESISTANCE_OHM:g} ohm); sampling "
            f"resistor {g.sampling_resistance:g} ohm (not stated; docs/model.md, Electrical drive); "
            f"{paper.TABLE1_VOLTAGE_V:g} V then drives {cold_current:.2f} A, close to the "
            f"{paper.SUPPLY_CURRENT_A:g} A of Table A1."
        ),
        "heat transfer": _heat_transfer(g),
        "torque test": (
            "Fig. 8's torques are blocked-joint torques: the joint is held by the sensor "
            f"({g.sensor_stiffness:g} N m/rad) and the line in series with the wires has "
            f"{g.line_stiffness:.0f} N/m (cord, printed frame, sensor). The wires' bearing-capacity "
            f"limit ({paper.BEARING_CAPACITY_N:g} N per wire, section 3.2) caps the force; the "
            "sensitivity to the line stiffness is reported."
        ),
    }


#: The assumptions the report states, with why (key -> text), for the default geometry.
ASSUMPTIONS: dict[str, str] = assumptions(AnkleGeometry())
