"""``playmates interface show|list|package|packages``: ros2 interface's verbs.

The interfaces are found as rosidl_runtime_py finds them (it has no wheel): the ament resource
index ``rosidl_interfaces`` under every prefix of ``AMENT_PREFIX_PATH`` (or this environment's
own prefix, where the ROS wheels and playmates_msgs install), each package listing its
``msg/X.msg``, ``srv/Y.srv`` and ``action/Z.action`` files in ``share/<package>/``. ``show``
prints a definition as ros2interface 0.32 does, with rosidl_adapter's parser deciding which
lines are comments and which fields are nested types (expanded below, indented by a tab).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections import defaultdict
from pathlib import Path

from playmates.tools.options import Ros2Exit

__all__ = ["interface_path", "interfaces", "prefixes", "register"]

_KINDS = {"msg": ".msg", "srv": ".srv", "action": ".action"}


def prefixes() -> list[Path]:
    """Install prefixes to search: AMENT_PREFIX_PATH, else this interpreter's environment."""
    text = os.environ.get("AMENT_PREFIX_PATH", "")
    found = [Path(p) for p in text.split(os.pathsep) if p]
    return found or [Path(sys.prefix)]


def interfaces(kind: str | None = None, packages: list[str] | None = None) -> dict[str, list[str]]:
    """``{package: ["msg/String", ...]}`` (rosidl_runtime_py.get_interfaces and its per-kind variants).

    A package asked for by name that has no interfaces raises LookupError, as there.
    """
    out: dict[str, list[str]] = {}
    for prefix in prefixes():
        index = prefix / "share" / "ament_index" / "resource_index" / "rosidl_interfaces"
        if not index.is_dir():
            continue
        for entry in sorted(index.iterdir()):
            if entry.name in out or (packages is not None and entry.name not in packages):
                continue
            names = []
            for line in entry.read_text().splitlines():
                line = line.strip()
                folder, _, file = line.partition("/")
                suffix = _KINDS.get(folder)
                if "_" in line or suffix is None or (kind is not None and folder != kind):
                    continue  # rosidl_runtime_py hides names with '_' (generated request/response parts)
                for ending in (suffix, ".idl"):
                    if file.endswith(ending):
                        names.append(f"{folder}/{file[: -len(ending)]}")
            out[entry.name] = sorted(set(names))
    for name in packages or []:
        if name not in out:
            raise LookupError(f"Unknown package '{name}'")
    return out


def interface_path(identifier: str) -> Path:
    """``pkg/msg/Name`` -> its definition file (rosidl_runtime_py.get_interface_path)."""
    pkg, kind, name = identifier.split("/")
    for prefix in prefixes():
        path = prefix / "share" / pkg / kind / f"{name}{_KINDS.get(kind, '.' + kind)}"
        if path.is_file():
            return path
    if not any((prefix / "share" / pkg).is_dir() for prefix in prefixes()):
        raise LookupError(f"Unknown package '{pkg}'")
    raise LookupError(f"Could not find the interface '{path}'")


# ---------------------------------------------------------------------- show
class _Line:
    """One line of a definition, parsed as ros2interface's InterfaceTextLine parses it."""

    def __init__(self, pkg: str, name: str, text: str) -> None:
        from rosidl_adapter.parser import (
            ACTION_REQUEST_RESPONSE_SEPARATOR,
            SERVICE_REQUEST_RESPONSE_SEPARATOR,
            parse_message_string,
        )

        self.text = text
        self.spec = None
        if text not in (SERVICE_REQUEST_RESPONSE_SEPARATOR, ACTION_REQUEST_RESPONSE_SEPARATOR):
            self.spec = parse_message_string(pkg_name=pkg, msg_name=name, message_string=text)

    @property
    def _field(self):  # noqa: ANN202 - rosidl_adapter's Field
        return self.spec.fields[0] if self.spec and self.spec.fields else None

    @property
    def _constant(self):  # noqa: ANN202
        return self.spec.constants[0] if self.spec and self.spec.constants else None

    def is_comment(self) -> bool:
        return bool(self.spec and self.spec.annotations.get("comment"))

    def trailing_comment(self) -> str | None:
        for item in (self._field, self._constant):
            if item is not None and item.annotations.get("comment"):
                return item.annotations["comment"][0]
        return None

    def nested_type(self) -> str | None:
        field = self._field
        if field is None or "/" not in str(field.type):
            return None
        text = str(field.type)
        if field.type.is_array:
            text = text[: text.find("[")]
        return text.replace("/", "/msg/")


def _show(identifier: str, comments: bool, nested_comments: bool, indent: int = 0) -> None:
    parts = identifier.split("/")
    if len(parts) != 3:
        raise ValueError(f"Invalid name '{identifier}'. Expected three parts separated by '/'")
    pkg, _, name = parts
    path = interface_path(identifier)
    for raw in path.read_text(encoding="utf-8").splitlines():
        line = _Line(pkg, name, raw.rstrip())
        text = line.text
        skip = False
        if not comments:
            if not text or line.is_comment():
                skip = True
            else:
                trailing = line.trailing_comment()
                if trailing:
                    # Up to the comment's '#': what ros2interface's own tests expect
                    # ('bool BOOL_CONST=true' for 'bool BOOL_CONST=true # Comment').
                    text = text[: text.rfind(trailing)].rstrip().removesuffix("#").rstrip()
        if not skip:
            print(f"{indent * chr(9)}{text}" if text else "")
        nested = line.nested_type()
        if nested:
            _show(nested, nested_comments, nested_comments, indent + 1)


def _interface_show(args: argparse.Namespace) -> int:
    identifier = args.type
    if identifier == "-":
        if sys.stdin.isatty():
            raise Ros2Exit("expected stdin pipe")
        identifier = sys.stdin.readline().strip()
    if not identifier:
        raise Ros2Exit("the passed value is empty")
    try:
        _show(identifier, not args.no_comments, args.all_comments)
    except (ValueError, LookupError) as exc:
        raise Ros2Exit(str(exc)) from None
    return 0


# ---------------------------------------------------------------------- list / package / packages
def _print_kind(title: str, kind: str) -> None:
    print(f"{title}:")
    found = interfaces(kind)
    for pkg in sorted(found):
        for item in sorted(found[pkg]):
            print(f"    {pkg}/{item}")


def _interface_list(args: argparse.Namespace) -> int:
    chosen = [(args.only_msgs, "Messages", "msg"), (args.only_srvs, "Services", "srv"),
              (args.only_actions, "Actions", "action")]
    for flag, title, kind in chosen:
        if flag or not any(c[0] for c in chosen):
            _print_kind(title, kind)
    return 0


def _interface_package(args: argparse.Namespace) -> int:
    kinds = [k for flag, k in ((args.only_msgs, "msg"), (args.only_srvs, "srv"), (args.only_actions, "action")) if flag]
    found: dict[str, list[str]] = defaultdict(list)
    try:
        for kind in kinds or [None]:
            for pkg, names in interfaces(kind, [args.package_name]).items():
                found[pkg] += names
    except LookupError as exc:
        raise Ros2Exit(str(exc)) from None
    for pkg in sorted(found):
        for item in found[pkg]:
            print(f"{pkg}/{item}")
    return 0


def _interface_packages(args: argparse.Namespace) -> int:
    kind = "msg" if args.only_msgs else "srv" if args.only_srvs else "action" if args.only_actions else None
    for pkg, names in sorted(interfaces(kind).items()):
        if names or kind is None:
            print(pkg)
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``interface`` to the ``playmates`` command."""
    parser = subparsers.add_parser("interface", help="Show information about ROS interfaces (like ros2 interface)",
                                   description="Show information about ROS interfaces, as ros2 interface does.")
    verbs = parser.add_subparsers(dest="verb", title="Commands",
                                  metavar="Call `playmates interface <command> -h` for more detailed usage.")
    for name, help_text, func in (("list", "List all interface types available", _interface_list),
                                  ("package", "Output a list of available interface types within one package",
                                   _interface_package)):
        p = verbs.add_parser(name, help=help_text, description=help_text + ".")
        p.add_argument("-m", "--only-msgs", action="store_true", help="Print out only the message types")
        p.add_argument("-s", "--only-srvs", action="store_true", help="Print out only the service types")
        p.add_argument("-a", "--only-actions", action="store_true", help="Print out only the action types")
        if name == "package":
            p.add_argument("package_name", help="Name of the ROS package (e.g. 'example_interfaces')")
        p.set_defaults(func=func)

    p = verbs.add_parser("packages", help="Output a list of packages that provide interfaces",
                         description="Output a list of packages that provide interfaces.")
    p.add_argument("-m", "--only-msgs", action="count", help="Only list packages that generate messages")
    p.add_argument("-s", "--only-srvs", action="count", help="Only list packages that generate services")
    p.add_argument("-a", "--only-actions", action="count", help="Only list packages that generate actions")
    p.set_defaults(func=_interface_packages)

    p = verbs.add_parser("show", help="Output the interface definition", description="Output the interface definition.")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--all-comments", default=False, action="store_true",
                       help="Show all comments, including for nested interface definitions")
    group.add_argument("--no-comments", default=False, action="store_true", help="Show no comments or whitespace")
    p.add_argument("type", help="Show an interface definition (e.g. 'example_interfaces/msg/String'). Passing '-' reads "
                                "the argument from stdin (e.g. 'playmates topic type /chatter | playmates interface show -').")
    p.set_defaults(func=_interface_show)
    parser.set_defaults(func=lambda a: (parser.print_help(), 0)[1])
