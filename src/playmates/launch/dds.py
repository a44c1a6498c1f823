"""The DDS settings of processes that must stay on this host: the demo, sessions, tests, CI.

ROS 2 Jazzy's default middleware is Fast DDS (rmw_fastrtps_cpp), the one the rclpy wheels
bring. Two settings keep a graph to itself and fast:

- ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``: rmw_fastrtps discovers participants on this
  host only (unicast to 127.0.0.1, no multicast) and talks over shared memory or loopback;
- ``FASTRTPS_DEFAULT_PROFILES_FILE=fastdds.xml``: a 16 MB shared-memory segment, so camera
  images go between processes in one piece (docs/runtime.md has the measurements).

``ROS_DOMAIN_ID`` separates graphs running at once on one host (sessions of ``--jobs``, test runs).
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["FASTDDS_PROFILE", "local_environment", "profile_environment"]

#: The Fast DDS profile of every playmates process (robots included: the images need it there too).
FASTDDS_PROFILE = Path(__file__).with_name("fastdds.xml")


def profile_environment() -> dict[str, str]:
    """The variables that load the Fast DDS profile (Fast DDS 2.x reads the first, 3.x the second)."""
    return {"FASTRTPS_DEFAULT_PROFILES_FILE": str(FASTDDS_PROFILE),
            "FASTDDS_DEFAULT_PROFILES_FILE": str(FASTDDS_PROFILE)}


def local_environment(domain_id: int | None = None) -> dict[str, str]:
    """The variables for a graph that stays on this host (and in ``domain_id`` when given)."""
    env = {**profile_environment(), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    return env
