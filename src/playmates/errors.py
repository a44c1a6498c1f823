"""The root of the project's exceptions.

Every subpackage defines its own Error class derived from PlaymatesError, so callers can catch
one concern (``DynamixelError``, ``BagError``) or everything the project raises. Messages name
the thing that is wrong and how to fix it.
"""


class PlaymatesError(Exception):
    """Base class of every error the project raises on purpose."""
