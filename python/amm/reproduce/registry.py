"""Every experiment of `amm reproduce`, declared once: name, run function, figures, needs.

`EXPERIMENTS` (the names, in run order; the names `--only` accepts) and `DEPENDS` are read off
`REGISTRY`; `select` turns an `--only` list into the experiments to run.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..errors import ParameterError
from . import runs
from .experiment import Experiment

#: The experiments in run order (an experiment runs after everything it needs).
REGISTRY: tuple[Experiment, ...] = (
    Experiment("sds", runs.sds, summary="Table A1: the SDS model's stroke (comparison row)"),
    Experiment("bearing", runs.bearing, summary="section 3.2: bearing capacity of one wire (comparison row)"),
    Experiment(
        "matrix",
        runs.matrix,
        figures=tuple(f.stem for f in runs.MATRIX_FIGURES),
        summary="Fig. 2, 4, 5, 9, 10, 12: the artificial muscle matrix",
    ),
    Experiment("table1", runs.table1, figures=("fig07_angle",), summary="Table 1, Fig. 7: angle against m"),
    Experiment("torque", runs.torque, figures=("fig08_torque",), summary="Fig. 8: torque against n"),
    Experiment(
        "holding",
        runs.holding,
        figures=("fig13_holding", "fig15_temperature"),
        summary="Fig. 13, 15: angles held under load",
    ),
    Experiment(
        "table2",
        runs.table2,
        needs=("table1", "torque", "holding"),
        summary="Table 2: range of motion and torque beside other joints",
    ),
    Experiment(
        "beyond",
        runs.beyond,
        figures=("beyond_bandwidth",),
        summary="beyond the paper: the ankle's closed-loop bandwidth (--quick: from 0.1 Hz up)",
    ),
    Experiment(
        "cast",
        runs.cast,
        figures=("cast_fig02_sds", "cast_pulse", "cast_fig15_temperature"),
        needs=("sds",),
        summary="the SDS-level protocols on the paper's model, the rate form in the cast and the paper's "
        "actuator (brinson, cast in Ecoflex 00-30): Fig. 2, the 14 V / 300 ms pulse and its 6 s of "
        "cooling, the thermocouple of Fig. 15",
    ),
    Experiment(
        "cast_table1",
        runs.cast_table1,
        figures=("cast_fig07_angle",),
        needs=("table1",),
        summary="Table 1, Fig. 7 on the ankle as built (cast brinson wires, real antagonist) beside the "
        "bare (--quick: m = 4 only)",
    ),
    Experiment(
        "cast_torque",
        runs.cast_torque,
        figures=("cast_fig08_torque",),
        needs=("torque",),
        summary="Fig. 8 on the ankle as built beside the bare (--quick: n = 4 only)",
    ),
    Experiment(
        "cast_holding",
        runs.cast_holding,
        figures=("cast_fig13_holding", "cast_fig15_holding_temperature"),
        needs=("holding",),
        summary="Fig. 13, 15 on the cast ankle beside the bare: angles held under load, the thermocouple "
        "in the hold and its cooling",
    ),
    Experiment(
        "built_holding",
        runs.built_holding,
        figures=("built_fig13_holding", "built_fig15_holding_temperature"),
        needs=("holding",),
        summary="Fig. 13, 15 on the actuator as built: the paper's build's reach, the holds of a design "
        "variant that reaches the +-20 deg set-points and of the one that takes the paper's loads (not "
        "under --quick)",
    ),
)
#: The experiments by name.
BY_NAME = {e.name: e for e in REGISTRY}
#: Experiment names in run order.
EXPERIMENTS = tuple(BY_NAME)
#: What each experiment needs before it (only those that need something).
DEPENDS = {e.name: e.needs for e in REGISTRY if e.needs}


def select(only: Sequence[str] | None) -> list[str]:
    """The experiments to run for `--only` (all when empty), with what they need, in run order."""
    if not only:
        return list(EXPERIMENTS)
    unknown = [x for x in only if x not in BY_NAME]
    if unknown:
        raise ParameterError(
            f"invalid `--only`: {', '.join(unknown)} (allowed: {', '.join(EXPERIMENTS)})",
            field="only",
            value=list(only),
            allowed=", ".join(EXPERIMENTS),
        )
    want: set[str] = set()
    stack = list(only)
    while stack:
        name = stack.pop()
        if name not in want:
            want.add(name)
            stack.extend(BY_NAME[name].needs)
    return [x for x in EXPERIMENTS if x in want]
