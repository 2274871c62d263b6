"""amm: simulator and controller toolkit for shape-memory-alloy artificial muscle matrices.

The compiled core (`amm._core`, Rust) integrates ensembles of NiTi wires; this package adds
matrix topology, controllers, the bionic ankle, the paper's experiments, Monte Carlo studies and
the `amm` command line. Units are SI with temperatures in degrees Celsius.
"""

from ._core import Convection, Load, Sheath, WireBank, WireParams, __version__, parameter_names
from .ankle import AnkleGeometry, Encoder, hold_angles
from .config import load_config, run_config
from .errors import AmmError, ConfigError, ParameterError, SelectionError, SolverError
from .matrix import AMM, DriveElectronics, LoadLaw, compute_envelope, select_matrix
from .montecarlo import Study as MonteCarloStudy
from .montecarlo import run_study
from .simulate import Trace, simulate, snapshot

__all__ = [
    "AMM",
    "AmmError",
    "AnkleGeometry",
    "ConfigError",
    "Convection",
    "DriveElectronics",
    "Encoder",
    "Load",
    "LoadLaw",
    "MonteCarloStudy",
    "ParameterError",
    "SelectionError",
    "Sheath",
    "SolverError",
    "Trace",
    "WireBank",
    "WireParams",
    "__version__",
    "compute_envelope",
    "hold_angles",
    "load_config",
    "parameter_names",
    "run_config",
    "run_study",
    "select_matrix",
    "simulate",
    "snapshot",
]
