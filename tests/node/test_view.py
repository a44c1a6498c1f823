"""``playmates view`` in a real headless browser, fed over real DDS from this test process.

The view runs as its own process (as ``playmates view --local`` beside a session); the test
publishes what the robots would (behaviour states, a camera frame and its blobs, a switcher's
saliencies, an interaction) and checks what a person looking at the page would see: both
robots, the frame with its blob drawn, the strategy the switcher chose, and a new interaction
appearing in the log without the page being reloaded.
"""

from __future__ import annotations

import array
import re
import signal
import socket

import numpy as np
import pytest

from support.browser import chromium
from support.processes import TopicPublisher, start_playmates, wait_until


def _start_view(*extra: str):
    proc = start_playmates("view", "--local", "--port", "0", *extra, name="playmates view")
    line = proc.wait_for_line(r"playmates view: http://", timeout=60)
    return proc, re.search(r"(http://\S+)", line).group(1)


@pytest.fixture(scope="module")
def view():
    proc, url = _start_view()
    yield proc, url
    proc.stop()


@pytest.fixture(scope="module")
def browser():
    with chromium() as driver:
        yield driver


@pytest.fixture(scope="module")
def graph():
    """One DDS participant in this process with the robots' publishers."""
    from playmates_msgs.msg import BehaviourState, BlobArray, Interaction, Saliencies
    from sensor_msgs.msg import Image

    from playmates_ros import qos

    endpoint = TopicPublisher("/jimmy/interactions", Interaction, qos.RECORDS)
    node = endpoint.node
    pubs = {"interactions": endpoint.pub,
            "state/jimmy": node.create_publisher(BehaviourState, "/jimmy/behaviour/state", qos.STATE),
            "state/jenny": node.create_publisher(BehaviourState, "/jenny/behaviour/state", qos.STATE),
            "image": node.create_publisher(Image, "/jimmy/camera/image_raw", qos.SENSOR),
            "blobs": node.create_publisher(BlobArray, "/jimmy/blobs", qos.SENSOR),
            "saliencies": node.create_publisher(Saliencies, "/jimmy/saliencies", qos.MODEL)}
    yield endpoint, pubs
    endpoint.close()


def _wait(driver, script: str, what: str, timeout: float = 30.0):
    from selenium.webdriver.support.ui import WebDriverWait

    try:
        return WebDriverWait(driver, timeout, poll_frequency=0.05).until(lambda d: d.execute_script(script))
    except Exception as exc:  # TimeoutException: say what the page showed instead
        body = driver.execute_script("return document.body.innerText.slice(0, 1500)")
        raise AssertionError(f"the page did not show {what} within {timeout} s; it shows:\n{body}") from exc


def _interaction(sequence: int, sound: bool):
    from diagnostic_msgs.msg import KeyValue
    from playmates_msgs.msg import Interaction

    msg = Interaction(robot="jimmy", sequence=sequence, object_id="small-green", action_type="poke",
                      sound=sound, sound_level=-14.0 if sound else float("nan"),
                      strategy="switch-sides:stimulus-enhancement", demonstration="")
    msg.context = [KeyValue(key="colour", value="green"), KeyValue(key="size", value="small")]
    msg.parameters = [KeyValue(key="speed", value="fast"), KeyValue(key="distance", value="close")]
    msg.header.stamp.sec = 40 + sequence
    return msg


def test_the_page_shows_both_robots_and_what_their_topics_say(view, browser, graph):
    from playmates_msgs.msg import BehaviourState, Blob, BlobArray, Saliencies, Saliency
    from sensor_msgs.msg import Image

    proc, url = view
    endpoint, pubs = graph
    browser.get(url)
    _wait(browser, "return document.body.dataset.connected === 'true'", "a live connection")
    names = browser.execute_script("return [...document.querySelectorAll('.robot')].map(e => e.dataset.robot)")
    assert names == ["jimmy", "jenny"]
    assert "Jimmy" in browser.find_element("id", "robot-jimmy").text
    assert "Jenny" in browser.find_element("id", "robot-jenny").text
    wait_until(lambda: pubs["interactions"].get_subscription_count() > 0, 20, what="the view subscribing")
    # No services a tool could wait on in vain (rclpy 7.1.6's EventsExecutor answers none).
    wait_until(lambda: "view" in endpoint.node.get_node_names(), 20, what="the view's node in the graph")
    assert endpoint.node.get_service_names_and_types_by_node("view", "/") == []

    for robot, role, state in (("jimmy", "learner", "approach"), ("jenny", "partner", "wait_turn")):
        msg = BehaviourState(robot=robot, role=role, state=state, previous_state="observe", interaction=0,
                             budget=4, target_object="small-green" if robot == "jimmy" else "",
                             target_action="poke speed=fast distance=close" if robot == "jimmy" else "")
        msg.header.stamp.sec = 30
        pubs[f"state/{robot}"].publish(msg)
    image = np.zeros((240, 320, 3), np.uint8)
    image[100:140, 150:190] = (60, 200, 60)
    frame = Image(height=240, width=320, encoding="bgr8", step=960, data=array.array("B", image.tobytes()))
    frame.header.stamp.sec = 31
    blobs = BlobArray(blobs=[Blob(colour="green", size_class="small", centroid_x=170.0, centroid_y=120.0, area=1600,
                                  bbox_x=150, bbox_y=100, bbox_width=40, bbox_height=40, bearing=0.05,
                                  distance=0.17)])
    blobs.header.stamp.sec = 31
    sal = Saliencies(robot="jimmy", strategy="switch-sides:blind-imitation", interaction=0, update_source="self",
                     objects=[Saliency(attribute="colour", value=v, saliency=s) for v, s in (("green", 0.7), ("pink", 0.3))],
                     actions=[Saliency(attribute="action_type", value=v, saliency=s) for v, s in (("poke", 0.6), ("grasp", 0.2))])
    sal.header.stamp.sec = 31

    def send_stream() -> bool:  # best effort: sent again until the page has them
        pubs["image"].publish(frame)
        pubs["blobs"].publish(blobs)
        endpoint.spin_for(0.2)
        return browser.execute_script(
            "const c = document.getElementById('robot-jimmy');"
            "return !c.querySelector('.camera img').hidden && c.querySelectorAll('.camera rect.blob').length === 1")

    pubs["saliencies"].publish(sal)
    wait_until(send_stream, 30, interval=0.05, what="the camera frame with its blob on the page")
    _wait(browser, "return document.getElementById('robot-jimmy').dataset.state === 'approach'"
                   " && document.getElementById('robot-jenny').dataset.state === 'wait_turn'", "both robots' states")
    strategy = browser.find_element("css selector", "#robot-jimmy .strategy").text
    assert "switch-sides chose blind-imitation" in strategy
    best = browser.execute_script("return [...document.querySelectorAll('#robot-jimmy rect.bar.best')]"
                                  ".map(r => r.dataset.attr + '=' + r.dataset.value)")
    assert best == ["colour=green", "action_type=poke"], "Fig. 2 marks the value each attribute picks"
    assert "0 updates" not in browser.find_element("id", "updates").text

    # A new interaction arrives: the page changes by itself (no reload: the marker survives).
    browser.execute_script("window.notReloaded = true")
    assert browser.find_elements("css selector", "#log tbody tr") == []
    pubs["interactions"].publish(_interaction(1, sound=True))
    endpoint.spin_for(0.1)
    _wait(browser, "return document.querySelector('#log tr[data-robot=jimmy][data-sequence=\"1\"]') !== null",
          "the new interaction in the log")
    row = browser.find_element("css selector", "#log tr[data-robot=jimmy]").text
    assert "small-green" in row and "poke speed=fast distance=close" in row and "SOUND" in row
    assert "switch-sides → stimulus-enhancement" in row, "the log says which strategy the switcher chose"
    assert browser.execute_script("return window.notReloaded === true")
    assert browser.execute_script("return document.querySelectorAll('#robot-jimmy svg.timeline circle').length") == 1
    assert proc.returncode is None


def test_the_view_stops_on_sigterm_and_says_what_it_cost(tmp_path):
    proc, _url = _start_view()
    proc.proc.send_signal(signal.SIGTERM)
    assert proc.wait_exit(20) == 0
    assert proc.count_lines(r"playmates view: stopped after \d+ s: .* CPU [\d.]+ s") == 1


def test_a_port_in_use_is_refused_by_name():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        proc = start_playmates("view", "--local", "--port", str(port), name="playmates view")
        assert proc.wait_exit(60) == 1
    assert proc.count_lines(rf"cannot serve the page on 127.0.0.1:{port}: .*choose another --port") == 1


def _bag(path):
    """A bag of Jenny's: two interactions and a behaviour state, with the QoS their topics offer."""
    from playmates_msgs.msg import BehaviourState
    from rclpy.serialization import serialize_message
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
    from rosbags.rosbag2 import StoragePlugin, Writer

    from playmates.bag.types import message_definition, type_hash

    zero = QosTime(0, 0)
    latched = Qos(QosHistory.KEEP_LAST, 100, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL,
                  zero, zero, QosLiveliness.AUTOMATIC, zero, False)
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    conns = {topic: writer.add_connection(topic, kind, msgdef=message_definition(kind), rihs01=type_hash(kind),
                                          offered_qos_profiles=[latched])
             for topic, kind in (("/jenny/interactions", "playmates_msgs/msg/Interaction"),
                                 ("/jenny/behaviour/state", "playmates_msgs/msg/BehaviourState"))}
    start = 1_700_000_000_000_000_000
    state = BehaviourState(robot="jenny", role="partner", state="act", previous_state="approach", budget=2)
    state.header.stamp.sec = 41
    writer.write(conns["/jenny/behaviour/state"], start, bytes(serialize_message(state)))
    for k in (1, 2):
        msg = _interaction(k, sound=k == 2)
        msg.robot, msg.strategy, msg.demonstration = "jenny", "goal-only", "goal"
        writer.write(conns["/jenny/interactions"], start + k * 200_000_000, bytes(serialize_message(msg)))
    writer.close()


def test_a_bag_played_by_the_view_is_shown(browser, tmp_path):
    _bag(tmp_path / "bag")
    proc, url = _start_view("--play", str(tmp_path / "bag"), "--rate", "2")
    try:
        browser.get(url)
        _wait(browser, "return document.querySelectorAll('#log tr[data-robot=jenny]').length === 2",
              "the bag's two interactions")
        assert "goal-only (goal)" in browser.find_element("css selector", "#log tr[data-robot=jenny]").text
        _wait(browser, "return document.getElementById('robot-jenny').dataset.state === 'act'", "the bag's state")
        proc.wait_for_line("the bag ended", timeout=30)
    finally:
        assert proc.stop() == 0


def test_sigterm_stops_the_view_and_the_bag_player_it_started(tmp_path):
    import os

    _bag(tmp_path / "bag")
    proc, _url = _start_view("--play", str(tmp_path / "bag"), "--loop")

    def player() -> int | None:
        # A child running the bag player: between fork and exec (its PR_SET_PDEATHSIG is set
        # there) its cmdline is not yet its own, and with --loop each pass is a new player.
        try:
            children = open(f"/proc/{proc.pid}/task/{proc.pid}/children").read().split()
        except OSError:
            return None
        for child in children:
            try:
                if "bag" in open(f"/proc/{child}/cmdline").read():
                    return int(child)
            except OSError:
                continue
        return None

    try:
        pid = wait_until(player, 20, what="the bag player started by the view")
        proc.proc.send_signal(signal.SIGTERM)
        assert proc.wait_exit(30) == 0
    finally:
        proc.stop()  # a failed wait must not leave the view and its player running
    assert not os.path.exists(f"/proc/{pid}") or "Z" in open(f"/proc/{pid}/stat").read().split()[2], \
        "the bag player outlived the view"
