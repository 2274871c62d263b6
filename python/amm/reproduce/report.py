"""What `amm reproduce` writes: `report.md` (the table, the prose, the figures) and `results.json`."""

from __future__ import annotations

import json
import math
import platform
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import paper
from .._core import __version__
from ..ankle.geometry import ASSUMPTIONS, AnkleGeometry
from ..experiments.results import to_plain
from . import prose
from .comparisons import Comparison


@dataclass
class Report:
    """What `reproduce` produced."""

    out: Path
    comparisons: list[Comparison] = field(default_factory=list)
    figures: dict[str, Path] = field(default_factory=dict)
    results: dict[str, Any] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    notes: dict[str, str] = field(default_factory=dict)
    skipped: dict[str, str] = field(default_factory=dict)
    quick: bool = False

    @property
    def report_md(self) -> Path:
        """Path of report.md."""
        return self.out / "report.md"

    @property
    def results_json(self) -> Path:
        """Path of results.json."""
        return self.out / "results.json"


def _fmt(v: Any) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if v == 0:
            return "0"
        return f"{v:.3g}" if abs(v) < 1000 else f"{v:.0f}"
    return str(v)


def _pct(c: Comparison, r: float | None = None) -> str:
    r = c.rel_diff if r is None else r
    if isinstance(c.paper, bool):
        return "match" if r == 0 else "differs"
    if not math.isfinite(r):
        return "n/a"
    return f"{r * 100:+.1f} %"


def _built(c: Comparison) -> tuple[str, str]:
    """The actuator's value and its relative difference, or blanks where it did not run."""
    if c.built is None or c.built_rel_diff is None:
        return "", ""
    return _fmt(c.built), _pct(c, c.built_rel_diff)


def write_markdown(rep: Report, argv: Sequence[str]) -> None:
    """Write `rep.report_md`."""
    lines = [
        "# amm reproduce: the paper's numbers beside ours",
        "",
        f"Paper: {paper.CITATION}.",
        "",
        f"`amm {' '.join(argv)}` · amm {__version__} · Python {platform.python_version()} · "
        f"{time.strftime('%Y-%m-%d %H:%M:%S')} · total {sum(rep.timings.values()):.1f} s"
        + (" · **--quick** (shortened cooling and holds)" if rep.quick else ""),
        "",
        "Kinds: *result* = simulated by amm and compared; *anchor* = used to derive a parameter "
        "(equal by construction); *input* = a condition or parameter taken from the paper.",
        "",
        "Model variants: *amm* is the paper's own model (Table A1: a bare wire in air with the "
        'Liang-Rogers rate form, `constitutive="liang_rogers"`), the one the paper simulated and the '
        "rest of this report explains; *amm, as built* is the paper's actuator, each wire cast in "
        f'{paper.SDS_SILICONE} with the total-form law of two martensites (`constitutive="brinson"`), '
        "the ankle's antagonist its real wires (see 'The SDS cast in' below). Each has its own "
        "relative difference to the paper; a blank *as built* cell is a protocol the actuator did not "
        "run (or, under --quick, a row it skipped).",
        "",
        "## Every published number beside ours",
        "",
        "| key | quantity | paper | amm | amm, as built | unit | rel. diff. | as built: rel. diff. | kind | "
        "source | note |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in rep.comparisons:
        built, built_pct = _built(c)
        lines.append(
            f"| `{c.key}` | {c.quantity} | {_fmt(c.paper)} | {_fmt(c.ours)} | {built} | {c.unit} | "
            f"{_pct(c)} | {built_pct} | {c.kind} | {c.source} | {c.note} |"
        )
    res = rep.results
    if res.get("matrix"):
        lines += ["", f"## {prose.matrix_heading()}", "", prose.matrix_text(res["matrix"], rep.quick)]
    if "table1" in res:
        lines += [
            "",
            "## Table 1 and Fig. 7: angle against driven SDSs",
            "",
            prose.table1_text(res["table1"]),
        ]
    if "torque" in res:
        lines += ["", "## Fig. 8 and the explosive torque", "", prose.explosive_text(res["torque"])]
    if "holding" in res:
        lines += ["", "## Fig. 13 and Fig. 15: holding under load", "", prose.holding_text(res["holding"])]
    if "table2" in res:
        lines += [
            "",
            "## Table 2: bionic joints",
            "",
            "| model | driving | bidirectional | max angle | max torque |",
            "|---|---|---|---|---|",
        ]
        lines += [f"| {' | '.join(r)} |" for r in res["table2"].rows()]
    on_ankle = "cast_table1" in res or "cast_torque" in res
    if "cast" in res or on_ankle or "cast_holding" in res or "built_holding" in res:
        lines += ["", f"## {prose.cast_heading()}"]
    if "cast" in res:
        lines += ["", prose.cast_text(res["cast"])]
    if on_ankle:
        lines += ["", prose.cast_ankle_text(res, rep.quick)]
    if "cast_holding" in res:
        bare = res["holding"].hold if "holding" in res else None
        lines += ["", prose.cast_hold_text(res["cast_holding"], bare)]
    if "built_holding" in res:
        bare = res["holding"].hold if "holding" in res else None
        lines += ["", prose.built_hold_text(res["built_holding"], bare, rep.quick)]
    if "beyond" in res:
        lines += ["", f"## {prose.beyond_heading()}", "", prose.beyond_text(res["beyond"])]
    lines += ["", "## Assumptions (not in the paper) and why", ""]
    lines += [f"- **{k}**: {v}" for k, v in ASSUMPTIONS.items()]
    if rep.notes:
        lines += ["", "## Notes", ""] + [f"- **{k}**: {v}" for k, v in rep.notes.items()]
    if rep.skipped:
        lines += ["", "## Not run", ""] + [f"- `{k}`: {v}" for k, v in rep.skipped.items()]
    lines += ["", "## Figures", ""]
    captions = prose.captions()
    for name, path in rep.figures.items():
        lines += [f"![{name}]({path.name})", "", f"*{captions.get(name, name)}*", ""]
    lines += ["", "## Wall time per experiment", "", "| experiment | s |", "|---|---|"]
    lines += [f"| {k} | {v:.1f} |" for k, v in rep.timings.items()]
    rep.report_md.write_text("\n".join(lines) + "\n", encoding="utf-8")


def write_json(rep: Report, names: Sequence[str], geometry: AnkleGeometry, argv: Sequence[str]) -> None:
    """Write `rep.results_json`: the same numbers, and each experiment's data, for machines."""
    payload = {
        "meta": {
            "amm_version": __version__,
            "python": platform.python_version(),
            "quick": rep.quick,
            "experiments": list(names),
            "timings_s": rep.timings,
            "argv": list(argv),
        },
        "geometry": to_plain(dict(geometry.to_dict().items())),
        "comparisons": [c.to_dict() for c in rep.comparisons],
        "experiments": {k: to_plain(v) for k, v in rep.results.items()},
        "assumptions": ASSUMPTIONS,
        "skipped": rep.skipped,
        "figures": {k: v.name for k, v in rep.figures.items()},
    }
    rep.results_json.write_text(json.dumps(payload, indent=1, default=str, allow_nan=True), encoding="utf-8")
