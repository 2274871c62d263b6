"""The example scenarios shipped with `amm simulate`: one for every experiment of the paper, and
every one runs (the quick ones in the default suite, the long holds under `-m slow`)."""

import pytest
from amm.config import example_configs, load_config, run_config

#: Shipped examples that take more than a couple of seconds (10 s holds, full envelopes).
SLOW = {
    "fig07_actuator_m4_dorsiflexion",
    "fig09_self_sensing_detector",
    "fig10_envelope",
    "fig12_holding",
    "fig13_holding",
    "fig15_actuator_pulse",
    "fig15_temperature",
    "table2",
}
#: Every figure and table of the paper that is an experiment (Fig. 1, 3, 6, 11, 14 are photographs
#: and diagrams of the set-up).
PAPER_EXPERIMENTS = (
    "fig02",
    "fig04",
    "fig05",
    "fig07",
    "fig08",
    "fig09",
    "fig10",
    "fig12",
    "fig13",
    "fig15",
    "table1",
    "table2",
)
EXAMPLES = sorted(example_configs())


def test_every_paper_experiment_has_a_shipped_example() -> None:
    for prefix in PAPER_EXPERIMENTS:
        assert any(name.startswith(prefix) for name in EXAMPLES), prefix
    assert SLOW <= set(EXAMPLES)


@pytest.mark.parametrize(
    "name", [pytest.param(n, marks=pytest.mark.slow) if n in SLOW else n for n in EXAMPLES]
)
def test_shipped_example_runs(name: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    res = run_config(load_config(name), tmp_path, plot=False)
    assert res.summary, name
    assert not res.summary.get("warnings"), res.summary["warnings"]
    assert "fail_time_s" not in res.summary, res.summary
    assert any(tmp_path.iterdir())
