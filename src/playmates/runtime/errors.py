"""The runtime's errors: one package class, plus rclpy's exception names for the cases nodes catch.

Node code written for rclpy catches ``rclpy.exceptions.ParameterNotDeclaredException`` and
friends; the same names live here (re-exported by ``playmates.runtime.exceptions``) and all of
them derive from :class:`DdsRuntimeError`, so the CLI reports them like any project error.
"""

from __future__ import annotations

from playmates.errors import PlaymatesError


class DdsRuntimeError(PlaymatesError):
    """Something the Cyclone DDS runtime cannot do; the message names the thing and the fix."""


class MessageTypeError(DdsRuntimeError, TypeError):
    """A message field got a value of the wrong type, or a field does not exist."""


class NotInitializedException(DdsRuntimeError):
    """rclpy.init() has not been called (or shutdown() already was)."""

    def __init__(self, what: str = "this") -> None:
        super().__init__(f"{what} needs rclpy.init() first (or the context was shut down)")


class ParameterException(DdsRuntimeError):
    """Base of the parameter errors (rclpy names)."""


class ParameterNotDeclaredException(ParameterException):
    """The parameter was never declared on this node."""

    def __init__(self, parameters: object) -> None:
        super().__init__(f"Invalid access to undeclared parameter(s): {parameters}")


class ParameterAlreadyDeclaredException(ParameterException):
    """declare_parameter() was called twice for one name."""

    def __init__(self, parameters: object) -> None:
        super().__init__(f"Parameter(s) already declared: {parameters}")


class InvalidParameterException(ParameterException):
    """The parameter name is not valid."""


class InvalidParameterValueException(ParameterException):
    """A value was rejected (range, read-only, or an on-set callback)."""

    def __init__(self, parameter: str, value: object, reason: str) -> None:
        super().__init__(f"Invalid parameter value ({value!r}) for parameter '{parameter}'. Reason: {reason}")


class InvalidParameterTypeException(ParameterException):
    """The value's type differs from the parameter's declared type."""

    def __init__(self, desired_parameter: object, expected_type: object) -> None:
        name = getattr(desired_parameter, "name", desired_parameter)
        value = getattr(desired_parameter, "value", None)
        super().__init__(
            f"Trying to set parameter '{name}' to {value!r} of type "
            f"'{getattr(getattr(desired_parameter, 'type_', None), 'name', '?')}', expecting type "
            f"'{expected_type}' (write e.g. 10.0, not 10, for a double; or declare it with dynamic_typing)"
        )


class ParameterImmutableException(ParameterException):
    """The parameter is read-only."""

    def __init__(self, parameter_name: str) -> None:
        super().__init__(f"Attempted to modify read-only parameter '{parameter_name}'")


class ParameterUninitializedException(ParameterException):
    """A statically typed parameter was declared without a value and none was given."""

    def __init__(self, parameter_name: str) -> None:
        super().__init__(
            f"The parameter '{parameter_name}' is not initialized: give it with "
            f"--ros-args -p {parameter_name}:=<value> or in a --params-file"
        )


class NoParameterOverrideProvidedException(ParameterException):
    """rclpy name for a typed declaration without value and without override."""

    def __init__(self, parameter_name: str) -> None:
        super().__init__(
            f"parameter '{parameter_name}' has no value: give it with "
            f"--ros-args -p {parameter_name}:=<value> or in a --params-file"
        )


class ROSInterruptException(DdsRuntimeError):
    """The context was shut down while waiting."""
