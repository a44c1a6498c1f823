"""Message classes: rclpy-like construction and checks, CDR bytes identical to rosbags' and cyclonedds'."""

from __future__ import annotations

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from playmates.runtime.errors import DdsRuntimeError, MessageTypeError
from playmates.runtime.idl import idl_struct
from playmates.runtime.messages import deserialize, get_message, message_types, serialize, type_hash

Image = get_message("sensor_msgs/msg/Image")
Header = get_message("std_msgs/msg/Header")
DiagnosticStatus = get_message("diagnostic_msgs/msg/DiagnosticStatus")


def test_defaults_nested_and_keyword_construction():
    img = Image()
    assert (img.height, img.encoding, img.is_bigendian, len(img.data)) == (0, "", 0, 0)
    assert img.header == Header() and img.header.stamp.sec == 0
    assert get_message("geometry_msgs/msg/Quaternion")().w == 1.0  # the .msg default
    blob_array = get_message("playmates_msgs/msg/BlobArray")(neck_angle=0.5)
    assert blob_array.blobs == [] and blob_array.neck_angle == 0.5
    assert get_message("playmates_msgs/BlobArray") is type(blob_array)  # short form too


def test_constants_fields_and_repr_like_rclpy():
    ArmAction = get_message("playmates_msgs/msg/ArmAction")
    assert ArmAction.POKE == "poke" and get_message("playmates_msgs/msg/ArmStatus").DONE == 2
    assert Image.get_fields_and_field_types()["data"] == "sequence<uint8>"
    assert get_message("sensor_msgs/msg/Imu").get_fields_and_field_types()["orientation_covariance"] == "double[9]"
    assert repr(get_message("std_msgs/msg/String")(data="hi")) == "std_msgs.msg.String(data='hi')"


def test_byte_fields_compare_like_rclpy_bytes():
    s = DiagnosticStatus(level=DiagnosticStatus.ERROR, name="servo 3")
    back = deserialize(serialize(s), "diagnostic_msgs/msg/DiagnosticStatus")
    assert back.level == DiagnosticStatus.ERROR == b"\x02" and back.level == 2
    back.level = b"\x01"
    assert back.level == DiagnosticStatus.WARN


def test_uint8_data_accepts_bytes_and_numpy_without_copying_per_element():
    frame = np.arange(640 * 480 * 3, dtype=np.uint64).astype(np.uint8)
    for value in (frame, frame.tobytes(), bytearray(frame.tobytes()), memoryview(frame.tobytes())):
        img = Image(height=480, width=640, encoding="bgr8", step=1920, data=value)
        assert img.data.dtype == np.uint8 and img.data.size == frame.size
    back = deserialize(bytes(serialize(img)), "sensor_msgs/msg/Image")
    assert np.array_equal(back.data, frame) and back == img
    # Writable like rclpy's arrays: drawing into a received frame must work.
    view = np.frombuffer(back.data, np.uint8).reshape(480, 640, 3)
    view[0, 0] = 7
    assert back.data[0] == 7


@pytest.mark.parametrize(
    ("build", "words"),
    [
        (lambda: get_message("playmates_msgs/msg/ArmAction")(angle=1), ["ArmAction.angle", "float", "1.0"]),
        (lambda: Image(widht=3), ["sensor_msgs/msg/Image", "widht"]),
        (lambda: Image(width=-1), ["Image.width", "uint32", "range"]),
        (lambda: Image(data=[1.5]), ["Image.data", "integers"]),
        (lambda: Image(header="x"), ["Image.header", "std_msgs/msg/Header"]),
        (lambda: get_message("sensor_msgs/msg/Imu")(orientation_covariance=[0.0] * 8), ["exactly 9"]),
        (lambda: setattr(Image(), "colour", 1), ["no field 'colour'"]),
    ],
)
def test_wrong_field_or_value_names_type_and_field(build, words):
    with pytest.raises(MessageTypeError) as err:
        build()
    for word in words:
        assert word in str(err.value)


def test_unknown_type_and_bad_name_are_explained():
    with pytest.raises(DdsRuntimeError, match="unknown message type 'sensor_msgs/msg/Imag'"):
        get_message("sensor_msgs/msg/Imag")
    with pytest.raises(DdsRuntimeError, match="pkg/msg/Name"):
        get_message("Image")


def test_truncated_bytes_fail_with_the_type_named():
    data = bytes(serialize(get_message("std_msgs/msg/String")(data="hello world")))
    with pytest.raises(DdsRuntimeError, match="std_msgs/msg/String"):
        deserialize(data[:9], "std_msgs/msg/String")


def _every_custom_message():
    return [t for t in message_types() if t.startswith("playmates_msgs/")]


@pytest.mark.parametrize("typename", _every_custom_message() + ["sensor_msgs/msg/JointState", "nav_msgs/msg/Odometry",
                                                                 "diagnostic_msgs/msg/DiagnosticArray", "rosgraph_msgs/msg/Clock"])
def test_bytes_equal_cyclonedds_own_serializer(typename):
    """Our CDR (rosbags) == cyclonedds' IdlStruct.serialize() for a filled-in message of each type."""
    msg = get_message(typename)()
    _fill(msg)
    ours = bytes(serialize(msg))
    theirs = idl_struct(typename).deserialize(ours).serialize()
    assert ours[: len(theirs)] == theirs and set(ours[len(theirs):]) <= {0}
    assert deserialize(ours, typename) == msg


def _fill(msg, depth=0):
    """Put non-default values in every field, so layout mistakes show."""
    from playmates.runtime.messages import Message

    for name, typ in msg.get_fields_and_field_types().items():
        value = getattr(msg, name)
        if isinstance(value, Message):
            _fill(value, depth + 1)
        elif isinstance(value, bool):
            setattr(msg, name, True)
        elif isinstance(value, float):
            setattr(msg, name, 1.5)
        elif isinstance(value, int):
            setattr(msg, name, 3)
        elif isinstance(value, str):
            setattr(msg, name, f"{name}-x")
        elif isinstance(value, np.ndarray):
            setattr(msg, name, np.ones(value.size if "[" in typ and not typ.startswith("sequence") else 3, dtype=value.dtype))
        elif isinstance(value, list) and typ.startswith("sequence<") and "/" in typ and depth < 2:
            item = get_message(typ[len("sequence<"):].split(",")[0].rstrip(">"))()
            _fill(item, depth + 1)
            setattr(msg, name, [item, item])
        elif isinstance(value, list) and "string" in typ:
            setattr(msg, name, ["a", "bc"] if typ.startswith("sequence") else ["a"] * len(value))


def test_rihs01_hash_is_jazzy_s():
    assert type_hash("std_msgs/msg/String") == get_typestore(Stores.ROS2_JAZZY).hash_rihs01("std_msgs/msg/String")
    assert type_hash("playmates_msgs/msg/Blob").startswith("RIHS01_")
