"""The world: objects on the floor, two robot bodies on their servos, and what happens between them.

One call of :meth:`World.step` advances sim time by one clock step: every robot's virtual
servos move (``VirtualBus.step``), its body follows them (joints) and integrates its wheels
(pose), the contact watcher looks for an arm sweep reaching an object, and each strike is
classified and judged by the setting's environment rule. The outcomes and the sounds they
make are kept for the microphones and for ground truth. No topic is read here.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

from playmates_sim import SimError
from playmates_sim.bodies import Body, RobotModel
from playmates_sim.contact import ContactWatcher, Miss, Strike
from playmates_sim.layout import Layout, WorldObject
from playmates_sim.settings import Setting

log = logging.getLogger("playmates_sim.world")


@dataclass(frozen=True)
class Outcome:
    """One executed action on one object, as the world classified and judged it."""

    t: float
    robot: str
    object_id: str
    action_type: str
    parameters: dict[str, str]
    distance_m: float
    measure: float  # poke: peak shoulder speed rad/s; grasp: hand gap m
    sound_maker: bool
    sound: bool
    x: float  # where the sound comes from (the object), world frame
    y: float

    @property
    def reached(self) -> bool:
        """False for a motion that reached no object (object_id is then "")."""
        return bool(self.object_id)

    def action(self) -> str:
        """The action string of docs/architecture.md, e.g. 'poke speed=fast distance=close'.

        A miss has no distance: 'poke speed=fast'.
        """
        second = "speed" if self.action_type == "poke" else "width"
        text = f"{self.action_type} {second}={self.parameters[second]}"
        return f"{text} distance={self.parameters['distance']}" if "distance" in self.parameters else text


@dataclass
class RobotSlot:
    """A robot in the world: its model, body, bus (virtual servos) and contact watcher."""

    model: RobotModel
    body: Body
    bus: object | None
    watcher: ContactWatcher


@dataclass
class World:
    """The playground of one setting with its robots."""

    setting: Setting
    robots: dict[str, RobotSlot] = field(default_factory=dict)
    t: float = 0.0
    outcomes: list[Outcome] = field(default_factory=list)

    @property
    def layout(self) -> Layout:
        return self.setting.layout

    @property
    def objects(self) -> tuple[WorldObject, ...]:
        return self.setting.layout.objects

    def add_robot(self, model: RobotModel, bus: object | None = None) -> RobotSlot:
        """Put a robot at its home pose of the layout, driven by ``bus`` (a VirtualBus)."""
        name = model.name
        if name not in self.layout.homes:
            raise SimError(
                f"layout {self.layout.source} has no home for robot {name!r}; add robots.{name}.home"
            )
        body = Body(model, self.layout.homes[name])
        if bus is not None:
            body.read_bus(bus)
        slot = RobotSlot(model, body, bus, ContactWatcher(name))
        self.robots[name] = slot
        return slot

    def step(self, dt: float) -> list[Outcome]:
        """Advance the world by ``dt`` s of sim time; return the outcomes that happened."""
        self.t += dt
        new: list[Outcome] = []
        for slot in self.robots.values():
            if slot.bus is not None:
                slot.bus.step(dt)
                slot.body.read_bus(slot.bus)
            slot.body.integrate(dt)
            seen = len(slot.watcher.misses)
            for strike in slot.watcher.update(self.t, slot.body, self.objects):
                new.append(self._judge(strike, slot.model))
            for miss in slot.watcher.misses[seen:]:
                new.append(self._miss(miss))
        self.outcomes.extend(new)
        return new

    def _miss(self, miss: Miss) -> Outcome:
        table = self.setting.environment.table
        if miss.action_type == "poke":
            parameters = {"speed": table.speed.classify(miss.measure)}
        else:
            parameters = {"width": table.width.classify(miss.measure)}
        outcome = Outcome(miss.t, miss.robot, "", miss.action_type, parameters, math.nan, miss.measure,
                          False, False, math.nan, math.nan)
        log.info("%s: %s at %.3f s reached no object (%s)", miss.robot, outcome.action(), miss.t, miss.describe())
        return outcome

    def _judge(self, strike: Strike, model: RobotModel) -> Outcome:
        env = self.setting.environment
        executed = strike.executed
        parameters = executed.parameters(env.table)
        sound = env.sounds(strike.object_id, executed.action_type, parameters)
        obj = self.layout.object(strike.object_id)
        outcome = Outcome(
            strike.t,
            strike.robot,
            strike.object_id,
            executed.action_type,
            parameters,
            executed.distance_m,
            executed.measure,
            env.is_sound_maker(strike.object_id),
            sound,
            obj.x,
            obj.y,
        )
        unit = "rad/s" if executed.action_type == "poke" else "m gap"
        log.info(
            "%s: %s on %s at %.3f s (measured %.3f m, %.3f %s) -> %s",
            strike.robot,
            outcome.action(),
            strike.object_id,
            strike.t,
            executed.distance_m,
            executed.measure,
            unit,
            "SOUND" if sound else "silent",
        )
        return outcome

    def distance_to(self, robot: str, x: float, y: float) -> float:
        """Floor distance from a robot's base centre to a point (for loudness)."""
        pose = self.robots[robot].body.pose
        return math.hypot(pose.x - x, pose.y - y)
