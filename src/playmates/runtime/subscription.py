"""rclpy.subscription.Subscription over a raw CDR DataReader."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


class Subscription:
    """Delivers each sample of one topic to ``callback`` (a message, or CDR bytes when raw)."""

    def __init__(self, subscription_impl: Any, msg_type: type, topic: str, callback: Callable[[Any], None], callback_group: Any, qos_profile: Any, raw: bool, event_callbacks: Any) -> None:
        self.__subscription = subscription_impl
        self.msg_type = msg_type
        self.topic = topic
        self.__callback = callback
        self.callback_group = callback_group
        self.qos_profile = qos_profile
        self.raw = raw
        self.event_callbacks = event_callbacks
        self._on_destroy: list[Any] = []

    def get_publisher_count(self) -> int:
        return 0 if self.__subscription is None else self.__subscription.matched_count()

    @property
    def handle(self) -> Any:
        return self.__subscription

    def destroy(self) -> None:
        reader, self.__subscription = self.__subscription, None
        if reader is not None:
            for cb in self._on_destroy:
                cb(self, reader)
            reader.close()

    @property
    def topic_name(self) -> str:
        return self.topic

    @property
    def callback(self) -> Callable[[Any], None]:
        return self.__callback

    @callback.setter
    def callback(self, value: Callable[[Any], None]) -> None:
        self.__callback = value
