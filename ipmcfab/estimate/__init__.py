"""Actuator parameters: measured (Table 1) or estimated from a part's geometry."""

from ipmcfab.estimate.parameters import (
    BodyParameters,
    ElectricalParameters,
    LegParameters,
    RobotParameters,
    default_actuator_names,
    load_table1,
    measured_parameters,
)

__all__ = [
    "ElectricalParameters",
    "BodyParameters",
    "LegParameters",
    "RobotParameters",
    "load_table1",
    "default_actuator_names",
    "measured_parameters",
]
