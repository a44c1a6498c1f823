"""``playmates param list|get|set|dump|describe|load|delete``: ros2 param's verbs over the parameter services.

The calls go through rclpy's ``AsyncParameterClient`` (the services every rclpy and rclcpp node
offers: list_parameters, get_parameters, set_parameters, describe_parameters), and the flags
and printed formats are those of ros2param 0.32 (Jazzy), read off its sources: ``Integer value
is: 5``, ``Set parameter successful``, a dump as ``{/node: {ros__parameters: ...}}`` YAML.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from typing import Any

from playmates.tools.node import NodeName, node_names, parse_node_name
from playmates.tools.options import Ros2Exit, add_node_arguments

__all__ = ["register"]

#: ros2param waits this long for a node's parameter services.
SERVICE_TIMEOUT = 5.0
#: A request with no reply after this many seconds is sent again, up to REPLY_ATTEMPTS times.
REPLY_TIMEOUT = 2.0
REPLY_ATTEMPTS = 5

_GET_LABELS = {
    "PARAMETER_BOOL": ("Boolean value is:", "bool_value"),
    "PARAMETER_INTEGER": ("Integer value is:", "integer_value"),
    "PARAMETER_DOUBLE": ("Double value is:", "double_value"),
    "PARAMETER_STRING": ("String value is:", "string_value"),
    "PARAMETER_BYTE_ARRAY": ("Byte values are:", "byte_array_value"),
    "PARAMETER_BOOL_ARRAY": ("Boolean values are:", "bool_array_value"),
    "PARAMETER_INTEGER_ARRAY": ("Integer values are:", "integer_array_value"),
    "PARAMETER_DOUBLE_ARRAY": ("Double values are:", "double_array_value"),
    "PARAMETER_STRING_ARRAY": ("String values are:", "string_array_value"),
}
_TYPE_STRINGS = {
    "PARAMETER_BOOL": "boolean", "PARAMETER_INTEGER": "integer", "PARAMETER_DOUBLE": "double",
    "PARAMETER_STRING": "string", "PARAMETER_BYTE_ARRAY": "byte array", "PARAMETER_BOOL_ARRAY": "boolean array",
    "PARAMETER_INTEGER_ARRAY": "integer array", "PARAMETER_DOUBLE_ARRAY": "double array",
    "PARAMETER_STRING_ARRAY": "string array", "PARAMETER_NOT_SET": "not set",
}


def _type_key(type_id: int) -> str:
    from rcl_interfaces.msg import ParameterType

    for key in _TYPE_STRINGS:
        if getattr(ParameterType, key) == type_id:
            return key
    return ""


def _absolute(name: str | None) -> str | None:
    if not name:
        return None
    return name if name.startswith("/") else "/" + name


def _probe(args: argparse.Namespace) -> Any:
    from playmates.tools.probe import Probe

    return Probe(use_sim_time=bool(getattr(args, "use_sim_time", False)))


def _wait_for_node(tool: Any, args: argparse.Namespace, full_name: str) -> bool:
    """ros2node.api.wait_for_node: discovery, then up to ``--timeout`` s more for the node."""
    deadline = time.monotonic() + args.timeout
    while True:
        names = node_names(tool, args.spin_time if time.monotonic() < deadline else 0.0, args.include_hidden_nodes)
        if full_name in {n.full_name for n in names}:
            return True
        if time.monotonic() >= deadline or not tool.ok():
            return False
        tool.spin(0.1)


class _Client:
    """One remote node's parameter services, called synchronously through the probe's executor."""

    def __init__(self, tool: Any, node_name: str) -> None:
        from rclpy.parameter_client import AsyncParameterClient

        self.tool = tool
        self.node_name = node_name
        self.client = AsyncParameterClient(tool.node, node_name)

    def ready(self) -> bool:
        deadline = time.monotonic() + SERVICE_TIMEOUT
        while not self.client.services_are_ready():
            if time.monotonic() >= deadline or not self.tool.ok():
                return False
            self.tool.spin(0.1)
        return True

    def call(self, method: str, *args: Any, **kwargs: Any) -> Any:
        """``AsyncParameterClient.<method>(*args)``, sent again when no reply comes in REPLY_TIMEOUT s.

        rmw_fastrtps drops a reply whose reader its response writer has not matched yet, with
        only a warning on the server's side (ros2/rmw_fastrtps#842): ros2param then waits for
        ever. The parameter requests are idempotent, so sending one again is safe.
        """
        for _ in range(REPLY_ATTEMPTS):
            future = getattr(self.client, method)(*args, **kwargs)
            self.tool.executor.spin_until_future_complete(future, timeout_sec=REPLY_TIMEOUT)
            if future.done():
                if future.result() is None:
                    raise Ros2Exit(f"Exception while calling service of node {self.node_name}: {future.exception()}")
                return future.result()
            future.cancel()
            if not self.tool.ok():
                break
        raise Ros2Exit(f"No reply from the parameter services of node {self.node_name} to {method} "
                       f"({REPLY_ATTEMPTS} requests, {REPLY_TIMEOUT:g} s apart): is the node's executor spinning?")

    def require(self) -> None:
        if not self.ready():
            raise Ros2Exit(f"Wait for service timed out waiting for parameter services for node {self.node_name}")


def _call_node(args: argparse.Namespace, method: str, *call_args: Any) -> Any:
    """Wait for NODE and its parameter services as ros2param does, make one call, close the probe."""
    absolute = _absolute(args.node_name)
    tool = _probe(args)
    try:
        if not _wait_for_node(tool, args, absolute):
            raise Ros2Exit("Node not found")
        client = _Client(tool, absolute)
        client.require()
        return client.call(method, *call_args)
    finally:
        tool.close()


def _reason(result: Any) -> str:
    return f": {result.reason}" if result.reason else ""


def _param_list(args: argparse.Namespace) -> int:
    tool = _probe(args)
    try:
        names = node_names(tool, args.spin_time, args.include_hidden_nodes)
        wanted = _absolute(args.node_name)
        if wanted:
            if wanted not in [n.full_name for n in names]:
                raise Ros2Exit("Node not found")
            names = [n for n in names if n.full_name == wanted]
        regex = re.compile(args.filter[0]) if args.filter is not None else None
        responses: dict[NodeName, Any] = {}
        for name in names:
            client = _Client(tool, name.full_name)
            responses[name] = client.call("list_parameters", prefixes=args.param_prefixes) \
                if client.ready() else None
        for name in sorted(responses):
            response = responses[name]
            if response is None:
                print(f"Wait for service timed out waiting for parameter services for node {name}")
                continue
            found = sorted(response.result.names)
            if regex is not None:
                found = [p for p in found if regex.match(p)]
            if not args.node_name and found:
                print(f"{name.full_name}:")
            types: dict[str, str] = {}
            if args.param_type:
                client = _Client(tool, name.full_name)
                client.require()
                for descriptor in client.call("describe_parameters", found).descriptors:
                    types[descriptor.name] = _TYPE_STRINGS[_type_key(descriptor.type)]
            for p in found:
                print(f"  {p} (type: {types[p]})" if args.param_type else f"  {p}")
    finally:
        tool.close()
    return 0


def _param_get(args: argparse.Namespace) -> int:
    response = _call_node(args, "get_parameters", [args.parameter_name])
    if not response.values:
        raise Ros2Exit("Parameter not set")
    pvalue = response.values[0]
    key = _type_key(pvalue.type)
    if key == "PARAMETER_NOT_SET":
        label, value = "Parameter not set.", None
    elif key in _GET_LABELS:
        label, attribute = _GET_LABELS[key]
        value = getattr(pvalue, attribute)
        if key in ("PARAMETER_INTEGER_ARRAY", "PARAMETER_DOUBLE_ARRAY"):
            value = value.tolist()
    else:
        raise Ros2Exit(f"Unknown parameter type '{pvalue.type}'")
    if not args.hide_type:
        print(label, value) if value is not None else print(label)
    else:
        print(value)
    return 0


def _param_set(args: argparse.Namespace) -> int:
    from rcl_interfaces.msg import Parameter
    from rclpy.parameter import get_parameter_value

    parameter = Parameter(name=args.parameter_name, value=get_parameter_value(string_value=args.value))
    response = _call_node(args, "set_parameters", [parameter])
    result = response.results[0]
    if result.successful:
        print("Set parameter successful" + _reason(result))
    else:
        print("Setting parameter failed" + _reason(result), file=sys.stderr)
    return 0


def _insert(tree: dict[str, Any], key: str, value: Any) -> None:
    head, sep, rest = key.partition(".")
    if sep:
        _insert(tree.setdefault(head, {}), rest, value)
    else:
        tree[key] = value


def _param_dump(args: argparse.Namespace) -> int:
    import yaml
    from rclpy.parameter import parameter_value_to_python

    absolute = _absolute(args.node_name)
    tool = _probe(args)
    try:
        if not _wait_for_node(tool, args, absolute):
            raise Ros2Exit("Node not found")
        who = parse_node_name(absolute)
        client = _Client(tool, absolute)
        if not client.ready():
            print(f"Wait for service timed out waiting for parameter services for node {who.full_name}", file=sys.stderr)
            return 0
        names = sorted(client.call("list_parameters").result.names)
        values = client.call("get_parameters", names).values
    finally:
        tool.close()
    out: dict[str, Any] = {who.full_name: {"ros__parameters": {}}}
    for name, value in zip(names, values):
        _insert(out[who.full_name]["ros__parameters"], name, parameter_value_to_python(value))
    print(yaml.dump(out, default_flow_style=False))
    return 0


def _param_describe(args: argparse.Namespace) -> int:
    response = _call_node(args, "describe_parameters", args.parameter_names)
    for descriptor in response.descriptors:
        print("Parameter name:", descriptor.name)
        print("  Type:", _TYPE_STRINGS[_type_key(descriptor.type)])
        if descriptor.description:
            print("  Description:", descriptor.description)
        print("  Constraints:")
        if descriptor.read_only:
            print("    Read only: true")
        ranges = list(descriptor.floating_point_range) + list(descriptor.integer_range)
        if ranges:
            print("    Min value:", ranges[0].from_value)
            print("    Max value:", ranges[0].to_value)
            if ranges[0].step:
                print("    Step:", ranges[0].step)
        if descriptor.additional_constraints:
            print("    Additional constraints:", descriptor.additional_constraints)
    return 0


def _param_load(args: argparse.Namespace) -> int:
    from rclpy.parameter import parameter_dict_from_yaml_file

    try:
        names = list(parameter_dict_from_yaml_file(args.parameter_file, not args.no_use_wildcard).values())
    except (OSError, RuntimeError, ValueError, TypeError) as exc:
        raise Ros2Exit(f"cannot read parameter file {args.parameter_file}: {exc}") from None
    response = _call_node(args, "load_parameter_file", args.parameter_file, not args.no_use_wildcard)
    for parameter, result in zip(names, response.results):
        if result.successful:
            print(f"Set parameter {parameter.name} successful" + _reason(result))
        else:
            print(f"Set parameter {parameter.name} failed" + _reason(result), file=sys.stderr)
    return 0


def _param_delete(args: argparse.Namespace) -> int:
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue

    unset = Parameter(name=args.parameter_name, value=ParameterValue(type=ParameterType.PARAMETER_NOT_SET))
    result = _call_node(args, "set_parameters", [unset]).results[0]
    if result.successful:
        print("Deleted parameter successfully" + _reason(result))
    else:
        print("Deleting parameter failed" + _reason(result), file=sys.stderr)
    return 0


def _node_args(p: argparse.ArgumentParser) -> None:
    add_node_arguments(p)
    p.add_argument("node_name", help="Name of the ROS node")
    p.add_argument("--include-hidden-nodes", action="store_true", help="Consider hidden nodes as well")


def _timeout(p: argparse.ArgumentParser) -> None:
    p.add_argument("--timeout", metavar="N", type=int, default=1,
                   help="Wait for N seconds until node becomes available (default %(default)s sec)")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``param`` to the ``playmates`` command."""
    param = subparsers.add_parser("param", help="Various param related sub-commands (like ros2 param)",
                                  description="Various param related sub-commands, as ros2 param has them, over the "
                                              "parameter services.")
    verbs = param.add_subparsers(dest="verb", metavar="Call `playmates param <command> -h` for more detailed usage.",
                                 title="Commands")

    p = verbs.add_parser("delete", help="Delete parameter", description="Delete parameter.")
    _node_args(p)
    p.add_argument("parameter_name", help="Name of the parameter")
    _timeout(p)
    p.set_defaults(func=_param_delete)

    p = verbs.add_parser("describe", help="Show descriptive information about declared parameters",
                         description="Show descriptive information about declared parameters.")
    _node_args(p)
    p.add_argument("parameter_names", nargs="+", help="Names of the parameters")
    _timeout(p)
    p.set_defaults(func=_param_describe)

    p = verbs.add_parser("dump", help="Show all of the parameters of a node in a YAML file format",
                         description="Show all of the parameters of a node in a YAML file format.")
    _node_args(p)
    _timeout(p)
    p.set_defaults(func=_param_dump)

    p = verbs.add_parser("get", help="Get parameter", description="Get parameter.")
    _node_args(p)
    p.add_argument("parameter_name", help="Name of the parameter")
    p.add_argument("--hide-type", action="store_true", help="Hide the type information")
    _timeout(p)
    p.set_defaults(func=_param_get)

    p = verbs.add_parser("list", help="Output a list of available parameters",
                         description="Output a list of available parameters.")
    add_node_arguments(p)
    p.add_argument("node_name", nargs="?", help="Name of the ROS node")
    p.add_argument("--filter", nargs=1,
                   help="Only parameters matching the regex expression will be showed. Supports `re` regex syntax.")
    p.add_argument("--include-hidden-nodes", action="store_true", help="Consider hidden nodes as well")
    p.add_argument("--param-prefixes", nargs="+", default=[], help="Only list parameters with the provided prefixes")
    p.add_argument("--param-type", action="store_true", help="Print parameter types with parameter names")
    p.set_defaults(func=_param_list)

    p = verbs.add_parser("load", help="Load parameter file for a node", description="Load parameter file for a node.")
    _node_args(p)
    p.add_argument("parameter_file", help="Parameter file")
    p.add_argument("--no-use-wildcard", action="store_true",
                   help="Do not load parameters in the '/**' namespace into the node")
    _timeout(p)
    p.set_defaults(func=_param_load)

    p = verbs.add_parser("set", help="Set parameter", description="Set parameter.")
    _node_args(p)
    p.add_argument("parameter_name", help="Name of the parameter")
    p.add_argument("value", help="Value of the parameter")
    _timeout(p)
    p.set_defaults(func=_param_set)

    param.set_defaults(func=lambda a: (param.print_help(), 0)[1])
