"""Start a playmates graph description under ros2 launch.

    ros2 launch playmates_ros graph.launch.py graph:=robot robot:=jimmy

``graph`` is a file, or the name of one in share/playmates_ros/graphs/; every other
``name:=value`` goes to the graph's own arguments. The pure-pip equivalent is
``playmates launch robot robot:=jimmy`` (docs/launch.md).
"""

from playmates_ros.launch_description import generate_graph_launch_description


def generate_launch_description():
    """The launch description ros2 launch asks for."""
    return generate_graph_launch_description()
