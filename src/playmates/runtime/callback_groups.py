"""rclpy.callback_groups: accepted for compatibility; every callback runs in the spinning thread."""

from __future__ import annotations

from typing import Any


class CallbackGroup:
    """Groups entities; this runtime executes all callbacks one at a time, so groups only tag."""

    def __init__(self) -> None:
        self.entities: set[Any] = set()

    def add_entity(self, entity: Any) -> None:
        self.entities.add(entity)

    def has_entity(self, entity: Any) -> bool:
        return entity in self.entities

    def can_execute(self, entity: Any) -> bool:
        return True

    def beginning_execution(self, entity: Any) -> bool:
        return True

    def ending_execution(self, entity: Any) -> None:
        return None


class MutuallyExclusiveCallbackGroup(CallbackGroup):
    """Callbacks never overlap (always true here)."""


class ReentrantCallbackGroup(CallbackGroup):
    """Callbacks may overlap in rclpy's MultiThreadedExecutor; here they run one at a time."""
