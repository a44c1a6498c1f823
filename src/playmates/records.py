"""Interaction records in their plain-dict form: the one check every receiver applies.

A record (``robot``, ``sequence``, ``object_id``, ``context``, ``action_type``,
``parameters``, ``sound``, ...) reaches the relay over the network and the learner's journal
from the network or from disk. Both apply :func:`check_record`, so both refuse the same things
with the same words, each refusal naming the record by robot and sequence (``jenny#7``):

- ``sequence``: an integer 1..4294967294. The wire type is uint32; 0 means "none" and
  4294967295 (2^32 - 1) is what a wrapped or uninitialised counter shows, so neither is a record.
- ``sound``: a boolean, never the string ``"false"`` (which ``bool()`` would call true).
- ``context`` and ``parameters``: names mapped to value names, each key once (a message that
  repeats a key arrives as a list of pairs from :func:`fields`, refused here).
- text fields at most :data:`MAX_TEXT` characters and the whole record at most
  :data:`MAX_RECORD_BYTES` as JSON: a 20 MB string is an attack or a bug, not an interaction.
- with a domain, the object and the action must exist in it (no "teapot", no "kick") and the
  perceived context must agree with the object.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping
from typing import Any

from playmates.domain import Domain, DomainError
from playmates.errors import PlaymatesError

__all__ = [
    "MAX_RECORD_BYTES",
    "MAX_SEQUENCE",
    "MAX_TEXT",
    "RecordError",
    "check_record",
    "describe",
    "fields",
    "same_interaction",
]

#: The highest valid sequence (2^32 - 2; see the module docstring).
MAX_SEQUENCE = 2**32 - 2
#: Characters of any one text field, key or value.
MAX_TEXT = 256
#: Entries of ``context`` or ``parameters``.
MAX_ENTRIES = 32
#: Bytes of a whole record as JSON (extra keys included).
MAX_RECORD_BYTES = 16 * 1024

#: The keys that say what the interaction was; a record sent twice must agree on these.
SUBSTANCE = ("object_id", "context", "action_type", "parameters", "sound", "strategy", "demonstration")


class RecordError(PlaymatesError):
    """An interaction record was refused; the message names it (``jenny#7``) and why."""

    def __init__(self, message: str, robot: str = "?", sequence: Any = None, reason: str = "") -> None:
        super().__init__(message)
        self.robot = robot
        self.sequence = sequence
        self.reason = reason or message


def _short(value: Any, limit: int = 40) -> str:
    text = repr(value)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def describe(record: Any) -> str:
    """``jenny#7`` for any record, however broken (never raises)."""
    if not isinstance(record, Mapping):
        return f"a {type(record).__name__} (not a record)"
    robot = record.get("robot", "?")
    robot = robot if isinstance(robot, str) and len(robot) <= MAX_TEXT else _short(robot, 20)
    if "sequence" not in record:
        return f"{robot}#(no sequence)"
    sequence = record["sequence"]
    seq = str(sequence) if isinstance(sequence, int) and not isinstance(sequence, bool) else _short(sequence, 24)
    return f"{robot}#{seq}"


def fields(pairs: Iterable[tuple[str, str]]) -> dict[str, str] | list[tuple[str, str]]:
    """Key-value pairs of a message as a mapping; the pairs themselves when a key repeats.

    The list form is what :func:`check_record` refuses, naming the repeated key, so a message
    that says ``speed=fast`` and ``speed=slow`` is never silently read as one of them.
    """
    items = [(str(k), str(v)) for k, v in pairs]
    mapping = dict(items)
    return mapping if len(mapping) == len(items) else items


def _check_fields(name: str, value: Any) -> None:
    if isinstance(value, list) and all(isinstance(p, (list, tuple)) and len(p) == 2 for p in value):
        seen: dict[Any, Any] = {}
        for key, item in value:
            if key in seen:
                raise ValueError(f"'{name}' gives {key!r} twice ({seen[key]!r} and {item!r})")
            seen[key] = item
    if not isinstance(value, Mapping):
        raise ValueError(f"'{name}' must map names to value names, got {_short(value)}")
    if len(value) > MAX_ENTRIES:
        raise ValueError(f"'{name}' has {len(value)} entries; at most {MAX_ENTRIES}")
    for key, item in value.items():
        if not isinstance(key, str) or not isinstance(item, str):
            raise ValueError(f"'{name}' must map names to value names, got {_short(key)}: {_short(item)}")
        if not key or len(key) > MAX_TEXT or len(item) > MAX_TEXT:
            raise ValueError(f"'{name}' entry {_short(key)} is empty or longer than {MAX_TEXT} characters")


def _check_domain(record: Mapping[str, Any], domain: Domain) -> None:
    try:
        obj = domain.object(record["object_id"])
    except DomainError:
        raise ValueError(
            f"object {record['object_id']!r} is not in the {domain.name} domain; objects: "
            f"{', '.join(o.id for o in domain.objects)}"
        ) from None
    action_type = record["action_type"]
    if action_type not in domain.action_types:
        raise ValueError(f"action {action_type!r} is not in the {domain.name} domain; actions: "
                         f"{', '.join(domain.action_types)}")
    parameters = record.get("parameters", {})
    expected = [a.key for a in domain.parameters[action_type]]
    if sorted(parameters) != sorted(expected):
        raise ValueError(f"{action_type} takes the parameters {', '.join(expected)}, "
                         f"got {', '.join(parameters) or 'none'}")
    for attr in domain.parameters[action_type]:
        if parameters[attr.key] not in attr.values:
            raise ValueError(f"{action_type} {attr.key} {parameters[attr.key]!r} is not one of "
                             f"{', '.join(attr.values)}")
    features = dict(obj.features)
    for key, value in record.get("context", {}).items():
        if key in features and value != features[key]:
            raise ValueError(f"the context says {key}={value} but object {obj.id} has {key}={features[key]}")


def check_record(record: Any, *, robot: str | None = None, domain: Domain | None = None) -> None:
    """Raise :class:`RecordError` naming ``record`` and what is wrong with it; see the module docstring.

    ``robot``: the only robot whose records are wanted (None: any). ``domain``: check the
    object and the action against it (None: shape only).
    """
    name = describe(record)
    who = record.get("robot", "?") if isinstance(record, Mapping) else "?"
    seq = record.get("sequence") if isinstance(record, Mapping) else None
    try:
        _check(record, robot, domain)
    except ValueError as exc:
        raise RecordError(f"interaction {name} refused: {exc}", who if isinstance(who, str) else "?", seq,
                          str(exc)) from None


def _check(record: Any, robot: str | None, domain: Domain | None) -> None:
    if not isinstance(record, Mapping):
        raise ValueError("a record is a mapping of fields")
    for key, kind in (("robot", str), ("sequence", int), ("object_id", str), ("action_type", str), ("sound", bool)):
        if key not in record:
            raise ValueError(f"it lacks '{key}'")
        value = record[key]
        if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
            what = {"sound": "true or false (a boolean)", "sequence": "an integer"}.get(key, "text")
            raise ValueError(f"'{key}' must be {what}, got {_short(value)}")
    if robot is not None and record["robot"] != robot:
        raise ValueError(f"it is {record['robot']!r}'s record; only {robot!r}'s are taken here")
    if not 1 <= record["sequence"] <= MAX_SEQUENCE:
        raise ValueError(f"'sequence' must be 1..{MAX_SEQUENCE}, got {record['sequence']}")
    for key in ("robot", "object_id", "action_type", "strategy", "demonstration"):
        value = record.get(key, "")
        if key in ("strategy", "demonstration") and not isinstance(value, str):
            raise ValueError(f"'{key}' must be text, got {_short(value)}")
        if len(value) > MAX_TEXT:
            raise ValueError(f"'{key}' is {len(value)} characters long; at most {MAX_TEXT}")
    if not record["robot"]:
        raise ValueError("'robot' is empty")
    for key in ("context", "parameters"):
        _check_fields(key, record.get(key, {}))
    level = record.get("sound_level")
    if level is not None and (isinstance(level, bool) or not isinstance(level, (int, float))):
        raise ValueError(f"'sound_level' must be a number or null, got {_short(level)}")
    stamp = record.get("stamp", 0.0)
    if isinstance(stamp, bool) or not isinstance(stamp, (int, float)) or not math.isfinite(stamp):
        raise ValueError(f"'stamp' must be a finite number of seconds, got {_short(stamp)}")
    try:
        size = len(json.dumps(record, allow_nan=True))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"it cannot be written as JSON ({exc})") from None
    if size > MAX_RECORD_BYTES:
        raise ValueError(f"it is {size} bytes as JSON; at most {MAX_RECORD_BYTES}")
    if domain is not None:
        _check_domain(record, domain)


def same_interaction(a: Mapping[str, Any], b: Mapping[str, Any]) -> bool:
    """Whether two records with one (robot, sequence) say the same thing (:data:`SUBSTANCE`).

    The stamp and the sound level may differ by a conversion; what was done to what, and
    whether it sounded, may not.
    """
    empty = {"context": {}, "parameters": {}, "strategy": "", "demonstration": ""}
    return all(a.get(k, empty.get(k)) == b.get(k, empty.get(k)) for k in SUBSTANCE)
