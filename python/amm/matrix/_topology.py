"""The artificial muscle matrix (AMM): `m` SDSs in series, `n` channels (sets) in parallel each.

What a "set" is (a modelling choice). The paper (section 4.1) gives 11.5 ohm per set of SMA
wires at room temperature. One 80 mm strand of 0.15 mm wire is 57 ohm/m x 0.08 m = 4.56 ohm
(Table A1), so a set must be more than one strand. We model a set (= one channel CHi of one SDS)
as one wire looped `strands_per_channel = 2` times through the SDS: two 80 mm strands,
electrically in series (9.12 ohm) and mechanically in parallel (both span the SDS plates), plus
`lead_resistance = 2.38 ohm` of PCB traces, contacts and transistor so the set measures 11.5 ohm.
The default sampling resistor (1 ohm, docs/model.md, Electrical drive) then gives 14 V / 12.5 ohm = 1.12 A,
close to Table A1's 1.2 A. Every strand of an SDS shares the SDS's displacement (rigid plates);
the load is shared by the strands in tension; unheated strands go slack when the heated ones
contract and pick up load again when the SDS re-extends to their length; SDSs in series share
the force. All of this is done by the Rust core (`WireBank`); this module names the topology.

Channel `c` of an AMM is `sds * n + channel` (the core's order); strand `s` of it is wire
`c * strands_per_channel + s`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import paper
from .._core import MAX_COUNT, Convection, Load, Sheath, WireBank, WireParams
from ..errors import ParameterError
from ._drive import DriveElectronics
from .law import WireLaw

#: Resistance of one set of SMA wires at room temperature (Jia et al., section 4.1), ohm.
PAPER_SET_RESISTANCE = paper.SET_RESISTANCE_OHM
#: The paper's demo matrix (Jia et al., sections 1 and 5): 4 SDSs of 4 channels.
PAPER_N = paper.AMM_CHANNELS
PAPER_M = paper.AMM_SDS
#: Strands per set in our model of a set (see the module docstring).
DEFAULT_STRANDS_PER_CHANNEL = 2


def check_sheath(sheath: object, name: str = "sheath") -> None:
    """Refuse anything but an `amm.Sheath` or None (bare wires) as a sheath."""
    if sheath is not None and not isinstance(sheath, Sheath):
        raise ParameterError(
            f"invalid `{name}`: {sheath!r} (allowed: an amm.Sheath, e.g. Sheath.ecoflex_00_30(), "
            "or None for bare wires)",
            field=name,
            value=sheath,
            allowed="amm.Sheath or None",
        )


def _default_params() -> WireParams:
    return WireParams.table_a1()


@dataclass(frozen=True)
class AMM:
    """Topology and electronics of one artificial muscle matrix (build many with `build`).

    `n` channels (sets) per SDS, `m` SDSs in series, `strands_per_channel` strands per set.
    `lead_resistance=None` picks the lead resistance that makes a cold set measure
    `set_resistance` (11.5 ohm by default), never less than 0. `silicone_stiffness` is the
    Ecoflex stiffness per SDS (N/m, in parallel with the wires). `sheath` is the silicone cast
    around every wire (an `amm.Sheath`, e.g. `Sheath.ecoflex_00_30()` for the paper's SDS;
    docs/physics.md, "Silicone sheath"); None (the default) leaves the wires bare. With a sheath
    the wire's own convection (`h0`, `h2`) is replaced by conduction into the cast, whose free
    surface loses heat with the sheath's `outer_h`, and the bank runs the core's scalar path.
    `convection` (an `amm.Convection`, None: the wires' `h0 + h2 T^2` or the sheath's `outer_h`)
    and `emissivity` (grey-body radiation to ambient, 0: none) act on the surface in air: the bare
    wires', or the sheet's free surface (docs/physics.md, "Convection in the bank").
    `law` is the wires' constitutive law and installed state (`amm.matrix.WireLaw`; default
    the paper's `liang_rogers`).
    """

    n: int = PAPER_N
    m: int = PAPER_M
    strands_per_channel: int = DEFAULT_STRANDS_PER_CHANNEL
    params: WireParams = field(default_factory=_default_params)
    drive: DriveElectronics = field(default_factory=DriveElectronics)
    set_resistance: float = PAPER_SET_RESISTANCE
    lead_resistance: float | None = None
    silicone_stiffness: float = 0.0
    sheath: Sheath | None = None
    convection: Convection | None = None
    emissivity: float = 0.0
    law: WireLaw = field(default_factory=WireLaw)

    def __post_init__(self) -> None:
        if not isinstance(self.law, WireLaw):
            raise ParameterError(
                f"invalid `law`: {self.law!r} (allowed: an amm.matrix.WireLaw)",
                field="law",
                value=self.law,
                allowed="WireLaw",
            )
        for name in ("n", "m", "strands_per_channel"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or not 1 <= v <= MAX_COUNT:
                raise ParameterError(f"invalid `{name}`: {v!r} (allowed: an integer in 1..{MAX_COUNT})")
            object.__setattr__(self, name, int(v))  # numpy integers as plain ints
        if not (np.isfinite(self.silicone_stiffness) and self.silicone_stiffness >= 0):
            raise ParameterError(
                f"invalid `silicone_stiffness`: {self.silicone_stiffness} (allowed: finite and >= 0 N/m)"
            )
        if not (np.isfinite(self.set_resistance) and self.set_resistance > 0):
            raise ParameterError(f"invalid `set_resistance`: {self.set_resistance} (allowed: > 0 ohm)")
        if self.lead_resistance is not None and not (
            np.isfinite(self.lead_resistance) and self.lead_resistance >= 0
        ):
            raise ParameterError(f"invalid `lead_resistance`: {self.lead_resistance} (allowed: >= 0 ohm)")
        check_sheath(self.sheath)
        if self.convection is not None and not isinstance(self.convection, Convection):
            raise ParameterError(
                f"invalid `convection`: {self.convection!r} (allowed: an amm.Convection, e.g. "
                "Convection.natural(), or None)",
                field="convection",
                value=self.convection,
                allowed="an amm.Convection or None",
            )
        if not (np.isfinite(self.emissivity) and 0.0 <= self.emissivity <= 1.0):
            raise ParameterError(
                f"invalid `emissivity`: {self.emissivity} (allowed: a value in [0, 1])",
                field="emissivity",
                value=self.emissivity,
                allowed="a value in [0, 1]",
            )

    # ----- derived quantities -------------------------------------------------------------
    @property
    def channels(self) -> int:
        """Channels (sets) per AMM, `n * m`."""
        return self.n * self.m

    @property
    def wires(self) -> int:
        """Strands per AMM."""
        return self.n * self.m * self.strands_per_channel

    @property
    def strand_resistance(self) -> float:
        """Cold resistance of one strand (stretched martensite at the reference temperature), ohm."""
        return float(self.params.resistance)

    @property
    def leads(self) -> float:
        """Lead resistance per channel actually used, ohm."""
        if self.lead_resistance is not None:
            return float(self.lead_resistance)
        return max(0.0, self.set_resistance - self.strands_per_channel * self.strand_resistance)

    @property
    def cold_set_resistance(self) -> float:
        """Strands plus leads of one set, cold, ohm (11.5 by default)."""
        return self.strands_per_channel * self.strand_resistance + self.leads

    @property
    def cold_current(self) -> float:
        """Channel current at the supply voltage with cold wires, A (1.12 A by default)."""
        return float(self.drive.current(self.cold_set_resistance))

    @property
    def cold_sampling_voltage(self) -> float:
        """Sampling voltage at the supply voltage with cold wires, V."""
        return float(self.drive.sampling_voltage(self.cold_set_resistance))

    def replace(self, **changes: Any) -> AMM:
        """A copy with fields replaced (`dataclasses.replace`)."""
        import dataclasses

        return dataclasses.replace(self, **changes)

    # ----- indexing -----------------------------------------------------------------------
    def channel_index(self, sds: ArrayLike, channel: ArrayLike) -> NDArray[np.int64]:
        """Index of channel `channel` (0-based, CH1 = 0) of SDS `sds` in the channel arrays."""
        s = np.asarray(sds, dtype=np.int64)
        c = np.asarray(channel, dtype=np.int64)
        if np.any((s < 0) | (s >= self.m)) or np.any((c < 0) | (c >= self.n)):
            raise ParameterError(
                f"invalid channel address ({s.tolist()}, {c.tolist()}) for an AMM of n={self.n}, m={self.m}"
            )
        return s * self.n + c

    def selection_mask(self, n_active: ArrayLike, m_active: ArrayLike) -> NDArray[np.bool_]:
        """Which channels the number sequence `(n_active, m_active)` drives: CH1..CHn_active of
        SDS 1..m_active. Scalars give shape `(channels,)`; arrays of `k` sequences (one per AMM)
        give `(k, channels)`. Vectorised: no Python loop over AMMs."""
        na = np.asarray(n_active)
        ma = np.asarray(m_active)
        bad_n = (na < 0) | (na > self.n) | (na != np.round(na))
        bad_m = (ma < 0) | (ma > self.m) | (ma != np.round(ma))
        if np.any(bad_n) or np.any(bad_m):
            raise ParameterError(
                f"invalid number sequence (n={na.tolist()}, m={ma.tolist()}) "
                f"(allowed: integers 0..{self.n} and 0..{self.m})"
            )
        c = np.arange(self.channels)
        sds, ch = c // self.n, c % self.n
        return (ch < na[..., None]) & (sds < ma[..., None])

    def channel_view(self, per_wire: ArrayLike) -> NDArray[np.float64]:
        """Reshape a per-wire array `(n_amms, wires)` to `(n_amms, channels, strands)`."""
        a = np.asarray(per_wire, dtype=float)
        return a.reshape(a.shape[0], self.channels, self.strands_per_channel)

    # ----- building -----------------------------------------------------------------------
    def build(
        self,
        n_amms: int = 1,
        *,
        load: Load | None = None,
        load_scale: ArrayLike | None = None,
        overrides: Mapping[str, ArrayLike] | None = None,
        initial_temperature: ArrayLike | None = None,
    ) -> WireBank:
        """A `WireBank` of `n_amms` independent AMMs: the one way the package builds the bank of
        an AMM (the ankle's `AnkleGeometry.bank` and the Monte Carlo runner call it).

        Each AMM is one chain of `m` SDSs of `n` channels of `strands_per_channel` strands
        (two chains, one per side, with `Load.joint`), with this AMM's wire `params`, lead
        resistance (`leads`), the drive's sampling resistor and the silicone stiffness.
        `load` defaults to no load (`Load.constant(0.0)`); `load_scale` (one per AMM)
        multiplies the load force; `overrides` give any `WireParams` field per wire (shape
        `(n_amms, wires * chains)` or flat; an empty mapping means none);
        `initial_temperature` (C) starts every wire there instead of at its ambient; the
        `sheath`, if any, casts every wire of every AMM (its shells start at the wire's
        temperature); the wires follow `law`."""
        kwargs: dict[str, Any] = {
            "sds_per_chain": self.m,
            "channels_per_sds": self.n,
            "strands_per_channel": self.strands_per_channel,
            "load": load if load is not None else Load.constant(0.0),
            "silicone_stiffness": self.silicone_stiffness,
            "sampling_resistance": self.drive.sampling_resistance,
            "lead_resistance": self.leads,
        }
        if load_scale is not None:
            kwargs["load_scale"] = np.asarray(load_scale, dtype=float)
        if overrides:
            kwargs["overrides"] = {k: np.asarray(v, dtype=float) for k, v in overrides.items()}
        if initial_temperature is not None:
            kwargs["initial_temperature"] = initial_temperature
        if self.sheath is not None:
            kwargs["sheath"] = self.sheath
        if self.convection is not None:
            kwargs["convection"] = self.convection
        if self.emissivity:
            kwargs["emissivity"] = self.emissivity
        kwargs |= self.law.bank_kwargs()
        return WireBank(self.params, int(n_amms), **kwargs)
