"""`amm reproduce --quick` writes every figure and a complete report (run in CI)."""

import json
import math

import pytest
from amm import paper
from amm.cli import main
from amm.reproduce import EXPERIMENTS, _select


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    assert main(["reproduce", "--quick", "--no-progress", "--out", str(out)]) == 0
    return out


#: Every figure of the paper that `amm reproduce` draws (Fig. 1, 3, 6, 11 and 14 are photographs
#: and diagrams of the set-up).
FIGURES = (
    "fig02_sds_contraction",
    "fig04_bearing_capacity",
    "fig05_series_parallel",
    "fig07_angle",
    "fig08_torque",
    "fig09_self_sensing",
    "fig10_envelope",
    "fig12_holding",
    "fig13_holding",
    "fig15_temperature",
)


def test_every_figure_written(report_dir):
    names = {p.stem for p in report_dir.glob("*.png")}
    assert set(FIGURES) <= names, sorted(set(FIGURES) - names)
    for p in report_dir.glob("*.png"):
        assert p.stat().st_size > 5000
    text = (report_dir / "report.md").read_text()
    assert "## Not run" not in text  # nothing was skipped


def test_report_md_has_the_side_by_side_table(report_dir):
    text = (report_dir / "report.md").read_text()
    assert "| key | quantity | paper | amm |" in text
    assert "## Assumptions" in text and "moment arm" in text
    assert "Explosive torque" in text or "explosive torque" in text
    for fig in report_dir.glob("*.png"):
        assert f"({fig.name})" in text


def test_every_paper_target_has_a_paper_and_an_amm_value(report_dir):
    data = json.loads((report_dir / "results.json").read_text())
    rows = {c["key"]: c for c in data["comparisons"]}
    for key, value in paper.flat_targets().items():
        keys = [f"{key}[{i}]" for i in range(len(value))] if isinstance(value, list) else [key]
        for k in keys:
            assert k in rows, f"{k} missing from the report table"
            row = rows[k]
            assert row["paper"] is not None and row["ours"] is not None
            if not isinstance(row["ours"], bool):
                assert math.isfinite(float(row["ours"])), k
    md = (report_dir / "report.md").read_text()
    for k in rows:
        assert f"`{k}`" in md


def test_results_json_numbers(report_dir):
    data = json.loads((report_dir / "results.json").read_text())
    assert data["meta"]["quick"] is True
    t1 = data["experiments"]["table1"]
    assert len(t1["dorsiflexion_deg"]) == 4
    assert all(e["rel_diff"] is not None for e in data["comparisons"])


def test_only_adds_dependencies():
    assert _select(["table2"]) == ["table1", "torque", "holding", "table2"]
    assert _select(None) == list(EXPERIMENTS)
