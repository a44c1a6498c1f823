"""rclpy.exceptions names (see playmates.runtime.errors)."""

from playmates.runtime.errors import (
    DdsRuntimeError,
    InvalidParameterException,
    InvalidParameterTypeException,
    InvalidParameterValueException,
    NoParameterOverrideProvidedException,
    NotInitializedException,
    ParameterAlreadyDeclaredException,
    ParameterException,
    ParameterImmutableException,
    ParameterNotDeclaredException,
    ParameterUninitializedException,
    ROSInterruptException,
)

__all__ = [
    "DdsRuntimeError",
    "InvalidParameterException",
    "InvalidParameterTypeException",
    "InvalidParameterValueException",
    "NoParameterOverrideProvidedException",
    "NotInitializedException",
    "ParameterAlreadyDeclaredException",
    "ParameterException",
    "ParameterImmutableException",
    "ParameterNotDeclaredException",
    "ParameterUninitializedException",
    "ROSInterruptException",
]
