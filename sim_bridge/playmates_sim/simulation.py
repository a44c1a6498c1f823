"""The simulated hardware of both robots as one ROS-free loop: servos, world, cameras, microphones.

``Simulation`` owns, per robot, a virtual servo bus on a pseudo-terminal (with a fixed symlink
``<link_dir>/<robot>/ttyDXL`` the dynamixel node is given as its ``port``), the robot's body in
the world, its camera and its microphone; and one sim clock. :meth:`Simulation.step` advances
one clock step and returns what became due (camera frames, audio blocks, outcomes, and whether
/clock should be published); the bridge node (playmates_sim.bridge) publishes it, the tests
and the benchmark can drive it directly.

One simulation holds its link folder: :class:`LinkDirLock` (an ``flock`` on
``<link_dir>/.lock``, which the kernel releases when the process dies, however it dies) makes a
second simulation on the same folder refuse to start instead of replacing the first one's links
and deleting them when it stops.
"""

from __future__ import annotations

import errno
import fcntl
import logging
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

from playmates_sim import SimError
from playmates_sim.bodies import RobotModel, load_robot
from playmates_sim.camera import Frame, VirtualCamera
from playmates_sim.clock import SimClock
from playmates_sim.faults import SERVO_KINDS, Fault, FaultSchedule
from playmates_sim.layout import Pose
from playmates_sim.microphone import Chunk, VirtualMicrophone, audio_settings
from playmates_sim.servos.bus import REPLY_SPIN
from playmates_sim.settings import Setting, load_setting
from playmates_sim.world import Outcome, World

log = logging.getLogger("playmates_sim")

DEFAULT_LINK_DIR = Path(os.environ.get("PLAYMATES_SIM_DIR", "/tmp/playmates-sim"))


class LinkDirLock:
    """The exclusive hold of one simulation on its link folder (``<link_dir>/.lock``)."""

    NAME = ".lock"

    def __init__(self, link_dir: Path | str) -> None:
        self.path = Path(link_dir) / self.NAME
        self._fd: int | None = None

    def acquire(self) -> None:
        """Hold the folder, or raise SimError naming the simulation that holds it."""
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise SimError(f"cannot create the servo link folder {self.path.parent}: {exc.strerror}; "
                           "pass another --link-dir") from exc
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                holder = os.pread(fd, 64, 0).decode("ascii", "replace").strip() or "?"
                os.close(fd)
                if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN):
                    raise SimError(f"cannot lock the servo link folder {self.path.parent}: {exc.strerror}") from exc
                raise SimError(
                    f"the servo link folder {self.path.parent} is in use by another running simulation "
                    f"(pid {holder}): its dynamixel nodes talk through the links there. Give this one "
                    "its own folder with --link-dir (sim_dir:=... for a launched graph), or stop the "
                    "other one first") from None
            # The holder before us may have removed the file between our open and our lock.
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self._fd = fd

    def release(self) -> None:
        """Let the folder go (and remove the lock file, while still holding it)."""
        if self._fd is None:
            return
        try:
            self.path.unlink(missing_ok=True)
        except OSError:
            pass
        os.close(self._fd)
        self._fd = None


def port_link(robot: str, link_dir: Path | str = DEFAULT_LINK_DIR) -> Path:
    """Where the bridge puts the symlink to ``robot``'s servo pty (the dynamixel node's port)."""
    return Path(link_dir) / robot / "ttyDXL"


@dataclass
class StepOutput:
    frames: list[tuple[str, Frame]] = field(default_factory=list)
    chunks: list[tuple[str, Chunk]] = field(default_factory=list)
    outcomes: list[Outcome] = field(default_factory=list)
    clock: bool = False


@dataclass
class SimOptions:
    """Everything a run can be configured with (the ``playmates sim`` flags and node parameters)."""

    setting: str = "act50-obj50"
    robots: tuple[str, ...] = ("jimmy", "jenny")
    rtf: float = 1.0
    step: float = 0.005
    clock_period: float = 0.02  # s of sim time between /clock messages
    link_dir: Path = DEFAULT_LINK_DIR
    cameras: bool = True
    camera_width: int = 0  # 0: hw/camera.yaml's resolution
    camera_height: int = 0
    fps: float = 0.0  # 0: hw/camera.yaml's frame rate
    lighting: float = 1.0
    gradient: float = 0.2
    image_noise: float = 3.0
    audio: bool = True
    sample_rate: int = 0  # 0: hw/audio.yaml's
    block_size: int = 0
    noise_dbfs: float = -50.0
    emulate_timing: bool = True
    reply_spin: float = REPLY_SPIN  # s a servo reply spins before it is due
    seed: int = 0
    render_process: bool = False  # draw and publish frames in a worker process (the bridge does)
    #: Start poses other than home: robot -> (x, y, yaw), or robot -> (object id, distance m)
    #: to stand facing that object with its centre ``distance`` m in front of the base.
    placements: dict = field(default_factory=dict)
    #: Hold sim time while a robot's driver, once it has talked to its bus, falls silent for
    #: more than ``hold_after`` s of sim time (it was not scheduled), up to ``hold_max`` s wall.
    hold_for_drivers: bool = True
    hold_after: float = 0.15
    hold_max: float = 2.0


    def validate(self) -> None:
        """Raise SimError naming the first option that is out of range, and its range."""
        checks = (
            ("fps", self.fps, 0.0, 120.0, "0 = hw/camera.yaml's"),
            ("lighting", self.lighting, 0.0, 3.0, "1 = the calibration room, 0 = dark"),
            ("gradient", self.gradient, 0.0, 1.0, ""),
            ("image_noise", self.image_noise, 0.0, 80.0, "std in 8-bit units"),
            ("clock_period", self.clock_period, 0.001, 1.0, "s of sim time; --clock-rate 1 .. 1000 Hz"),
            ("noise_dbfs", self.noise_dbfs, -120.0, -6.0, "dBFS"),
            ("reply_spin", self.reply_spin, 0.0, 0.01, "s"),
        )
        for name, value, lo, hi, note in checks:
            if not lo <= value <= hi:
                extra = f" ({note})" if note else ""
                raise SimError(f"sim option {name} = {value} is out of range; use {lo:g} .. {hi:g}{extra}")
        if self.block_size and not 64 <= self.block_size <= 16384:
            raise SimError(f"sim option block_size = {self.block_size} is out of range; use 64 .. 16384 samples "
                           "per audio chunk (0 = hw/audio.yaml's)")
        if not self.robots:
            raise SimError("sim options: no robots; give at least one, e.g. --robots jimmy")


class Simulation:
    """Both robots' hardware and the world between them."""

    def __init__(self, options: SimOptions, faults: FaultSchedule | None = None,
                 setting: Setting | None = None) -> None:
        options.validate()
        self.options = options
        self.faults = faults or FaultSchedule(seed=options.seed)
        self.models: dict[str, RobotModel] = {r: load_robot(r) for r in options.robots}
        first = self.models[options.robots[0]]
        self.setting = setting or load_setting(options.setting, table=first.table)
        self.world = World(self.setting)
        self.clock = SimClock(rtf=options.rtf, step=options.step)
        self.cameras: dict[str, VirtualCamera] = {}
        self.microphones: dict[str, VirtualMicrophone] = {}
        self.buses: dict[str, object] = {}
        self.lock = LinkDirLock(options.link_dir)
        self._next_clock_ns = 0
        self._clock_period_ns = int(round(options.clock_period * 1e9))
        self._servo_faults: list[Fault] = [f for f in self.faults.faults if f.kind in SERVO_KINDS]
        self._started = False
        self.render_worker = None
        # robot -> [packets seen, sim ns of the last new packet, wall s when the hold began or None, gave up]
        self._traffic: dict[str, list] = {}
        self.held_s = 0.0

    # -- life cycle --------------------------------------------------------------------------

    def start(self) -> None:
        """Open the servo ptys (and their links), build cameras and microphones."""
        from playmates_sim.servos.bus import VirtualBus  # the pty opens here, not at import

        o = self.options
        audio = audio_settings() if o.audio else {}
        self.lock.acquire()
        try:
            self._start(o, audio, VirtualBus)
        except BaseException:
            self.close()
            raise
        self._started = True

    def _start(self, o: SimOptions, audio: dict, VirtualBus) -> None:  # noqa: N803 - the class, imported late
        for i, robot in enumerate(o.robots):
            link = port_link(robot, o.link_dir)
            try:
                link.parent.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise SimError(f"cannot create {link.parent} for the servo port link: {exc.strerror}; pass --link-dir") from exc
            bus = VirtualBus.for_robot(self.models[robot].description, emulate_timing=o.emulate_timing,
                                       link=link, seed=o.seed + i, reply_spin=o.reply_spin)
            self.buses[robot] = bus
            slot = self.world.add_robot(self.models[robot], bus)
            if robot in o.placements:
                slot.body.pose = self.placement(robot, o.placements[robot])
                log.info("%s: starts at x=%.3f y=%.3f yaw=%.3f", robot, *slot.body.pose.__dict__.values())
            if o.cameras:
                from playmates.perception.camera import load_camera

                model = load_camera()
                if o.camera_width and o.camera_height:
                    model = model.scaled(o.camera_width, o.camera_height)
                self.cameras[robot] = VirtualCamera(robot, model, o.lighting, o.gradient, o.image_noise,
                                                    o.fps or None, self.faults, seed=o.seed + 10 + i)
            if o.audio:
                self.microphones[robot] = VirtualMicrophone(
                    robot, o.sample_rate or int(audio.get("sample_rate", 16000)),
                    o.block_size or int(audio.get("block_size", 512)), o.noise_dbfs,
                    faults=self.faults, seed=o.seed + 20 + i)
            log.info("%s: servo bus on %s (link %s)", robot, bus.path, link)
        if o.cameras and o.render_process:
            from playmates_sim.render_worker import CameraSpec, RenderWorker

            specs = [CameraSpec(r, o.camera_width, o.camera_height, o.fps, o.lighting, o.gradient, o.image_noise,
                                o.seed + 10 + i) for i, r in enumerate(o.robots)]
            self.render_worker = RenderWorker(specs, self.world.objects)
            if not self.render_worker.wait_ready(60.0):
                raise SimError("the camera render worker did not start within 60 s (is the machine overloaded?)")

    def placement(self, robot: str, where) -> Pose:
        """A start pose: (x, y, yaw) as given, or facing an object from a distance in front of it."""
        if len(where) == 3:
            return Pose(*(float(v) for v in where))
        object_id, distance = where
        table = self.models[robot].table.distance
        if isinstance(distance, str) and distance in table.values:
            distance = table.nominal(distance)
        try:
            distance = float(distance)
        except ValueError:
            raise SimError(f"placement of {robot}: distance {distance!r} is not one of {', '.join(table.values)} "
                           "or a number of metres") from None
        obj = self.world.layout.object(str(object_id))
        home = self.world.layout.homes[robot]
        # Face the object along the line from home, so the approach is the one the robot would drive.
        yaw = math.atan2(obj.y - home.y, obj.x - home.x) if (obj.x, obj.y) != (home.x, home.y) else home.yaw
        back = self.models[robot].base_front + float(distance)
        return Pose(obj.x - back * math.cos(yaw), obj.y - back * math.sin(yaw), yaw)

    def ports(self) -> dict[str, tuple[str, str]]:
        """(pty path, link path) per robot."""
        return {r: (b.path, str(b.link)) for r, b in self.buses.items()}

    def close(self) -> None:
        if self.render_worker is not None:
            self.render_worker.close()
            self.render_worker = None
        try:
            for robot, bus in self.buses.items():
                try:
                    bus.close()
                finally:
                    link = port_link(robot, self.options.link_dir)
                    if link.is_symlink() and os.readlink(link) == bus.path:
                        link.unlink()
                    try:
                        link.parent.rmdir()  # only when empty: nothing of anyone else's goes
                    except OSError:
                        pass
            self.buses.clear()
        finally:
            self.lock.release()

    def __enter__(self) -> Simulation:
        if not self._started:
            self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- one step ----------------------------------------------------------------------------

    def step(self) -> StepOutput:
        """Advance sim time by one step; return what is due now."""
        out = StepOutput()
        now_ns = self.clock.advance()
        t = now_ns / 1e9
        self._apply_servo_faults(t)
        out.outcomes = self.world.step(self.clock.step)
        for outcome in out.outcomes:
            if outcome.sound and outcome.reached:
                for robot, mic in self.microphones.items():
                    mic.sound(outcome.t, self.world.distance_to(robot, outcome.x, outcome.y))
        bodies = {r: s.body for r, s in self.world.robots.items()}
        for robot, cam in self.cameras.items():
            if cam.due(now_ns):
                others = [b for r, b in bodies.items() if r != robot]
                request = cam.plan(now_ns, bodies[robot], others)
                if request is None:
                    continue
                if self.render_worker is not None:
                    self.render_worker.submit(request)
                else:
                    out.frames.append((robot, cam.execute(request, self.world.objects)))
        for robot, mic in self.microphones.items():
            body = bodies[robot]
            while mic.due(now_ns):
                speed = max([abs(v) for v in body.speeds.values()] + [abs(w) for w in body.wheel_speeds] + [0.0])
                out.chunks.append((robot, mic.block(speed)))
        if now_ns >= self._next_clock_ns:
            out.clock = True
            self._next_clock_ns = now_ns + self._clock_period_ns
        return out

    def lagging(self) -> str | None:
        """The robot whose driver has been silent too long in sim time, if the loop should wait for it.

        Why: the world runs on sim time but a driver runs on the wall clock of a process a loaded
        machine may not schedule; without waiting, its control loop would see the world jump
        (joints overshoot, odometry lags) and outcomes would depend on the machine's load. A
        driver that has never talked, or stays silent longer than ``hold_max`` of wall time
        (stopped, killed), is not waited for.
        """
        o = self.options
        if not o.hold_for_drivers:
            return None
        now_ns = self.clock.now_ns
        for robot, bus in self.buses.items():
            packets = bus.counters.packets
            state = self._traffic.setdefault(robot, [0, now_ns, None, False])
            if packets != state[0]:
                if state[2] is not None:
                    self.held_s += time.perf_counter() - state[2]
                state[:] = [packets, now_ns, None, False]
                continue
            if packets == 0 or state[3] or now_ns - state[1] < o.hold_after * 1e9:
                continue
            wall = time.perf_counter()
            if state[2] is None:
                state[2] = wall
            if wall - state[2] > o.hold_max:
                state[3] = True
                self.held_s += wall - state[2]
                state[2] = None
                log.warning("%s: its driver has been silent for %.1f s; the world runs on without it", robot, o.hold_max)
                continue
            return robot
        return None

    def _servo_id(self, fault: Fault) -> int:
        desc = self.models[fault.robot].description
        if isinstance(fault.servo, int):
            return fault.servo
        try:
            return desc.joint(str(fault.servo)).id
        except Exception:
            try:
                return desc.wheel(str(fault.servo)).id
            except Exception:
                raise SimError(f"fault {fault.describe()}: {fault.robot} has no joint or wheel {fault.servo!r}") from None

    def _apply_servo_faults(self, t: float) -> None:
        for fault in self._servo_faults:
            bus = self.buses.get(fault.robot)
            if bus is None:
                continue
            if not fault.started and t >= fault.at:
                sid = self._servo_id(fault)
                if fault.kind == "servo_lost_reply":
                    if fault.duration > 0:
                        bus.drop_replies(sid, count=0, probability=fault.probability)
                    else:
                        bus.drop_replies(sid, count=1)
                elif fault.kind == "servo_corrupt_checksum":
                    if fault.duration > 0:
                        bus.corrupt_replies(sid, count=0, probability=fault.probability)
                    else:
                        bus.corrupt_replies(sid, count=1)
                elif fault.kind == "servo_overload":
                    bus.block(sid, True)
                elif fault.kind == "servo_overheat":
                    bus.overheat(sid, 80.0)
                self.faults.fire(fault, t, f"servo id {sid}")
            elif fault.started and not fault.ended and fault.duration > 0 and t >= fault.at + fault.duration:
                sid = self._servo_id(fault)
                if fault.kind in ("servo_lost_reply", "servo_corrupt_checksum"):
                    what = "dropped" if fault.kind == "servo_lost_reply" else "corrupted"
                    log.warning("%s: %s ends; the bus has %s %d replies in all so far", fault.robot, fault.kind,
                                what, getattr(bus.counters, what))
                    f = bus.faults.get(sid)
                    if f is not None:
                        f.drop_probability = 0.0 if fault.kind == "servo_lost_reply" else f.drop_probability
                        f.corrupt_probability = 0.0 if fault.kind == "servo_corrupt_checksum" else f.corrupt_probability
                elif fault.kind == "servo_overload":
                    bus.block(sid, False)
        self.faults.expire(t)
