"""The one error class of the Dynamixel package."""

from playmates.errors import PlaymatesError


class DynamixelError(PlaymatesError):
    """A Dynamixel bus, servo or robot description problem; the message names the thing and the fix."""
