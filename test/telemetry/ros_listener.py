"""A subscriber in the test process, on a private localhost domain, spinning in its own thread (tests only).

`Listener(domain, {topic: msg_class})` collects (monotonic receive s, message) per topic, reliable keep-all
(best effort for the topics `best_effort` names, such as a paced twin's AccelerationBlock);
`wait(topic, test, timeout)` returns the first message satisfying `test` and the time it arrived.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "ros"))
import dds_helpers

RELIABLE = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)
BEST_EFFORT = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.VOLATILE)


class Listener:
    """Subscriptions in this process (module text)."""

    def __init__(self, domain: int, subscriptions: dict[str, type[Any]], name: str = "telemetry_listener",
                 best_effort: tuple[str, ...] = ()) -> None:
        with dds_helpers.environ_set(dds_helpers.dds_overrides(domain)):
            self.context = Context()
            rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
            self.node = rclpy.create_node(name, context=self.context)
        self.received: dict[str, list[tuple[float, Any]]] = {topic: [] for topic in subscriptions}
        self.lock = threading.Lock()
        self.subscriptions = {
            topic: self.node.create_subscription(msg_class, topic, self._callback(topic),
                                                 BEST_EFFORT if topic in best_effort else RELIABLE)
            for topic, msg_class in subscriptions.items()
        }
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.running = True
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _callback(self, topic: str) -> Callable[[Any], None]:
        def on_message(msg: Any) -> None:
            with self.lock:
                self.received[topic].append((time.monotonic(), msg))

        return on_message

    def _spin(self) -> None:
        while self.running:
            self.executor.spin_once(timeout_sec=0.02)

    def messages(self, topic: str) -> list[tuple[float, Any]]:
        """What arrived on `topic` so far."""
        with self.lock:
            return list(self.received[topic])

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

    def publishers(self, topic: str) -> int:
        """Publishers matched on `topic`."""
        return int(self.subscriptions[topic].get_publisher_count())

    def close(self) -> None:
        """Stop spinning, shut the context down."""
        self.running = False
        self.thread.join(5)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)
