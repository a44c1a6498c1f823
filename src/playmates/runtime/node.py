"""rclpy.node.Node over Cyclone DDS: names, parameters, publishers, subscriptions, timers, graph.

Names and parameter lists are rclpy Jazzy's (checked by tests/unit/test_runtime_api.py).
Not offered: services and clients (see docs/runtime.md: they do not interoperate between
rmw_cyclonedds and rmw_fastrtps, so parameter services are absent too), guard conditions,
waitables, /rosout and /parameter_events publishing, the type description service.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Callable
from typing import Any

from playmates.runtime import arguments as arguments_mod
from playmates.runtime import context as context_mod
from playmates.runtime import messages
from playmates.runtime.clock import Clock, ClockType, ROSClock
from playmates.runtime.dds import RawReader, RawWriter
from playmates.runtime.errors import (
    DdsRuntimeError,
    InvalidParameterException,
    InvalidParameterTypeException,
    InvalidParameterValueException,
    NotInitializedException,
    ParameterAlreadyDeclaredException,
    ParameterImmutableException,
    ParameterNotDeclaredException,
    ParameterUninitializedException,
)
from playmates.runtime.parameter import Parameter, ParameterDescriptor, SetParametersResult
from playmates.runtime.publisher import Publisher
from playmates.runtime.qos import (
    DurabilityPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_clock,
    qos_profile_services_default,
)
from playmates.runtime.rcutils_logger import RcutilsLogger
from playmates.runtime.subscription import Subscription
from playmates.runtime.timer import Rate, Timer

_NAME_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_TOKEN_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_USE_SIM_TIME = "use_sim_time"


def _validate_node_name(name: str) -> None:
    if not isinstance(name, str) or not _NAME_RE.match(name):
        raise DdsRuntimeError(
            f"invalid node name {name!r}: use letters, digits and '_' only, not starting with a digit"
        )


def _normalize_namespace(namespace: str | None) -> str:
    ns = namespace or ""
    if not ns.startswith("/"):
        ns = "/" + ns
    if len(ns) > 1:
        ns = ns.rstrip("/")
    if ns != "/" and not all(_TOKEN_RE.match(t) for t in ns[1:].split("/")):
        raise DdsRuntimeError(f"invalid namespace {namespace!r}: tokens of letters, digits and '_' separated by '/'")
    return ns


def expand_topic_name(topic: str, node_name: str, namespace: str) -> str:
    """rcl_expand_topic_name: '~' and relative names -> absolute, {node}/{ns} substituted."""
    if not isinstance(topic, str) or not topic:
        raise DdsRuntimeError(f"invalid topic name {topic!r}: it must be a non-empty string")
    fq_node = namespace.rstrip("/") + "/" + node_name
    name = topic.replace("{node}", node_name).replace("{ns}", namespace).replace("{namespace}", namespace)
    if name == "~":
        name = fq_node
    elif name.startswith("~/"):
        name = fq_node + name[1:]
    elif not name.startswith("/"):
        name = namespace.rstrip("/") + "/" + name
    tokens = name[1:].split("/")
    if name.endswith("/") or not all(_TOKEN_RE.match(t) for t in tokens):
        raise DdsRuntimeError(
            f"invalid topic name {topic!r} (expanded {name!r}): tokens of letters, digits and '_' "
            "not starting with a digit, separated by single '/'"
        )
    return name


class Node:
    """A ROS node (rclpy.node.Node); see the module doc for what is covered."""

    PARAM_REL_TOL = 1e-6

    def __init__(
        self,
        node_name: str,
        *,
        context: context_mod.Context | None = None,
        cli_args: list[str] | None = None,
        namespace: str | None = None,
        use_global_arguments: bool = True,
        enable_rosout: bool = True,
        start_parameter_services: bool = True,
        parameter_overrides: list[Parameter] | None = None,
        allow_undeclared_parameters: bool = False,
        automatically_declare_parameters_from_overrides: bool = False,
        enable_logger_service: bool = False,
    ) -> None:
        self._context = context_mod.get_default_context() if context is None else context
        if not self._context.ok():
            raise NotInitializedException("Node()")
        _validate_node_name(node_name)
        local = arguments_mod.parse(cli_args)
        if local.unparsed and "--ros-args" not in (cli_args or []):
            # rcl ignores arguments outside --ros-args; say so instead of ignoring them silently.
            RcutilsLogger(node_name).warning(
                f"cli_args {local.unparsed} are not inside a --ros-args section and are ignored "
                "(as rclpy does); write cli_args=['--ros-args', ...]"
            )
        self._arg_sets = [local] + ([self._context.arguments] if use_global_arguments else [])
        original_name = node_name
        for args in reversed(self._arg_sets):  # local wins: applied last
            node_name = args.node_name(original_name) or node_name
        _validate_node_name(node_name)
        ns = namespace
        for args in reversed(self._arg_sets):
            ns = args.namespace(original_name) or args.namespace(node_name) or ns
        self._node_name = node_name
        self._original_name = original_name
        self._namespace = _normalize_namespace(ns)
        self._publishers: list[Publisher] = []
        self._subscriptions: list[Subscription] = []
        self._timers: list[Timer] = []
        self._generation = 0
        self._destroyed = False
        self._executor: Any = None
        self._allow_undeclared = allow_undeclared_parameters
        self._parameters: dict[str, Parameter] = {}
        self._descriptors: dict[str, Any] = {}
        self._pre_set_callbacks: list[Callable[[list[Parameter]], list[Parameter]]] = []
        self._on_set_callbacks: list[Callable[[list[Parameter]], Any]] = []
        self._post_set_callbacks: list[Callable[[list[Parameter]], None]] = []
        self.default_callback_group: Any = None
        from playmates.runtime.callback_groups import MutuallyExclusiveCallbackGroup

        self.default_callback_group = MutuallyExclusiveCallbackGroup()
        self._logger = RcutilsLogger(self._logger_name())
        self._clock = ROSClock()
        self._clock_sub: Subscription | None = None

        overrides: dict[str, Any] = {}
        for args in reversed(self._arg_sets):
            overrides.update(args.parameters_for(self.get_fully_qualified_name(), self._node_name))
        self._parameter_overrides: dict[str, Parameter] = {}
        for name, value in overrides.items():
            try:
                self._parameter_overrides[name] = Parameter(name, value=value)
            except (TypeError, ValueError) as exc:
                raise InvalidParameterException(
                    f"override for parameter '{name}' of node {self.get_fully_qualified_name()} is not a "
                    f"valid parameter value ({value!r}): {exc}; lists must hold one type"
                ) from None
        for p in parameter_overrides or []:
            self._parameter_overrides[p.name] = p

        self._context.graph.add_node(self._namespace, self._node_name)
        # rclpy declares use_sim_time on every node and lets its TimeSource follow it.
        self.declare_parameter(_USE_SIM_TIME, False)
        if automatically_declare_parameters_from_overrides:
            for name, p in self._parameter_overrides.items():
                if name not in self._parameters:
                    self.declare_parameter(name, p.value)
        self._apply_use_sim_time(self.get_parameter(_USE_SIM_TIME).value)

    # ------------------------------------------------------------------ identity
    def _logger_name(self) -> str:
        if self._namespace == "/":
            return self._node_name
        return self._namespace[1:].replace("/", ".") + "." + self._node_name

    @property
    def publishers(self) -> list[Publisher]:
        return list(self._publishers)

    @property
    def subscriptions(self) -> list[Subscription]:
        return list(self._subscriptions)

    @property
    def clients(self) -> list[Any]:
        return []

    @property
    def services(self) -> list[Any]:
        return []

    @property
    def timers(self) -> list[Timer]:
        return list(self._timers)

    @property
    def guards(self) -> list[Any]:
        return []

    @property
    def waitables(self) -> list[Any]:
        return []

    @property
    def executor(self) -> Any:
        return self._executor

    @executor.setter
    def executor(self, new_executor: Any) -> None:
        if self._executor is new_executor:
            return
        if self._executor is not None:
            self._executor.remove_node(self)
        if new_executor is not None:
            new_executor.add_node(self)
        self._executor = new_executor

    @property
    def context(self) -> context_mod.Context:
        return self._context

    @property
    def handle(self) -> Node:
        return self

    def get_name(self) -> str:
        return self._node_name

    def get_namespace(self) -> str:
        return self._namespace

    def get_fully_qualified_name(self) -> str:
        return self._namespace.rstrip("/") + "/" + self._node_name

    def get_clock(self) -> Clock:
        return self._clock

    def get_logger(self) -> RcutilsLogger:
        return self._logger

    # ------------------------------------------------------------------ parameters
    def declare_parameter(self, name: str, value: Any = None, descriptor: Any = None, ignore_override: bool = False) -> Parameter:
        """Declare one parameter; an override (-p, --params-file, parameter_overrides) wins."""
        return self.declare_parameters("", [(name, value, descriptor)], ignore_override)[0]

    def declare_parameters(self, namespace: str, parameters: list[tuple[Any, ...]], ignore_override: bool = False) -> list[Parameter]:
        declared: list[Parameter] = []
        for entry in parameters:
            if isinstance(entry, str) or not isinstance(entry, (tuple, list)) or not 1 <= len(entry) <= 3:
                raise TypeError("Invalid parameter tuple: use (name,), (name, value) or (name, value, descriptor)")
            name = entry[0]
            value = entry[1] if len(entry) > 1 else None
            descriptor = entry[2] if len(entry) > 2 and entry[2] is not None else ParameterDescriptor()
            if not isinstance(name, str) or not name:
                raise TypeError("First element of a parameter tuple must be a non-empty string")
            full = f"{namespace}.{name}" if namespace else name
            declared.append(self._declare_one(full, value, descriptor, ignore_override))
        return declared

    def _declare_one(self, name: str, value: Any, descriptor: Any, ignore_override: bool) -> Parameter:
        if name in self._parameters:
            raise ParameterAlreadyDeclaredException([name])
        if not re.match(r"^[A-Za-z_][A-Za-z0-9_.]*$", name):
            raise InvalidParameterException(f"invalid parameter name {name!r}")
        typed_only = isinstance(value, Parameter.Type)
        if typed_only:
            declared_type = value
            value = None
        else:
            if isinstance(value, Parameter):
                value = value.value
            declared_type = Parameter.Type.from_parameter_value(value)
        descriptor.name = name
        if descriptor.type == 0:
            descriptor.type = int(declared_type)
        if not ignore_override and name in self._parameter_overrides:
            override = self._parameter_overrides[name]
            value = override.value
        if value is None and not descriptor.dynamic_typing and declared_type != Parameter.Type.NOT_SET:
            # Typed declaration without default and without override: uninitialized (Jazzy).
            self._descriptors[name] = descriptor
            self._parameters[name] = Parameter(name, Parameter.Type.NOT_SET, None)
            return self._parameters[name]
        if value is None and declared_type == Parameter.Type.NOT_SET:
            descriptor.dynamic_typing = True
        parameter = Parameter(name, value=value)
        self._descriptors[name] = descriptor
        result = self._set_one(parameter, declaring=True)
        if not result.successful:
            del self._descriptors[name]
            if result.reason.startswith("Wrong parameter type"):
                raise InvalidParameterTypeException(parameter, Parameter.Type(descriptor.type).name)
            raise InvalidParameterValueException(name, value, result.reason)
        return self._parameters[name]

    def undeclare_parameter(self, name: str) -> None:
        if name not in self._parameters:
            raise ParameterNotDeclaredException([name])
        if self._descriptors[name].read_only:
            raise ParameterImmutableException(name)
        del self._parameters[name]
        del self._descriptors[name]

    def has_parameter(self, name: str) -> bool:
        return name in self._parameters

    def get_parameter_types(self, names: list[str]) -> list[Parameter.Type]:
        return [self.get_parameter_type(n) for n in names]

    def get_parameter_type(self, name: str) -> Parameter.Type:
        if name not in self._parameters:
            raise ParameterNotDeclaredException([name])
        return self._parameters[name].type_

    def get_parameters(self, names: list[str]) -> list[Parameter]:
        if not all(isinstance(n, str) for n in names):
            raise TypeError("All names must be instances of type str")
        return [self.get_parameter(n) for n in names]

    def get_parameter(self, name: str) -> Parameter:
        if name in self._parameters:
            p = self._parameters[name]
            desc = self._descriptors.get(name)
            if p.type_ == Parameter.Type.NOT_SET and desc is not None and desc.type != 0 and not desc.dynamic_typing:
                raise ParameterUninitializedException(name)
            return p
        if self._allow_undeclared:
            return Parameter(name, Parameter.Type.NOT_SET, None)
        raise ParameterNotDeclaredException(name)

    def get_parameter_or(self, name: str, alternative_value: Parameter | None = None) -> Parameter:
        if alternative_value is None:
            alternative_value = Parameter(name, Parameter.Type.NOT_SET)
        return self._parameters.get(name, alternative_value)

    def get_parameters_by_prefix(self, prefix: str) -> dict[str, Parameter]:
        start = prefix + "." if prefix else ""
        return {n[len(start):]: p for n, p in self._parameters.items() if n.startswith(start)}

    def set_parameters(self, parameter_list: list[Parameter]) -> list[Any]:
        """Set each parameter on its own; returns one SetParametersResult per parameter."""
        results = []
        for p in parameter_list:
            if not isinstance(p, Parameter):
                raise TypeError(f"set_parameters expects Parameter objects, got {p!r}")
            if p.name not in self._parameters:
                if not self._allow_undeclared:
                    raise ParameterNotDeclaredException(p.name)
                self._descriptors[p.name] = ParameterDescriptor(name=p.name, dynamic_typing=True)
            results.append(self._set_many([p]))
        return results

    def set_parameters_atomically(self, parameter_list: list[Parameter]) -> Any:
        for p in parameter_list:
            if p.name not in self._parameters and not self._allow_undeclared:
                raise ParameterNotDeclaredException(p.name)
            self._descriptors.setdefault(p.name, ParameterDescriptor(name=p.name, dynamic_typing=True))
        return self._set_many(list(parameter_list))

    def _set_one(self, parameter: Parameter, declaring: bool = False) -> Any:
        return self._set_many([parameter], declaring=declaring)

    def _set_many(self, parameter_list: list[Parameter], declaring: bool = False) -> Any:
        for cb in self._pre_set_callbacks:
            parameter_list = cb(parameter_list)
            if not parameter_list:
                return SetParametersResult(successful=False, reason="parameter list cannot be empty, this might be due to pre_set_parameters_callback modifying the original parameters list.")
        for p in parameter_list:
            reason = self._check_descriptor(p, declaring)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
        if not declaring or parameter_list[0].name != _USE_SIM_TIME:
            for cb in self._on_set_callbacks:
                result = cb(parameter_list)
                if result is None or not hasattr(result, "successful"):
                    raise DdsRuntimeError(
                        f"on-set-parameters callback {cb!r} of node {self.get_fully_qualified_name()} must "
                        "return rcl_interfaces/msg/SetParametersResult"
                    )
                if not result.successful:
                    return result
        for p in parameter_list:
            self._parameters[p.name] = p
            if p.name == _USE_SIM_TIME and not declaring:
                self._apply_use_sim_time(p.value)
        for cb in self._post_set_callbacks:
            cb(parameter_list)
        return SetParametersResult(successful=True)

    def _check_descriptor(self, p: Parameter, declaring: bool) -> str:
        desc = self._descriptors[p.name]
        if desc.read_only and not declaring:
            return f"Trying to set a read-only parameter: {p.name}."
        if p.name == _USE_SIM_TIME and p.type_ != Parameter.Type.BOOL:
            return "Wrong parameter type, expected 'BOOL' for use_sim_time"
        if not desc.dynamic_typing and desc.type != 0 and p.type_ != Parameter.Type(desc.type) and p.type_ != Parameter.Type.NOT_SET:
            if not (p.type_.value >= 5 and p.value == [] and Parameter.Type(desc.type).value >= 5):
                return f"Wrong parameter type, parameter {p.name} is of type {Parameter.Type(desc.type).name}, setting it to {p.type_.name} is not allowed."
        if desc.integer_range and p.type_ == Parameter.Type.INTEGER:
            r = desc.integer_range[0]
            if not r.from_value <= p.value <= r.to_value or (r.step and (p.value - r.from_value) % r.step and p.value != r.to_value):
                return f"Parameter {p.name} out of range. Min: {r.from_value}, Max: {r.to_value}, value: {p.value}"
        if desc.floating_point_range and p.type_ == Parameter.Type.DOUBLE:
            r = desc.floating_point_range[0]
            v = p.value
            close = (math.isclose(v, r.from_value, rel_tol=self.PARAM_REL_TOL) or math.isclose(v, r.to_value, rel_tol=self.PARAM_REL_TOL))
            if not (r.from_value <= v <= r.to_value or close):
                return f"Parameter {p.name} out of range. Min: {r.from_value}, Max: {r.to_value}, value: {v}"
        return ""

    def list_parameters(self, prefixes: list[str], depth: int) -> Any:
        result = messages.get_message("rcl_interfaces/msg/ListParametersResult")()
        names = []
        for name in sorted(self._parameters):
            if prefixes and not any(name == p or name.startswith(p + ".") for p in prefixes):
                continue
            if depth and name.count(".") >= depth and not prefixes:
                continue
            names.append(name)
        result.names = names
        result.prefixes = sorted({n.rsplit(".", 1)[0] for n in names if "." in n})
        return result

    def add_pre_set_parameters_callback(self, callback: Callable[[list[Parameter]], list[Parameter]]) -> None:
        self._pre_set_callbacks.insert(0, callback)

    def add_on_set_parameters_callback(self, callback: Callable[[list[Parameter]], Any]) -> None:
        self._on_set_callbacks.insert(0, callback)

    def add_post_set_parameters_callback(self, callback: Callable[[list[Parameter]], None]) -> None:
        self._post_set_callbacks.insert(0, callback)

    def remove_pre_set_parameters_callback(self, callback: Callable[..., Any]) -> None:
        self._pre_set_callbacks.remove(callback)

    def remove_on_set_parameters_callback(self, callback: Callable[..., Any]) -> None:
        self._on_set_callbacks.remove(callback)

    def remove_post_set_parameters_callback(self, callback: Callable[..., Any]) -> None:
        self._post_set_callbacks.remove(callback)

    def describe_parameter(self, name: str) -> Any:
        if name not in self._descriptors:
            if self._allow_undeclared:
                return ParameterDescriptor()
            raise ParameterNotDeclaredException(name)
        return self._descriptors[name]

    def describe_parameters(self, names: list[str]) -> list[Any]:
        return [self.describe_parameter(n) for n in names]

    def set_descriptor(self, name: str, descriptor: Any, alternative_value: Any = None) -> Any:
        if name not in self._parameters:
            raise ParameterNotDeclaredException(name)
        if self._descriptors[name].read_only:
            raise ParameterImmutableException(name)
        descriptor.name = name
        self._descriptors[name] = descriptor
        if alternative_value is not None:
            self._set_one(Parameter(name, value=alternative_value.value if isinstance(alternative_value, Parameter) else alternative_value))
        return self.get_parameter(name).get_parameter_value()

    # ------------------------------------------------------------------ sim time
    def _apply_use_sim_time(self, enabled: bool) -> None:
        """rclpy TimeSource: follow /clock (BEST_EFFORT, depth 1) while use_sim_time is true."""
        if enabled and self._clock_sub is None:
            self._clock._set_ros_time_is_active(True)
            self._clock_sub = self.create_subscription(
                messages.get_message("rosgraph_msgs/msg/Clock"), "/clock", self._on_clock, qos_profile_clock
            )
        elif not enabled and self._clock_sub is not None:
            self.destroy_subscription(self._clock_sub)
            self._clock_sub = None
            self._clock._set_ros_time_is_active(False)

    def _on_clock(self, msg: Any) -> None:
        from playmates.runtime.time import Time

        self._clock.set_ros_time_override(Time.from_msg(msg.clock))

    # ------------------------------------------------------------------ names
    def resolve_topic_name(self, topic: str, *, only_expand: bool = False) -> str:
        expanded = expand_topic_name(topic, self._node_name, self._namespace)
        if only_expand:
            return expanded
        for args in self._arg_sets:
            for rule in args.remaps:
                if rule.source.startswith("__"):
                    continue
                if rule.node is not None and rule.node not in (self._node_name, self._original_name):
                    continue
                if expand_topic_name(rule.source, self._node_name, self._namespace) == expanded:
                    return expand_topic_name(rule.target, self._node_name, self._namespace)
        return expanded

    def resolve_service_name(self, service: str, *, only_expand: bool = False) -> str:
        return self.resolve_topic_name(service, only_expand=only_expand)

    # ------------------------------------------------------------------ entities
    def _check_alive(self, what: str) -> None:
        if self._destroyed:
            raise DdsRuntimeError(f"{what} on destroyed node {self.get_fully_qualified_name()}")
        if not self._context.ok():
            raise NotInitializedException(what)

    def _profile(self, qos_profile: QoSProfile | int, topic: str) -> QoSProfile:
        if isinstance(qos_profile, QoSProfile):
            profile = qos_profile
        elif isinstance(qos_profile, int) and not isinstance(qos_profile, bool):
            profile = QoSProfile(depth=qos_profile)
        else:
            raise DdsRuntimeError(f"QoS for {topic} must be a QoSProfile or a depth (int), got {qos_profile!r}")
        if profile.reliability == ReliabilityPolicy.BEST_AVAILABLE or profile.durability == DurabilityPolicy.BEST_AVAILABLE:
            resolved = QoSProfile(**profile.get_c_qos_profile())
            if resolved.reliability == ReliabilityPolicy.BEST_AVAILABLE:
                resolved.reliability = ReliabilityPolicy.RELIABLE
            if resolved.durability == DurabilityPolicy.BEST_AVAILABLE:
                resolved.durability = DurabilityPolicy.VOLATILE
            profile = resolved
        return profile

    def _dds_name(self, resolved: str, profile: QoSProfile) -> str:
        return resolved.lstrip("/") if profile.avoid_ros_namespace_conventions else "rt" + resolved

    def create_publisher(self, msg_type: Any, topic: str, qos_profile: QoSProfile | int, *, callback_group: Any = None, event_callbacks: Any = None, qos_overriding_options: Any = None, publisher_class: type = Publisher) -> Publisher:
        self._check_alive("create_publisher")
        typename = messages.type_name_of(msg_type)
        resolved = self.resolve_topic_name(topic)
        profile = self._profile(qos_profile, resolved)
        writer = RawWriter(self._context.topics, self._dds_name(resolved, profile), typename, profile)
        pub = publisher_class(writer, msg_type, resolved, profile, event_callbacks, callback_group or self.default_callback_group)
        pub._on_destroy.append(self._forget_publisher)
        self._publishers.append(pub)
        self._context.graph.add_endpoint(self._namespace, self._node_name, "writers", writer.gid)
        return pub

    def create_subscription(self, msg_type: Any, topic: str, callback: Callable[[Any], None], qos_profile: QoSProfile | int, *, callback_group: Any = None, event_callbacks: Any = None, qos_overriding_options: Any = None, raw: bool = False) -> Subscription:
        self._check_alive("create_subscription")
        typename = messages.type_name_of(msg_type)
        if not callable(callback):
            raise DdsRuntimeError(f"subscription callback for {topic} is not callable: {callback!r}")
        resolved = self.resolve_topic_name(topic)
        profile = self._profile(qos_profile, resolved)
        reader = RawReader(self._context.topics, self._dds_name(resolved, profile), typename, profile)
        sub = Subscription(reader, msg_type, resolved, callback, callback_group or self.default_callback_group, profile, raw, event_callbacks)
        sub._on_destroy.append(self._forget_subscription)
        self._subscriptions.append(sub)
        self._changed()
        self._context.graph.add_endpoint(self._namespace, self._node_name, "readers", reader.gid)
        return sub

    def create_client(self, srv_type: Any, srv_name: str, *, qos_profile: QoSProfile = qos_profile_services_default, callback_group: Any = None) -> Any:
        raise DdsRuntimeError(
            f"services are not available on the Cyclone DDS runtime (client for {srv_name}): "
            "they do not interoperate across RMWs; use topics (see docs/runtime.md)"
        )

    def create_service(self, srv_type: Any, srv_name: str, callback: Callable[..., Any], *, qos_profile: QoSProfile = qos_profile_services_default, callback_group: Any = None) -> Any:
        raise DdsRuntimeError(
            f"services are not available on the Cyclone DDS runtime (service {srv_name}): "
            "they do not interoperate across RMWs; use topics (see docs/runtime.md)"
        )

    def create_timer(self, timer_period_sec: float, callback: Callable[[], Any] | None, callback_group: Any = None, clock: Clock | None = None, autostart: bool = True) -> Timer:
        self._check_alive("create_timer")
        period_ns = int(float(timer_period_sec) * 1e9)
        if period_ns < 0:
            raise DdsRuntimeError(f"timer period must be >= 0 s, got {timer_period_sec}")
        timer = Timer(callback, callback_group or self.default_callback_group, period_ns, clock or self._clock, context=self._context, autostart=autostart)
        self._timers.append(timer)
        self._changed()
        return timer

    def create_guard_condition(self, callback: Callable[[], Any], callback_group: Any = None) -> Any:
        raise DdsRuntimeError("guard conditions are not offered by the Cyclone DDS runtime; use a timer or a Future")

    def create_rate(self, frequency: float, clock: Clock | None = None) -> Rate:
        if frequency <= 0:
            raise ValueError("frequency must be > 0")
        timer = Timer(None, None, int(1e9 / frequency), clock or Clock(clock_type=ClockType.STEADY_TIME), context=self._context)
        return Rate(timer, context=self._context)

    def _changed(self) -> None:
        self._generation += 1
        self._context.wake()

    def _forget_publisher(self, pub: Publisher, writer: RawWriter) -> None:
        if pub in self._publishers:
            self._publishers.remove(pub)
        if self._context.ok():
            self._context.graph.remove_endpoint(self._namespace, self._node_name, "writers", writer.gid)

    def _forget_subscription(self, sub: Subscription, reader: RawReader) -> None:
        if sub in self._subscriptions:
            self._subscriptions.remove(sub)
        self._changed()
        if self._context.ok():
            self._context.graph.remove_endpoint(self._namespace, self._node_name, "readers", reader.gid)

    def destroy_publisher(self, publisher: Publisher) -> bool:
        if publisher not in self._publishers:
            return False
        publisher.destroy()
        return True

    def destroy_subscription(self, subscription: Subscription) -> bool:
        if subscription not in self._subscriptions:
            return False
        subscription.destroy()
        return True

    def destroy_client(self, client: Any) -> bool:
        return False

    def destroy_service(self, service: Any) -> bool:
        return False

    def destroy_timer(self, timer: Timer) -> bool:
        if timer not in self._timers:
            return False
        timer.destroy()
        self._timers.remove(timer)
        self._changed()
        return True

    def destroy_guard_condition(self, guard: Any) -> bool:
        return False

    def destroy_rate(self, rate: Rate) -> bool:
        rate.destroy()
        return True

    def destroy_node(self) -> None:
        """Destroy every entity of the node and take it out of the graph."""
        if self._destroyed:
            return
        self._destroyed = True
        for pub in list(self._publishers):
            pub.destroy()
        for sub in list(self._subscriptions):
            sub.destroy()
        for timer in list(self._timers):
            timer.destroy()
        self._timers.clear()
        self._changed()
        if self._context.ok():
            self._context.graph.remove_node(self._namespace, self._node_name)
        if self._executor is not None:
            self._executor.remove_node(self)

    def add_waitable(self, waitable: Any) -> None:
        raise DdsRuntimeError("waitables are not offered by the Cyclone DDS runtime")

    def remove_waitable(self, waitable: Any) -> None:
        raise DdsRuntimeError("waitables are not offered by the Cyclone DDS runtime")

    # ------------------------------------------------------------------ graph
    def get_topic_names_and_types(self, no_demangle: bool = False) -> list[tuple[str, list[str]]]:
        return self._context.graph.topic_names_and_types(no_demangle)

    def get_service_names_and_types(self) -> list[tuple[str, list[str]]]:
        return []

    def _by_node(self, node_name: str, node_namespace: str, kind: str) -> list[tuple[str, list[str]]]:
        if (self.get_namespace(), self.get_name()) == (node_namespace, node_name):
            ents = self._publishers if kind == "publication" else self._subscriptions
            found: dict[str, set[str]] = {}
            for e in ents:
                found.setdefault(e.topic, set()).add(messages.type_name_of(e.msg_type))
            return sorted((k, sorted(v)) for k, v in found.items())
        return self._context.graph.names_and_types_by_node(node_name, node_namespace, kind)

    def get_publisher_names_and_types_by_node(self, node_name: str, node_namespace: str, no_demangle: bool = False) -> list[tuple[str, list[str]]]:
        return self._by_node(node_name, node_namespace, "publication")

    def get_subscriber_names_and_types_by_node(self, node_name: str, node_namespace: str, no_demangle: bool = False) -> list[tuple[str, list[str]]]:
        return self._by_node(node_name, node_namespace, "subscription")

    def get_service_names_and_types_by_node(self, node_name: str, node_namespace: str) -> list[tuple[str, list[str]]]:
        return []

    def get_client_names_and_types_by_node(self, node_name: str, node_namespace: str) -> list[tuple[str, list[str]]]:
        return []

    def get_node_names(self) -> list[str]:
        return [name for name, _ in self.get_node_names_and_namespaces()]

    def get_fully_qualified_node_names(self) -> list[str]:
        return [ns.rstrip("/") + "/" + name for name, ns in self.get_node_names_and_namespaces()]

    def get_node_names_and_namespaces(self) -> list[tuple[str, str]]:
        return self._context.graph.node_names_and_namespaces()

    def get_node_names_and_namespaces_with_enclaves(self) -> list[tuple[str, str, str]]:
        return [(name, ns, "/") for name, ns in self.get_node_names_and_namespaces()]

    def count_publishers(self, topic_name: str) -> int:
        resolved = self.resolve_topic_name(topic_name)
        return self._context.graph.count("publication", "rt" + resolved)

    def count_subscribers(self, topic_name: str) -> int:
        resolved = self.resolve_topic_name(topic_name)
        return self._context.graph.count("subscription", "rt" + resolved)

    def count_clients(self, service_name: str) -> int:
        return 0

    def count_services(self, service_name: str) -> int:
        return 0

    def get_publishers_info_by_topic(self, topic_name: str, no_mangle: bool = False) -> list[Any]:
        return self._info_by_topic(topic_name, no_mangle, "publication")

    def get_subscriptions_info_by_topic(self, topic_name: str, no_mangle: bool = False) -> list[Any]:
        return self._info_by_topic(topic_name, no_mangle, "subscription")

    def _info_by_topic(self, topic_name: str, no_mangle: bool, kind: str) -> list[Any]:
        dds_name = topic_name if no_mangle else "rt" + self.resolve_topic_name(topic_name)
        return self._context.graph.endpoint_infos(kind, dds_name)

    def wait_for_node(self, fully_qualified_node_name: str, timeout: float) -> bool:
        fq = fully_qualified_node_name if fully_qualified_node_name.startswith("/") else "/" + fully_qualified_node_name
        deadline = time.monotonic() + timeout
        while True:
            if fq in self.get_fully_qualified_node_names():
                return True
            if time.monotonic() >= deadline:
                return False
            time.sleep(0.05)

    def __repr__(self) -> str:
        return f"<Node {self.get_fully_qualified_name()}>"
