"""Controllers of the AMM that see only measured signals: sensor (ADC) model, self-sensing
detection of points A and B, PD holding on the PWM duty (eq. 9), watchdog, and the vectorised
closed-loop stepper `ClosedLoop.step` (one control period for a whole ensemble: duty, filter,
gate, advance, sample, check), which `ClosedLoop.run`, the ankle hold and the Monte Carlo
runner all use; the sensor's fault model (`SensorFault`) and the watchdog's sensor checks
(`SENSOR_CHECKS`: a faulty reading cuts the channel)."""

from ._controllers import (
    Controller,
    Measurement,
    OpenLoop,
    PDHolder,
    SelfSensingHeater,
    nominal_bias_duty,
)
from ._faults import FAULT_KINDS, SensorFault
from ._loop import DEFAULT_RECORD, READOUTS, RECORDABLE, ClosedLoop, DutyFilter, LoopResult, Period, Sample
from ._selfsensing import DONE, SEEKING_A, SEEKING_B, TransformationDetector
from ._sensor import DEFAULT_ADC_BITS, DEFAULT_ADC_REFERENCE, SamplingVoltageSensor, counter_normal
from ._thermal import OBSERVER_SHELLS, CastThermalModel, JouleHeatModel, steady_power, thermal_resistance
from ._watchdog import KINDS, SAFE_TEMPERATURE, SENSOR_CHECKS, Breach, PlantModel, Watchdog
from ._workflows import BIAS_BELOW_AS, HoldResult, hold, self_sensing_heating

__all__ = [
    "BIAS_BELOW_AS",
    "DEFAULT_ADC_BITS",
    "DEFAULT_ADC_REFERENCE",
    "DEFAULT_RECORD",
    "DONE",
    "FAULT_KINDS",
    "KINDS",
    "OBSERVER_SHELLS",
    "READOUTS",
    "RECORDABLE",
    "SAFE_TEMPERATURE",
    "SEEKING_A",
    "SEEKING_B",
    "SENSOR_CHECKS",
    "Breach",
    "CastThermalModel",
    "ClosedLoop",
    "Controller",
    "DutyFilter",
    "HoldResult",
    "JouleHeatModel",
    "LoopResult",
    "Measurement",
    "OpenLoop",
    "PDHolder",
    "Period",
    "PlantModel",
    "Sample",
    "SamplingVoltageSensor",
    "SelfSensingHeater",
    "SensorFault",
    "TransformationDetector",
    "Watchdog",
    "counter_normal",
    "hold",
    "nominal_bias_duty",
    "self_sensing_heating",
    "steady_power",
    "thermal_resistance",
]
