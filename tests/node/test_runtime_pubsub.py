"""Pub/sub between real processes over Cyclone DDS on loopback, through the runtime."""

from __future__ import annotations

import json

from support.processes import TopicListener, TopicPublisher, start_demo, wait_for_node, wait_for_topic, wait_until

from playmates.runtime.messages import get_message


def test_talker_process_reaches_listener_in_test():
    with start_demo("talker", "-p", "rate:=20.0") as talker:
        with TopicListener("/chatter", "std_msgs/msg/String") as listener:
            listener.wait_for_publishers(1)
            msgs = listener.wait_for(3)
    texts = [m.data for m in msgs]
    assert all(t.startswith("Hello World: ") for t in texts)
    numbers = [int(t.split(": ")[1]) for t in texts]
    assert numbers == sorted(numbers) and len(set(numbers)) == len(numbers)
    assert talker.returncode == 0


def test_custom_message_from_test_reaches_listener_process():
    Interaction = get_message("playmates_msgs/msg/Interaction")
    KeyValue = get_message("diagnostic_msgs/msg/KeyValue")
    with start_demo(
        "listener", "-p", "topic:=/jenny/interactions", "-p", "type:=playmates_msgs/msg/Interaction"
    ) as listener:
        with TopicPublisher("/jenny/interactions", "playmates_msgs/msg/Interaction") as pub:
            pub.wait_for_subscribers(1)
            sent = Interaction(
                robot="jenny",
                sequence=7,
                object_id="small-green",
                context=[KeyValue(key="colour", value="green")],
                action_type="poke",
                sound=True,
                sound_level=-12.5,
                strategy="social",
            )
            pub.publish(sent)
            line = listener.wait_for_line("I heard: ")
    got = json.loads(line.split("I heard: ", 1)[1])
    assert got["robot"] == "jenny" and got["sequence"] == 7 and got["sound"] is True
    assert got["context"] == [{"key": "colour", "value": "green"}]
    assert got["sound_level"] == -12.5


def test_graph_helpers_see_a_node_and_its_topic():
    with start_demo("talker", "-r", "__ns:=/jenny", "-p", "rate:=5.0"):
        assert wait_for_topic("/jenny/chatter", "std_msgs/msg/String") == ["std_msgs/msg/String"]
        wait_for_node("/jenny/talker")


def test_listener_survives_publisher_restart():
    with TopicListener("/chatter2", "std_msgs/msg/String") as listener:
        for _ in range(2):
            with start_demo("talker", "-p", "topic:=/chatter2", "-p", "rate:=50.0"):
                before = len(listener.messages)
                listener.wait_for_publishers(1)
                listener.wait_for(before + 2)
            wait_until(lambda: listener.sub.get_publisher_count() == 0, 10, what="publisher gone")


def test_destroyed_subscription_unmatches_at_once():
    with TopicPublisher("/gone", "std_msgs/msg/String") as pub, TopicListener("/gone", "std_msgs/msg/String") as sub:
        pub.wait_for_subscribers(1)
        sub.node.destroy_subscription(sub.sub)
        wait_until(lambda: pub.pub.get_subscription_count() == 0, 10, what="the subscription to unmatch")


def test_sigterm_stops_a_spinning_node_cleanly():
    import signal

    with start_demo("talker", "-p", "rate:=20.0", "-p", "topic:=/term") as talker:
        talker.wait_for_line("Publishing #1", timeout=30)
        talker.proc.send_signal(signal.SIGTERM)
        assert talker.wait_exit(10) == 0  # ExternalShutdownException ends spin(), not a kill
