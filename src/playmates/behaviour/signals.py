"""What goes into the behaviour machine (percepts, statuses, messages) and what comes out.

Plain frozen dataclasses, so the core never sees a ROS message and tests can write events by
hand; the node converts at the topic boundary. Times are seconds on the node's clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any


# ---- inputs -------------------------------------------------------------------------------
@dataclass(frozen=True)
class Blob:
    """One colour blob as perception reports it (playmates_msgs/Blob)."""

    colour: str
    size_class: str
    bearing: float  # rad, left positive
    distance: float  # m, object centre to the front of the base; NaN when unknown


@dataclass(frozen=True)
class BlobFrame:
    """All blobs of one camera frame."""

    stamp: float
    blobs: tuple[Blob, ...]


@dataclass(frozen=True)
class Pose2D:
    """A pose on the floor: metres and radians (REP 103), in the odometry frame."""

    x: float
    y: float
    yaw: float


@dataclass(frozen=True)
class ArmStatus:
    """Progress of one ArmAction: state is 'started', 'done' or 'failed'."""

    id: int
    state: str
    reason: str = ""


@dataclass(frozen=True)
class SoundEvent:
    """A sound the detector heard: onset time (s), duration (s), level (dBFS)."""

    onset: float
    duration: float = 0.0
    level: float = math.nan


@dataclass(frozen=True)
class Turn:
    """One turn hand-over (playmates_msgs/Turn); next_robot '' ends the session."""

    robot: str
    next_robot: str
    turn: int
    last_sequence: int


# ---- outputs ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Velocity:
    """Drive command: forward m/s, counter-clockwise rad/s (geometry_msgs/Twist)."""

    linear: float
    angular: float


@dataclass(frozen=True)
class ArmCommand:
    """A motion primitive request (playmates_msgs/ArmAction)."""

    id: int
    primitive: str
    parameter: str
    angle: float = 0.0  # rad, the joint angle for "neck" and "torso"


@dataclass(frozen=True)
class StateReport:
    """One transition of the machine (playmates_msgs/BehaviourState)."""

    state: str
    previous_state: str
    interaction: int
    budget: int
    target_object: str = ""
    target_action: str = ""
    failure: str = ""
    detail: str = ""


@dataclass(frozen=True)
class SaliencyReport:
    """The learner's attention after an update (playmates_msgs/Saliencies)."""

    interaction: int
    update_source: str  # "self" or "partner"
    objects: tuple[tuple[str, str, float], ...]  # (attribute, value, saliency)
    actions: tuple[tuple[str, str, float], ...]


@dataclass(frozen=True)
class InteractionOut:
    """An interaction record to publish on ``interactions`` (the plain-dict form of records.py)."""

    record: dict[str, Any] = field(hash=False)


@dataclass(frozen=True)
class TurnOut:
    """A turn message to publish on /turn."""

    turn: Turn


Output = Velocity | ArmCommand | StateReport | SaliencyReport | InteractionOut | TurnOut
