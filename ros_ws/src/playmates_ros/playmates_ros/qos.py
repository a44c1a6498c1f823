"""The QoS of every playmates topic, in one place (docs/architecture.md, "Topics").

Publisher and subscription of a topic must agree (a transient-local reader does not match a
volatile writer), so nodes take their profiles from here instead of spelling them out.
"""

from __future__ import annotations

from rclpy.qos import (
    DurabilityPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)


def reliable(depth: int = 10) -> QoSProfile:
    """Reliable, volatile: commands and events that matter only while everyone is up."""
    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)


def latched(depth: int) -> QoSProfile:
    """Reliable, transient local: state a late joiner (or a restarted node) must still get."""
    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


SENSOR = qos_profile_sensor_data   # camera/image_raw, blobs, joint_states, odom
AUDIO = reliable(50)               # audio: a lost chunk would cut a rattle
EVENTS = reliable(10)              # sound_events, arm/action, arm/status, cmd_vel
RECORDS = latched(100)             # interactions, interactions/ack, partner/observation
MODEL = latched(1)                 # learner/model, predictions, decision; saliencies
STATE = latched(10)                # behaviour/state, /turn
#: /tf and /tf_static as tf2_ros' broadcasters offer them (DynamicBroadcasterQoS, StaticBroadcasterQoS):
#: a late /tf_static subscriber (RViz, Foxglove, a recorder) still gets every fixed transform.
TF = reliable(100)
TF_STATIC = latched(1)
CAMERA_INFO = SENSOR               # camera/camera_info, beside camera/image_raw with its stamp
