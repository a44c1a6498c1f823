"""Node entries that share a ``container:`` become one process: ``python -m playmates_ros.container``.

A graph description asks for composition per node (``container: nodes`` puts the node in the
container ``<its namespace>/nodes``); the nodes keep their own names, namespaces, parameters
and remaps, so the ROS graph is the same as with one process per node. The container starts
where its first node stood in the file, respawns if its nodes respawn (all of them must agree),
and takes the union of their environments. Both launchers start it as a plain process.
"""

from __future__ import annotations

from collections.abc import Sequence

from playmates.launch.errors import LaunchError
from playmates.launch.graph import Entry, NodeSpec, ProcessSpec

__all__ = ["CONTAINER_PACKAGE", "compose"]

#: Only this package's executables can run in a container (playmates_ros.container imports them).
CONTAINER_PACKAGE = "playmates_ros"


def _check(node: NodeSpec) -> None:
    if node.package != CONTAINER_PACKAGE or node.module:
        raise LaunchError(f"{node.where}: only {CONTAINER_PACKAGE} executables run in a container; drop "
                          f"'container:' from {node.full_name} or its package/module")
    if node.arguments:
        raise LaunchError(f"{node.where}: a node in a container takes no 'arguments:' (only ROS arguments); "
                          f"drop 'container:' from {node.full_name}")


def _container(name: str, members: list[NodeSpec]) -> ProcessSpec:
    for field in ("respawn", "required", "respawn_delay", "respawn_max_retries"):
        values = {getattr(m, field) for m in members}
        if len(values) > 1:
            raise LaunchError(f"{members[0].where}: the nodes of container {name} disagree on '{field}' "
                              f"({', '.join(f'{m.full_name}: {getattr(m, field)}' for m in members)}); "
                              "a container starts and stops as one process")
    first = members[0]
    command: list[str] = ["python", "-m", f"{CONTAINER_PACKAGE}.container"]
    env: dict[str, str] = {}
    for member in members:
        command += ["--node", member.executable, *member.ros_args()]
        env.update(member.env)
    return ProcessSpec(name=name.lstrip("/"), command=tuple(command), env=env, required=first.required,
                       respawn=first.respawn, respawn_delay=first.respawn_delay,
                       respawn_max_retries=first.respawn_max_retries, where=first.where)


def compose(entries: Sequence[Entry]) -> tuple[Entry, ...]:
    """The entries with every container's nodes replaced by one process, in first-member order."""
    groups: dict[str, list[NodeSpec]] = {}
    for entry in entries:
        if isinstance(entry, NodeSpec) and entry.container:
            _check(entry)
            groups.setdefault(entry.container, []).append(entry)
    if not groups:
        return tuple(entries)
    out: list[Entry] = []
    placed: set[str] = set()
    for entry in entries:
        if isinstance(entry, NodeSpec) and entry.container:
            if entry.container not in placed:
                placed.add(entry.container)
                out.append(_container(entry.container, groups[entry.container]))
        else:
            out.append(entry)
    return tuple(out)
