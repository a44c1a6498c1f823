"""Virtual AX-12A servos behind a real pseudo-terminal: the simulated Dynamixel bus.

The driver (``playmates.dynamixel``, or ROBOTIS DynamixelSDK directly) opens ``bus.path`` like
/dev/ttyUSB0 and gets, byte for byte, the status packets real AX-12As send. API for the owner
of the bus (the simulated world, tests, the benchmark)::

    from playmates_sim.servos import VirtualBus, VirtualAX12

    bus = VirtualBus.for_robot("jimmy")     # servos of hw/jimmy.yaml, joints at the home pose
    bus.path                                # "/dev/pts/N": give it to the dynamixel node as `port`
    bus.step(dt)                            # advance motion by dt s of YOUR clock (sim time)
    bus.start_clock(rate=200, speed=1.0)    # or: a real-time stepping thread (standalone use)

    bus.joint_positions()   # {joint name: rad}, the robot's joint convention (hw yaml)
    bus.joint_velocities()  # {joint name: rad/s}
    bus.joint_moving()      # {joint name: bool}
    bus.wheel_speeds()      # {"left_wheel": rad/s, "right_wheel": rad/s}, + drives forward
    bus.servo(id)           # one VirtualAX12: .position (rad), .velocity (rad/s), .moving,
                            # .wheel_mode, .torque_enabled, .load, .temperature, .memory

    # injectable faults
    bus.drop_replies(id, count=1, probability=0.0)     # lost status packets
    bus.corrupt_replies(id, count=1, probability=0.0)  # wrong checksums
    bus.unplug(id) / bus.plug(id)                      # the servo stops / resumes answering
    bus.block(id)            # obstacle: the servo stalls -> overload alarm (alarm shutdown)
    bus.overheat(id, 80.0)   # above the temperature limit -> overheating alarm
    bus.set_voltage(id, 5.0) # outside 6..14 V -> input voltage error bit
    bus.power_cycle(id)      # RAM back to defaults (torque off, lock cleared), EEPROM kept
    bus.clear_faults()

    bus.emulate_timing = False   # answer at once instead of after return delay + wire time
    bus.close()                  # (or use it as a context manager)

Hand kinematics for classifying actions: ``playmates.dynamixel.kinematics.hand_position`` and
``hand_gap`` on ``bus.joint_positions()`` with ``bus.robot``. Standalone:
``python -m playmates_sim.servos --robot jimmy`` prints the device path and runs in real time.
docs/dynamixel.md has the details.
"""

from playmates_sim.servos.bus import VirtualBus
from playmates_sim.servos.servo import VirtualAX12

__all__ = ["VirtualAX12", "VirtualBus"]
