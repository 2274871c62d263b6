"""The bionic mechanical ankle (paper sections 4.1-4.5): geometry, encoder and the outer angle loop."""

from .control import (
    Calibration,
    HoldPlan,
    HoldResult,
    ThermalCeiling,
    ankle_loop,
    calibrate_holds,
    hold_angles,
    hold_calibrated,
    select_holds,
)
from .encoder import Encoder
from .geometry import (
    ASSUMPTIONS,
    DERIVED_MOMENT_ARM,
    DORSIFLEXION,
    PLANTARFLEXION,
    AnkleGeometry,
    assumptions,
    rigid_lever_moment_arm,
)
from .joint import Pulse, PulseResult, calibrate_moment_arm, peak_angles, pulse_response
from .selection import AnkleEnvelope, HoldSettings, held_envelope, reaching_design, select_nm

__all__ = [
    "ASSUMPTIONS",
    "DERIVED_MOMENT_ARM",
    "DORSIFLEXION",
    "PLANTARFLEXION",
    "AnkleEnvelope",
    "AnkleGeometry",
    "Calibration",
    "Encoder",
    "HoldPlan",
    "HoldResult",
    "HoldSettings",
    "Pulse",
    "PulseResult",
    "ThermalCeiling",
    "ankle_loop",
    "assumptions",
    "calibrate_holds",
    "calibrate_moment_arm",
    "held_envelope",
    "hold_angles",
    "hold_calibrated",
    "peak_angles",
    "pulse_response",
    "reaching_design",
    "rigid_lever_moment_arm",
    "select_holds",
    "select_nm",
]
