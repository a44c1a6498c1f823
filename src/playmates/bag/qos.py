"""QoS for recording and playing, chosen the way rosbag2 chooses it.

Recording (rosbag2's ``Rosbag2QoS::adapt_request_to_offers``): subscribe RELIABLE only if every
publisher offers RELIABLE, else BEST_EFFORT (which matches every publisher); TRANSIENT_LOCAL only
if every publisher offers it (so latched messages are recorded), else VOLATILE. The offered
profiles are stored in the bag (``offered_qos_profiles``).

Playing (``adapt_offer_to_recorded_offers``): the same rule over the recorded offers, so a
player republishes a transient-local topic as transient local and a best-effort camera as best
effort.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)

_S = 1_000_000_000
#: History depth rosbag2 uses when no publisher says more (rmw_qos_profile_default).
DEFAULT_DEPTH = 10
#: The recorder's reader depth at least: a Python recorder takes samples more slowly than
#: rosbag2's C++ one, and a keep-last reader drops what it cannot hold (measured: 12 of 90
#: 640x480 images at 30 Hz lost with depth 10 on the loaded CI machine).
RECORD_DEPTH = 100


def _time(duration: Any) -> QosTime:
    ns = int(getattr(duration, "nanoseconds", 0) or 0)
    sec, nsec = divmod(max(ns, 0), _S)
    return QosTime(sec, nsec)


def to_rosbags(profile: Any) -> Qos:
    """An rclpy QoSProfile as the ``Qos`` rosbags writes into metadata.yaml."""
    liveliness = int(profile.liveliness)
    return Qos(
        history=QosHistory(int(profile.history)),
        depth=int(profile.depth),
        reliability=QosReliability(int(profile.reliability)),
        durability=QosDurability(int(profile.durability)),
        deadline=_time(profile.deadline),
        lifespan=_time(profile.lifespan),
        liveliness=QosLiveliness(liveliness) if liveliness in {m.value for m in QosLiveliness} else QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=_time(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
    )


def endpoint_profile(info: Any) -> QoSProfile | None:
    """The QoSProfile of one ``get_publishers_info_by_topic`` entry (rclpy's TopicEndpointInfo)."""
    return getattr(info, "qos_profile", None)


def _adapt(reliable: Sequence[bool], transient: Sequence[bool], depths: Iterable[int],
           least: int = DEFAULT_DEPTH) -> QoSProfile:
    all_reliable = bool(reliable) and all(reliable)
    all_transient = bool(transient) and all(transient)
    depth = max([least, *depths])
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if all_reliable or not reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if all_transient else DurabilityPolicy.VOLATILE,
    )


def subscription_profile(offers: Sequence[QoSProfile]) -> QoSProfile:
    """The recorder's subscription QoS for publishers offering ``offers``.

    The depth is at least RECORD_DEPTH and at least every publisher's depth, so a burst is
    not dropped on our side. (A transient-local reader still gets only what each publisher
    keeps: its own depth.) DDS does not announce a remote publisher's history depth (rclpy
    reports 0 for it), so RECORD_DEPTH is what usually decides.
    """
    return _adapt(
        [p.reliability == ReliabilityPolicy.RELIABLE for p in offers],
        [p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offers],
        [int(p.depth) for p in offers],
        RECORD_DEPTH,
    )


def playback_profile(recorded: Sequence[Qos]) -> QoSProfile:
    """The player's publisher QoS for a topic recorded with ``recorded`` offers (rosbags Qos)."""
    return _adapt(
        [q.reliability == QosReliability.RELIABLE for q in recorded],
        [q.durability == QosDurability.TRANSIENT_LOCAL for q in recorded],
        [int(q.depth) for q in recorded],
    )


def describe(profile: Any) -> str:
    """``reliable, transient_local, keep_last 10`` for logs."""
    return (f"{profile.reliability.name.lower()}, {profile.durability.name.lower()}, "
            f"{profile.history.name.lower()} {profile.depth}")
