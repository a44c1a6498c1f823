"""rclpy.parameter.Parameter and its Type; values checked like rclpy does."""

from __future__ import annotations

import array
import enum
from typing import Any

from playmates.runtime.messages import get_message


class Parameter:
    """A named, typed parameter value (rclpy.parameter.Parameter)."""

    class Type(enum.IntEnum):
        NOT_SET = 0
        BOOL = 1
        INTEGER = 2
        DOUBLE = 3
        STRING = 4
        BYTE_ARRAY = 5
        BOOL_ARRAY = 6
        INTEGER_ARRAY = 7
        DOUBLE_ARRAY = 8
        STRING_ARRAY = 9

        @classmethod
        def from_parameter_value(cls, parameter_value: Any) -> Parameter.Type:
            """The Type a Python value has (rclpy's inference rules)."""
            if parameter_value is None:
                return cls.NOT_SET
            if isinstance(parameter_value, bool):
                return cls.BOOL
            if isinstance(parameter_value, int):
                return cls.INTEGER
            if isinstance(parameter_value, float):
                return cls.DOUBLE
            if isinstance(parameter_value, str):
                return cls.STRING
            if isinstance(parameter_value, (list, tuple, array.array)):
                items = list(parameter_value)
                if all(isinstance(v, bytes) for v in items):
                    return cls.BYTE_ARRAY
                if all(isinstance(v, bool) for v in items):
                    return cls.BOOL_ARRAY
                if all(isinstance(v, int) and not isinstance(v, bool) for v in items):
                    return cls.INTEGER_ARRAY
                if all(isinstance(v, float) for v in items):
                    return cls.DOUBLE_ARRAY
                if all(isinstance(v, str) for v in items):
                    return cls.STRING_ARRAY
                raise TypeError(
                    f"The given value is not a list of one of the allowed types '{parameter_value}'."
                )
            raise TypeError(f"The given value is not one of the allowed types '{parameter_value}'.")

        def check(self, parameter_value: Any) -> bool:
            if self == Parameter.Type.NOT_SET:
                return parameter_value is None
            try:
                return Parameter.Type.from_parameter_value(parameter_value) == self or (
                    isinstance(parameter_value, (list, tuple)) and not parameter_value and self.value >= 5
                )
            except TypeError:
                return False

    def __init__(self, name: str, type_: Parameter.Type | None = None, value: Any = None) -> None:
        if type_ is None:
            type_ = Parameter.Type.from_parameter_value(value)
        if not isinstance(type_, Parameter.Type):
            raise TypeError("type must be an instance of '{}'".format(repr(Parameter.Type)))
        if not type_.check(value):
            raise ValueError(f"Type '{type_}' and value '{value}' do not agree")
        self._type_ = type_
        self._name = name
        self._value = list(value) if isinstance(value, tuple) else value

    @property
    def name(self) -> str:
        return self._name

    @property
    def type_(self) -> Parameter.Type:
        return self._type_

    @property
    def value(self) -> Any:
        return self._value

    def __repr__(self) -> str:
        return f"Parameter(name={self._name!r}, type_={self._type_.name}, value={self._value!r})"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Parameter):
            return NotImplemented
        return (self._name, self._type_, self._value) == (other._name, other._type_, other._value)

    def get_parameter_value(self) -> Any:
        """rcl_interfaces/msg/ParameterValue of this parameter."""
        pv = get_message("rcl_interfaces/msg/ParameterValue")(type=int(self._type_))
        t, v = self._type_, self._value
        if t == Parameter.Type.BOOL:
            pv.bool_value = v
        elif t == Parameter.Type.INTEGER:
            pv.integer_value = v
        elif t == Parameter.Type.DOUBLE:
            pv.double_value = v
        elif t == Parameter.Type.STRING:
            pv.string_value = v
        elif t == Parameter.Type.BYTE_ARRAY:
            pv.byte_array_value = b"".join(v)
        elif t == Parameter.Type.BOOL_ARRAY:
            pv.bool_array_value = v
        elif t == Parameter.Type.INTEGER_ARRAY:
            pv.integer_array_value = v
        elif t == Parameter.Type.DOUBLE_ARRAY:
            pv.double_array_value = v
        elif t == Parameter.Type.STRING_ARRAY:
            pv.string_array_value = v
        return pv

    def to_parameter_msg(self) -> Any:
        return get_message("rcl_interfaces/msg/Parameter")(name=self._name, value=self.get_parameter_value())

    @classmethod
    def from_parameter_msg(cls, param_msg: Any) -> Parameter:
        return cls(param_msg.name, Parameter.Type(param_msg.value.type), parameter_value_to_python(param_msg.value))


def parameter_value_to_python(parameter_value: Any) -> Any:
    """rclpy.parameter.parameter_value_to_python."""
    t = Parameter.Type(parameter_value.type)
    if t == Parameter.Type.NOT_SET:
        return None
    if t == Parameter.Type.BOOL:
        return parameter_value.bool_value
    if t == Parameter.Type.INTEGER:
        return parameter_value.integer_value
    if t == Parameter.Type.DOUBLE:
        return parameter_value.double_value
    if t == Parameter.Type.STRING:
        return parameter_value.string_value
    if t == Parameter.Type.BYTE_ARRAY:
        return [bytes((b,)) for b in parameter_value.byte_array_value]
    if t == Parameter.Type.BOOL_ARRAY:
        return [bool(b) for b in parameter_value.bool_array_value]
    if t == Parameter.Type.INTEGER_ARRAY:
        return [int(v) for v in parameter_value.integer_array_value]
    if t == Parameter.Type.DOUBLE_ARRAY:
        return [float(v) for v in parameter_value.double_array_value]
    return list(parameter_value.string_array_value)


def ParameterDescriptor(**kwargs: Any) -> Any:  # noqa: N802  (a message class factory, rclpy spelling)
    """rcl_interfaces/msg/ParameterDescriptor."""
    return get_message("rcl_interfaces/msg/ParameterDescriptor")(**kwargs)


def SetParametersResult(**kwargs: Any) -> Any:  # noqa: N802
    """rcl_interfaces/msg/SetParametersResult."""
    return get_message("rcl_interfaces/msg/SetParametersResult")(**kwargs)
