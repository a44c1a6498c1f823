"""Running out of Cyclone participant indices gives an error that says what to change."""

from __future__ import annotations

import os

from support.processes import start_demo


def test_too_many_processes_for_the_participant_index_range(tmp_path):
    config = tmp_path / "cyclonedds.xml"
    config.write_text(
        '<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface name="lo"/></Interfaces>'
        "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
        "<MaxAutoParticipantIndex>1</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers>"
        "</Discovery></Domain></CycloneDDS>"
    )
    # A domain of its own (201..230), so nothing else of this test run holds its indices.
    env = {"CYCLONEDDS_URI": config.as_uri(), "ROS_DOMAIN_ID": str(201 + os.getpid() % 30)}
    with start_demo("talker", "-p", "rate:=2.0", env=env) as first:
        first.wait_for_line("Publishing #1", timeout=30)
        with start_demo("listener", env=env) as second:
            assert second.wait_exit(30) == 1
    assert "cannot join DDS domain" in second.output and "MaxAutoParticipantIndex" in second.output
