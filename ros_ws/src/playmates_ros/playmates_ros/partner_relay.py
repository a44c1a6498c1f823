"""partner_relay: the partner's interaction records, validated and in order, as our observations.

Subscribes to the partner robot's ``/<partner>/interactions`` (across hosts, over DDS) and
publishes each accepted record once, in sequence order, on this robot's ``partner/observation``.
Gaps that outlive ``gap_timeout`` are logged and counted on /diagnostics, with what was refused
(``rejected``; of those ``far_future``: too far ahead of the window, ``conflicts``: another
record under a taken sequence, ``late``: after its gap was reported), ``resyncs`` of the window,
``pending`` records waiting for an earlier one and ``held_ahead`` records held aside.
"""

from __future__ import annotations

from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from playmates_msgs.msg import Interaction
from rclpy.node import Node

from playmates.domain import physical_domain, study_domain
from playmates.relay import DEFAULT_WINDOW, PartnerRelay, RelayError
from playmates_ros.qos import RECORDS
from playmates_ros.records import msg_from_record, record_from_msg
from playmates_ros.spin import run


class PartnerRelayNode(Node):
    """Forward one partner's interaction records to partner/observation."""

    def __init__(self) -> None:
        super().__init__("partner_relay")
        partner = self.declare_parameter("partner", "").value
        gap_timeout = self.declare_parameter("gap_timeout", 5.0).value
        window = self.declare_parameter("window", DEFAULT_WINDOW).value
        domain_name = self.declare_parameter("domain", "physical").value
        domains = {"physical": physical_domain, "study": study_domain, "any": lambda: None}
        try:
            if domain_name not in domains:
                raise RelayError(f"parameter 'domain' is one of {', '.join(domains)}, got {domain_name!r}")
            self.relay = PartnerRelay(partner, gap_timeout=gap_timeout, window=window,
                                      domain=domains[domain_name]())
        except RelayError as exc:
            raise SystemExit(f"partner_relay: {exc}") from None
        source = f"/{partner}/interactions"
        self.observations = self.create_publisher(Interaction, "partner/observation", RECORDS)
        self.diagnostics = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_subscription(Interaction, source, self.on_record, RECORDS)
        self.create_timer(0.2, self.on_tick)
        self.create_timer(1.0, self.publish_diagnostics)
        self._gaps_reported = 0
        self.get_logger().info(f"relaying {source} -> {self.resolve_topic_name('partner/observation')}")

    def now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def on_record(self, msg: Any) -> None:
        try:
            released = self.relay.offer(record_from_msg(msg), self.now())
        except RelayError as exc:
            self.get_logger().warning(f"rejected a record: {exc}")
            return
        self.forward(released)

    def on_tick(self) -> None:
        self.forward(self.relay.poll(self.now()))

    def forward(self, records: list[dict[str, Any]]) -> None:
        for gap in self.relay.stats.gaps[self._gaps_reported:]:
            self.get_logger().error(f"gap: {gap}")
        self._gaps_reported = len(self.relay.stats.gaps)
        for record in records:
            self.observations.publish(msg_from_record(record))
            self.get_logger().info(
                f"observed {record['robot']} #{record['sequence']}: {record['action_type']} "
                f"on {record['object_id']} -> {'sound' if record['sound'] else 'silence'}")

    def publish_diagnostics(self) -> None:
        stats = self.relay.stats
        status = DiagnosticStatus(
            level=DiagnosticStatus.WARN if stats.gaps else DiagnosticStatus.OK,
            name=f"{self.get_namespace().strip('/')}/partner_relay",
            message=f"{len(stats.gaps)} gap(s)" if stats.gaps else "ok",
            hardware_id=self.relay.partner,
            values=[KeyValue(key=k, value=str(v)) for k, v in (
                ("accepted", stats.accepted), ("released", stats.released),
                ("duplicates", stats.duplicates), ("reordered", stats.reordered),
                ("rejected", stats.rejected), ("far_future", stats.far_future),
                ("conflicts", stats.conflicts), ("late", stats.late), ("resyncs", stats.resyncs),
                ("gaps", len(stats.gaps)), ("pending", self.relay.pending),
                ("held_ahead", self.relay.held_ahead))],
        )
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self.diagnostics.publish(array)


def main(args: list[str] | None = None) -> int:
    return run(PartnerRelayNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
