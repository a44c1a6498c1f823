"""The core's Python log records, sent to a node's logger (so they reach /rosout and the console)."""

from __future__ import annotations

import logging

from rclpy.node import Node

__all__ = ["ToNodeLogger", "core_logs_to"]


class ToNodeLogger(logging.Handler):
    """A logging handler that writes each record through ``node``'s logger at its level."""

    def __init__(self, node: Node) -> None:
        super().__init__()
        self.node = node

    def emit(self, record: logging.LogRecord) -> None:
        logger = self.node.get_logger()
        message = record.getMessage()
        if record.levelno >= logging.ERROR:
            logger.error(message)
        elif record.levelno >= logging.WARNING:
            logger.warning(message)
        else:
            logger.info(message)


def core_logs_to(node: Node, name: str, level: int = logging.INFO) -> logging.Logger:
    """Send logger ``name`` (e.g. ``playmates.journal``) at ``level`` and above to ``node`` only."""
    core = logging.getLogger(name)
    core.setLevel(level)
    core.propagate = False
    core.addHandler(ToNodeLogger(node))
    return core
