"""Dynamixel AX-12A on protocol 1.0: codec, control table, port, bus, robot driver, primitives.

Layers (like pypot): ``protocol`` (packets) -> ``port`` (DynamixelSDK PortHandler, opening
errors) -> ``bus`` (transactions with retries and counters, control table as data in
``control_table``) -> ``driver`` (a robot of ``robot``'s hw/<robot>.yaml: primitives of
``motion``, wheels and odometry of ``kinematics``, faults, diagnostics) -> the ROS node in
playmates_ros.dynamixel. docs/dynamixel.md is the user's page.
"""

from playmates.dynamixel.bus import Bus, ServoStats
from playmates.dynamixel.control_table import AX12A, ControlTable, Item
from playmates.dynamixel.driver import ArmEvent, RobotDriver, ServoDiagnostic
from playmates.dynamixel.errors import DynamixelError
from playmates.dynamixel.robot import RobotDescription, load_robot

__all__ = [
    "AX12A",
    "ArmEvent",
    "Bus",
    "ControlTable",
    "DynamixelError",
    "Item",
    "RobotDescription",
    "RobotDriver",
    "ServoDiagnostic",
    "ServoStats",
    "load_robot",
]
