"""The bionic-ankle experiments of the paper (sections 4.2-4.5) as functions.

Each returns a result object with the data, `figure()` (matplotlib, paper-style axes and legend)
and `to_dict()` (plain numbers for `results.json`):

- `table1`: output angle against the number of driven SDSs, both directions (Table 1, Fig. 7);
- `torque`: explosive (40 V, 50 ms) and non-explosive (14 V, 300 ms) blocked-joint torque against
  `n` (Fig. 8), with the arithmetic of what the published explosive torques imply;
- `holding`: angles held for 10 s under 0, 0.15 and 0.3 N m with the outer angle loop (Fig. 13)
  and the wire temperature during the hold (Fig. 15);
- `table2`: range of motion and torque beside the other joints of Table 2.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from matplotlib import rc_context
from numpy.typing import NDArray

from .. import paper
from ..ankle.control import HoldResult, HoldSettings, hold_angles
from ..ankle.geometry import AnkleGeometry
from ..ankle.joint import Pulse, PulseResult, pulse_response
from .style import DEG_C, LIMIT, M_COLOURS, OURS, PAPER, new_figure, paper_style

Progress = Callable[[float], None] | None

#: Tensile strength of NiTi wire, Pa: the typical vendor and handbook range (Dynalloy's Flexinol
#: data sheet; ASM handbook, Shape Memory Alloys) is 1.0-1.9 GPa.
NITI_TENSILE_STRENGTH_RANGE = (1.0e9, 1.9e9)
#: The one used in the explosive-torque arithmetic: the upper end, to be generous to the paper.
NITI_TENSILE_STRENGTH = NITI_TENSILE_STRENGTH_RANGE[1]
#: A held angle counts as held while it stays within this of its set-point, deg (our criterion
#: for the paper's "stable holding" of section 4.4).
HOLD_TOLERANCE_DEG = 1.0
#: The hottest driven wire should stay below `A_f` plus this, K (ours: the limit drawn in Fig. 15).
OVERHEAT_MARGIN_K = 15.0


#: The figure helpers live in `amm.experiments.style` (one look for every figure).
_figure = new_figure


def drive_label(voltage: float, heat_s: float) -> str:
    """A heating pulse as the paper writes it, e.g. "14 V / 300 ms"."""
    return f"{voltage:g} V / {heat_s * 1e3:.0f} ms"


# ----------------------------------------------------------------------------- Table 1, Fig. 7
@dataclass
class Table1Result:
    """Peak angles (deg, positive) for m = 1..4 driven SDSs (n = 4 sets each, 14 V, 300 ms).

    `dorsiflexion_deg[i]` / `plantarflexion_deg[i]` for `sds[i]`; `trace` holds the time series
    (rows: m = 1..4 dorsiflexion, then m = 1..4 plantarflexion). `no_gravity_deg`: the same
    pulses with the foot plate's gravity switched off (then both directions are equal), which
    isolates what gravity does to the two directions."""

    geometry: AnkleGeometry
    sds: list[int]
    dorsiflexion_deg: NDArray[np.float64]
    plantarflexion_deg: NDArray[np.float64]
    trace: PulseResult
    no_gravity_deg: NDArray[np.float64] | None = None

    @property
    def simulation_deg(self) -> NDArray[np.float64]:
        """Our simulated angle in the sense of Table 1's simulation column (dorsiflexion)."""
        return self.dorsiflexion_deg

    def gravity_asymmetry(self) -> dict[str, Any]:
        """What the foot plate's gravity does to the two directions, simulated and by hand.

        The plate's weight is carried at rest by the dorsiflexion tendon (the joint rests at
        theta = 0), so to first order it is balanced in both directions; what is left is that
        its moment `G cos(theta)` falls as the plate turns either way. With tendons of stiffness
        `k_t` on a moment arm `r` the static balance gives a contraction `X = 2 r theta -+
        G (1 - cos theta) / (r k_t)` (dorsi -, plantar +), so at the same contraction
        `theta_d - theta_p = G (1 - cos theta) / (r^2 k_t)`. The dorsiflexion AMM also carries
        `G / r` more tension, which costs it only the elastic difference of its strands."""
        g = self.geometry
        theta = np.radians(0.5 * (self.dorsiflexion_deg + self.plantarflexion_deg))
        by_hand = np.degrees(
            g.gravity_torque * (1.0 - np.cos(theta)) / (g.moment_arm**2 * g.free_tendon_stiffness)
        )
        w = g.wire
        area = np.pi * w.diameter**2 / 4
        extra_n = g.gravity_torque / g.moment_arm
        per_strand = extra_n / (4 * g.strands)  # n = 4 sets of `strands` strands
        elastic_mm = per_strand * w.length * (1 / w.e_m - 1 / w.e_a) / area * 1e3
        return {
            "gravity_torque_Nm": g.gravity_torque,
            "simulated_difference_deg": (self.dorsiflexion_deg - self.plantarflexion_deg).tolist(),
            "second_order_difference_deg": by_hand.tolist(),
            "extra_tension_dorsi_N": extra_n,
            "extra_force_per_strand_N": per_strand,
            "elastic_cost_per_sds_mm": elastic_mm,
            "no_gravity_deg": None if self.no_gravity_deg is None else self.no_gravity_deg.tolist(),
        }

    def figure(self) -> Any:
        """Fig. 7: (a) the ankle angle over a 300 ms pulse and the cooling, m = 1..4, both ways;
        (b) Table 1: the peak angles against m, ours beside the paper's simulation and
        measurements."""
        from matplotlib.lines import Line2D

        with rc_context(paper_style()):
            fig, (ax, bx) = new_figure(2, 3.6, 3.0, gridspec_kw={"width_ratios": [1.35, 1.0]})
            k = len(self.sds)
            t = self.trace.time
            for i, m in enumerate(self.sds):
                c = M_COLOURS[i % len(M_COLOURS)]
                ax.plot(t, np.degrees(self.trace.angle[i]), color=c, label=f"m = {m}")
                ax.plot(t, np.degrees(self.trace.angle[k + i]), color=c, ls="--")
            ax.axhline(0.0, color="0.6", lw=0.6)
            ax.set_xlabel("time (s)")
            ax.set_ylabel("output angle (deg)")
            ax.set_title(
                f"(a) {paper.TABLE1_VOLTAGE_V:g} V for {paper.TABLE1_HEAT_S * 1e3:.0f} ms, then cooling",
                loc="left",
            )
            lim = 1.25 * float(max(np.max(self.dorsiflexion_deg), np.max(self.plantarflexion_deg)))
            ax.set_ylim(-lim, lim)
            handles = [
                Line2D([], [], color=M_COLOURS[i % len(M_COLOURS)], label=f"m = {m}")
                for i, m in enumerate(self.sds)
            ]
            handles += [
                Line2D([], [], color="0.55", label="dorsiflexion (+)"),
                Line2D([], [], color="0.55", ls="--", label="plantarflexion (-)"),
            ]
            ax.legend(handles=handles, loc="upper right", ncol=3, fontsize=7, columnspacing=1.0)
            ms = np.asarray(self.sds, dtype=float)
            mk = {"ms": 7, "mfc": "none", "ls": "none", "color": PAPER}
            bx.plot(ms, paper.TABLE1_SIMULATION_DEG, "s", label="paper: simulation", **mk)
            bx.plot(ms, paper.TABLE1_DORSIFLEXION_DEG, "^", label="paper: dorsiflexion", **mk)
            bx.plot(ms, paper.TABLE1_PLANTARFLEXION_DEG, "v", label="paper: plantarflexion", **mk)
            bx.plot(ms, self.dorsiflexion_deg, "^-", ms=4, color=OURS, label="amm: dorsiflexion")
            bx.plot(ms, self.plantarflexion_deg, "v--", ms=4, color=OURS, label="amm: plantarflexion")
            if self.no_gravity_deg is not None:
                bx.plot(ms, self.no_gravity_deg, ":", color="0.3", label="amm: no foot-plate gravity")
            bx.set_xticks(ms)
            bx.set_xlim(0.6, ms[-1] + 0.4)
            bx.set_ylim(0.0, 1.45 * float(np.max(paper.TABLE1_SIMULATION_DEG)))
            bx.set_xlabel("driven SDSs m")
            bx.set_ylabel("peak angle (deg)")
            bx.set_title("(b) Table 1 (n = 4 sets per SDS)", loc="left")
            bx.legend(loc="upper left", fontsize=6.5, handlelength=1.8, labelspacing=0.3)
            fig.suptitle("Fig. 7: angle of the ankle driven by m SDSs", fontsize=9)
            fig.tight_layout()
        return fig

    def to_dict(self) -> dict[str, Any]:
        """Plain numbers."""
        return {
            "sds": self.sds,
            "dorsiflexion_deg": self.dorsiflexion_deg.tolist(),
            "plantarflexion_deg": self.plantarflexion_deg.tolist(),
            "peak_temperature_C": self.trace.peak_temperature.tolist(),
            "end_angle_deg": np.degrees(self.trace.angle[:, -1]).tolist(),
            "moment_arm_m": self.geometry.moment_arm,
            "gravity": self.gravity_asymmetry(),
        }


def table1(
    geometry: AnkleGeometry | None = None,
    *,
    sds: Sequence[int] = paper.TABLE1_SDS,
    n: int = paper.AMM_CHANNELS,
    cool_s: float = paper.TABLE1_COOL_S,
    quick: bool = False,
    gravity_check: bool = True,
    progress: Progress = None,
) -> Table1Result:
    """Table 1 / Fig. 7: one 14 V, 300 ms pulse on `n` sets of `m` SDSs, then `cool_s` of cooling,
    for every `m` in `sds` and both directions, as one bank. `quick` shortens the cooling to 2 s
    (the peak angle is reached within about 1 s). `gravity_check` repeats the dorsiflexion
    pulses without the foot plate's gravity (`Table1Result.no_gravity_deg`)."""
    g = geometry or AnkleGeometry()
    sds = list(sds)
    cases = [Pulse(n, m, d, paper.TABLE1_VOLTAGE_V, paper.TABLE1_HEAT_S) for d in (0, 1) for m in sds]
    res = pulse_response(g, cases, cool_s=2.0 if quick else cool_s, cool_record=0.02, progress=progress)
    peaks = res.peak_angle_deg()
    k = len(sds)
    flat = None
    if gravity_check:
        flat = pulse_response(g.replace(gravity_torque=0.0), cases[:k], cool_s=1.0, cool_record=0.05)
        flat_peaks = flat.peak_angle_deg()
    return Table1Result(g, sds, peaks[:k], peaks[k:], res, None if flat is None else flat_peaks)


# ----------------------------------------------------------------------------- Fig. 8
@dataclass
class TorqueResult:
    """Blocked-joint torques (N m) against `n` for the explosive and non-explosive drives, the
    sensitivity of both to the line stiffness, and the arithmetic of the published numbers."""

    geometry: AnkleGeometry
    n: list[int]
    m: int
    explosive_Nm: NDArray[np.float64]
    non_explosive_Nm: NDArray[np.float64]
    peak_temperature_explosive: NDArray[np.float64]
    peak_temperature_non_explosive: NDArray[np.float64]
    plastic_strain_explosive: NDArray[np.float64]
    plastic_strain_non_explosive: NDArray[np.float64]
    trace: PulseResult
    sensitivity: dict[float, tuple[list[float], list[float]]] = field(default_factory=dict)

    def implied(self) -> list[dict[str, float]]:
        """What the paper's explosive torques imply at our moment arm: chain force, force and
        stress per loaded wire (2 strands per set, SDSs in series share the force), and the
        moment arm the wires would need at the tensile strength."""
        a = self.geometry.wire.diameter**2 * np.pi / 4
        out = []
        for n, tq in zip(paper.TORQUE_N, paper.EXPLOSIVE_TORQUE_NM, strict=True):
            wires = n * self.geometry.strands
            f = tq / self.geometry.moment_arm
            out.append(
                {
                    "n": n,
                    "torque_Nm": tq,
                    "chain_force_N": f,
                    "wires": wires,
                    "force_per_wire_N": f / wires,
                    "stress_per_wire_GPa": f / wires / a / 1e9,
                    "moment_arm_needed_at_uts_mm": tq / (wires * NITI_TENSILE_STRENGTH * a) * 1e3,
                    "moment_arm_needed_at_bearing_mm": tq / (wires * paper.BEARING_CAPACITY_N) * 1e3,
                }
            )
        return out

    def figure(self) -> Any:
        """Fig. 8: (a) explosive and (b) non-explosive torque against n, ours beside the paper's."""
        with rc_context(paper_style()):
            fig, axes = _figure(2, 3.3, 2.8)
            x = np.asarray(self.n, dtype=float)
            for ax, ours, ref, title in (
                (
                    axes[0],
                    self.explosive_Nm,
                    paper.EXPLOSIVE_TORQUE_NM,
                    f"(a) explosive, {drive_label(paper.EXPLOSIVE_VOLTAGE_V, paper.EXPLOSIVE_HEAT_S)}",
                ),
                (
                    axes[1],
                    self.non_explosive_Nm,
                    paper.NON_EXPLOSIVE_TORQUE_NM,
                    "(b) non-explosive, "
                    + drive_label(paper.NON_EXPLOSIVE_VOLTAGE_V, paper.NON_EXPLOSIVE_HEAT_S),
                ),
            ):
                ax.bar(x - 0.2, ref, width=0.4, color="0.7", label="paper (measured)")
                ax.bar(x + 0.2, ours, width=0.4, color="#1565c0", label="amm (simulated)")
                ax.set_xticks(x)
                ax.set_xlabel("wire sets n")
                ax.set_ylabel("output torque (N m)")
                ax.set_title(title)
                ax.legend(loc="upper left")
            fig.tight_layout()
        return fig

    def to_dict(self) -> dict[str, Any]:
        """Plain numbers."""
        return {
            "n": self.n,
            "m": self.m,
            "explosive_Nm": self.explosive_Nm.tolist(),
            "non_explosive_Nm": self.non_explosive_Nm.tolist(),
            "peak_temperature_explosive_C": self.peak_temperature_explosive.tolist(),
            "peak_temperature_non_explosive_C": self.peak_temperature_non_explosive.tolist(),
            "plastic_strain_explosive": self.plastic_strain_explosive.tolist(),
            "plastic_strain_non_explosive": self.plastic_strain_non_explosive.tolist(),
            "line_stiffness_N_per_m": self.geometry.line_stiffness,
            "sensitivity": {
                str(k): {"explosive_Nm": v[0], "non_explosive_Nm": v[1]} for k, v in self.sensitivity.items()
            },
            "implied_by_paper": self.implied(),
        }


def _torque_run(
    g: AnkleGeometry, n_values: list[int], m: int, progress: Progress, cool_s: float = 0.5
) -> PulseResult:
    cases = [Pulse(n, m, 0, paper.EXPLOSIVE_VOLTAGE_V, paper.EXPLOSIVE_HEAT_S) for n in n_values]
    cases += [Pulse(n, m, 0, paper.NON_EXPLOSIVE_VOLTAGE_V, paper.NON_EXPLOSIVE_HEAT_S) for n in n_values]
    return pulse_response(
        g, cases, blocked=True, cool_s=cool_s, heat_record=1e-3, cool_record=1e-2, progress=progress
    )


def torque(
    geometry: AnkleGeometry | None = None,
    *,
    n: Sequence[int] = paper.TORQUE_N,
    m: int = paper.AMM_SDS,
    sensitivity: Sequence[float] = (5.0e3, 2.0e4),
    quick: bool = False,
    cool_s: float = 0.5,
    progress: Progress = None,
) -> TorqueResult:
    """Fig. 8: the joint is held by the torque sensor; `n` sets of `m` SDSs of the dorsiflexion
    AMM are heated at 40 V for 50 ms (explosive) or 14 V for 300 ms (non-explosive), one bank of
    `2 len(n)` ankles; the torque is the peak sensor reading. `sensitivity`: the same at other
    line stiffnesses (skipped when `quick`). The peak is read over the heating and `cool_s` s of
    cooling after it."""
    g = geometry or AnkleGeometry()
    nv = list(n)
    res = _torque_run(g, nv, m, progress, cool_s)
    peaks = res.peak_torque()
    k = len(nv)
    sens: dict[float, tuple[list[float], list[float]]] = {}
    if not quick:
        for ks in sensitivity:
            p = _torque_run(g.replace(line_stiffness=float(ks)), nv, m, None, cool_s).peak_torque()
            sens[float(ks)] = (p[:k].tolist(), p[k:].tolist())
    return TorqueResult(
        geometry=g,
        n=nv,
        m=m,
        explosive_Nm=peaks[:k],
        non_explosive_Nm=peaks[k:],
        peak_temperature_explosive=res.peak_temperature[:k],
        peak_temperature_non_explosive=res.peak_temperature[k:],
        plastic_strain_explosive=res.plastic_strain[:k],
        plastic_strain_non_explosive=res.plastic_strain[k:],
        trace=res,
        sensitivity=sens,
    )


# ----------------------------------------------------------------------------- Fig. 13, Fig. 15
@dataclass
class HoldingResult:
    """Fig. 13 and Fig. 15: set-points held for `hold_s` under each load with the outer angle
    loop, and the open-loop check that a heavier load gives a smaller angle at the same drive."""

    geometry: AnkleGeometry
    hold: HoldResult
    same_drive_loads_Nm: list[float]
    same_drive_angle_deg: NDArray[np.float64]
    same_drive_nm: tuple[int, int]
    same_drive: PulseResult | None = None
    noisy: HoldResult | None = None
    noise_V: float = 0.0
    same_drive_heat_s: float = 0.12

    def figure(self) -> Any:
        """Fig. 13: (a) the same open-loop drive under each load (heavier load, smaller angle);
        (b) the set-points held with the outer angle loop, one line per load (and direction);
        (c) the error of every hold over its hold window, against the +-1 deg band."""
        h = self.hold
        colors = ["#212121", "#1565c0", "#c2185b", "#2e7d32", "#ef6c00"]
        load_colour = {lo: colors[i % len(colors)] for i, lo in enumerate(self.same_drive_loads_Nm)}
        with rc_context(paper_style()):
            fig, (ax0, ax, ax2) = new_figure(3, 3.3, 3.0)
            if self.same_drive is not None:
                sd = self.same_drive
                for i, lo in enumerate(self.same_drive_loads_Nm):
                    ax0.plot(sd.time, np.degrees(sd.angle[i]), color=load_colour[lo], label=f"{lo:g} N m")
            n, m = self.same_drive_nm
            ax0.set_xlabel("time (s)")
            ax0.set_ylabel("output angle (deg)")
            heat_ms = self.same_drive_heat_s * 1e3
            ax0.set_title(
                f"(a) open loop, (n, m) = ({n}, {m}), {paper.TABLE1_VOLTAGE_V:g} V / {heat_ms:.0f} ms",
                loc="left",
            )
            ax0.legend(loc="lower right", title="load", title_fontsize=8)
            w = h.window()
            for i in range(h.setpoint_deg.size):
                way = "dorsi" if h.setpoint_deg[i] > 0 else "plantar"
                c = load_colour.get(float(h.load_Nm[i]), colors[i % len(colors)])
                if h.setpoint_deg[i] < 0:
                    c = "#2e7d32"
                label = f"{way}, {h.load_Nm[i]:g} N m: (n, m) = ({h.n[i]}, {h.m[i]})"
                ax.plot(h.time, h.angle[i], color=c, label=label)
                ax.axhline(h.setpoint_deg[i], color="0.6", ls=":", lw=0.8)
                ax2.plot(h.time[w] - h.time[w][0], h.angle[i, w] - h.setpoint_deg[i], color=c, lw=0.9)
            ax.axvspan(h.time[-1] - h.hold_s, h.time[-1], color="0.93", zorder=0)
            ax.set_xlabel("time (s)")
            ax.set_ylabel("output angle (deg)")
            ax.set_title(f"(b) closed loop (Fig. 11), shaded: {h.hold_s:g} s hold", loc="left")
            ax.legend(loc="center right", fontsize=7)
            tol = HOLD_TOLERANCE_DEG
            ax2.axhspan(-tol, tol, color="0.93", zorder=0, label=f"+-{tol:g} deg")
            ax2.axhline(0.0, color="0.6", lw=0.6)
            ax2.set_ylim(-1.6, 1.6)
            ax2.set_xlabel("time in the hold (s)")
            ax2.set_ylabel("angle - set-point (deg)")
            ax2.set_title("(c) hold error (true angle)", loc="left")
            ax2.legend(loc="upper right", fontsize=7)
            loads = ", ".join(f"{lo:g}" for lo in self.same_drive_loads_Nm[:-1])
            loads += f" and {self.same_drive_loads_Nm[-1]:g}"
            fig.suptitle(f"Fig. 13: output angle of the ankle under {loads} N m", fontsize=9)
            fig.tight_layout()
        return fig

    def temperature_figure(self) -> Any:
        """Fig. 15: the hottest driven wire during the holds, with A_f dashed."""
        h = self.hold
        a_f = self.geometry.wire.a_f
        with rc_context(paper_style()):
            fig, (ax,) = _figure(1, 4.6, 3.2)
            colors = ["#212121", "#1565c0", "#c2185b", "#2e7d32", "#ef6c00"]
            for i in range(h.setpoint_deg.size):
                ax.plot(
                    h.time,
                    h.temperature[i],
                    color=colors[i % len(colors)],
                    label=f"{h.setpoint_deg[i]:+g} deg, {h.load_Nm[i]:g} N m",
                )
            ax.axhline(a_f, color=LIMIT, ls="--", lw=1.0, label=f"$A_f$ = {a_f:g} {DEG_C}")
            ax.axhline(
                a_f + OVERHEAT_MARGIN_K,
                color=LIMIT,
                ls=":",
                lw=0.8,
                label=f"$A_f$ + {OVERHEAT_MARGIN_K:g} {DEG_C}",
            )
            ax.set_ylim(top=max(a_f + 22.0, float(np.max(h.temperature)) + 5.0))
            ax.set_xlabel("time (s)")
            ax.set_ylabel(f"hottest driven wire ({DEG_C})")
            ax.set_title("Fig. 15: temperature during holding (PD, eq. 9)")
            ax.legend(loc="lower right", fontsize=7)
            fig.tight_layout()
        return fig

    def to_dict(self) -> dict[str, Any]:
        """Plain numbers."""
        h = self.hold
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
            "v_min_V": h.v_min.tolist(),
            "v_max_V": h.v_max.tolist(),
            "eps_c_final": h.eps_c[:, -1].tolist(),
            "watchdog_breaches": len(h.breaches),
            "noise_V": self.noise_V,
            "noisy_hold_error_deg": None if self.noisy is None else self.noisy.hold_error_deg().tolist(),
            "noisy_peak_temperature_C": None if self.noisy is None else self.noisy.peak_temperature.tolist(),
            "same_drive": {
                "n": self.same_drive_nm[0],
                "m": self.same_drive_nm[1],
                "loads_Nm": self.same_drive_loads_Nm,
                "angle_deg": self.same_drive_angle_deg.tolist(),
                "heat_s": self.same_drive_heat_s,
            },
        }


def holding(
    geometry: AnkleGeometry | None = None,
    *,
    setpoint_deg: float = 20.0,
    loads: Sequence[float] = paper.HOLD_LOADS_NM,
    plantarflexion: bool = True,
    hold_s: float = paper.HOLD_S,
    settings: HoldSettings | None = None,
    same_drive_nm: tuple[int, int] = (4, 4),
    same_drive_heat_s: float = 0.12,
    noise_V: float = 0.0,
    quick: bool = False,
    progress: Progress = None,
) -> HoldingResult:
    """Fig. 13 / Fig. 15: hold `setpoint_deg` of dorsiflexion for `hold_s` under each load (and,
    with `plantarflexion`, the same angle of plantarflexion without load: the joint is
    bidirectional), all in one bank. `quick` holds 2 s. The same-drive check heats
    `same_drive_nm` at 14 V for `same_drive_heat_s` under each load, open loop: a pulse short
    enough that the transformation is incomplete, so the load's stress (which raises the
    transformation temperatures by `sigma / C_A`) leaves more martensite and a smaller angle.
    `noise_V` > 0 repeats the holds with that ADC noise (V rms at the sampling resistor)."""
    g = geometry or AnkleGeometry()
    sp = [setpoint_deg] * len(loads)
    ld = list(loads)
    if plantarflexion:
        sp.append(-setpoint_deg)
        ld.append(0.0)
    hold = hold_angles(g, sp, ld, hold_s=2.0 if quick else hold_s, settings=settings, progress=progress)
    n, m = same_drive_nm
    lmax = max(abs(x) for x in loads) or 1.0
    cases = [Pulse(n, m, 0, paper.TABLE1_VOLTAGE_V, same_drive_heat_s) for _ in loads]
    same = pulse_response(g, cases, cool_s=1.2, load_torque=lmax, load_scale=np.asarray(loads) / lmax)
    noisy = None
    if noise_V > 0:
        base = settings or HoldSettings()
        ns = replace(base, sensor=replace(base.sensor, noise=noise_V, seed=1))
        noisy = hold_angles(g, sp, ld, hold_s=2.0 if quick else hold_s, settings=ns)
    return HoldingResult(
        g, hold, list(loads), same.peak_angle_deg(), (n, m), same, noisy, noise_V, same_drive_heat_s
    )


# ----------------------------------------------------------------------------- Table 2
@dataclass
class Table2Result:
    """Table 2: this joint's range of motion (largest dorsiflexion + plantarflexion, deg) and
    largest non-explosive torque (N m) beside the other joints of the paper's comparison."""

    max_output_angle_deg: float
    dorsiflexion_deg: float
    plantarflexion_deg: float
    max_output_torque_Nm: float
    bidirectional: bool

    def rows(self) -> list[tuple[str, str, str, str, str]]:
        """Table rows: model, driving mode, bidirectional, max angle, max torque."""
        out = [
            (name, mode, "Yes" if bi else "No", f"{ang:g} deg", "-" if tq is None else f"{tq:g} N m")
            for name, mode, bi, ang, tq in paper.TABLE2_OTHERS
        ]
        out.append(
            (
                "This paper",
                "SMA",
                "Yes",
                f"{paper.MAX_OUTPUT_ANGLE_DEG:g} deg",
                f"{paper.MAX_OUTPUT_TORQUE_NM:g} N m",
            )
        )
        out.append(
            (
                "amm (simulated)",
                "SMA",
                "Yes" if self.bidirectional else "No",
                f"{self.max_output_angle_deg:.1f} deg",
                f"{self.max_output_torque_Nm:.2f} N m",
            )
        )
        return out

    def to_dict(self) -> dict[str, Any]:
        """Plain numbers."""
        return {
            "max_output_angle_deg": self.max_output_angle_deg,
            "dorsiflexion_deg": self.dorsiflexion_deg,
            "plantarflexion_deg": self.plantarflexion_deg,
            "max_output_torque_Nm": self.max_output_torque_Nm,
            "bidirectional": self.bidirectional,
        }


def table2(t1: Table1Result, tq: TorqueResult, hold: HoldingResult | None = None) -> Table2Result:
    """Table 2 from the other experiments: range of motion from Table 1's 4-SDS angles both ways,
    torque from Fig. 8's non-explosive n = 4, bidirectional when both directions moved (and,
    given `hold`, were held)."""
    d, p = float(np.max(t1.dorsiflexion_deg)), float(np.max(t1.plantarflexion_deg))
    bi = d > 1.0 and p > 1.0
    if hold is not None:
        bi = bi and bool(np.any(hold.hold.setpoint_deg > 0)) and bool(np.any(hold.hold.setpoint_deg < 0))
    return Table2Result(d + p, d, p, float(np.max(tq.non_explosive_Nm)), bi)
