"""``${...}`` substitutions in graph descriptions.

launch's own substitution classes need a running LaunchContext and only exist where ROS 2 is
installed, and the pure-pip launcher must give the same results, so both sides evaluate the
graph here, once, to plain strings. The syntax is a small, shell-like subset:

- ``${name}``: a graph argument or a ``for_each`` variable;
- ``${env:NAME}`` / ``${env:NAME:-default}``: an environment variable;
- ``${path:relative/file}``: the first existing ``root/relative/file`` over the search roots
  (the repository, then the package share directory, then the graph's own directory);
- ``$$``: a literal ``$``.

Substitutions nest (``${path:hw/${robot}.yaml}``).
"""

from __future__ import annotations

import difflib
import os
from collections.abc import Callable, Mapping

from playmates.launch.errors import LaunchError


class Substituter:
    """Evaluates substitutions against variables and a path resolver."""

    def __init__(
        self,
        variables: Mapping[str, str],
        resolve_path: Callable[[str, str], str],
        environ: Mapping[str, str] | None = None,
    ) -> None:
        self.variables = dict(variables)
        self.resolve_path = resolve_path
        self.environ = os.environ if environ is None else environ

    def child(self, **more: str) -> Substituter:
        """A substituter that also knows ``more`` (a for_each variable)."""
        return Substituter({**self.variables, **more}, self.resolve_path, self.environ)

    def __call__(self, text: str, where: str) -> str:
        """Return ``text`` with every substitution replaced; ``where`` names it in errors."""
        value, end = self._parse(text, 0, where, nested=False)
        assert end == len(text)
        return value

    @staticmethod
    def has_substitution(text: str) -> bool:
        """Whether ``text`` contains a ``${`` (a value whose type launch would re-parse)."""
        return "${" in text.replace("$$", "")

    def _parse(self, text: str, i: int, where: str, *, nested: bool) -> tuple[str, int]:
        out: list[str] = []
        n = len(text)
        while i < n:
            c = text[i]
            if c == "$" and text.startswith("$$", i):
                out.append("$")
                i += 2
            elif c == "$" and text.startswith("${", i):
                inner, i = self._parse(text, i + 2, where, nested=True)
                out.append(self._evaluate(inner, where))
            elif c == "}" and nested:
                return "".join(out), i + 1
            else:
                out.append(c)
                i += 1
        if nested:
            raise LaunchError(f"{where}: unclosed '${{' in {text!r}; close it with '}}' (or write '$$' for a literal '$')")
        return "".join(out), i

    def _evaluate(self, expression: str, where: str) -> str:
        kind, sep, rest = expression.partition(":")
        if sep and kind == "env":
            name, dflt_sep, default = rest.partition(":-")
            if name in self.environ:
                return self.environ[name]
            if dflt_sep:
                return default
            raise LaunchError(
                f"{where}: environment variable {name!r} is not set (${{env:{name}}}); "
                f"set it, or give a default: ${{env:{name}:-VALUE}}"
            )
        if sep and kind == "path":
            return self.resolve_path(rest, where)
        if sep:
            raise LaunchError(
                f"{where}: unknown substitution kind {kind!r} in ${{{expression}}}; "
                "use ${name}, ${env:NAME}, ${env:NAME:-default} or ${path:relative/path}"
            )
        name = expression.strip()
        if name in self.variables:
            return self.variables[name]
        known = sorted(self.variables)
        close = difflib.get_close_matches(name, known, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise LaunchError(
            f"{where}: unknown argument ${{{name}}}{hint}; the graph declares: "
            f"{', '.join(known) or 'no arguments'} (declare it under 'arguments:')"
        )
