"""Contacts: when an arm sweep reaches an object, what was physically executed.

The watcher sees only joint angles, joint speeds and the robot's pose, every sim step. It tells
a poke from a grasp by what the arms do (one shoulder sweeping forward alone; both shoulder
rolls closing together with the arms raised), finds the object the motion reached, and measures
the executed parameters at that moment: the distance of the object centre from the front of
the base, the peak forward speed of the poking shoulder since its sweep began, the gap between
the hands when the closing sweep ends.

Reach model (an assumption, documented in docs/sim.md): the arms of hw/<robot>.yaml are 0.16 m
long, while the paper's acting distances put the object centre 0.19-0.33 m in front of the
shoulders; the real robots lean into the object. The world therefore treats an arm as a ray
from the shoulder through the hand out to ``REACH`` metres, ``HAND_RADIUS`` thick, and a grasp
as closing on the nearest object between the two arms within ``GRASP_REACH`` of the base front.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from playmates_sim.bodies import Body
from playmates_sim.layout import WorldObject
from playmates_sim.outcomes import ExecutedAction

REACH = 0.40  # m along the arm ray from the shoulder
HAND_RADIUS = 0.025  # m, half the width of a Bioloid hand
GRASP_REACH = 0.32  # m from the base front: the farthest object a grasp closes on
SWEEP_START = 0.3  # rad/s: a shoulder moving forward faster than this is sweeping
STILL = 0.05  # rad/s: slower than this is standing still
ARMS_RAISED = 0.5  # rad of shoulder pitch: arms held forward, as in a grasp
CLOSE_MIN = 0.1  # rad of inward roll before a closing sweep counts as a grasp


@dataclass(frozen=True)
class Strike:
    """An executed action that reached an object."""

    t: float  # sim time of the contact (poke) or of the end of the closing sweep (grasp)
    robot: str
    object_id: str
    executed: ExecutedAction


@dataclass(frozen=True)
class Miss:
    """An executed motion that reached no object (a sweep through air, a grasp of nothing)."""

    t: float
    robot: str
    action_type: str
    measure: float  # poke: peak shoulder speed rad/s; grasp: final hand gap m
    arm: str = ""

    def describe(self) -> str:
        if self.action_type == "poke":
            return f"{self.arm} arm swept at {self.measure:.2f} rad/s and reached no object"
        return f"grasp closed to {self.measure:.3f} m with no object between the arms"


@dataclass
class _ArmState:
    sweeping: bool = False
    peak: float = 0.0
    struck: bool = False


@dataclass
class _GraspState:
    closing: bool = False
    start_gap: float = 0.0
    start_roll: tuple[float, float] = (0.0, 0.0)


def ray_distance(start: np.ndarray, through: np.ndarray, point: np.ndarray, reach: float) -> float:
    """Distance from ``point`` to the segment from ``start`` toward ``through``, ``reach`` long."""
    axis = through - start
    norm = float(np.linalg.norm(axis))
    if norm < 1e-9:
        return float(np.linalg.norm(point - start))
    u = axis / norm
    t = min(max(float(np.dot(point - start, u)), 0.0), reach)
    return float(np.linalg.norm(point - start - t * u))


@dataclass
class ContactWatcher:
    """Watches one robot's body and reports each Strike once."""

    robot: str
    arms: dict[str, _ArmState] = field(default_factory=lambda: {"left": _ArmState(), "right": _ArmState()})
    grasp: _GraspState = field(default_factory=_GraspState)
    misses: list[Miss] = field(default_factory=list)  # executed motions that reached nothing

    def update(self, t: float, body: Body, objects: tuple[WorldObject, ...]) -> list[Strike]:
        strikes = []
        strike = self._grasp(t, body, objects)
        if strike:
            strikes.append(strike)
        for side in ("left", "right"):
            strike = self._poke(t, body, objects, side)
            if strike:
                strikes.append(strike)
        return strikes

    def _poke(self, t: float, body: Body, objects: tuple[WorldObject, ...], side: str) -> Strike | None:
        other = "left" if side == "right" else "right"
        model = body.model
        pitch_joint, other_pitch = model.arms[side].pitch, model.arms[other].pitch
        speed = body.speeds.get(pitch_joint, 0.0)
        state = self.arms[side]
        # A poke is one arm alone: the other arm must hang still, or this is a grasp opening.
        alone = abs(body.speeds.get(other_pitch, 0.0)) < SWEEP_START and body.q(other_pitch) < ARMS_RAISED
        if speed > SWEEP_START and alone:
            if not state.sweeping:
                state.sweeping, state.peak = True, 0.0
            state.peak = max(state.peak, speed)
        elif speed < STILL:
            if state.sweeping and not state.struck and state.peak > 0:
                self.misses.append(Miss(t, self.robot, "poke", state.peak, side))
            state.sweeping = False
            state.struck = False
            return None
        if not state.sweeping or state.struck:
            return None
        shoulder, hand = body.arm_points(side)
        for obj in objects:
            bx, by = body.to_base(obj.x, obj.y)
            centre = np.array([bx, by, obj.radius])
            if ray_distance(shoulder, hand, centre, REACH) < obj.radius + HAND_RADIUS:
                state.struck = True
                executed = ExecutedAction("poke", body.front_distance(obj.x, obj.y), state.peak, side)
                return Strike(t, self.robot, obj.id, executed)
        return None

    def _grasp(self, t: float, body: Body, objects: tuple[WorldObject, ...]) -> Strike | None:
        model = body.model
        left, right = model.arms["left"], model.arms["right"]
        raised = body.q(left.pitch) > ARMS_RAISED and body.q(right.pitch) > ARMS_RAISED
        rolls = (body.q(left.roll), body.q(right.roll))
        roll_speeds = (body.speeds.get(left.roll, 0.0), body.speeds.get(right.roll, 0.0))
        g = self.grasp
        if raised and min(roll_speeds) > SWEEP_START:
            if not g.closing:
                g.closing, g.start_gap, g.start_roll = True, body.hand_gap(), rolls
            return None
        if not g.closing:
            return None
        if max(abs(s) for s in roll_speeds) >= STILL and raised:
            return None  # still closing (or slowing down)
        g.closing = False
        closed = min(rolls[0] - g.start_roll[0], rolls[1] - g.start_roll[1])
        if closed < CLOSE_MIN:
            return None
        gap = body.hand_gap()
        target, best = None, math.inf
        for obj in objects:
            bx, by = body.to_base(obj.x, obj.y)
            front = bx - model.base_front
            if -obj.radius <= front <= GRASP_REACH and abs(by) < g.start_gap / 2.0 and front < best:
                target, best = obj, front
        if target is None:
            self.misses.append(Miss(t, self.robot, "grasp", gap))
            return None
        executed = ExecutedAction("grasp", body.front_distance(target.x, target.y), gap)
        return Strike(t, self.robot, target.id, executed)
