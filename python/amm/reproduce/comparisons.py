"""The report's table: every published number of `amm.paper.TARGETS` beside ours.

The rows are data (`ROWS`): the paper's key, what it is, its unit, its kind, the experiment it
needs and where our number comes from (a dotted path into the results: an experiment's name, then
attributes or keys; `geometry`, `paper` and `derived` name the ankle geometry, `amm.paper` and the
few numbers computed in `derived`). Quantities and notes are format strings over `facts`, so that
every number in them comes from `amm.paper`, the geometry or the results.

Model variants (`variants`): `ours` is the paper's own model (the bare `liang_rogers` wire of
Table A1), the column every explanation of the report refers to; `built`, where a row has one, is
the same protocol on the paper's actuator as built (`variants.ACTUATOR`: cast, `brinson`), shown
beside it with its own relative difference to the paper. A row without an actuator run (or, under
`--quick`, an index the actuator did not run) has none.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .. import paper
from ..ankle.control import HoldSettings
from ..ankle.geometry import AnkleGeometry
from ..experiments.ankle import HOLD_TOLERANCE_DEG, drive_label
from . import runs

#: Index in Table 1 of the row the moment arm is solved on: all `AMM_SDS` SDSs driven
#: (`amm.ankle.joint.calibrate_moment_arm`).
ANCHOR = paper.TABLE1_SDS.index(paper.AMM_SDS)


@dataclass
class Comparison:
    """One row of the report's table: a published number beside ours.

    `kind`: "result" (simulated by amm and compared), "anchor" (used to derive a parameter,
    equal by construction), "input" (a condition or parameter taken from the paper)."""

    key: str
    quantity: str
    paper: float | bool
    ours: float | bool
    unit: str
    kind: str = "result"
    source: str = ""
    note: str = ""
    built: float | bool | None = None

    @property
    def rel_diff(self) -> float:
        """(ours - paper) / paper; 0 or 1 for booleans (match / mismatch)."""
        return _rel(self.paper, self.ours)

    @property
    def built_rel_diff(self) -> float | None:
        """(built - paper) / paper for the actuator as built; None without it."""
        return None if self.built is None else _rel(self.paper, self.built)

    def to_dict(self) -> dict[str, Any]:
        """Plain record with the relative differences (`built` keys only where the row has one)."""
        d = asdict(self)
        d["rel_diff"] = self.rel_diff
        if self.built is None:
            d.pop("built")
        else:
            d["built_rel_diff"] = self.built_rel_diff
        return d


def _rel(paper_value: float | bool, ours: float | bool) -> float:
    """(ours - paper) / paper; 0 or 1 for booleans (match / mismatch)."""
    if isinstance(paper_value, bool) or isinstance(ours, bool):
        return 0.0 if bool(paper_value) == bool(ours) else 1.0
    p, o = float(paper_value), float(ours)
    return (o - p) / p if p != 0 else (0.0 if o == 0 else math.inf)


@dataclass(frozen=True)
class Row:
    """One published number (or list of numbers) of `amm.paper.TARGETS` and where ours is.

    `key`: the paper's key (a list expands to `key[i]`, with `{index_name}` in the texts set to
    the paper's `index_of[i]`); `ours`: dotted path to our value (indexed like the key);
    `needs`: the experiment without which the row is left out; `anchor_kind`/`anchor_note`:
    kind and note of the `ANCHOR` element of a Table 1 list; `built`: dotted path to the actuator's
    value (its experiment's name first; left out when that did not run), `built_index` the path to
    the labels (m or n) a list of it is indexed by."""

    key: str
    quantity: str
    unit: str
    ours: str
    kind: str = "result"
    needs: str | None = None
    note: str = ""
    index_of: str = ""
    index_name: str = ""
    anchor_kind: str | None = None
    anchor_note: str | None = None
    built: str | None = None
    built_index: str | None = None


_T1 = {"needs": "table1", "index_of": "ankle.table1.sds", "index_name": "m", "built_index": "cast_table1.sds"}
_TQ = {"needs": "torque", "index_of": "ankle.torque.n", "index_name": "n", "built_index": "cast_torque.n"}

#: The table, in the order the report shows it.
ROWS: tuple[Row, ...] = (
    Row("sds.effective_length_mm", "effective length of an SDS", "mm", "derived.wire_length_mm", "input",
        note="wire length L0 of the model"),
    Row("sds.contraction_mm", "SDS contraction (model, {supply_current_A:g} A, {sds_heat_ms:.0f} ms)", "mm",
        "sds.stroke_mm", needs="sds", built="cast.sds_model.cast.stroke_mm"),
    Row("sds.wires_in_model", "wires in the SDS model n1", "", "paper.WIRES_IN_MODEL", "input",
        note="{wires_in_model} wires per SDS also in the ankle: {channels} sets x {strands} strands"),
    Row("sds.bias_spring_N_per_m", "bias spring k", "N/m", "paper.BIAS_SPRING_N_PER_M", "input",
        note="also the ankle's tendon stiffness"),
    Row("sds.supply_current_A", "supply current", "A", "derived.supply_current_A",
        note="ankle: {table1_voltage_V:g} V over the {set_resistance_ohm:g} ohm set + {sampling_ohm:g} ohm "
        "sampling resistor (the SDS model uses {supply_current_A:g} A)"),
    Row("wire.bearing_capacity_N", "bearing capacity of one wire", "N", "bearing.capacity_N", needs="bearing",
        note="largest constant load leaving < {recoverable_pct:g} % unrecoverable strain; the core's "
        "bearing_stress is set from the paper's {bearing_N:g} N (docs/model.md, Bearing capacity), "
        "so this checks the model, not the paper"),
    Row("ankle.set_resistance_ohm", "set resistance at room temperature", "ohm", "geometry.set_resistance",
        "input", note="{strands} strands x {strand_ohm:.2f} ohm + {lead_ohm:g} ohm leads (lead chosen to "
        "match)"),
    Row("ankle.encoder_pulses_per_rev", "encoder resolution", "P/R", "paper.ENCODER_PULSES_PER_REV", "input"),
    Row("ankle.table1.sds", "driven SDSs m", "", "table1.sds", "input", **_T1),
    Row("ankle.table1.simulation_deg", "Table 1 simulated angle, m = {m}", "deg", "table1.simulation_deg",
        note="prediction (dorsiflexion)", anchor_kind="anchor",
        anchor_note="moment arm solved from this number{built_anchor}", built="cast_table1.simulation_deg",
        **_T1),
    Row("ankle.table1.dorsiflexion_deg", "Table 1 dorsiflexion (measured), m = {m}", "deg",
        "table1.dorsiflexion_deg",
        anchor_note="ours is the anchor above ({anchor_deg:g} deg by construction)",
        built="cast_table1.dorsiflexion_deg", **_T1),
    Row("ankle.table1.plantarflexion_deg", "Table 1 plantarflexion (measured), m = {m}", "deg",
        "table1.plantarflexion_deg", built="cast_table1.plantarflexion_deg", **_T1),
    Row("ankle.torque.n", "wire sets n", "", "torque.n", "input", **_TQ),
    Row("ankle.torque.explosive_Nm", "explosive torque {explosive_drive}, n = {n}", "N m",
        "torque.explosive_Nm",
        note="cannot follow from a {wire_diameter_mm:g} mm wire: see 'Explosive torque'",
        built="cast_torque.explosive_Nm", **_TQ),
    Row("ankle.torque.non_explosive_Nm", "non-explosive torque {non_explosive_drive}, n = {n}", "N m",
        "torque.non_explosive_Nm", built="cast_torque.non_explosive_Nm", **_TQ),
    Row("ankle.holding.hold_s", "time every held angle stays within +-{hold_tolerance_deg:g} deg", "s",
        "derived.hold_within_s", needs="holding",
        note="{holds} holds, largest error {hold_error_deg:.2f} deg in a {hold_s:g} s window{quick_note}"),
    Row("ankle.holding.loads_Nm", "load torque of a hold", "N m", "holding.hold.load_Nm", "input",
        needs="holding"),
    Row("ankle.holding.self_sensing_heating_V", "self-sensing heating voltage", "V", "derived.hold_heat_V",
        "input", needs="holding", note="the holds heat at {hold_heat_V:g} V"),
    Row("ankle.holding.self_sensing_heating_ms", "self-sensing heating duration (Fig. 9)", "ms",
        "derived.fig9_heating_ms", "input", needs="holding",
        note="Fig. 9 condition; our calibration heats only until point B is detected"),
    Row("table2.max_output_angle_deg", "range of motion (dorsi + plantar, m = {anchor_m})", "deg",
        "table2.max_output_angle_deg", needs="table2",
        note="ours {t2_dorsi:.1f} (the anchor) + {t2_plantar:.1f} (predicted); paper {paper_dorsi:g} + "
        "{paper_plantar:g}"),
    Row("table2.max_output_torque_Nm", "largest non-explosive torque", "N m", "table2.max_output_torque_Nm",
        needs="table2"),
    Row("table2.bidirectional", "bidirectional rotation", "", "table2.bidirectional", needs="table2"),
)  # fmt: skip


def derived(res: Mapping[str, Any], g: AnkleGeometry) -> dict[str, Any]:
    """The few of our numbers that are computed for the table rather than read off a result."""
    out: dict[str, Any] = {
        "wire_length_mm": g.wire.length * 1e3,
        "supply_current_A": paper.TABLE1_VOLTAGE_V / (g.set_resistance + g.sampling_resistance),
        "hold_heat_V": HoldSettings().heat_voltage,
        "fig9_heating_ms": runs.MATRIX_BY_FUNCTION["fig9_self_sensing"].conditions["duration"] * 1e3,
    }
    if "holding" in res:
        h = res["holding"].hold
        w = h.window()
        t_w = h.time[w]
        out_of_band = np.any(np.abs(h.angle[:, w] - h.setpoint_deg[:, None]) > HOLD_TOLERANCE_DEG, axis=0)
        out["hold_within_s"] = (
            float(h.hold_s) if not out_of_band.any() else float(t_w[np.argmax(out_of_band)] - t_w[0])
        )
    return out


def facts(res: Mapping[str, Any], g: AnkleGeometry) -> dict[str, Any]:
    """The numbers the quantities and notes cite, by name."""
    d = derived(res, g)
    f: dict[str, Any] = {
        "supply_current_A": paper.SUPPLY_CURRENT_A,
        "sds_heat_ms": runs.SDS_HEAT_S * 1e3,
        "wires_in_model": paper.WIRES_IN_MODEL,
        "channels": g.channels,
        "strands": g.strands,
        "table1_voltage_V": paper.TABLE1_VOLTAGE_V,
        "set_resistance_ohm": g.set_resistance,
        "sampling_ohm": g.sampling_resistance,
        "recoverable_pct": runs.RECOVERABLE_STRAIN * 100,
        "bearing_N": paper.BEARING_CAPACITY_N,
        "strand_ohm": g.wire.resistance_per_length * g.wire.length,
        "lead_ohm": g.lead_resistance,
        "anchor_deg": paper.TABLE1_SIMULATION_DEG[ANCHOR],
        "anchor_m": paper.TABLE1_SDS[ANCHOR],
        "explosive_drive": drive_label(paper.EXPLOSIVE_VOLTAGE_V, paper.EXPLOSIVE_HEAT_S),
        "non_explosive_drive": drive_label(paper.NON_EXPLOSIVE_VOLTAGE_V, paper.NON_EXPLOSIVE_HEAT_S),
        "wire_diameter_mm": paper.WIRE_DIAMETER_MM,
        "hold_tolerance_deg": HOLD_TOLERANCE_DEG,
        "hold_heat_V": d["hold_heat_V"],
        "paper_dorsi": paper.TABLE1_DORSIFLEXION_DEG[ANCHOR],
        "paper_plantar": paper.TABLE1_PLANTARFLEXION_DEG[ANCHOR],
        "built_anchor": "",
    }
    if "cast_table1" in res:
        built_g = res["cast_table1"].geometry
        f["built_anchor"] = (
            " (as built: a prediction; the actuator's moment arm is the rigid lever of its installed "
            "stroke on this number, not solved on its simulation)"
            if built_g.law.detwins
            else " (as built: the bare wire's moment arm, so a prediction)"
        )
    if "holding" in res:
        h = res["holding"].hold
        f |= {
            "holds": h.setpoint_deg.size,
            "hold_error_deg": float(h.hold_error_deg().max()),
            "hold_s": h.hold_s,
            "quick_note": f" (--quick: the holds last {h.hold_s:g} s)" if h.hold_s < paper.HOLD_S else "",
        }
    if "table2" in res:
        f |= {"t2_dorsi": res["table2"].dorsiflexion_deg, "t2_plantar": res["table2"].plantarflexion_deg}
    return f


def _resolve(path: str, sources: Mapping[str, Any]) -> Any:
    head, *rest = path.split(".")
    node = sources[head]
    for part in rest:
        node = node[part] if isinstance(node, Mapping) else getattr(node, part)
    return node


def _plain(x: Any) -> Any:
    return x.item() if isinstance(x, np.generic) else x


def compare(res: Mapping[str, Any], g: AnkleGeometry) -> list[Comparison]:
    """The table's rows for the experiments in `res` (rows whose experiment did not run are left out)."""
    sources = {**res, "geometry": g, "paper": paper, "derived": derived(res, g)}
    names = facts(res, g)
    rows: list[Comparison] = []
    for row in ROWS:
        if row.needs is not None and row.needs not in res:
            continue
        ref = paper.target(row.key)
        ours = _resolve(row.ours, sources)
        src = paper.source(row.key)
        has_built = row.built is not None and row.built.split(".")[0] in res
        built = _resolve(row.built, sources) if has_built and row.built is not None else None
        if not isinstance(ref, list):
            rows.append(
                Comparison(row.key, row.quantity.format(**names), ref, _plain(ours), row.unit, row.kind, src,
                           row.note.format(**names), None if built is None else _plain(built))
            )  # fmt: skip
            continue
        built_at: dict[Any, Any] = {}
        if built is not None and row.built_index is not None:
            built_at = dict(zip(_resolve(row.built_index, sources), built, strict=True))
        labels = paper.target(row.index_of) if row.index_of else ref
        for i, p in enumerate(ref):
            at_anchor = i == ANCHOR
            kind = row.anchor_kind if at_anchor and row.anchor_kind else row.kind
            note = row.anchor_note if at_anchor and row.anchor_note is not None else row.note
            each = {**names, row.index_name: labels[i]}
            b = built_at.get(labels[i])
            rows.append(
                Comparison(f"{row.key}[{i}]", row.quantity.format(**each), p, _plain(ours[i]), row.unit, kind,
                           src, note.format(**each), None if b is None else _plain(b))
            )  # fmt: skip
    return rows
