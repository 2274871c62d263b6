"""The SDS cast in silicone beside the bare wire: the SDS-level protocols of `amm reproduce` run on
both, and what the paper's thermocouple reads in the model.

The paper's SDSs are cast in Ecoflex 00-30 (section 2); the core models the cast as a cell of
silicone around every wire (`amm.Sheath.ecoflex_00_30`, docs/physics.md, "Silicone sheath"). The
bare wire is the paper's own model (Table A1, eq. 8 and its heat balance with `h`).

**The thermocouple's reading.** Section 4.4 (Fig. 14, 15): "the insulated 36AWG T-type
thermocouple was spot-welded to the SMA wire and cast into the SDS". Its junction is a bead about
one conductor across (ours) that touches the wire, so its centre lies half a conductor beyond the
wire's surface: `d_36 / 2` = 63.5 um, with `d_36` = 0.127 mm from the AWG definition
(`awg_diameter`). The model's reading is the silicone's temperature at that radius, the shell
temperatures (at their log-centres) interpolated linearly in `ln r`, which is exact for steady
radial conduction; the bead's extent, from the wire's surface to one conductor beyond it, gives
the band the local temperature could lie in. That is the silicone's temperature where the bead
sits; what the thermocouple reads is the bead's own temperature, which follows it with the
first-order lag of a lumped sphere in a conducting medium (`Thermocouple.time_constant`:
`tau = rho c d^2 / (12 k)`, about 23 ms for the 0.127 mm bead in Ecoflex 00-30; `first_order_lag`
applies it to the simulated trace). Neglected: the heat the leads draw along the cast and through
the weld from the wire (the first lowers the reading, the second raises it), and the silicone's
own heat capacity next to the bead (the quasi-steady conductance `2 pi k d` holds once the
signal is slower than the diffusion time over the bead's radius, about 30 ms).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib import rc_context
from numpy.typing import ArrayLike, NDArray

from .. import paper
from .._checks import positive
from .._core import Load, Sheath, WireBank
from ..ankle.geometry import AnkleGeometry
from ..ankle.selection import HoldSettings
from ..control import Watchdog
from ..errors import ParameterError
from ..experiments.style import DEG_C, LIMIT, new_figure, panel_label, paper_style

#: The paper's Fig. 15 draws heating in orange and cooling in blue.
HEATING = "#ef6c00"
COOLING = "#1565c0"
#: Bare and cast side by side.
BARE = "#212121"
CAST = "#c2185b"
#: After its cooling an SDS counts as reset while its contraction is within this fraction of the
#: stroke its pulse gave (ours).
RESET_FRACTION = 0.01
#: Record steps of the pulse: while heating, while cooling, s.
HEAT_RECORD_S = 2e-3
COOL_RECORD_S = 2e-2


#: Volumetric heat capacity of a type T junction, J/(m^3 K): the mean of its two conductors,
#: copper (8933 kg/m^3, 385 J/(kg K)) and constantan (8920 kg/m^3, 384 J/(kg K)) (Incropera and
#: DeWitt, Fundamentals of Heat and Mass Transfer, Table A.1, at 300 K).
TYPE_T_HEAT_CAPACITY = 0.5 * (8933.0 * 385.0 + 8920.0 * 384.0)


def first_order_lag(time: ArrayLike, signal: ArrayLike, tau: float) -> NDArray[np.float64]:
    """The response `y` of `tau dy/dt = u - y` to the sampled `signal` `u` (last axis over
    `time`, s), starting in equilibrium (`y = u` at the first sample), exact for `u` linear
    between samples: over a step `h` with `u` rising by `du`, the offset `e = y - u` decays as
    `e e^(-h/tau) - (du/h) tau (1 - e^(-h/tau))`. `tau = 0` returns the signal."""
    t = np.asarray(time, dtype=float)
    u = np.asarray(signal, dtype=float)
    if not (np.isfinite(tau) and tau >= 0):
        raise ParameterError(
            f"invalid `tau`: {tau!r} s (allowed: finite and >= 0)", field="tau", value=tau, allowed=">= 0 s"
        )
    if t.ndim != 1 or u.shape[-1:] != t.shape or np.any(np.diff(t) <= 0):
        raise ParameterError(
            f"invalid `time`: shape {t.shape} against the signal's {u.shape} (allowed: increasing "
            "times, one per sample of the signal's last axis)",
            field="time",
            value=t.shape,
            allowed="increasing, as long as the signal's last axis",
        )
    if tau == 0.0:
        return u.copy()
    h = np.diff(t)
    decay = np.exp(-h / tau)
    ramp = tau / h * (1.0 - decay)
    du = np.diff(u, axis=-1)
    e = np.zeros(u.shape[:-1])
    out = np.empty_like(u)
    out[..., 0] = u[..., 0]
    for k in range(h.size):
        e = e * decay[k] - du[..., k] * ramp[k]
        out[..., k + 1] = u[..., k + 1] + e
    return out


def awg_diameter(gauge: int) -> float:
    """Diameter of a solid conductor of American Wire Gauge `gauge`, m: by the gauge's definition
    (ASTM B258) `0.005 in x 92^((36 - gauge) / 39)`, 0.127 mm for 36 AWG."""
    return 0.005 * 0.0254 * 92.0 ** ((36 - gauge) / 39)


@dataclass(frozen=True)
class Thermocouple:
    """The model's thermocouple cast next to the wire: its bead sits in the silicone at `offset`
    beyond the wire's surface (m; default half a 36 AWG conductor, the bead's centre), within a
    band from the wire's surface to `span` beyond it (the bead's extent, one conductor). It reads
    its own temperature, which lags the silicone's there by `time_constant`: a sphere of
    `bead_diameter` (m; default one 36 AWG conductor, ours) and volumetric heat capacity
    `bead_heat_capacity` (J/(m^3 K); default `TYPE_T_HEAT_CAPACITY`, the paper's type T)."""

    offset: float = awg_diameter(paper.THERMOCOUPLE_AWG) / 2
    span: float = awg_diameter(paper.THERMOCOUPLE_AWG)
    bead_diameter: float = awg_diameter(paper.THERMOCOUPLE_AWG)
    bead_heat_capacity: float = TYPE_T_HEAT_CAPACITY

    def __post_init__(self) -> None:
        for name in ("bead_diameter", "bead_heat_capacity"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ParameterError(
                    f"invalid `{name}`: {v!r} (allowed: finite and > 0)",
                    field=name,
                    value=v,
                    allowed="> 0",
                )
        for name in ("offset", "span"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ParameterError(
                    f"invalid `{name}`: {v!r} m (allowed: finite and >= 0)",
                    field=name,
                    value=v,
                    allowed=">= 0 m",
                )
        if self.span < self.offset:
            raise ParameterError(
                f"invalid `span`: {self.span!r} m (allowed: at least the offset, {self.offset!r} m)",
                field="span",
                value=self.span,
                allowed=f">= {self.offset} m",
            )

    def time_constant(self, conductivity: float) -> float:
        """The bead's first-order time constant in a medium of `conductivity` (W/(m K)), s:
        `rho c V / (G)` with the steady conductance of a sphere in an unbounded medium,
        `G = 2 pi k d` (Nusselt number 2), so `tau = rho c d^2 / (12 k)`."""
        conductivity = positive("conductivity", conductivity, unit="W/(m K)")
        return float(self.bead_heat_capacity * self.bead_diameter**2 / (12.0 * conductivity))

    def bead(self, time: ArrayLike, local: ArrayLike, conductivity: float) -> NDArray[np.float64]:
        """The thermocouple's reading: the bead's temperature (C) over `time` (s) from the
        silicone's `local` temperature at its centre (`read`'s first output; last axis over
        `time`), through `first_order_lag` with `time_constant(conductivity)`."""
        return first_order_lag(time, local, self.time_constant(conductivity))

    def radii(self, wire_diameter: float) -> tuple[float, float, float]:
        """The radii read: the reading's, the band's inner and outer end, m."""
        r_w = wire_diameter / 2
        return r_w + self.offset, r_w, r_w + self.span

    def read(
        self,
        wire_temperature: NDArray[np.float64],
        shell_temperature: NDArray[np.float64],
        wire_diameter: float,
        cell_radius: float,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """The reading and its band (C, each shaped like `wire_temperature`) from the wire's and the
        shells' temperatures (`shell_temperature`: one more axis, the shells from the wire
        outwards, as `WireBank.sheath_temperature`) of a cell of radius `cell_radius` (m). Inside
        the first shell's centre the wire's temperature is the other node: perfect contact, as the
        preset's."""
        r_w = wire_diameter / 2
        shells = shell_temperature.shape[-1]
        q = (cell_radius / r_w) ** (1.0 / shells)
        ln_nodes = np.log(np.concatenate([[r_w], r_w * q ** (np.arange(shells) + 0.5)]))
        nodes = np.concatenate([np.asarray(wire_temperature)[..., None], shell_temperature], axis=-1)
        out = []
        for r in self.radii(wire_diameter):
            if r > cell_radius:
                raise ParameterError(
                    f"invalid thermocouple: it reaches {r * 1e3:.4g} mm from the wire's axis (allowed: "
                    f"within the cast's cell, up to {cell_radius * 1e3:.4g} mm)",
                    field="span",
                    value=self.span,
                    allowed=f"<= {cell_radius - r_w} m",
                )
            x = np.log(r)
            j = int(np.clip(np.searchsorted(ln_nodes, x, side="right") - 1, 0, shells - 1))
            w = min(1.0, (x - ln_nodes[j]) / (ln_nodes[j + 1] - ln_nodes[j]))
            out.append((1.0 - w) * nodes[..., j] + w * nodes[..., j + 1])
        return out[0], out[1], out[2]


@dataclass
class PulseRun:
    """One SDS through an open-loop pulse and its cooling, bare or cast (`cast`).

    Time series (one value per record, `time` in s): `wire_C` the hottest driven wire,
    `reading_C` the silicone's temperature at the thermocouple's bead and its band
    (`reading_inner_C` at the wire's surface, `reading_outer_C` one bead beyond it), `bead_C` the
    thermocouple's reading (the bead's lagged temperature, time constant `bead_tau_s`; all `None`
    bare: no cast to read), `martensite` the mean
    martensite fraction of the driven wires and `twinned` its twinned part (0 for `liang_rogers`),
    `contraction_mm` the SDS's contraction.
    `peak_wire_C`: the core's peak over the run (between records too); `energy_J` the electrical
    energy per driven wire; `shells` the cast's shell count; `constitutive` the wires' law."""

    cast: bool
    voltage: float
    heat_s: float
    cool_s: float
    sets: int
    time: NDArray[np.float64]
    wire_C: NDArray[np.float64]
    martensite: NDArray[np.float64]
    contraction_mm: NDArray[np.float64]
    peak_wire_C: float
    energy_J: float
    shells: int | None = None
    constitutive: str = "liang_rogers"
    reading_C: NDArray[np.float64] | None = None
    reading_inner_C: NDArray[np.float64] | None = None
    reading_outer_C: NDArray[np.float64] | None = None
    twinned: NDArray[np.float64] | None = None
    bead_C: NDArray[np.float64] | None = None
    bead_tau_s: float | None = None

    @property
    def heating(self) -> NDArray[np.bool_]:
        """The records up to the end of the heating."""
        return self.time <= self.heat_s + 1e-12

    @property
    def stroke_mm(self) -> float:
        """The largest contraction of the run."""
        return float(np.max(self.contraction_mm))

    @property
    def reset(self) -> bool:
        """Whether the SDS is back within `RESET_FRACTION` of its stroke at the end."""
        return bool(self.contraction_mm[-1] <= RESET_FRACTION * self.stroke_mm)

    @property
    def reset_s(self) -> float | None:
        """Time after the heating at which the contraction first falls within `RESET_FRACTION` of
        the stroke (and stays), s; None if it does not within the run."""
        back = self.contraction_mm <= RESET_FRACTION * self.stroke_mm
        after = ~self.heating
        if not back[-1]:
            return None
        stays = np.flatnonzero(~back & after)
        first = stays[-1] + 1 if stays.size else int(np.argmax(after))
        return float(self.time[first] - self.heat_s)

    def summary(self) -> dict[str, Any]:
        """The numbers the report cites."""
        out: dict[str, Any] = {
            "peak_wire_C": self.peak_wire_C,
            "least_martensite": float(np.min(self.martensite)),
            "stroke_mm": self.stroke_mm,
            "end_wire_C": float(self.wire_C[-1]),
            "end_martensite": float(self.martensite[-1]),
            "end_twinned": None if self.twinned is None else float(self.twinned[-1]),
            "end_contraction_mm": float(self.contraction_mm[-1]),
            "reset": self.reset,
            "reset_s": self.reset_s,
            "energy_J": self.energy_J,
        }
        if self.reading_C is not None:
            assert self.reading_inner_C is not None and self.reading_outer_C is not None
            k = int(np.argmax(self.reading_C))
            out |= {
                "peak_reading_C": float(self.reading_C[k]),
                "peak_reading_s": float(self.time[k]),
                "peak_reading_band_C": [float(self.reading_outer_C[k]), float(self.reading_inner_C[k])],
                "end_reading_C": float(self.reading_C[-1]),
                "wire_minus_reading_at_peak_K": float(self.wire_C[k] - self.reading_C[k]),
            }
        if self.bead_C is not None:
            assert self.reading_C is not None
            j = int(np.argmax(self.bead_C))
            out |= {
                "bead_tau_s": self.bead_tau_s,
                "peak_bead_C": float(self.bead_C[j]),
                "peak_bead_s": float(self.time[j]),
                "reading_minus_bead_at_peak_K": float(np.max(self.reading_C) - self.bead_C[j]),
                "wire_minus_bead_at_peak_K": float(self.wire_C[j] - self.bead_C[j]),
                "end_bead_C": float(self.bead_C[-1]),
            }
        return out

    def to_dict(self) -> dict[str, Any]:
        """Plain numbers: the conditions, the summary and the time series."""
        d: dict[str, Any] = {
            "cast": self.cast,
            "voltage_V": self.voltage,
            "heat_s": self.heat_s,
            "cool_s": self.cool_s,
            "sets": self.sets,
            "shells": self.shells,
            **self.summary(),
            "time_s": self.time.tolist(),
            "wire_C": self.wire_C.tolist(),
            "martensite": self.martensite.tolist(),
            "contraction_mm": self.contraction_mm.tolist(),
        }
        if self.reading_C is not None:
            d["reading_C"] = self.reading_C.tolist()
        if self.bead_C is not None:
            d["bead_C"] = self.bead_C.tolist()
        return d


def sds_bank(geometry: AnkleGeometry, sheath: Sheath | None) -> WireBank:
    """One SDS of the ankle's AMM (its sets, strands, leads and sampling resistor) against the
    tendon (the paper's 500 N/m bias spring and our pretension), bare or cast in `sheath`."""
    g = geometry
    return WireBank(
        g.wire,
        1,
        sds_per_chain=1,
        channels_per_sds=g.channels,
        strands_per_channel=g.strands,
        load=Load.bias_spring(g.tendon_stiffness, preload=g.tendon_preload),
        sampling_resistance=g.sampling_resistance,
        lead_resistance=g.lead_resistance,
        sheath=sheath,
        **g.law.bank_kwargs(),
    )


def open_loop_pulse(
    geometry: AnkleGeometry,
    sheath: Sheath | None,
    *,
    voltage: float = paper.TABLE1_VOLTAGE_V,
    heat_s: float = paper.TABLE1_HEAT_S,
    cool_s: float = paper.TABLE1_COOL_S,
    sets: int = paper.AMM_CHANNELS,
    thermocouple: Thermocouple | None = None,
) -> PulseRun:
    """The paper's open-loop pulse on one SDS (`sds_bank`): `sets` of its sets at `voltage` for
    `heat_s`, then `cool_s` of cooling, recorded every `HEAT_RECORD_S` / `COOL_RECORD_S` s (the
    solver of the geometry's law, as the ankle's pulses). Cast, the thermocouple is read on the hottest
    driven wire: the silicone at its bead and the bead's lagged reading (`Thermocouple.bead`)."""
    if not (1 <= sets <= geometry.channels):
        raise ParameterError(
            f"invalid `sets`: {sets} (allowed: 1..{geometry.channels})",
            field="sets",
            value=sets,
            allowed=f"1..{geometry.channels}",
        )
    tc = thermocouple or Thermocouple()
    bank = sds_bank(geometry, sheath)
    solver, cooling = geometry.law.solver(), geometry.law.solver(cooling=True)
    drive = np.zeros((1, geometry.channels))
    drive[0, :sets] = voltage
    driven = np.arange(sets * geometry.strands)
    d_wire = geometry.wire.diameter
    rows: list[tuple[float, ...]] = []

    def record(t: float) -> None:
        temp = np.asarray(bank.temperature)[0, driven]
        w = int(np.argmax(temp))
        row = [
            t,
            float(temp[w]),
            float(np.mean(np.asarray(bank.martensite_fraction)[0, driven])),
            float(np.asarray(bank.sds_contraction)[0, 0] * 1e3),
            float(np.mean(np.asarray(bank.twinned_fraction)[0, driven])),
        ]
        if sheath is not None:
            shells = np.asarray(bank.sheath_temperature)[0, driven[w]]
            row += [
                float(x[0]) for x in tc.read(temp[w : w + 1], shells[None, :], d_wire, sheath.cell_radius)
            ]
        rows.append(tuple(row))

    record(0.0)
    n_heat = max(1, round(heat_s / HEAT_RECORD_S))
    for i in range(n_heat):
        bank.advance(heat_s / n_heat, voltage=drive, **solver)
        record((i + 1) * heat_s / n_heat)
    n_cool = max(1, round(cool_s / COOL_RECORD_S))
    for i in range(n_cool):
        bank.advance(cool_s / n_cool, voltage=0.0 * drive, **cooling)
        record(heat_s + (i + 1) * cool_s / n_cool)
    a = np.array(rows)
    bead = None if sheath is None else tc.bead(a[:, 0], a[:, 5], sheath.conductivity)
    return PulseRun(
        cast=sheath is not None,
        constitutive=geometry.law.constitutive,
        voltage=voltage,
        heat_s=heat_s,
        cool_s=cool_s,
        sets=sets,
        time=a[:, 0],
        wire_C=a[:, 1],
        martensite=a[:, 2],
        contraction_mm=a[:, 3],
        peak_wire_C=float(np.asarray(bank.peak_temperature)[0, driven].max()),
        energy_J=float(np.mean(np.asarray(bank.energy_electrical)[0, driven])),
        shells=None if sheath is None else int(np.asarray(bank.sheath_temperature).shape[-1]),
        twinned=a[:, 4],
        reading_C=a[:, 5] if sheath is not None else None,
        reading_inner_C=a[:, 6] if sheath is not None else None,
        reading_outer_C=a[:, 7] if sheath is not None else None,
        bead_C=bead,
        bead_tau_s=None if sheath is None else tc.time_constant(sheath.conductivity),
    )


def _heat_cool(ax: Any, t: NDArray[np.float64], y: NDArray[np.float64], heat_s: float, **kw: Any) -> None:
    """One curve drawn as the paper's Fig. 15: orange while heating, blue while cooling."""
    k = int(np.searchsorted(t, heat_s + 1e-12))
    ax.plot(t[:k], y[:k], color=HEATING, **kw)
    ax.plot(t[k - 1 :], y[k - 1 :], color=COOLING, **kw)


def temperature_figure(bare: PulseRun, cast: PulseRun, a_f: float) -> Any:
    """Fig. 15 on the SDS, bare beside cast: the open-loop pulse's heating (orange) and cooling
    (blue); cast, the thermocouple's reading (the bead's lagged temperature, thick), the
    silicone's temperature at the bead (thin dashed) with its band and the wire itself (thin
    grey), and an inset of the pulse where the lag shows."""
    from matplotlib.lines import Line2D

    top = 1.08 * max(bare.peak_wire_C, cast.peak_wire_C)
    with rc_context(paper_style()):
        fig, axes = new_figure(2, 3.6, 3.0, sharey=True)
        for ax, run, name in zip(
            axes,
            (bare, cast),
            (f"(a) bare wire, {bare.constitutive}", f"(b) cast in Ecoflex 00-30, {cast.constitutive}"),
            strict=True,
        ):
            if run.reading_C is None:
                _heat_cool(ax, run.time, run.wire_C, run.heat_s, lw=1.6)
            else:
                _cast_curves(ax, run)
                _pulse_inset(ax, run)
            ax.axhline(a_f, color=LIMIT, ls="--", lw=1.0)
            ax.set_xlabel("time (s)")
            ax.set_xlim(0.0, float(run.time[-1]))
            panel_label(ax, f"{name}: peak {run.peak_wire_C:.0f} {DEG_C}")
        axes[0].set_ylabel(f"temperature ({DEG_C})")
        axes[0].set_ylim(15.0, top)
        handles = [
            Line2D([], [], color=HEATING, lw=1.6, label="heating"),
            Line2D([], [], color=COOLING, lw=1.6, label="cooling"),
            Line2D([], [], color=LIMIT, ls="--", label=f"$A_f$ = {a_f:g} {DEG_C}"),
        ]
        axes[0].legend(handles=handles, loc="upper right")
        tau = cast.bead_tau_s or 0.0
        axes[1].legend(
            handles=[
                Line2D([], [], color=HEATING, lw=1.6, label=f"thermocouple (bead, tau {tau * 1e3:.0f} ms)"),
                Line2D([], [], color=HEATING, lw=0.8, ls="--", label="silicone at the bead"),
                Line2D([], [], color="0.88", lw=6, label="its bead's span"),
                Line2D([], [], color="0.35", lw=0.7, label="wire"),
            ],
            loc="upper left",
            fontsize=6.5,
        )
        fig.suptitle(
            f"Fig. 15 on one SDS: {paper.TABLE1_VOLTAGE_V:g} V / {bare.heat_s * 1e3:.0f} ms open loop, "
            f"{bare.cool_s:g} s cooling",
            fontsize=9,
        )
        fig.tight_layout()
    return fig


def _cast_curves(ax: Any, run: PulseRun) -> None:
    """A cast pulse's temperatures: the local band, the wire, the silicone at the bead and the bead."""
    assert run.reading_C is not None and run.reading_inner_C is not None and run.reading_outer_C is not None
    ax.fill_between(run.time, run.reading_outer_C, run.reading_inner_C, color="0.88", lw=0)
    ax.plot(run.time, run.wire_C, color="0.35", lw=0.7)
    _heat_cool(ax, run.time, run.reading_C, run.heat_s, lw=0.8, ls="--")
    if run.bead_C is not None:
        _heat_cool(ax, run.time, run.bead_C, run.heat_s, lw=1.6)


def _pulse_inset(ax: Any, run: PulseRun) -> None:
    """An inset of the heating and the first of the cooling, where the bead's lag is visible."""
    span = 2.0 * run.heat_s
    k = run.time <= span + 1e-12
    inset = ax.inset_axes((0.5, 0.42, 0.46, 0.36))
    _cast_curves(inset, PulseRun(**{**run.__dict__, **_clip_series(run, k)}))
    inset.set_xlim(0.0, span)
    lo = float(np.min(run.reading_outer_C[k])) if run.reading_outer_C is not None else 15.0
    inset.set_ylim(lo, 1.05 * float(np.max(run.wire_C[k])))
    inset.tick_params(labelsize=5.5, direction="in")


def _clip_series(run: PulseRun, keep: NDArray[np.bool_]) -> dict[str, Any]:
    """The run's time series restricted to `keep`."""
    names = ("time", "wire_C", "martensite", "contraction_mm", "reading_C", "reading_inner_C",
             "reading_outer_C", "twinned", "bead_C")  # fmt: skip
    return {n: getattr(run, n)[keep] for n in names if getattr(run, n) is not None}


def pulse_figure(bare: PulseRun, cast: PulseRun) -> Any:
    """The open-loop pulse's state, bare beside cast: the SDS's contraction and the driven wires'
    martensite fraction over the heating (shaded) and the cooling."""
    from matplotlib.lines import Line2D

    with rc_context(paper_style()):
        fig, axes = new_figure(2, 3.6, 3.0, sharey=True)
        top = 1.2 * max(bare.stroke_mm, cast.stroke_mm)
        names = (f"(a) bare wire, {bare.constitutive}", f"(b) cast, {cast.constitutive}")
        for ax, run, name in zip(axes, (bare, cast), names, strict=True):
            c = CAST if run.cast else BARE
            ax.plot(run.time, run.contraction_mm, color=c)
            ax.plot(run.time, run.martensite * top / 1.2, color="0.45", ls="--", lw=0.9)
            ax.axvspan(0.0, run.heat_s, color="0.93", zorder=0)
            state = "reset" if run.reset else "not reset"
            panel_label(ax, f"{name}: {state} after {run.cool_s:g} s")
            ax.text(
                0.45,
                0.45,
                f"at {run.time[-1]:g} s: {max(0.0, run.contraction_mm[-1]):.2f} mm, "
                f"xi = {run.martensite[-1]:.2f}",
                transform=ax.transAxes,
                ha="center",
                va="center",
                fontsize=8,
            )
            ax.set_xlabel("time (s)")
            ax.set_xlim(0.0, float(run.time[-1]))
        xi = axes[1].secondary_yaxis("right", functions=(lambda y: y * 1.2 / top, lambda f: f * top / 1.2))
        xi.set_ylabel("martensite fraction (driven wires)")
        xi.tick_params(direction="in")
        axes[0].set_ylabel("SDS contraction (mm)")
        axes[0].set_ylim(0.0, top)
        axes[0].legend(
            handles=[
                Line2D([], [], color=BARE, label="contraction"),
                Line2D([], [], color="0.45", ls="--", lw=0.9, label="martensite fraction"),
            ],
            loc="lower left",
            bbox_to_anchor=(0.05, 0.12),
        )
        fig.suptitle(
            f"The paper's open-loop pulse on one SDS ({bare.sets} sets, {paper.TABLE1_VOLTAGE_V:g} V / "
            f"{bare.heat_s * 1e3:.0f} ms, shaded), then {bare.cool_s:g} s of cooling",
            fontsize=9,
        )
        fig.tight_layout()
    return fig


def stroke_figure(bare: dict[str, Any], cast: dict[str, Any]) -> Any:
    """Fig. 2 (Table A1's SDS model), bare beside cast: the contraction under the 1.2 A pulse, and
    with the current held on until the stroke is complete."""
    with rc_context(paper_style()):
        fig, axes = new_figure(2, 3.6, 2.9, sharey=True)
        for ax, run, name, c in zip(
            axes, (bare, cast), ("(a) bare wire", "(b) cast"), (BARE, CAST), strict=True
        ):
            ax.plot(
                run["time_s"], run["contraction_mm"], color=c, label=f"{run['heat_s'] * 1e3:.0f} ms pulse"
            )
            ax.plot(run["held_time_s"], run["held_contraction_mm"], color=c, ls=":", label="current held on")
            if run["full_stroke_s"] is not None:
                ax.axvline(run["full_stroke_s"], color="0.6", lw=0.6)
            ax.axhline(paper.SDS_CONTRACTION_MM, color="0.55", ls="--", lw=0.8, label="paper: about 4 mm")
            ax.set_xlim(0.0, 0.6)
            ax.set_xlabel("time (s)")
            panel_label(ax, f"{name}: {run['stroke_mm']:.2f} mm")
        axes[0].set_ylabel("SDS contraction (mm)")
        axes[0].set_ylim(0.0, 1.2 * paper.SDS_CONTRACTION_MM)
        axes[1].legend(loc="lower right")
        fig.suptitle(
            f"Fig. 2, Table A1's SDS model ({paper.WIRES_IN_MODEL} wires, {paper.SUPPLY_CURRENT_A:g} A), "
            "bare and cast",
            fontsize=9,
        )
        fig.tight_layout()
    return fig


def table1_figure(bare: Any, cast: Any) -> Any:
    """Table 1 and Fig. 7, bare beside cast (`amm.experiments.ankle.Table1Result` each): (a) the
    dorsiflexion angle over the pulse, bare dashed and cast solid, for the m the cast ran; (b) the
    peak angles against m, both beside the paper's simulation and measurements."""
    from ..experiments.style import M_COLOURS, PAPER

    with rc_context(paper_style()):
        fig, (ax, bx) = new_figure(2, 3.6, 3.0, gridspec_kw={"width_ratios": [1.35, 1.0]})
        for j, m in enumerate(cast.sds):
            i = bare.sds.index(m)
            c = M_COLOURS[i % len(M_COLOURS)]
            ax.plot(bare.trace.time, np.degrees(bare.trace.angle[i]), color=c, ls="--", lw=0.9)
            ax.plot(cast.trace.time, np.degrees(cast.trace.angle[j]), color=c, label=f"m = {m}")
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("dorsiflexion (deg)")
        panel_label(
            ax,
            f"(a) {paper.TABLE1_VOLTAGE_V:g} V / {paper.TABLE1_HEAT_S * 1e3:.0f} ms: cast (solid), "
            "bare (dashed)",
        )
        ax.legend(loc="upper right", fontsize=7)
        mk = {"ms": 7, "mfc": "none", "ls": "none", "color": PAPER}
        ms = np.asarray(bare.sds, dtype=float)
        bx.plot(ms, paper.TABLE1_SIMULATION_DEG, "s", label="paper: simulation", **mk)
        bx.plot(ms, paper.TABLE1_DORSIFLEXION_DEG, "^", label="paper: dorsiflexion", **mk)
        bx.plot(ms, paper.TABLE1_PLANTARFLEXION_DEG, "v", label="paper: plantarflexion", **mk)
        bx.plot(ms, bare.dorsiflexion_deg, "^--", ms=4, color=BARE, lw=0.9, label="amm bare: dorsi")
        mc = np.asarray(cast.sds, dtype=float)
        bx.plot(mc, cast.dorsiflexion_deg, "^-", ms=4, color=CAST, label="amm cast: dorsi")
        bx.plot(mc, cast.plantarflexion_deg, "v:", ms=4, color=CAST, label="amm cast: plantar")
        bx.set_xticks(ms)
        bx.set_xlim(0.6, ms[-1] + 0.4)
        bx.set_ylim(0.0, 1.45 * float(np.max(paper.TABLE1_SIMULATION_DEG)))
        bx.set_xlabel("driven SDSs m")
        bx.set_ylabel("peak angle (deg)")
        panel_label(bx, "(b) Table 1 (n = 4 sets per SDS)")
        bx.legend(loc="upper left", fontsize=6.5, handlelength=1.8, labelspacing=0.3)
        fig.suptitle(f"Fig. 7 and Table 1, bare beside cast in {paper.SDS_SILICONE}", fontsize=9)
        fig.tight_layout()
    return fig


def torque_figure(bare: Any, cast: Any) -> Any:
    """Fig. 8, bare beside cast (`amm.experiments.ankle.TorqueResult` each): the blocked-joint
    torque against n for (a) the explosive and (b) the non-explosive drive, beside the paper's."""
    from ..experiments.ankle import drive_label

    with rc_context(paper_style()):
        fig, axes = new_figure(2, 3.3, 2.8)
        x = np.asarray(bare.n, dtype=float)
        xc = np.asarray(cast.n, dtype=float)
        for ax, b, c, ref, title in (
            (axes[0], bare.explosive_Nm, cast.explosive_Nm, paper.EXPLOSIVE_TORQUE_NM,
             f"(a) explosive, {drive_label(paper.EXPLOSIVE_VOLTAGE_V, paper.EXPLOSIVE_HEAT_S)}"),
            (axes[1], bare.non_explosive_Nm, cast.non_explosive_Nm, paper.NON_EXPLOSIVE_TORQUE_NM,
             f"(b) non-explosive, {drive_label(paper.NON_EXPLOSIVE_VOLTAGE_V, paper.NON_EXPLOSIVE_HEAT_S)}"),
        ):  # fmt: skip
            ax.bar(x - 0.27, ref, width=0.27, color="0.7", label="paper (measured)")
            ax.bar(x, b, width=0.27, color=BARE, label="amm, bare")
            ax.bar(xc + 0.27, c, width=0.27, color=CAST, label="amm, cast")
            ax.set_xticks(x)
            ax.set_xlabel("wire sets n")
            ax.set_ylabel("output torque (N m)")
            panel_label(ax, title)
            ax.legend(loc="upper left")
        fig.suptitle(f"Fig. 8, bare beside cast in {paper.SDS_SILICONE}", fontsize=9)
        fig.tight_layout()
    return fig


# ----------------------------------------------------------------------------- the hold, cast
#: Duty of the cast hold's approach until point A (the bare hold's `HoldSettings.heat_duty` is
#: 0.3). Ours: the cast soaks heat, so at 0.3 of the 12 V on-power its wire would take tens of
#: seconds to reach A_s (line source: the rise grows with ln t); at 0.75 the observer's cast model
#: (and the core) reach A_s in about 0.6 s, twice the bare approach, without the overshoot of a
#: full-power approach during the detector's lag.
CAST_APPROACH_DUTY = 0.75
#: The cast hold's encoder-loop gain, eps_c per degree per second (the bare hold's
#: `HoldSettings.k_angle` is 0.08). Ours: the outer loop must stay slower than the inner thermal
#: response, and the cast's approach takes about twice the bare's, so the gain is halved; at the
#: bare 0.08 the angle overshoots, is cooled back and parks 0.7-0.9 deg above the set-point.
CAST_K_ANGLE = 0.04
#: Heating and settling before the cast hold's window, s (the bare hold's `settle_s` is 1.5 s).
#: Ours: the cast's approach to A takes about twice the bare's, and the heaviest load's sets reach
#: their angle about 2 s after the start.
CAST_SETTLE_S = 3.0


def cast_watchdog() -> Watchdog:
    """A fresh watchdog for a cast hold: the default checks with the on-time check physical
    (`Watchdog.with_heat_model`: the strand's heat model in the cast, cut at `SAFE_TEMPERATURE`).
    The bare wire's leaky on-time limit (0.4 s of full power within about 2 s) trips a healthy
    cast hold, which needs half its power for seconds."""
    return Watchdog.with_heat_model()


#: Cooling recorded after the cast hold (the paper's Fig. 15 shows heating and cooling), s, and
#: its record step.
HOLD_COOL_S = paper.TABLE1_COOL_S
HOLD_COOL_RECORD_S = 0.05


@dataclass
class CastHold:
    """Fig. 13 and Fig. 15 on the cast ankle: `hold` the angle hold (`amm.ankle.control`, the same
    set-points and loads as the bare `holding`), then `cool_s` of cooling with every switch open.

    Traces per system `(systems, samples)` on `time` (the hold's records, then the cooling's):
    `wire_C` the hottest driven wire, `reading_C` the silicone at the thermocouple's bead on it
    with its band (`reading_inner_C`, `reading_outer_C`), `bead_C` the thermocouple's reading
    (the bead's lagged temperature, time constant `bead_tau_s`), `estimate_C` the observer's
    estimate of the hottest driven set during the hold (NaN while cooling: the observer runs with
    the controller), `angle_deg` the true angle. `hold_end` is the index of the hold's last record.
    `watchdog_peak_C`: per system the highest temperature of the watchdog's heat model over the
    hold (its on-time check, `Watchdog.with_heat_model`), against its limit `watchdog_limit_C`
    (None for a watchdog without the heat model)."""

    hold: Any
    approach_duty: float
    k_angle: float
    cool_s: float
    time: NDArray[np.float64]
    wire_C: NDArray[np.float64]
    reading_C: NDArray[np.float64]
    reading_inner_C: NDArray[np.float64]
    reading_outer_C: NDArray[np.float64]
    estimate_C: NDArray[np.float64]
    angle_deg: NDArray[np.float64]
    hold_end: int
    watchdog_peak_C: NDArray[np.float64] | None = None
    watchdog_limit_C: float | None = None
    bead_C: NDArray[np.float64] | None = None
    bead_tau_s: float | None = None

    def observer_error_K(self) -> NDArray[np.float64]:
        """Largest |estimate - hottest driven wire| over the hold, K, per system."""
        k = self.hold_end + 1
        return np.max(np.abs(self.estimate_C[:, :k] - self.wire_C[:, :k]), axis=1)

    def reading_gap_K(self) -> NDArray[np.float64]:
        """Mean wire minus thermocouple reading over the hold window, K, per system."""
        w = np.flatnonzero(self.hold.window())
        return np.mean(self.wire_C[:, w] - self.reading_C[:, w], axis=1)

    def summary(self) -> dict[str, Any]:
        """The numbers the report cites, per system."""
        h = self.hold
        w = np.flatnonzero(h.window())
        return {
            "setpoint_deg": h.setpoint_deg.tolist(),
            "load_Nm": h.load_Nm.tolist(),
            "n": h.n.tolist(),
            "m": h.m.tolist(),
            "hold_s": h.hold_s,
            "hold_error_deg": h.hold_error_deg().tolist(),
            "mean_angle_deg": h.mean_angle_deg().tolist(),
            "peak_temperature_C": h.peak_temperature.tolist(),
            "hold_temperature_C": h.hold_temperature().tolist(),
            "hold_reading_C": np.mean(self.reading_C[:, w], axis=1).tolist(),
            "hold_bead_C": None if self.bead_C is None else np.mean(self.bead_C[:, w], axis=1).tolist(),
            "end_bead_C": None if self.bead_C is None else self.bead_C[:, -1].tolist(),
            "bead_tau_s": self.bead_tau_s,
            "reading_gap_K": self.reading_gap_K().tolist(),
            "observer_error_K": self.observer_error_K().tolist(),
            "end_wire_C": self.wire_C[:, -1].tolist(),
            "end_reading_C": self.reading_C[:, -1].tolist(),
            "end_angle_deg": self.angle_deg[:, -1].tolist(),
            "approach_duty": self.approach_duty,
            "k_angle": self.k_angle,
            "cool_s": self.cool_s,
            "watchdog_breaches": len(h.breaches),
            "watchdog_faults": len(h.faults),
            "watchdog_peak_C": None if self.watchdog_peak_C is None else self.watchdog_peak_C.tolist(),
            "watchdog_limit_C": self.watchdog_limit_C,
        }

    def to_dict(self) -> dict[str, Any]:
        """Plain numbers: the summary and the traces."""
        return {
            **self.summary(),
            "time_s": self.time.tolist(),
            "wire_C": self.wire_C.tolist(),
            "reading_C": self.reading_C.tolist(),
            "bead_C": None if self.bead_C is None else self.bead_C.tolist(),
            "estimate_C": self.estimate_C.tolist(),
            "angle_deg": self.angle_deg.tolist(),
        }


def cast_hold(
    geometry: AnkleGeometry,
    setpoints_deg: Sequence[float],
    loads_Nm: Sequence[float],
    *,
    hold_s: float = paper.HOLD_S,
    settle_s: float = CAST_SETTLE_S,
    settings: HoldSettings | None = None,
    cool_s: float = HOLD_COOL_S,
    thermocouple: Thermocouple | None = None,
    progress: Callable[[float], None] | None = None,
    nm: Sequence[tuple[int, int]] | None = None,
) -> CastHold:
    """The angle hold of `amm.ankle.control` on `geometry` cast in its sheath (a `ParameterError`
    without one), whatever its constitutive law: `settle_s` of heating and settling, `hold_s` of
    hold, then `cool_s` of cooling; the thermocouple read on the hottest driven wire all along.
    `settings` default to the bare hold's with the approach duty `CAST_APPROACH_DUTY`, the
    encoder-loop gain `CAST_K_ANGLE` and the watchdog armed (`cast_watchdog`). The number
    sequences `nm` (one `(n, m)` per set-point) are by default chosen on the bare twin's envelopes
    (`select_holds`): the full stroke is the wires' mechanics, and the envelope's short pulse does
    not complete the transformation in the cast."""
    from ..ankle.control import calibrate_holds, hold_calibrated, select_holds

    sheath = geometry.sheath
    if sheath is None:
        raise ParameterError(
            "invalid `geometry`: no sheath (allowed: an ankle cast in an amm.Sheath, e.g. "
            "AnkleGeometry(sheath=amm.Sheath.ecoflex_00_30()))",
            field="sheath",
            value=None,
            allowed="an amm.Sheath",
        )
    s = settings or HoldSettings(heat_duty=CAST_APPROACH_DUTY, k_angle=CAST_K_ANGLE, watchdog=cast_watchdog())
    tc = thermocouple or Thermocouple()
    plan = select_holds(geometry, setpoints_deg, loads_Nm, s, nm=nm)  # default: the bare twin's envelopes
    cal = calibrate_holds(geometry, plan, s)
    bank, wmask, cmask = plan.bank, plan.wire_masks, plan.masks
    d_wire = geometry.wire.diameter
    rows: list[NDArray[np.float64]] = []

    def record(t: float, estimate: NDArray[np.float64]) -> None:
        temp = np.where(wmask, np.asarray(bank.temperature), -np.inf)
        w = np.argmax(temp, axis=1)
        hot = temp[np.arange(temp.shape[0]), w]
        shells = np.asarray(bank.sheath_temperature)[np.arange(temp.shape[0]), w]
        read = tc.read(hot, shells, d_wire, sheath.cell_radius)
        angle = np.degrees(np.asarray(bank.angle))
        rows.append(np.stack([np.full(hot.shape, t), hot, *read, estimate, angle]))

    def on_record(loop: Any, observer: Any) -> None:
        record(loop.time, np.where(cmask, observer.estimate, -np.inf).max(axis=1))

    hold = hold_calibrated(
        geometry,
        plan,
        cal,
        hold_s=hold_s,
        settle_s=settle_s,
        settings=s,
        progress=None if progress is None else (lambda f: progress(0.9 * f)),
        on_record=on_record,
    )
    hold_end = len(rows) - 1
    wd = s.watchdog
    heat = None if wd is None else wd.heat_peak
    watchdog_peak = None if heat is None else np.where(cmask, heat, -np.inf).max(axis=1)
    t_end = hold.time[-1]
    n_cool = max(1, round(cool_s / HOLD_COOL_RECORD_S))
    nan = np.full(cmask.shape[0], np.nan)
    for i in range(n_cool):
        bank.advance(cool_s / n_cool, **geometry.law.solver(rtol=s.rtol, atol=s.atol, cooling=True))
        record(t_end + (i + 1) * cool_s / n_cool, nan)
    if progress is not None:
        progress(1.0)
    a = np.stack(rows, axis=-1)  # (fields, systems, samples)
    return CastHold(
        hold=hold,
        approach_duty=s.heat_duty,
        k_angle=s.k_angle,
        cool_s=cool_s,
        time=a[0, 0],
        wire_C=a[1],
        reading_C=a[2],
        reading_inner_C=a[3],
        reading_outer_C=a[4],
        estimate_C=a[5],
        angle_deg=a[6],
        hold_end=hold_end,
        watchdog_peak_C=watchdog_peak,
        watchdog_limit_C=None if wd is None else wd.overheat_temperature,
        bead_C=tc.bead(a[0, 0], a[2], sheath.conductivity),
        bead_tau_s=tc.time_constant(sheath.conductivity),
    )


def _load_label(setpoint: float, load: float) -> str:
    return f"{'dorsi' if setpoint > 0 else 'plantar'} {abs(setpoint):g} deg, {load:g} N m"


def hold_figure(
    bare: Any,
    cast: CastHold,
    tolerance_deg: float,
    title: str | None = None,
    label: str = "",
    more: Sequence[tuple[Any, CastHold, str]] = (),
) -> Any:
    """Fig. 13, bare beside cast (the bare `amm.ankle.control.HoldResult` of `holding`): (a) the
    angle of every hold, bare dashed, cast solid; (b) each hold's error over its hold window,
    against the +-`tolerance_deg` band. `title`: the figure's (default: the cast ankle's);
    `label` prefixes the cast's legend entries; `more`: further `(bare, cast, label)` groups drawn
    the same way (e.g. another design's holds beside the bare holds of the same cases)."""
    colours = ["#212121", "#1565c0", "#c2185b", "#2e7d32", "#ef6c00"]
    h = cast.hold
    prefix = f"{label}: " if label else ""
    groups = [(bare, cast, prefix), *((b, c, f"{x}: ") for b, c, x in more)]
    with rc_context(paper_style()):
        fig, (ax, bx) = new_figure(2, 3.8, 3.0)
        k = 0
        for b, c_hold, pre in groups:
            hh = c_hold.hold
            for i in range(hh.setpoint_deg.size):
                c = colours[k % len(colours)]
                k += 1
                ax.plot(b.time, b.angle[i], color=c, ls="--", lw=0.8)
                name = pre + _load_label(hh.setpoint_deg[i], hh.load_Nm[i])
                ax.plot(hh.time, hh.angle[i], color=c, label=name)
                ax.axhline(hh.setpoint_deg[i], color="0.6", ls=":", lw=0.6)
                wb, wc = b.window(), hh.window()
                bx.plot(b.time[wb] - b.time[wb][0], b.angle[i, wb] - b.setpoint_deg[i], color=c, ls="--",
                        lw=0.8)  # fmt: skip
                bx.plot(hh.time[wc] - hh.time[wc][0], hh.angle[i, wc] - hh.setpoint_deg[i], color=c, lw=1.0)
        ax.axvspan(h.time[-1] - h.hold_s, h.time[-1], color="0.93", zorder=0)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("output angle (deg)")
        panel_label(ax, "(a) closed loop: cast (solid), bare (dashed)")
        ax.legend(loc="center right", fontsize=6.5)
        bx.axhspan(-tolerance_deg, tolerance_deg, color="0.93", zorder=0)
        bx.axhline(0.0, color="0.6", lw=0.6)
        errors = [g.hold.angle[:, g.hold.window()] - g.hold.setpoint_deg[:, None] for _, g, _ in groups]
        worst = max(float(np.max(np.abs(e))) for e in errors)
        span = max(2.0 * tolerance_deg, 1.1 * worst)  # a hold far off its set-point stays in view
        bx.set_ylim(-span, span)
        bx.set_xlabel("time in the hold (s)")
        bx.set_ylabel("angle - set-point (deg)")
        panel_label(bx, f"(b) hold error, +-{tolerance_deg:g} deg shaded")
        default = f"Fig. 13 on the ankle cast in {paper.SDS_SILICONE} beside the bare wire"
        fig.suptitle(title or default, fontsize=9)
        fig.tight_layout()
    return fig


def hold_temperature_figure(
    bare: Any,
    cast: CastHold,
    a_f: float,
    system: int = -1,
    title: str | None = None,
    more: tuple[CastHold, str] | None = None,
) -> Any:
    """Fig. 15 of the hold, bare beside cast: (a) the bare hold's hottest driven wire; (b) the cast
    hold of `system` (default: the heaviest dorsiflexion load) and its cooling: the
    thermocouple's reading (the bead, heating orange, cooling blue), the silicone at the bead (thin
    dashed) with its band, the wire (thin grey) and the observer's estimate (dotted). `more`: a
    further cast hold and its label (e.g. another design's), drawn the same way in a panel (c)
    on its heaviest dorsiflexion load."""
    from matplotlib.lines import Line2D

    h = cast.hold
    k = int(np.argmax(np.where(h.setpoint_deg > 0, h.load_Nm, -np.inf))) if system < 0 else system
    panels = [(cast, k, "(b) cast: ")]
    if more is not None:
        mh = more[0].hold
        panels.append(
            (more[0], int(np.argmax(np.where(mh.setpoint_deg > 0, mh.load_Nm, -np.inf))), f"(c) {more[1]}: ")
        )
    with rc_context(paper_style()):
        fig, axes = new_figure(1 + len(panels), 3.6, 3.0, sharey=True)
        ax = axes[0]
        ax.plot(bare.time, bare.temperature[k], color=HEATING, lw=1.4)
        panel_label(ax, f"(a) bare: {_load_label(bare.setpoint_deg[k], bare.load_Nm[k])}")
        top = float(np.max(bare.temperature[k]))
        for bx, (c, j, name) in zip(axes[1:], panels, strict=True):
            t_heat = float(c.time[c.hold_end])
            bx.fill_between(c.time, c.reading_outer_C[j], c.reading_inner_C[j], color="0.88", lw=0)
            bx.plot(c.time, c.wire_C[j], color="0.35", lw=0.7)
            bx.plot(c.time, c.estimate_C[j], color="0.1", ls=":", lw=0.9)
            _heat_cool(bx, c.time, c.reading_C[j], t_heat, lw=0.8, ls="--")
            if c.bead_C is not None:
                _heat_cool(bx, c.time, c.bead_C[j], t_heat, lw=1.6)
            ch = c.hold
            panel_label(bx, f"{name}{_load_label(ch.setpoint_deg[j], ch.load_Nm[j])}, then cooling")
            top = max(top, float(np.max(c.wire_C[j])))
        for x in axes:
            x.axhline(a_f, color=LIMIT, ls="--", lw=1.0)
            x.set_xlabel("time (s)")
        ax.set_ylabel(f"temperature ({DEG_C})")
        ax.set_ylim(15.0, 1.15 * top)
        axes[1].legend(
            handles=[
                Line2D([], [], color=HEATING, lw=1.6, label="thermocouple (bead), hold"),
                Line2D([], [], color=COOLING, lw=1.6, label="thermocouple (bead), cooling"),
                Line2D([], [], color=HEATING, lw=0.8, ls="--", label="silicone at the bead"),
                Line2D([], [], color="0.88", lw=6, label="its bead's span"),
                Line2D([], [], color="0.35", lw=0.7, label="wire"),
                Line2D([], [], color="0.1", ls=":", lw=0.9, label="observer's estimate"),
                Line2D([], [], color=LIMIT, ls="--", label=f"$A_f$ = {a_f:g} {DEG_C}"),
            ],
            loc="lower center",
            fontsize=6.5,
        )
        fig.suptitle(title or "Fig. 15: temperature in the hold (PD, eq. 9), bare beside cast", fontsize=9)
        fig.tight_layout()
    return fig
