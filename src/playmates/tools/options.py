"""The flags every ros2cli verb shares, with ros2cli 0.32's names, defaults and help texts.

``add_node_arguments`` is ros2cli's ``add_strategy_node_arguments`` (``--spin-time``,
``-s/--use-sim-time``, ``--no-daemon``); ``add_qos_arguments`` is ros2topic's QoS group; the
argument types (``positive_float``, ``positive_int``, ``unsigned_int``) refuse the same values
with the same messages. A verb that ros2 ends with a message (``return 'Node not found'``)
raises :class:`Ros2Exit`, which the command line prints on stderr as ros2 does (no prefix) and
exits 1.
"""

from __future__ import annotations

import argparse
import copy
from typing import Any

from playmates.tools.errors import ToolError

__all__ = [
    "Ros2Exit",
    "add_node_arguments",
    "add_qos_arguments",
    "positive_float",
    "positive_int",
    "qos_from_args",
    "qos_given",
    "unsigned_int",
]

#: Our graph queries wait for discovery to settle instead of spinning a fixed time (probe.py).
DEFAULT_SPIN_TIME = 5.0


class Ros2Exit(ToolError):
    """A verb's ending message, printed as ros2 prints it: the text alone on stderr, exit 1."""

    plain = True


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value <= 0:
        raise argparse.ArgumentTypeError("value must be a positive integer")
    return value


def unsigned_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError("value must be non-negative integer")
    return value


def positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError("Expects a floating point number") from None
    if not value > 0.0:
        raise argparse.ArgumentTypeError("Value must be positive")
    return value


def add_node_arguments(parser: argparse.ArgumentParser, *, daemon: bool = True) -> None:
    """``--spin-time``, ``-s/--use-sim-time`` (and ``--no-daemon`` where ros2 has it)."""
    parser.add_argument(
        "--spin-time", type=float, default=DEFAULT_SPIN_TIME,
        help="Spin time in seconds to wait for discovery (only applies when not using an already "
             f"running daemon; there is no daemon here: the answer is given once discovery has "
             f"settled, at most after this long, default {DEFAULT_SPIN_TIME:g})")
    parser.add_argument("-s", "--use-sim-time", action="store_true", help="Enable ROS simulation time")
    if daemon:
        parser.add_argument("--no-daemon", action="store_true",
                            help="Do not spawn nor use an already running daemon (there is none here: accepted "
                                 "for ros2 compatibility)")


def add_qos_arguments(parser: argparse.ArgumentParser, subscribe_or_publish: str, default_profile: str) -> None:
    """ros2topic's ``add_qos_arguments``: a preset and overrides of its policies."""
    from rclpy import qos

    parser.add_argument(
        "--qos-profile", choices=qos.QoSPresetProfiles.short_keys(), default=default_profile,
        help=f"Quality of service preset profile to {subscribe_or_publish} with (default: {default_profile})")
    base = qos.QoSPresetProfiles.get_from_short_key(default_profile)
    parser.add_argument(
        "--qos-depth", metavar="N", type=int,
        help=f"Queue size setting to {subscribe_or_publish} with (overrides depth value of --qos-profile option)")
    parser.add_argument(
        "--qos-history", choices=qos.QoSHistoryPolicy.short_keys(),
        help=f"History of samples setting to {subscribe_or_publish} with (overrides history value of "
             f"--qos-profile option, default: {base.history.short_key})")
    parser.add_argument(
        "--qos-reliability", choices=qos.QoSReliabilityPolicy.short_keys(),
        help=f"Quality of service reliability setting to {subscribe_or_publish} with (overrides reliability "
             "value of --qos-profile option, default: Compatible profile with running endpoints )")
    parser.add_argument(
        "--qos-durability", choices=qos.QoSDurabilityPolicy.short_keys(),
        help=f"Quality of service durability setting to {subscribe_or_publish} with (overrides durability "
             "value of --qos-profile option, default: Compatible profile with running endpoints )")
    parser.add_argument(
        "--qos-liveliness", choices=qos.QoSLivelinessPolicy.short_keys(),
        help=f"Quality of service liveliness setting to {subscribe_or_publish} with (overrides liveliness "
             "value of --qos-profile option")
    parser.add_argument(
        "--qos-liveliness-lease-duration-seconds", type=float,
        help=f"Quality of service liveliness lease duration setting to {subscribe_or_publish} with "
             "(overrides liveliness lease duration value of --qos-profile option")


def qos_given(args: argparse.Namespace) -> bool:
    """Whether any policy override was given (ros2 topic echo then skips its own choice)."""
    return any(getattr(args, k, None) is not None for k in (
        "qos_depth", "qos_history", "qos_reliability", "qos_durability", "qos_liveliness",
        "qos_liveliness_lease_duration_seconds"))


def qos_from_args(args: argparse.Namespace) -> Any:
    """The preset with the given overrides (ros2topic's ``qos_profile_from_short_keys``)."""
    from rclpy import qos
    from rclpy.duration import Duration

    profile = copy.copy(qos.QoSPresetProfiles.get_from_short_key(args.qos_profile))
    if args.qos_history:
        profile.history = qos.QoSHistoryPolicy.get_from_short_key(args.qos_history)
    if args.qos_durability:
        profile.durability = qos.QoSDurabilityPolicy.get_from_short_key(args.qos_durability)
    if args.qos_reliability:
        profile.reliability = qos.QoSReliabilityPolicy.get_from_short_key(args.qos_reliability)
    if args.qos_liveliness:
        profile.liveliness = qos.QoSLivelinessPolicy.get_from_short_key(args.qos_liveliness)
    lease = args.qos_liveliness_lease_duration_seconds
    if lease and lease >= 0:
        profile.liveliness_lease_duration = Duration(seconds=lease)
    if args.qos_depth and args.qos_depth >= 0:
        profile.depth = args.qos_depth
    elif profile.durability == qos.QoSDurabilityPolicy.TRANSIENT_LOCAL and profile.depth == 0:
        profile.depth = 1
    return profile
