"""Motion primitives as data: a plan is a list of phases, each a set of joint goals and speeds.

The primitives realise the physical values of docs/architecture.md (hw/<robot>.yaml
``actions:``): a poke swings the poking shoulder through its sweep at the poke speed (the
servo's moving speed, so that is its peak speed; getting into and out of the sweep it moves at
most half as fast, so the peak over the whole primitive is the sweep's); a grasp opens both arms, then rolls both
shoulders in, at the grasp speed, to the roll that leaves ``width`` m between the hands
(``kinematics.grasp_roll``), holds, and brings the arms home. A primitive commands only the
joints it moves, so a poke still works when a servo of the other arm has stopped answering. The
driver executes plans; building them here keeps them testable without a bus.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from playmates.dynamixel.errors import DynamixelError
from playmates.dynamixel.kinematics import grasp_roll
from playmates.dynamixel.robot import RobotDescription

PRIMITIVES = ("poke", "grasp", "neck", "torso", "home")


@dataclass(frozen=True)
class Phase:
    """Move ``goals`` (joint -> rad) at ``speeds`` (joint -> rad/s), then wait ``hold`` s."""

    name: str
    goals: dict[str, float]
    speeds: dict[str, float]
    hold: float = 0.0


@dataclass(frozen=True)
class Plan:
    primitive: str
    parameter: str
    phases: tuple[Phase, ...]
    joints: frozenset[str] = field(default_factory=frozenset)


def _pose(robot: RobotDescription, name: str, pose: dict[str, float], speed: float, hold: float = 0.0) -> Phase:
    return Phase(name, dict(pose), {j: speed for j in pose}, hold)


def _only(pose: dict[str, float], joints: dict[str, float]) -> dict[str, float]:
    """The part of ``pose`` for the joints a primitive moved: a poke needs only its arm."""
    return {j: q for j, q in pose.items() if j in joints}


def _plan(primitive: str, parameter: str, *phases: Phase) -> Plan:
    joints = frozenset(j for p in phases for j in p.goals)
    return Plan(primitive, parameter, tuple(phases), joints)


def plan(robot: RobotDescription, primitive: str, parameter: str = "", angle: float = 0.0) -> Plan:
    """Build the plan of an ArmAction; DynamixelError with the reason if it cannot be done."""
    acts = robot.actions
    pose_speed = float(acts.get("pose_speed", 1.5))
    home = robot.poses["home"]
    if primitive == "poke":
        speed = robot.action_value("poke", parameter)
        poke = acts["poke"]
        joint = poke["joint"]
        start, end = (float(v) for v in poke["sweep"])
        ready = dict(poke.get("ready", {}))
        ready[joint] = start
        # Into and out of the sweep the poking shoulder moves at most half the poke speed, so
        # the peak speed over the whole primitive is the sweep's: what the world measures.
        slow = min(pose_speed, 0.5 * speed)
        into = _pose(robot, "ready", ready, pose_speed)
        back = _pose(robot, "return", _only(home, ready), pose_speed)
        into.speeds[joint] = back.speeds[joint] = slow
        return _plan("poke", parameter, into, Phase("sweep", {joint: end}, {joint: speed}), back)
    if primitive == "grasp":
        width = robot.action_value("grasp", parameter)
        grasp = acts["grasp"]
        open_pose = dict(grasp["open"])
        roll = grasp_roll(robot, width, open_pose)
        rolls = [robot.arms["left"].roll, robot.arms["right"].roll]
        speed = float(grasp["speed"])
        return _plan(
            "grasp",
            parameter,
            _pose(robot, "open", open_pose, pose_speed),
            Phase("close", {j: roll for j in rolls}, {j: speed for j in rolls}, float(grasp.get("hold", 0.5))),
            _pose(robot, "return", _only(home, open_pose), pose_speed),
        )
    if primitive in ("neck", "torso"):
        entry = acts[primitive]
        spec = robot.joint(entry["joint"])
        if not spec.min <= angle <= spec.max:
            raise DynamixelError(
                f"{primitive} angle {angle:.3f} rad is outside {spec.name}'s limits [{spec.min}, {spec.max}]"
            )
        return _plan(primitive, parameter, Phase(primitive, {spec.name: float(angle)}, {spec.name: float(entry["speed"])}))
    if primitive == "home":
        return _plan("home", parameter, _pose(robot, "home", home, pose_speed))
    raise DynamixelError(f"unknown primitive {primitive!r}; use one of {', '.join(PRIMITIVES)}")
