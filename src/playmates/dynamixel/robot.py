"""Robot descriptions (hw/<robot>.yaml): load, validate, convert joint angles to servo units.

Everything robot-specific (ids, joint names, limits, offsets, directions, wheel and arm geometry,
the poses and sweeps of the motion primitives, the fault policy) is data in the yaml file, so
Jimmy and Jenny differ only in their files. ``load_robot`` checks the whole file at start-up and
raises one DynamixelError that lists every problem with its yaml path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from playmates.dynamixel.control_table import POSITION_RANGE_RAD, position_to_rad, rad_to_position
from playmates.dynamixel.errors import DynamixelError

#: hw/ of the source tree (robots are found by bare name there).
HW_DIR = Path(__file__).resolve().parents[3] / "hw"
#: The joint the camera tilts with; the world and the behaviour node rely on this name.
NECK_JOINT = "neck_tilt"
RECOVERY_POLICIES = ("reenable", "stay_off")
#: Rates the AX-12A reaches (2,000,000 / (n + 1), within 3 %) that DynamixelSDK can also set.
BAUD_RATES = (1_000_000, 500_000, 115_200, 57_600, 38_400, 19_200, 9_600)
HALF_RANGE = POSITION_RANGE_RAD / 2.0


@dataclass(frozen=True)
class JointSpec:
    """One joint servo: ``servo_angle = direction * q + offset``."""

    name: str
    id: int
    direction: int
    offset: float
    min: float
    max: float

    def to_units(self, q: float) -> int:
        """Joint angle (rad) to goal position units (clamped to the servo's range)."""
        return rad_to_position(self.direction * q + self.offset)

    def to_angle(self, units: int) -> float:
        """Present position units to joint angle (rad)."""
        return (position_to_rad(units) - self.offset) * self.direction

    def clamp(self, q: float) -> float:
        return min(self.max, max(self.min, q))

    def limit_units(self) -> tuple[int, int]:
        """(CW, CCW) angle limit registers for the joint limits (CW is the lower position)."""
        a, b = self.to_units(self.min), self.to_units(self.max)
        return (min(a, b), max(a, b))


@dataclass(frozen=True)
class WheelSpec:
    name: str
    id: int
    direction: int


@dataclass(frozen=True)
class ArmSpec:
    side: str
    shoulder: tuple[float, float, float]
    pitch: str
    roll: str
    elbow: str


@dataclass(frozen=True)
class RobotDescription:
    """A validated hw/<robot>.yaml; ``raw`` keeps the file's mapping for anything else in it."""

    name: str
    path: Path
    bus: dict[str, Any]
    servo_defaults: dict[str, float]
    joints: tuple[JointSpec, ...]
    wheels: tuple[WheelSpec, ...]
    wheel_radius: float
    track: float
    wheel_max_speed: float
    cmd_vel_timeout: float
    base_front: float
    upper_arm: float
    forearm: float
    arms: dict[str, ArmSpec]
    poses: dict[str, dict[str, float]]
    actions: dict[str, Any]
    faults: dict[str, Any]
    raw: dict[str, Any] = field(repr=False)

    def joint(self, name: str) -> JointSpec:
        for j in self.joints:
            if j.name == name:
                return j
        raise DynamixelError(f"{self.name} has no joint {name!r}; joints: {', '.join(self.joint_names)}")

    @property
    def joint_names(self) -> list[str]:
        return [j.name for j in self.joints]

    @property
    def ids(self) -> list[int]:
        return [j.id for j in self.joints] + [w.id for w in self.wheels]

    def wheel(self, name: str) -> WheelSpec:
        for w in self.wheels:
            if w.name == name:
                return w
        raise DynamixelError(f"{self.name} has no wheel {name!r}")

    def by_id(self, dxl_id: int) -> JointSpec | WheelSpec:
        for spec in (*self.joints, *self.wheels):
            if spec.id == dxl_id:
                return spec
        raise DynamixelError(f"{self.name} has no servo with id {dxl_id}")

    def action_value(self, primitive: str, parameter: str) -> float:
        """Nominal physical value of a poke speed or grasp width name (e.g. poke, 'fast' -> 6.0)."""
        key = {"poke": "speed", "grasp": "width"}[primitive]
        values = self.actions[primitive][key]
        if parameter not in values:
            raise DynamixelError(
                f"{primitive} {key} {parameter!r} is not in {self.path.name} actions.{primitive}.{key}; "
                f"known: {', '.join(values)}"
            )
        return float(values[parameter])


def robot_path(robot: str | Path) -> Path:
    """hw/<robot>.yaml for a bare name, the path itself otherwise."""
    path = Path(robot)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return path
    return HW_DIR / f"{robot}.yaml"


def load_robot(robot: str | Path) -> RobotDescription:
    """Load and validate a robot description by name ('jimmy') or path."""
    path = robot_path(robot)
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        known = sorted(p.stem for p in HW_DIR.glob("*.yaml") if p.stem != "playground")
        raise DynamixelError(f"robot description {path} does not exist; robots in {HW_DIR}: {', '.join(known)}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DynamixelError(f"robot description {path} cannot be read as text: {exc}") from None
    except yaml.YAMLError as exc:
        raise DynamixelError(f"robot description {path} is not valid yaml: {exc}") from None
    return parse_robot(raw, path)


#: Any mapping key is allowed here (pose names, action value names, arm sides).
_ANY = "*"
#: The keys a robot description may have, section by section: a set lists leaf keys, a dict
#: nests, ``_ANY`` allows any key (the value is checked elsewhere). A key not here is a typo
#: or a setting nothing reads, and either way the user should hear of it.
SCHEMA: dict[str, Any] = {
    "robot": None,
    "bus": {"port", "baudrate", "latency_ms", "retries", "return_delay_us", "status_return_level"},
    "servo_defaults": {"compliance_margin", "compliance_slope", "torque_limit", "punch"},
    "joints": [{"name", "id", "direction", "offset", "min", "max"}],
    "wheels": {"left_wheel": {"id", "direction"}, "right_wheel": {"id", "direction"},
               "radius": None, "track": None, "max_speed": None, "cmd_vel_timeout": None},
    "geometry": {"base_front": None, "upper_arm": None, "forearm": None,
                 "arms": {_ANY: {"shoulder", "pitch", "roll", "elbow"}}, "camera": {"joint", "position"}},
    "poses": _ANY,
    "actions": {"distance": {"close", "middle", "far"}, "pose_speed": None, "tolerance": None,
                "poke": {"arm": None, "joint": None, "ready": _ANY, "sweep": None, "speed": _ANY},
                "grasp": {"open": _ANY, "speed": None, "hold": None, "width": _ANY},
                "neck": {"joint", "speed"}, "torso": {"joint", "speed"}},
    "faults": {"recovery", "cooldown", "max_recoveries", "unresponsive_after", "reprobe_interval",
               "action_timeout_margin"},
}


def _unknown_keys(value: Any, schema: Any, where: str, out: list[str]) -> None:
    """Every mapping key of ``value`` that ``schema`` does not allow, as a yaml path."""
    if schema is None or schema == _ANY:
        return
    if isinstance(schema, list):
        if isinstance(value, list):
            for i, item in enumerate(value):
                _unknown_keys(item, schema[0], f"{where}[{i}]", out)
        return
    if not isinstance(value, dict):
        return
    allowed = schema if isinstance(schema, (set, frozenset)) else set(schema)
    for key, item in value.items():
        path = f"{where}.{key}" if where else str(key)
        if _ANY in allowed:
            sub = schema[_ANY] if isinstance(schema, dict) else None
        elif key in allowed:
            sub = schema[key] if isinstance(schema, dict) else None
        else:
            out.append(f"{path}: unknown key (known here: {', '.join(sorted(allowed))})")
            continue
        _unknown_keys(item, sub, path, out)


def _non_finite(value: Any, where: str, out: list[str]) -> None:
    """Every nan or inf in ``value``, as a yaml path: yaml's .nan passes every comparison."""
    if isinstance(value, float) and not math.isfinite(value):
        out.append(f"{where}: {value} is not a finite number")
    elif isinstance(value, dict):
        for key, item in value.items():
            _non_finite(item, f"{where}.{key}" if where else str(key), out)
    elif isinstance(value, list):
        for i, item in enumerate(value):
            _non_finite(item, f"{where}[{i}]", out)


class _Checker:
    def __init__(self, path: Path) -> None:
        self.path = path
        self.problems: list[str] = []

    def fail(self, where: str, what: str) -> None:
        self.problems.append(f"{where}: {what}")

    def get(self, mapping: Any, key: str, where: str, kind: type | tuple[type, ...] = (int, float), default: Any = ...) -> Any:
        if not isinstance(mapping, dict) or key not in mapping:
            if default is not ...:
                return default
            self.fail(f"{where}.{key}" if where else key, "missing")
            return None
        value = mapping[key]
        if kind in ((int, float), float) and isinstance(value, bool):
            self.fail(f"{where}.{key}", f"{value!r} is not a number")
            return None
        if not isinstance(value, kind):
            names = kind.__name__ if isinstance(kind, type) else " or ".join(k.__name__ for k in kind)
            self.fail(f"{where}.{key}" if where else key, f"{value!r} is not a {names}")
            return None
        return value

    def positive(self, mapping: Any, key: str, where: str, default: Any = ...) -> float:
        value = self.get(mapping, key, where, default=default)
        if value is not None and value <= 0:
            self.fail(f"{where}.{key}", f"{value} must be positive")
        return float(value) if value is not None else float("nan")


def parse_robot(raw: Any, path: Path) -> RobotDescription:
    """Validate a loaded yaml mapping; raise one DynamixelError listing every problem."""
    c = _Checker(path)
    if not isinstance(raw, dict):
        raise DynamixelError(f"robot description {path} must be a mapping (robot:, bus:, joints:, ...)")
    early: list[str] = []
    _non_finite(raw, "", early)
    _unknown_keys(raw, SCHEMA, "", early)
    if early:
        # Reported before anything else: a nan would slip past every range check below.
        raise DynamixelError(
            f"robot description {path} has {len(early)} problem(s):\n  " + "\n  ".join(early)
        )
    name = c.get(raw, "robot", "", str) or path.stem
    bus = c.get(raw, "bus", "", dict) or {}
    c.get(bus, "port", "bus", str)
    baud = c.get(bus, "baudrate", "bus", int)
    if baud is not None and baud not in BAUD_RATES:
        c.fail("bus.baudrate", f"{baud} is not a rate both the AX-12A and DynamixelSDK can use: "
               f"{', '.join(map(str, BAUD_RATES))}")
    c.positive(bus, "latency_ms", "bus", default=16.0)
    retries = c.get(bus, "retries", "bus", int, default=2)
    if retries is not None and not 0 <= retries <= 10:
        c.fail("bus.retries", f"{retries} must be 0..10 (nothing is retried forever)")
    rd = c.get(bus, "return_delay_us", "bus", default=500)
    if rd is not None and not 0 <= rd <= 508:
        c.fail("bus.return_delay_us", f"{rd} must be 0..508 us (2 us units, register 0..254)")
    srl = c.get(bus, "status_return_level", "bus", int, default=2)
    if srl is not None and srl not in (1, 2):
        c.fail("bus.status_return_level", f"{srl} must be 1 or 2 (0 would hide every read)")
    servo_defaults = c.get(raw, "servo_defaults", "", dict, default={}) or {}
    tl = servo_defaults.get("torque_limit", 1.0)
    if isinstance(tl, bool) or not isinstance(tl, (int, float)) or not 0 < tl <= 1:
        c.fail("servo_defaults.torque_limit", f"{tl!r} must be a fraction in (0, 1]")
    for key in ("compliance_margin", "compliance_slope", "punch"):
        value = c.get(servo_defaults, key, "servo_defaults", int, default=None)
        if value is not None and not 0 <= value <= 1023:
            c.fail(f"servo_defaults.{key}", f"{value} must be a register value 0..1023")

    joints: list[JointSpec] = []
    seen_ids: dict[int, str] = {}
    for i, entry in enumerate(c.get(raw, "joints", "", list) or []):
        where = f"joints[{i}]"
        jname = c.get(entry, "name", where, str)
        jid = c.get(entry, "id", where, int)
        direction = c.get(entry, "direction", where, int, default=1)
        offset = c.get(entry, "offset", where, default=0.0)
        lo, hi = c.get(entry, "min", where), c.get(entry, "max", where)
        if None in (jname, jid, direction, offset, lo, hi):
            continue
        where = f"joints[{i}] ({jname})"
        if direction not in (1, -1):
            c.fail(where, f"direction {direction} must be 1 or -1")
            continue
        if not 0 <= jid <= 253:
            c.fail(where, f"id {jid} must be 0..253")
        if jid in seen_ids:
            c.fail(where, f"id {jid} is also {seen_ids[jid]}")
        seen_ids[jid] = jname
        if lo >= hi:
            c.fail(where, f"min {lo} must be below max {hi}")
        for label, q in (("min", lo), ("max", hi)):
            if abs(direction * q + offset) > HALF_RANGE:
                c.fail(where, f"{label} {q} rad is outside the servo's 300 degree range with offset {offset}")
        if any(j.name == jname for j in joints):
            c.fail(where, "joint name is used twice")
        joints.append(JointSpec(jname, jid, direction, float(offset), float(lo), float(hi)))
    names = {j.name for j in joints}
    if NECK_JOINT not in names and joints:
        c.fail("joints", f"no joint named {NECK_JOINT!r} (the camera's tilt; the world and behaviour rely on it)")

    wh = c.get(raw, "wheels", "", dict) or {}
    wheels: list[WheelSpec] = []
    for wname in ("left_wheel", "right_wheel"):
        entry = c.get(wh, wname, "wheels", dict)
        if entry is None:
            continue
        wid = c.get(entry, "id", f"wheels.{wname}", int)
        direction = c.get(entry, "direction", f"wheels.{wname}", int, default=1)
        if wid is None:
            continue
        if direction not in (1, -1):
            c.fail(f"wheels.{wname}", f"direction {direction} must be 1 or -1")
        if wid in seen_ids:
            c.fail(f"wheels.{wname}", f"id {wid} is also {seen_ids[wid]}")
        seen_ids[wid] = wname
        wheels.append(WheelSpec(wname, wid, direction))
    radius = c.positive(wh, "radius", "wheels")
    track = c.positive(wh, "track", "wheels")
    max_speed = c.positive(wh, "max_speed", "wheels")
    timeout = c.positive(wh, "cmd_vel_timeout", "wheels", default=0.5)

    geo = c.get(raw, "geometry", "", dict) or {}
    base_front = c.positive(geo, "base_front", "geometry")
    upper = c.positive(geo, "upper_arm", "geometry")
    fore = c.positive(geo, "forearm", "geometry")
    arms: dict[str, ArmSpec] = {}
    for side, entry in (c.get(geo, "arms", "geometry", dict) or {}).items():
        where = f"geometry.arms.{side}"
        shoulder = c.get(entry, "shoulder", where, list)
        if shoulder is not None and (len(shoulder) != 3 or not all(isinstance(v, (int, float)) for v in shoulder)):
            c.fail(f"{where}.shoulder", f"{shoulder!r} must be [x, y, z] in metres")
            shoulder = None
        jn = {k: c.get(entry, k, where, str) for k in ("pitch", "roll", "elbow")}
        for k, v in jn.items():
            if v is not None and v not in names:
                c.fail(f"{where}.{k}", f"{v!r} is not a joint")
        if shoulder is not None and None not in jn.values():
            arms[side] = ArmSpec(side, tuple(float(v) for v in shoulder), jn["pitch"], jn["roll"], jn["elbow"])
    for side in ("left", "right"):
        if side not in arms:
            c.fail("geometry.arms", f"arm {side!r} missing")

    poses = c.get(raw, "poses", "", dict) or {}
    if "home" not in poses:
        c.fail("poses", "a 'home' pose is required")

    def check_pose(pose: Any, where: str) -> None:
        if not isinstance(pose, dict):
            c.fail(where, "must map joint names to angles")
            return
        for jname, q in pose.items():
            if jname not in names:
                c.fail(f"{where}.{jname}", "is not a joint")
            elif not isinstance(q, (int, float)):
                c.fail(f"{where}.{jname}", f"{q!r} is not an angle")
            else:
                spec = next(j for j in joints if j.name == jname)
                if not spec.min <= q <= spec.max:
                    c.fail(f"{where}.{jname}", f"{q} is outside the joint limits [{spec.min}, {spec.max}]")

    for pname, pose in poses.items():
        check_pose(pose, f"poses.{pname}")

    actions = c.get(raw, "actions", "", dict) or {}
    for key, expected in (("distance", ("close", "middle", "far")),):
        values = c.get(actions, key, "actions", dict) or {}
        for v in expected:
            c.positive(values, v, f"actions.{key}")
    c.positive(actions, "pose_speed", "actions", default=1.5)
    c.positive(actions, "tolerance", "actions", default=0.05)
    poke = c.get(actions, "poke", "actions", dict) or {}
    pj = c.get(poke, "joint", "actions.poke", str)
    if pj is not None and pj not in names:
        c.fail("actions.poke.joint", f"{pj!r} is not a joint")
    if not isinstance(poke.get("arm"), str) or poke.get("arm") not in arms:
        c.fail("actions.poke.arm", f"{poke.get('arm')!r} must be an arm of geometry.arms")
    check_pose(poke.get("ready", {}), "actions.poke.ready")
    sweep = c.get(poke, "sweep", "actions.poke", list)
    if sweep is not None:
        if len(sweep) != 2 or not all(isinstance(v, (int, float)) for v in sweep):
            c.fail("actions.poke.sweep", f"{sweep!r} must be [from, to] in rad")
        elif pj in names:
            spec = next(j for j in joints if j.name == pj)
            if not all(spec.min <= v <= spec.max for v in sweep):
                c.fail("actions.poke.sweep", f"{sweep} leaves the limits of {pj} [{spec.min}, {spec.max}]")
    for v, s in (c.get(poke, "speed", "actions.poke", dict) or {}).items():
        if not isinstance(s, (int, float)) or not 0 < s <= 6.5:
            c.fail(f"actions.poke.speed.{v}", f"{s!r} must be in (0, 6.5] rad/s (the AX-12A's top speed)")
    grasp = c.get(actions, "grasp", "actions", dict) or {}
    check_pose(c.get(grasp, "open", "actions.grasp", dict) or {}, "actions.grasp.open")
    c.positive(grasp, "speed", "actions.grasp")
    c.get(grasp, "hold", "actions.grasp", default=0.5)
    for v, wdt in (c.get(grasp, "width", "actions.grasp", dict) or {}).items():
        if not isinstance(wdt, (int, float)) or wdt < 0:
            c.fail(f"actions.grasp.width.{v}", f"{wdt!r} must be a gap in metres (>= 0)")
    for prim in ("neck", "torso"):
        entry = c.get(actions, prim, "actions", dict) or {}
        jn = c.get(entry, "joint", f"actions.{prim}", str)
        if jn is not None and jn not in names:
            c.fail(f"actions.{prim}.joint", f"{jn!r} is not a joint")
        c.positive(entry, "speed", f"actions.{prim}")

    faults = c.get(raw, "faults", "", dict, default={}) or {}
    policy = faults.get("recovery", "reenable")
    if not isinstance(policy, str) or policy not in RECOVERY_POLICIES:
        c.fail("faults.recovery", f"{policy!r} must be one of {', '.join(RECOVERY_POLICIES)}")
    for key, kind, low in (("cooldown", (int, float), 0), ("reprobe_interval", (int, float), 0),
                           ("action_timeout_margin", (int, float), 0), ("max_recoveries", int, 0),
                           ("unresponsive_after", int, 1)):
        value = c.get(faults, key, "faults", kind, default=None)
        if value is not None and value < low:
            c.fail(f"faults.{key}", f"{value} must be at least {low}")
    if c.problems:
        raise DynamixelError(
            f"robot description {path} has {len(c.problems)} problem(s):\n  " + "\n  ".join(c.problems)
        )
    faults = {
        "recovery": policy,
        "cooldown": float(faults.get("cooldown", 2.0)),
        "max_recoveries": int(faults.get("max_recoveries", 3)),
        "unresponsive_after": int(faults.get("unresponsive_after", 3)),
        "reprobe_interval": float(faults.get("reprobe_interval", 2.0)),
        "action_timeout_margin": float(faults.get("action_timeout_margin", 1.5)),
    }
    if c.problems:
        raise DynamixelError(
            f"robot description {path} has {len(c.problems)} problem(s):\n  " + "\n  ".join(c.problems)
        )
    desc = RobotDescription(
        name=name,
        path=path,
        bus={
            "port": bus["port"],
            "baudrate": int(bus["baudrate"]),
            "latency_ms": float(bus.get("latency_ms", 16.0)),
            "retries": int(bus.get("retries", 2)),
            "return_delay_us": int(bus.get("return_delay_us", 500)),
            "status_return_level": int(bus.get("status_return_level", 2)),
        },
        servo_defaults={k: float(v) for k, v in servo_defaults.items()},
        joints=tuple(joints),
        wheels=tuple(wheels),
        wheel_radius=radius,
        track=track,
        wheel_max_speed=max_speed,
        cmd_vel_timeout=timeout,
        base_front=base_front,
        upper_arm=upper,
        forearm=fore,
        arms=arms,
        poses={k: {j: float(q) for j, q in v.items()} for k, v in poses.items()},
        actions=actions,
        faults=faults,
        raw=raw,
    )
    _check_plans(desc)
    return desc


def _check_plans(desc: RobotDescription) -> None:
    """Every action value must be doable with this geometry (e.g. a grasp width within reach)."""
    from playmates.dynamixel.motion import plan  # motion needs this module: import late

    problems = []
    for primitive, key in (("poke", "speed"), ("grasp", "width")):
        for value in desc.actions[primitive][key]:
            try:
                plan(desc, primitive, value)
            except DynamixelError as exc:
                problems.append(f"actions.{primitive}.{key}.{value}: {exc}")
    if problems:
        raise DynamixelError(f"robot description {desc.path} has {len(problems)} problem(s):\n  " + "\n  ".join(problems))

