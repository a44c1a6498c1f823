"""The launcher's error class."""

from __future__ import annotations

from playmates.errors import PlaymatesError


class LaunchError(PlaymatesError):
    """A graph description is wrong, or a graph could not be started; the message says where."""
