"""rclpy.publisher.Publisher over a raw CDR DataWriter."""

from __future__ import annotations

from typing import Any

from playmates.runtime import messages
from playmates.runtime.duration import Duration
from playmates.runtime.errors import DdsRuntimeError, MessageTypeError


class Publisher:
    """Publishes messages (or their serialized CDR bytes) on one topic."""

    def __init__(self, publisher_impl: Any, msg_type: type, topic: str, qos_profile: Any, event_callbacks: Any, callback_group: Any) -> None:
        self.__publisher = publisher_impl
        self.msg_type = msg_type
        self.topic = topic
        self.qos_profile = qos_profile
        self.event_callbacks = event_callbacks
        self.callback_group = callback_group
        self._on_destroy: list[Any] = []

    def publish(self, msg: Any) -> None:
        """Send ``msg``: an instance of the publisher's type, or serialized CDR bytes (like rclpy)."""
        writer = self.__publisher
        if writer is None:
            raise DdsRuntimeError(f"publisher on {self.topic} was destroyed; create a new one")
        if isinstance(msg, (bytes, bytearray, memoryview)):
            if len(msg) < 4 or bytes(msg[:2]) not in (b"\x00\x01", b"\x00\x00"):
                raise MessageTypeError(
                    f"serialized message for {self.topic} must start with a CDR header (00 01 00 00), "
                    f"got {bytes(msg[:4])!r}"
                )
            writer.write(msg)
            return
        if type(msg) is not self.msg_type:
            raise MessageTypeError(
                f"publisher on {self.topic} expects {messages.type_name_of(self.msg_type)}, "
                f"got {type(msg).__module__}.{type(msg).__name__}"
            )
        writer.write(messages.serialize(msg))

    def get_subscription_count(self) -> int:
        return 0 if self.__publisher is None else self.__publisher.matched_count()

    @property
    def topic_name(self) -> str:
        return self.topic

    @property
    def handle(self) -> Any:
        return self.__publisher

    def destroy(self) -> None:
        writer, self.__publisher = self.__publisher, None
        if writer is not None:
            for cb in self._on_destroy:
                cb(self, writer)
            writer.close()

    def assert_liveliness(self) -> None:
        """Liveliness is AUTOMATIC for every profile the runtime maps; nothing to assert."""

    def wait_for_all_acked(self, timeout: Duration = Duration(seconds=-1)) -> bool:
        """Wait until reliable readers acknowledged everything written (bounded by ``timeout``)."""
        writer = self.__publisher
        if writer is None:
            return False
        from cyclonedds.util import duration

        ns = timeout.nanoseconds
        try:
            writer.writer.wait_for_acks(duration(infinite=True) if ns < 0 else ns)
        except Exception:  # noqa: BLE001  (timeout is reported as False)
            return False
        return True


