"""Controllers of the AMM that see only measured signals: sensor (ADC) model, self-sensing
detection of points A and B, PD holding on the PWM duty (eq. 9), watchdog, and the vectorised
closed-loop runner (one core call per control period for a whole ensemble)."""

from ._controllers import (
    Controller,
    Measurement,
    OpenLoop,
    PDHolder,
    SelfSensingHeater,
    nominal_bias_duty,
)
from ._loop import DEFAULT_RECORD, RECORDABLE, ClosedLoop, LoopResult
from ._selfsensing import DONE, SEEKING_A, SEEKING_B, TransformationDetector
from ._sensor import DEFAULT_ADC_BITS, DEFAULT_ADC_REFERENCE, SamplingVoltageSensor, counter_normal
from ._watchdog import KINDS, Breach, Watchdog
from ._workflows import HoldResult, hold, self_sensing_heating

__all__ = [
    "DEFAULT_ADC_BITS",
    "DEFAULT_ADC_REFERENCE",
    "DEFAULT_RECORD",
    "DONE",
    "KINDS",
    "RECORDABLE",
    "SEEKING_A",
    "SEEKING_B",
    "Breach",
    "ClosedLoop",
    "Controller",
    "HoldResult",
    "LoopResult",
    "Measurement",
    "OpenLoop",
    "PDHolder",
    "SamplingVoltageSensor",
    "SelfSensingHeater",
    "TransformationDetector",
    "Watchdog",
    "counter_normal",
    "hold",
    "nominal_bias_duty",
    "self_sensing_heating",
]
