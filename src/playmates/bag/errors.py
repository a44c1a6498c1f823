"""The bag tools' error class."""

from __future__ import annotations

from playmates.errors import PlaymatesError


class BagError(PlaymatesError):
    """A bag is missing, corrupted or cannot be written; the message names the file and the problem."""
