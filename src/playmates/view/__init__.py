"""``playmates view``: a live web page of a running session, the robots, or a bag being played.

- :mod:`playmates.view.state`: what the page shows, kept from plain values (no ROS), and the
  changes since a page's last update;
- :mod:`playmates.view.node`: the rclpy node (its own context) that subscribes to both robots'
  topics and feeds the state;
- :mod:`playmates.view.server`: the web server that pushes the changes to every open page;
- :mod:`playmates.view.cli`: the command.

Importing this package imports neither rclpy nor the web server.
"""

from __future__ import annotations

from playmates.errors import PlaymatesError

__all__ = ["ViewError"]


class ViewError(PlaymatesError):
    """The view cannot start: a bad option, a port in use, a robot name ROS refuses."""
