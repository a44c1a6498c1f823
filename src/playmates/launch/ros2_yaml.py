"""ROS 2 launch YAML files (``launch:``), read into the same :class:`~playmates.launch.graph.Graph`.

``ros2 launch`` reads these files with launch's own frontend; it is not on PyPI (the PyPI
``launch`` is another project), so the pure-pip launcher translates the subset the graphs use,
with launch's meanings:

- actions ``arg`` (name, default, description, choices), ``let`` (name, value), ``node`` (pkg,
  exec, name, namespace, param (with launch_ros' ``type:``), remap, args, ros_args, env, respawn,
  respawn_delay, respawn_max_retries, on_exit, output), ``executable`` (cmd, name, cwd, env, respawn,
  respawn_delay, respawn_max_retries, on_exit, output, shell), ``group`` (scoped, children),
  ``push-ros-namespace`` (namespace), ``include`` (file, arg), each with ``if``/``unless``;
- substitutions ``$(var NAME)``, ``$(env NAME)``, ``$(env NAME DEFAULT)``,
  ``$(find-pkg-share PKG)``, nested (``$(find-pkg-share $(var pkg))``);
- a parameter value given as text (after substitution) is read as YAML, as launch_ros does
  (``"8"`` is the integer 8, ``"true"`` a bool); ``param: [{from: FILE}]`` is a parameter file;
- a process stops the graph when it exits only with ``on_exit: shutdown`` (launch's default
  is to let it go), which is what the graph format calls ``required``.

Anything else (another action, attribute or substitution) is refused by name before anything
starts, so a file that runs here also runs under ``ros2 launch``.
"""

from __future__ import annotations

import difflib
import os
import shlex
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from playmates.launch.errors import LaunchError

__all__ = ["is_launch_file", "launch_arguments", "load_launch"]

ACTIONS: dict[str, set[str]] = {
    "arg": {"name", "default", "description", "choices"},
    "let": {"name", "value", "if", "unless"},
    "node": {"pkg", "exec", "name", "namespace", "param", "remap", "args", "ros_args", "env", "respawn",
             "respawn_delay", "respawn_max_retries", "on_exit", "output", "if", "unless"},
    "executable": {"cmd", "name", "cwd", "env", "respawn", "respawn_delay", "respawn_max_retries", "on_exit",
                   "output", "shell", "if", "unless"},
    "group": {"scoped", "children", "if", "unless"},
    "push-ros-namespace": {"namespace"},
    "include": {"file", "arg", "if", "unless"},
}
SUBSTITUTIONS = ("var", "env", "find-pkg-share")
_TRUE, _FALSE = {"true", "1"}, {"false", "0"}


def is_launch_file(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a ROS 2 launch YAML file (a mapping with ``launch:``) rather than a graph file."""
    path = Path(path)
    if path.name.endswith((".launch.yaml", ".launch.yml")):
        return True
    try:
        head = path.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return False
    return any(line.startswith("launch:") for line in head.splitlines())


def _read(path: Path) -> list[Any]:
    from playmates.launch.graph import _load_yaml

    data = _load_yaml(path, "launch file")
    if not isinstance(data, dict) or "launch" not in data:
        raise LaunchError(f"{path}: a ROS 2 launch YAML file is a mapping with 'launch:' and a list of actions")
    extra = sorted(set(data) - {"launch"})
    if extra:
        raise LaunchError(f"{path}: unknown top-level key(s) {', '.join(map(str, extra))}; only 'launch:' is allowed")
    actions = data["launch"]
    if not isinstance(actions, list):
        raise LaunchError(f"{path}: 'launch:' must be a list of actions (- arg: ..., - node: ...)")
    return actions


def _action(item: Any, where: str) -> tuple[str, dict[str, Any]]:
    if not isinstance(item, dict) or len(item) != 1:
        raise LaunchError(f"{where}: an action is a mapping with one key ({', '.join(ACTIONS)}), not {item!r}")
    ((kind, body),) = item.items()
    if kind not in ACTIONS:
        close = difflib.get_close_matches(str(kind), list(ACTIONS), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise LaunchError(f"{where}: unknown action {kind!r}{hint}; this launcher reads: {', '.join(ACTIONS)}")
    if body is None:
        body = {}
    if not isinstance(body, dict):
        raise LaunchError(f"{where}: '{kind}:' takes a mapping of attributes, not {body!r}")
    for key in body:
        if key not in ACTIONS[kind]:
            close = difflib.get_close_matches(str(key), sorted(ACTIONS[kind]), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise LaunchError(f"{where}: unknown attribute {key!r} of '{kind}'{hint}; allowed: "
                              f"{', '.join(sorted(ACTIONS[kind]))}")
    return str(kind), body


def _text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return "" if value is None else str(value)


def launch_arguments(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The top-level ``arg`` actions as ArgumentSpecs (for ``--show-args``)."""
    from playmates.launch.graph import ArgumentSpec

    path = Path(path)
    out: dict[str, ArgumentSpec] = {}
    for i, item in enumerate(_read(path)):
        kind, body = _action(item, f"{path}: launch[{i}]")
        if kind == "arg":
            name = _arg_name(body, f"{path}: launch[{i}]")
            choices = tuple(_text(c.get("value") if isinstance(c, dict) else c) for c in body.get("choices") or [])
            default = body.get("default")
            out[name] = ArgumentSpec(name, None if default is None else _text(default),
                                     _text(body.get("description")), choices)
    return out


def _arg_name(body: dict[str, Any], where: str) -> str:
    from playmates.launch.graph import _IDENT

    name = body.get("name")
    if not isinstance(name, str) or not _IDENT.match(name):
        raise LaunchError(f"{where}: 'name:' must be an identifier (letters, digits, _), got {name!r}")
    return name


@dataclass
class _Scope:
    """Launch configurations and the pushed namespace, as launch's context holds them."""

    values: dict[str, str]
    namespace: str = "/"
    file: Path = Path(".")
    declared: set[str] = field(default_factory=set)

    def child(self, file: Path | None = None) -> _Scope:
        return _Scope(dict(self.values), self.namespace, file or self.file, set(self.declared))


class _Loader:
    def __init__(self, roots: tuple[Path, ...], share: Path | None, environ: Mapping[str, str] | None) -> None:
        self.roots = roots
        self.share = share
        self.environ = os.environ if environ is None else environ
        self.entries: list[Any] = []
        self.stack: list[Path] = []

    # -- substitutions

    def sub(self, value: Any, scope: _Scope, where: str) -> str:
        """``value`` as text with every substitution evaluated in ``scope``."""
        return self._parse(_text(value), 0, scope, where, nested=False)[0]

    def _parse(self, text: str, i: int, scope: _Scope, where: str, *, nested: bool) -> tuple[str, int]:
        out: list[str] = []
        while i < len(text):
            if text.startswith("$(", i):
                inner, i = self._parse(text, i + 2, scope, where, nested=True)
                out.append(self._evaluate(inner, scope, where))
            elif nested and text[i] == ")":
                return "".join(out), i + 1
            else:
                out.append(text[i])
                i += 1
        if nested:
            raise LaunchError(f"{where}: unclosed '$(' in {text!r}; close it with ')'")
        return "".join(out), i

    def _evaluate(self, expression: str, scope: _Scope, where: str) -> str:
        words = expression.split()
        if not words:
            raise LaunchError(f"{where}: empty substitution $()")
        kind, args = words[0], words[1:]
        if kind == "var" and len(args) == 1:
            if args[0] in scope.values:
                return scope.values[args[0]]
            close = difflib.get_close_matches(args[0], sorted(scope.values), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise LaunchError(f"{where}: $(var {args[0]}) is not set{hint}; declare it with '- arg: {{name: {args[0]}}}' "
                              f"or '- let:'; set here: {', '.join(sorted(scope.values)) or 'nothing'}")
        if kind == "env" and len(args) in (1, 2):
            if args[0] in self.environ:
                return self.environ[args[0]]
            if len(args) == 2:
                return args[1]
            raise LaunchError(f"{where}: environment variable {args[0]!r} is not set ($(env {args[0]})); set it, or "
                              f"give a default: $(env {args[0]} VALUE)")
        if kind == "find-pkg-share" and len(args) == 1:
            return str(self.package_share(args[0], where))
        if kind in SUBSTITUTIONS:
            raise LaunchError(f"{where}: $({expression}) has the wrong number of words; write $(var NAME), "
                              "$(env NAME), $(env NAME DEFAULT) or $(find-pkg-share PACKAGE)")
        raise LaunchError(f"{where}: unknown substitution $({kind} ...); this launcher reads "
                          f"{', '.join(f'$({k} ...)' for k in SUBSTITUTIONS)}")

    def package_share(self, package: str, where: str) -> Path:
        """share/<package>: the source tree for playmates_ros, else the ament index."""
        from playmates.launch.graph import DEFAULT_PACKAGE

        if package == DEFAULT_PACKAGE:
            if self.share is not None:
                return self.share
            for root in self.roots:
                for candidate in (root / "ros_ws" / "src" / package, root):
                    if (candidate / "package.xml").is_file() and f"<name>{package}</name>" in (
                            candidate / "package.xml").read_text():
                        return candidate
        prefixes = [Path(p) for p in self.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
        for prefix in [*prefixes, Path(sys.prefix)]:
            if (prefix / "share" / package).is_dir():
                return prefix / "share" / package
        raise LaunchError(f"{where}: $(find-pkg-share {package}): package {package!r} not found (looked in the "
                          "repository and under AMENT_PREFIX_PATH)")

    def flag(self, value: Any, scope: _Scope, where: str) -> bool:
        if isinstance(value, bool):
            return value
        text = self.sub(value, scope, where).strip().lower()
        if text in _TRUE:
            return True
        if text in _FALSE:
            return False
        raise LaunchError(f"{where}: {value!r} -> {text!r} is not a boolean (true/false/1/0)")

    def number(self, value: Any, scope: _Scope, where: str) -> float:
        text = self.sub(value, scope, where)
        try:
            return float(text)
        except ValueError:
            raise LaunchError(f"{where}: {text!r} is not a number") from None

    def condition(self, body: dict[str, Any], scope: _Scope, where: str) -> bool:
        if "if" in body and not self.flag(body["if"], scope, f"{where}.if"):
            return False
        return not ("unless" in body and self.flag(body["unless"], scope, f"{where}.unless"))

    # -- actions

    def run(self, actions: list[Any], scope: _Scope, where: str) -> None:
        for i, item in enumerate(actions):
            here = f"{where}[{i}]"
            kind, body = _action(item, here)
            if kind == "arg":
                name = _arg_name(body, here)
                scope.declared.add(name)
                if name not in scope.values:
                    if "default" not in body:
                        raise LaunchError(f"{here}: argument {name!r} has no default; pass {name}:=VALUE")
                    scope.values[name] = self.sub(body["default"], scope, f"{here}.default")
                choices = [_text(c.get("value") if isinstance(c, dict) else c) for c in body.get("choices") or []]
                if choices and scope.values[name] not in choices:
                    raise LaunchError(f"{here}: argument {name}:={scope.values[name]!r} is not one of {', '.join(choices)}")
                continue
            if not self.condition(body, scope, here):
                continue
            if kind == "let":
                scope.values[_arg_name(body, here)] = self.sub(body.get("value"), scope, f"{here}.value")
            elif kind == "push-ros-namespace":
                from playmates.launch.graph import join_namespace

                scope.namespace = join_namespace(scope.namespace, self.sub(body.get("namespace"), scope, here), here)
            elif kind == "group":
                children = body.get("children") or []
                if not isinstance(children, list):
                    raise LaunchError(f"{here}: a group's 'children:' is a list of actions")
                scoped = self.flag(body.get("scoped", True), scope, f"{here}.scoped")
                self.run(children, scope.child() if scoped else scope, f"{here}.group.children")
            elif kind == "include":
                self.include(body, scope, here)
            elif kind == "node":
                self.entries.append(self.node(body, scope, here))
            else:
                self.entries.append(self.process(body, scope, here))

    def include(self, body: dict[str, Any], scope: _Scope, where: str) -> None:
        if "file" not in body:
            raise LaunchError(f"{where}: an include needs 'file:'")
        path = Path(self.sub(body["file"], scope, f"{where}.file"))
        if not path.is_absolute():
            path = scope.file.parent / path
        if not path.is_file():
            raise LaunchError(f"{where}: included file {path} does not exist")
        if path.resolve() in self.stack:
            raise LaunchError(f"{where}: {path} includes itself (through {' -> '.join(p.name for p in self.stack)})")
        inner = scope.child(path)
        inner.declared = set()
        for j, item in enumerate(body.get("arg") or []):
            if not isinstance(item, dict) or set(item) - {"name", "value"} or "name" not in item:
                raise LaunchError(f"{where}.arg[{j}]: an include's argument is {{name: NAME, value: VALUE}}")
            inner.values[_arg_name(item, f"{where}.arg[{j}]")] = self.sub(item.get("value"), scope, f"{where}.arg[{j}]")
        self.stack.append(path.resolve())
        try:
            self.run(_read(path), inner, f"{path}: launch")
        finally:
            self.stack.pop()

    def _common(self, body: dict[str, Any], scope: _Scope, where: str) -> dict[str, Any]:
        env: dict[str, str] = {}
        for j, item in enumerate(body.get("env") or []):
            if not isinstance(item, dict) or set(item) != {"name", "value"}:
                raise LaunchError(f"{where}.env[{j}]: an environment variable is {{name: NAME, value: VALUE}}")
            env[self.sub(item["name"], scope, where)] = self.sub(item["value"], scope, where)
        respawn = self.flag(body.get("respawn", False), scope, f"{where}.respawn")
        on_exit = self.sub(body.get("on_exit", ""), scope, f"{where}.on_exit")
        if on_exit not in ("", "shutdown"):
            raise LaunchError(f"{where}: on_exit {on_exit!r}: launch YAML knows only 'shutdown'")
        if respawn and on_exit:
            raise LaunchError(f"{where}: 'respawn: true' and 'on_exit: shutdown' contradict; drop one")
        return {
            "env": env,
            "required": on_exit == "shutdown",
            "respawn": respawn,
            "respawn_delay": self.number(body.get("respawn_delay", 0.0), scope, f"{where}.respawn_delay"),
            "respawn_max_retries": int(self.number(body.get("respawn_max_retries", -1), scope,
                                                   f"{where}.respawn_max_retries")),
            "where": where,
        }

    def node(self, body: dict[str, Any], scope: _Scope, where: str) -> Any:
        from playmates.launch.graph import _IDENT, NodeSpec, flatten_parameters, join_namespace

        for key in ("pkg", "exec"):
            if key not in body:
                raise LaunchError(f"{where}: a node needs 'pkg:' and 'exec:'")
        package = self.sub(body["pkg"], scope, f"{where}.pkg")
        executable = self.sub(body["exec"], scope, f"{where}.exec")
        if not _IDENT.match(executable):
            raise LaunchError(f"{where}: exec {executable!r} must be an identifier (the node's executable)")
        name = self.sub(body.get("name", executable), scope, f"{where}.name")
        if not _IDENT.match(name):
            raise LaunchError(f"{where}: node name {name!r} is not a valid ROS node name (letters, digits and '_')")
        namespace = join_namespace(scope.namespace, self.sub(body.get("namespace", ""), scope, f"{where}.namespace"),
                                   where)
        parameters: list[Path | dict[str, Any]] = []
        inline: dict[str, Any] = {}
        for j, item in enumerate(body.get("param") or []):
            here = f"{where}.param[{j}]"
            if isinstance(item, dict) and set(item) == {"from"}:
                if inline:
                    parameters.append(flatten_parameters(inline, here))
                    inline = {}
                parameters.append(self.parameter_file(self.sub(item["from"], scope, here), scope, here))
            elif isinstance(item, dict) and set(item) in ({"name", "value"}, {"name", "value", "type"}):
                kind = _text(item.get("type", "yaml"))
                inline[self.sub(item["name"], scope, here)] = self.typed(item["value"], kind, scope, here)
            else:
                raise LaunchError(f"{here}: a parameter is {{name: NAME, value: VALUE[, type: TYPE]}} or {{from: FILE}}, "
                                  f"not {item!r}")
        if inline:
            parameters.append(flatten_parameters(inline, where))
        remappings = []
        for j, item in enumerate(body.get("remap") or []):
            if not isinstance(item, dict) or set(item) != {"from", "to"}:
                raise LaunchError(f"{where}.remap[{j}]: a remapping is {{from: NAME, to: NAME}}")
            remappings.append((self.sub(item["from"], scope, where), self.sub(item["to"], scope, where)))
        arguments = shlex.split(self.sub(body.get("args", ""), scope, f"{where}.args"))
        ros_args = shlex.split(self.sub(body.get("ros_args", ""), scope, f"{where}.ros_args"))
        if ros_args:
            arguments += ["--ros-args", *ros_args]
        return NodeSpec(name=name, namespace=namespace, executable=executable, package=package,
                        parameters=tuple(parameters), remappings=tuple(remappings), arguments=tuple(arguments),
                        **self._common(body, scope, where))

    def typed(self, raw: Any, kind: str, scope: _Scope, where: str) -> Any:
        """A parameter value of launch_ros' ``type:`` (str, bool, int, float, list_of_*, yaml)."""
        if kind == "yaml":
            return self.value(raw, scope, where)
        scalar = {"str": str, "bool": bool, "int": int, "float": float}
        if kind.startswith("list_of_") and kind[8:] in scalar:
            if not isinstance(raw, list):
                raise LaunchError(f"{where}: type {kind} needs a list value, got {raw!r}")
            return [self.typed(v, kind[8:], scope, where) for v in raw]
        if kind not in scalar:
            raise LaunchError(f"{where}: type {kind!r} is not one of str, bool, int, float, list_of_str, "
                              "list_of_bool, list_of_int, list_of_float, yaml")
        if kind == "str":
            return self.sub(raw, scope, where)  # kept as text, never re-read as YAML
        value = self.value(raw, scope, where)
        if kind == "bool" and isinstance(value, bool):
            return value
        if kind == "int" and isinstance(value, int) and not isinstance(value, bool):
            return value
        if kind == "float" and isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        raise LaunchError(f"{where}: {value!r} is not of type {kind}")

    def value(self, raw: Any, scope: _Scope, where: str) -> Any:
        """A parameter value: text is substituted and read as YAML (launch_ros), lists item by item."""
        if isinstance(raw, list):
            return [self.value(v, scope, where) for v in raw]
        if isinstance(raw, dict):
            raise LaunchError(f"{where}: a parameter value is a scalar or a list; nest with dotted names instead")
        if not isinstance(raw, str):
            return raw
        text = self.sub(raw, scope, where)
        try:
            parsed = yaml.safe_load(text)
        except yaml.YAMLError:
            return text
        return parsed if isinstance(parsed, (str, int, float, bool, list)) else text

    def parameter_file(self, text: str, scope: _Scope, where: str) -> Path:
        from playmates.launch.graph import _has_ros_parameters, _load_yaml

        path = Path(text)
        if not path.is_absolute():
            path = scope.file.parent / path
        data = _load_yaml(path, f"{where}: parameter file")
        if not isinstance(data, dict) or not _has_ros_parameters(data):
            raise LaunchError(f"{where}: {path} is not a ROS 2 parameter file (expected 'NODE_NAME: ros__parameters: "
                              "{...}' or '/**: ros__parameters: {...}')")
        return path

    def process(self, body: dict[str, Any], scope: _Scope, where: str) -> Any:
        from playmates.launch.graph import _PROCESS_NAME, ProcessSpec

        if "cmd" not in body:
            raise LaunchError(f"{where}: an executable needs 'cmd:'")
        words = shlex.split(self.sub(body["cmd"], scope, f"{where}.cmd"))
        if not words:
            raise LaunchError(f"{where}: 'cmd:' is empty after substitution")
        name = self.sub(body.get("name", Path(words[0]).name), scope, f"{where}.name")
        if not _PROCESS_NAME.match(name):
            raise LaunchError(f"{where}: process name {name!r} may hold letters, digits, '_', '-', '.', '/'")
        cwd = Path(self.sub(body["cwd"], scope, f"{where}.cwd")) if "cwd" in body else None
        return ProcessSpec(name=name, command=tuple(words), cwd=cwd, **self._common(body, scope, where))


def load_launch(path: str | os.PathLike[str], given: Mapping[str, str], *, roots: Sequence[Path],
                share: Path | None = None, strict: bool = True, environ: Mapping[str, str] | None = None) -> Any:
    """Evaluate a launch YAML file with ``given`` arguments into a Graph (see the module docstring)."""
    from playmates.launch.graph import Graph, check_unique

    path = Path(path)
    declared = launch_arguments(path)
    if strict:
        for name in given:
            if name not in declared:
                close = difflib.get_close_matches(name, list(declared), n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise LaunchError(f"{path}: no argument {name!r}{hint}; it declares: {', '.join(declared) or 'none'}")
    loader = _Loader(tuple(roots), share, environ)
    scope = _Scope({k: v for k, v in given.items() if k in declared or not strict}, "/", path)
    loader.stack.append(path.resolve())
    loader.run(_read(path), scope, f"{path}: launch")
    entries = tuple(loader.entries)
    if not entries:
        raise LaunchError(f"{path}: no node or executable is left after the conditions and arguments")
    check_unique(entries)
    values = {name: scope.values[name] for name in declared}
    return Graph(path, path.name.removesuffix(".yaml").removesuffix(".launch"), "", values, entries, tuple(roots))
