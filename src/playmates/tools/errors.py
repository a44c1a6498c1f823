"""The tools' error: a wrong name, type, value or flag, said with what to do instead."""

from playmates.errors import PlaymatesError

__all__ = ["ToolError"]


class ToolError(PlaymatesError):
    """A tool cannot do what it was asked; the message says why and what would work."""
