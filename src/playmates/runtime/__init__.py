"""rclpy's API over Cyclone DDS, with ROS 2's wire conventions (see docs/runtime.md).

Node code never imports this package directly; ``playmates_ros.ros`` exposes it as ``rclpy``
where real rclpy does not import. Module paths mirror rclpy's: ``node``, ``qos``, ``time``,
``duration``, ``clock``, ``parameter``, ``executors``, ``task``, ``exceptions``, plus
``messages.get_message`` for rosidl_runtime_py's.
"""

from __future__ import annotations

from typing import Any

from playmates.runtime.context import Context, get_default_context

__all__ = [
    "Context",
    "create_node",
    "get_default_context",
    "get_global_executor",
    "init",
    "ok",
    "shutdown",
    "spin",
    "spin_once",
    "spin_until_future_complete",
    "try_shutdown",
]

_global_executor: Any = None


def init(*, args: list[str] | None = None, context: Context | None = None, domain_id: int | None = None, signal_handler_options: Any = None) -> None:
    """Parse ROS arguments (``--ros-args ...``) into the context and install Ctrl-C handling."""
    from playmates.runtime import context as context_mod

    ctx = get_default_context() if context is None else context
    if ctx is get_default_context() and not ctx.ok() and getattr(ctx, "_was_used", False):
        # rclpy allows init() again after shutdown() on the default context.
        context_mod._default_context = ctx = Context()
    ctx.init(args, domain_id=domain_id)
    ctx._was_used = True  # type: ignore[attr-defined]
    if signal_handler_options is None or str(signal_handler_options).upper().endswith(("ALL", "SIGINT", "SIGTERM")):
        context_mod.install_signal_handlers()


def shutdown(*, context: Context | None = None, uninstall_handlers: bool | None = None) -> None:
    """Shut the context down (a second call raises, as in rclpy; use try_shutdown())."""
    global _global_executor
    from playmates.runtime import context as context_mod

    ctx = get_default_context() if context is None else context
    ctx.shutdown()
    if context is None or ctx is get_default_context():
        if _global_executor is not None:
            _global_executor = None
    if uninstall_handlers or uninstall_handlers is None:
        context_mod.uninstall_signal_handlers()


def try_shutdown(*, context: Context | None = None, uninstall_handlers: bool | None = None) -> None:
    ctx = get_default_context() if context is None else context
    if ctx.ok():
        shutdown(context=ctx, uninstall_handlers=uninstall_handlers)


def ok(*, context: Context | None = None) -> bool:
    return (get_default_context() if context is None else context).ok()


def get_global_executor() -> Any:
    global _global_executor
    from playmates.runtime.executors import SingleThreadedExecutor

    if _global_executor is None or _global_executor.context is not get_default_context():
        _global_executor = SingleThreadedExecutor()
    return _global_executor


def create_node(
    node_name: str,
    *,
    context: Context | None = None,
    cli_args: list[str] | None = None,
    namespace: str | None = None,
    use_global_arguments: bool = True,
    enable_rosout: bool = True,
    start_parameter_services: bool = True,
    parameter_overrides: list[Any] | None = None,
    allow_undeclared_parameters: bool = False,
    automatically_declare_parameters_from_overrides: bool = False,
    enable_logger_service: bool = False,
) -> Any:
    from playmates.runtime.node import Node

    return Node(
        node_name,
        context=context,
        cli_args=cli_args,
        namespace=namespace,
        use_global_arguments=use_global_arguments,
        enable_rosout=enable_rosout,
        start_parameter_services=start_parameter_services,
        parameter_overrides=parameter_overrides,
        allow_undeclared_parameters=allow_undeclared_parameters,
        automatically_declare_parameters_from_overrides=automatically_declare_parameters_from_overrides,
        enable_logger_service=enable_logger_service,
    )


def spin_once(node: Any, *, executor: Any = None, timeout_sec: float | None = None) -> None:
    executor = get_global_executor() if executor is None else executor
    try:
        executor.add_node(node)
        executor.spin_once(timeout_sec=timeout_sec)
    finally:
        executor.remove_node(node)


def spin(node: Any, executor: Any = None) -> None:
    executor = get_global_executor() if executor is None else executor
    try:
        executor.add_node(node)
        while executor.context.ok():
            executor.spin_once()
    finally:
        executor.remove_node(node)


def spin_until_future_complete(node: Any, future: Any, executor: Any = None, timeout_sec: float | None = None) -> None:
    executor = get_global_executor() if executor is None else executor
    try:
        executor.add_node(node)
        executor.spin_until_future_complete(future, timeout_sec)
    finally:
        executor.remove_node(node)
