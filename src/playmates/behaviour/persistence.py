"""The behaviour node's durable session state, so a killed node resumes where it stopped.

The state (sequence, completed and skipped interactions, the role's saliencies and random
generator, unacknowledged records, the turn, the partner's last observed record) is one JSON
document, replaced atomically: written to a temporary file, fsync'ed, renamed over the old one,
and the directory fsync'ed, so a kill at any moment leaves either the old or the new state,
never a torn one. A file that does not parse is moved aside (kept, not deleted) and reported.
"""

from __future__ import annotations

import json
import logging
import os
from pathlib import Path
from typing import Any

from playmates.behaviour import BehaviourError

log = logging.getLogger(__name__)

FORMAT = "playmates-behaviour-session/1"


class SessionStore:
    """Read and atomically replace one session file."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.writes = 0
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise BehaviourError(
                f"cannot create the folder of the session file {self.path}: {exc.strerror}; "
                "give the behaviour node a writable 'state_file' path"
            ) from exc

    def load(self) -> dict[str, Any] | None:
        """Return the saved state, or None when there is none (a fresh session)."""
        try:
            text = self.path.read_text(encoding="utf-8")
        except FileNotFoundError:
            return None
        except OSError as exc:
            raise BehaviourError(f"cannot read the session file {self.path}: {exc.strerror}") from exc
        try:
            state = json.loads(text)
            if not isinstance(state, dict) or state.get("format") != FORMAT:
                raise ValueError(f"not a {FORMAT} document")
        except ValueError as exc:
            aside = self.path.with_name(self.path.name + ".corrupt")
            os.replace(self.path, aside)
            raise BehaviourError(
                f"session file {self.path} is damaged ({exc}); moved it to {aside}. Restart to begin "
                "a fresh session, or restore a good copy to resume"
            ) from exc
        return state

    def save(self, state: dict[str, Any]) -> None:
        """Replace the session file with ``state`` atomically and durably."""
        document = dict(state, format=FORMAT)
        tmp = self.path.with_name(f".{self.path.name}.tmp")
        try:
            with open(tmp, "w", encoding="utf-8") as out:
                json.dump(document, out, sort_keys=True, allow_nan=True)
                out.flush()
                os.fsync(out.fileno())
            os.replace(tmp, self.path)
            fd = os.open(self.path.parent, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
        except OSError as exc:
            raise BehaviourError(f"cannot write the session file {self.path}: {exc.strerror}") from exc
        self.writes += 1

    def clear(self) -> None:
        """Remove the session file (a new session starts from scratch)."""
        self.path.unlink(missing_ok=True)
