"""The artificial muscle matrix: topology over `WireBank`, drive electronics and PWM, the
simulated force-displacement envelope and matrix selection (Jia et al., sections 2, 3.2, 4.4)."""

from ._drive import (
    DEFAULT_PWM_PERIOD,
    DEFAULT_SAMPLING_RESISTANCE,
    PAPER_SELF_SENSING_VOLTAGE,
    PAPER_SUPPLY_CURRENT,
    PAPER_SUPPLY_VOLTAGE,
    DriveElectronics,
)
from ._selection import Envelope, LoadLaw, Selection, compute_envelope, select_matrix
from ._topology import AMM, DEFAULT_STRANDS_PER_CHANNEL, PAPER_M, PAPER_N, PAPER_SET_RESISTANCE
from .law import WireLaw, half_detwinning_pre_strain

__all__ = [
    "AMM",
    "DEFAULT_PWM_PERIOD",
    "DEFAULT_SAMPLING_RESISTANCE",
    "DEFAULT_STRANDS_PER_CHANNEL",
    "PAPER_M",
    "PAPER_N",
    "PAPER_SELF_SENSING_VOLTAGE",
    "PAPER_SET_RESISTANCE",
    "PAPER_SUPPLY_CURRENT",
    "PAPER_SUPPLY_VOLTAGE",
    "DriveElectronics",
    "Envelope",
    "LoadLaw",
    "Selection",
    "WireLaw",
    "compute_envelope",
    "half_detwinning_pre_strain",
    "select_matrix",
]
