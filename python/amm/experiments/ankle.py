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
from numpy.typing import NDArray

from .. import paper
from ..ankle.control import HoldResult, HoldSettings, hold_angles
from ..ankle.geometry import AnkleGeometry
from ..ankle.joint import Pulse, PulseResult, pulse_response

Progress = Callable[[float], None] | None

#: Tensile strength of NiTi wire used in the explosive-torque arithmetic, Pa (typical vendor and
#: handbook range 1.0-1.9 GPa; the upper end is used, to be generous to the published numbers).
NITI_TENSILE_STRENGTH = 1.9e9


def paper_style() -> Any:
    """Matplotlib rc settings for paper-like figures (serif, inward ticks, frameless legends)."""
    return {
        "font.family": "serif",
        "font.size": 9,
        "axes.labelsize": 9,
        "axes.titlesize": 9,
        "legend.fontsize": 8,
        "legend.frameon": False,
        "xtick.direction": "in",
        "ytick.direction": "in",
        "xtick.top": True,
        "ytick.right": True,
        "lines.linewidth": 1.2,
        "savefig.dpi": 150,
    }


def _figure(ncols: int = 1, width: float = 3.5, height: float = 2.8) -> tuple[Any, Any]:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    with plt.rc_context(paper_style()):
        fig, axes = plt.subplots(1, ncols, figsize=(width * ncols, height), squeeze=False)
    return fig, axes[0]


def _rel(ours: float, ref: float) -> float:
    return (ours - ref) / ref if ref != 0 else float("nan")


# ----------------------------------------------------------------------------- Table 1, Fig. 7
@dataclass
class Table1Result:
    """Peak angles (deg, positive) for m = 1..4 driven SDSs (n = 4 sets each, 14 V, 300 ms).

    `dorsiflexion_deg[i]` / `plantarflexion_deg[i]` for `sds[i]`; `trace` holds the time series
    (rows: m = 1..4 dorsiflexion, then m = 1..4 plantarflexion)."""

    geometry: AnkleGeometry
    sds: list[int]
    dorsiflexion_deg: NDArray[np.float64]
    plantarflexion_deg: NDArray[np.float64]
    trace: PulseResult

    @property
    def simulation_deg(self) -> NDArray[np.float64]:
        """Our simulated angle in the sense of Table 1's simulation column (dorsiflexion)."""
        return self.dorsiflexion_deg

    def figure(self) -> Any:
        """Fig. 7: the ankle angle over a 300 ms pulse and the cooling, m = 1..4, both ways."""
        import matplotlib.pyplot as plt

        with plt.rc_context(paper_style()):
            fig, (ax,) = _figure(1, 4.6, 3.2)
            colors = ["#c2185b", "#1565c0", "#2e7d32", "#212121"]
            k = len(self.sds)
            t = self.trace.time
            for i, m in enumerate(self.sds):
                ax.plot(t, np.degrees(self.trace.angle[i]), color=colors[i % 4], label=f"m = {m}")
                ax.plot(t, np.degrees(self.trace.angle[k + i]), color=colors[i % 4], ls="--")
            ax.axhline(0.0, color="0.6", lw=0.6)
            ax.set_xlabel("time (s)")
            ax.set_ylabel("angle (deg)  [+ dorsiflexion, - plantarflexion]")
            ax.set_title("Fig. 7: ankle angle, m driven SDSs (14 V, 300 ms heat)")
            ax.legend(loc="upper right", ncol=2)
            fig.tight_layout()
        return fig

    def to_dict(self) -> dict[str, Any]:
        """Plain numbers."""
        return {
            "sds": self.sds,
            "dorsiflexion_deg": self.dorsiflexion_deg.tolist(),
            "plantarflexion_deg": self.plantarflexion_deg.tolist(),
            "peak_temperature_C": self.trace.peak_temperature.tolist(),
            "moment_arm_m": self.geometry.moment_arm,
        }


def table1(
    geometry: AnkleGeometry | None = None,
    *,
    sds: Sequence[int] = paper.TABLE1_SDS,
    n: int = 4,
    cool_s: float = paper.TABLE1_COOL_S,
    quick: bool = False,
    progress: Progress = None,
) -> Table1Result:
    """Table 1 / Fig. 7: one 14 V, 300 ms pulse on `n` sets of `m` SDSs, then `cool_s` of cooling,
    for every `m` in `sds` and both directions, as one bank. `quick` shortens the cooling to 2 s
    (the peak angle is reached within about 1 s)."""
    g = geometry or AnkleGeometry()
    sds = list(sds)
    cases = [Pulse(n, m, d, paper.TABLE1_VOLTAGE_V, paper.TABLE1_HEAT_S) for d in (0, 1) for m in sds]
    res = pulse_response(g, cases, cool_s=2.0 if quick else cool_s, cool_record=0.02, progress=progress)
    peaks = res.peak_angle_deg()
    k = len(sds)
    return Table1Result(g, sds, peaks[:k], peaks[k:], res)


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
        import matplotlib.pyplot as plt

        with plt.rc_context(paper_style()):
            fig, axes = _figure(2, 3.3, 2.8)
            x = np.asarray(self.n, dtype=float)
            for ax, ours, ref, title in (
                (axes[0], self.explosive_Nm, paper.EXPLOSIVE_TORQUE_NM, "(a) explosive, 40 V / 50 ms"),
                (
                    axes[1],
                    self.non_explosive_Nm,
                    paper.NON_EXPLOSIVE_TORQUE_NM,
                    "(b) non-explosive, 14 V / 300 ms",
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


def _torque_run(g: AnkleGeometry, n_values: list[int], m: int, progress: Progress) -> PulseResult:
    cases = [Pulse(n, m, 0, paper.EXPLOSIVE_VOLTAGE_V, paper.EXPLOSIVE_HEAT_S) for n in n_values]
    cases += [Pulse(n, m, 0, paper.NON_EXPLOSIVE_VOLTAGE_V, paper.NON_EXPLOSIVE_HEAT_S) for n in n_values]
    return pulse_response(
        g, cases, blocked=True, cool_s=0.5, heat_record=1e-3, cool_record=1e-2, progress=progress
    )


def torque(
    geometry: AnkleGeometry | None = None,
    *,
    n: Sequence[int] = paper.TORQUE_N,
    m: int = 4,
    sensitivity: Sequence[float] = (5.0e3, 2.0e4),
    quick: bool = False,
    progress: Progress = None,
) -> TorqueResult:
    """Fig. 8: the joint is held by the torque sensor; `n` sets of `m` SDSs of the dorsiflexion
    AMM are heated at 40 V for 50 ms (explosive) or 14 V for 300 ms (non-explosive), one bank of
    `2 len(n)` ankles; the torque is the peak sensor reading. `sensitivity`: the same at other
    line stiffnesses (skipped when `quick`)."""
    g = geometry or AnkleGeometry()
    nv = list(n)
    res = _torque_run(g, nv, m, progress)
    peaks = res.peak_torque()
    k = len(nv)
    sens: dict[float, tuple[list[float], list[float]]] = {}
    if not quick:
        for ks in sensitivity:
            p = _torque_run(g.replace(line_stiffness=float(ks)), nv, m, None).peak_torque()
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
        (b) the set-points held with the outer angle loop, one line per load (and direction)."""
        import matplotlib.pyplot as plt

        h = self.hold
        with plt.rc_context(paper_style()):
            fig, (ax0, ax) = _figure(2, 4.2, 3.2)
            if self.same_drive is not None:
                sd = self.same_drive
                for i, lo in enumerate(self.same_drive_loads_Nm):
                    ax0.plot(sd.time, np.degrees(sd.angle[i]), label=f"{lo:g} N m")
            n, m = self.same_drive_nm
            ax0.set_xlabel("time (s)")
            ax0.set_ylabel("output angle (deg)")
            ax0.set_title(
                f"(a) same drive, (n, m) = ({n}, {m}), 14 V / {self.same_drive_heat_s * 1e3:.0f} ms"
            )
            ax0.legend(loc="lower right")
            colors = ["#212121", "#1565c0", "#c2185b", "#2e7d32", "#ef6c00"]
            for i in range(h.setpoint_deg.size):
                way = "dorsi" if h.setpoint_deg[i] > 0 else "plantar"
                label = f"{way}, {h.load_Nm[i]:g} N m, (n, m) = ({h.n[i]}, {h.m[i]})"
                ax.plot(h.time, h.angle[i], color=colors[i % len(colors)], label=label)
                ax.axhline(h.setpoint_deg[i], color=colors[i % len(colors)], ls=":", lw=0.8)
            ax.axvspan(h.time[-1] - h.hold_s, h.time[-1], color="0.93", zorder=0)
            ax.set_xlabel("time (s)")
            ax.set_ylabel("output angle (deg)")
            ax.set_title(f"(b) held {h.hold_s:g} s with the outer loop (shaded: hold window)")
            fig.suptitle("Fig. 13: output angle under 0, 0.15 and 0.3 N m", fontsize=9)
            ax.legend(loc="center right", fontsize=7)
            fig.tight_layout()
        return fig

    def temperature_figure(self) -> Any:
        """Fig. 15: the hottest driven wire during the holds, with A_f dashed."""
        import matplotlib.pyplot as plt

        h = self.hold
        a_f = self.geometry.wire.a_f
        with plt.rc_context(paper_style()):
            fig, (ax,) = _figure(1, 4.6, 3.2)
            colors = ["#212121", "#1565c0", "#c2185b", "#2e7d32", "#ef6c00"]
            for i in range(h.setpoint_deg.size):
                ax.plot(
                    h.time,
                    h.temperature[i],
                    color=colors[i % len(colors)],
                    label=f"{h.setpoint_deg[i]:+g} deg, {h.load_Nm[i]:g} N m",
                )
            ax.axhline(a_f, color="red", ls="--", lw=1.0, label="A_f")
            ax.axhline(a_f + 15, color="red", ls=":", lw=0.8, label="A_f + 15 C")
            ax.set_ylim(top=max(a_f + 22.0, float(np.max(h.temperature)) + 5.0))
            ax.set_xlabel("time (s)")
            ax.set_ylabel("wire temperature (C)")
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
