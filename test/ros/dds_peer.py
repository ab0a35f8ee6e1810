"""The test's own ROS node on a private domain, spinning in a thread: one helper for every DDS test (tests only).

`DdsPeer(domain, name, {topic: msg_class})` creates its own rclpy context (so a test process can hold several
and none touches the global one), subscribes keep-all reliable (best effort for the topics `best_effort`
names, or any profile given per topic) and collects (monotonic arrival s, message) per topic; publishers and
service clients are made on `peer.node` as usual. `wait(topic, test, timeout)` returns the first message
satisfying `test` and when it arrived; `call(client, request)` waits for a service and its reply.

Import as `import dds_peer` (pytest puts test/ros on sys.path; other folders insert it, as ros_listener does).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Mapping
from typing import Any

import dds_helpers
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import Subscription

RELIABLE = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)
BEST_EFFORT = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.VOLATILE)
SPIN_TIMEOUT_S = 0.02  # one spin_once of the peer's thread


class DdsPeer:
    """A node in its own context on `domain` that collects what arrives on its subscriptions (module text)."""

    def __init__(self, domain: int, name: str, subscriptions: Mapping[str, type[Any]] | None = None, *,
                 best_effort: tuple[str, ...] = (), profiles: Mapping[str, QoSProfile] | None = None,
                 namespace: str | None = None, start: bool = True) -> None:
        with dds_helpers.environ_set(dds_helpers.dds_overrides(domain)):
            self.context = Context()
            rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
            self.node = Node(name, context=self.context, namespace=namespace)
        self.received: dict[str, list[tuple[float, Any]]] = {}
        self.lock = threading.Lock()
        self.subscriptions: dict[str, Subscription[Any]] = {}
        for topic, msg_class in (subscriptions or {}).items():
            profile = (profiles or {}).get(topic, BEST_EFFORT if topic in best_effort else RELIABLE)
            self.subscribe(topic, msg_class, profile)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.running = False
        self.thread = threading.Thread(target=self._spin, daemon=True)
        if start:
            self.start()

    def subscribe(self, topic: str, msg_class: type[Any], profile: QoSProfile = RELIABLE) -> Subscription[Any]:
        """Collect `topic` from now on (call before start() if a spin hook needs the subscription)."""
        with self.lock:
            self.received.setdefault(topic, [])
        subscription = self.node.create_subscription(msg_class, topic, self._callback(topic), profile)
        self.subscriptions[topic] = subscription
        return subscription

    def start(self) -> None:
        """Start spinning in the peer's thread."""
        self.running = True
        self.thread.start()

    def _callback(self, topic: str) -> Callable[[Any], None]:
        def on_message(msg: Any) -> None:
            with self.lock:
                self.received[topic].append((time.monotonic(), msg))

        return on_message

    def spin_once(self) -> None:
        """One turn of the peer's thread (a subclass may add its own polling)."""
        self.executor.spin_once(timeout_sec=SPIN_TIMEOUT_S)

    def _spin(self) -> None:
        while self.running:
            self.spin_once()

    def messages(self, topic: str) -> list[tuple[float, Any]]:
        """(arrival monotonic s, message) of what arrived on `topic` so far."""
        with self.lock:
            return list(self.received[topic])

    def got(self, topic: str) -> list[Any]:
        """The messages that arrived on `topic` so far."""
        return [msg for _, msg in self.messages(topic)]

    def snapshot(self) -> dict[str, list[Any]]:
        """topic -> the messages so far, for every subscribed topic."""
        with self.lock:
            return {topic: [msg for _, msg in items] for topic, items in self.received.items()}

    def count(self, topic: str) -> int:
        """Messages received on `topic` so far."""
        with self.lock:
            return len(self.received[topic])

    def wait(self, topic: str, test: Callable[[Any], bool], timeout: float, after: float = 0.0) -> tuple[float, Any]:
        """(arrival, message) of the first message on `topic` after monotonic `after` satisfying `test`."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for t, msg in self.messages(topic):
                if t >= after and test(msg):
                    return t, msg
            time.sleep(0.005)
        last = self.messages(topic)[-1:]
        raise TimeoutError(f"nothing matching on {topic} within {timeout} s (last: {last})")

    def settle(self, expected: Mapping[str, int], timeout: float) -> bool:
        """Wait until `expected[topic]` messages have arrived on each topic (e.g. what the publishers' summaries
        say they sent: acknowledged by DDS is not yet taken by this process's callbacks on a busy machine).
        False after `timeout` s: the caller's own asserts then say what is missing."""
        deadline = time.monotonic() + timeout
        while any(self.count(topic) < n for topic, n in expected.items()):
            if time.monotonic() > deadline:
                return False
            time.sleep(0.02)
        return True

    def publishers(self, topic: str) -> int:
        """Publishers matched on `topic`."""
        return int(self.subscriptions[topic].get_publisher_count())

    def call(self, client: Any, request: Any, timeout: float = 20.0) -> Any:
        """The reply of `client` (made on self.node) to `request`, once its service is ready."""
        dds_helpers.wait_until(client.service_is_ready, timeout, f"service {client.srv_name}")
        future = client.call_async(request)
        dds_helpers.wait_until(future.done, timeout, f"reply of {client.srv_name}")
        return future.result()

    def close(self) -> None:
        """Stop spinning, shut the context down."""
        self.running = False
        if self.thread.is_alive():
            self.thread.join(5)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
