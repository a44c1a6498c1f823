"""Start a graph of nodes, each in its own process, from one YAML graph description.

The same description drives ``ros2 launch playmates_ros graph.launch.py graph:=...`` on the robots
(through :mod:`playmates_ros.launch_description`) and ``playmates launch GRAPH`` on pip-only
machines (through :mod:`playmates.launch.supervisor`). See docs/launch.md for the format.
"""

from playmates.launch.errors import LaunchError
from playmates.launch.graph import Graph, NodeSpec, ProcessSpec, load_graph, read_graph

__all__ = ["Graph", "LaunchError", "NodeSpec", "ProcessSpec", "load_graph", "read_graph"]
