"""The bionic mechanical ankle (paper sections 4.1-4.5): geometry, encoder and the outer angle loop."""

from .control import AnkleEnvelope, HoldResult, HoldSettings, hold_angles, select_nm
from .encoder import Encoder
from .geometry import (
    ASSUMPTIONS,
    DERIVED_MOMENT_ARM,
    DORSIFLEXION,
    PLANTARFLEXION,
    AnkleGeometry,
)
from .joint import Pulse, PulseResult, calibrate_moment_arm, peak_angles, pulse_response

__all__ = [
    "ASSUMPTIONS",
    "DERIVED_MOMENT_ARM",
    "DORSIFLEXION",
    "PLANTARFLEXION",
    "AnkleEnvelope",
    "AnkleGeometry",
    "Encoder",
    "HoldResult",
    "HoldSettings",
    "Pulse",
    "PulseResult",
    "calibrate_moment_arm",
    "hold_angles",
    "peak_angles",
    "pulse_response",
    "select_nm",
]
