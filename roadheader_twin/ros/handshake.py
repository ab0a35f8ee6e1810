"""The start-up handshake: readers confirm the writers they have matched; a writer starts once confirmed.

DDS matching is two-sided and each side completes on its own: a writer can see a reader (its
`get_subscription_count()` counts it) before that reader has matched the writer, and a volatile sample sent
in between is lost to the reader (9 RotorState blocks once, under CI load). So no output of the twin is
used until its readers have *said* they match it:

* a reader (every stage's input, the recorder, a test collector) watches its subscriptions; once a
  subscription has matched as many publishers as the graph shows on its topic
  (`Subscription.get_publisher_count()`), it publishes a confirmation on the `handshake` topic (relative:
  /roadheader/handshake by default) naming itself, the topic and those publishers' gids;
* a writer counts the readers whose latest confirmation for its topic names its own publisher's gid.

The handshake topic is reliable and transient-local (keep last HISTORY), so a confirmation published
before the writer's handshake reader matched is delivered from history when it does: the handshake itself
cannot suffer the loss it guards against. It replaces a fixed `settle` wait (1 s per stage).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from roadheader_twin import topics

HISTORY = 100  # confirmations kept per handshake publisher (one per topic and writer set)
QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=HISTORY,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)


def gid_text(gid: Any) -> str:
    """An endpoint gid (list of ints or bytes) as hex."""
    return bytes(gid).hex()


class Handshake:
    """The handshake of one node: confirms its own subscriptions, collects the confirmations of its readers."""

    def __init__(self, node: Node, on_change: Callable[[], None] | None = None) -> None:
        """`on_change` is called when a confirmation arrives (the node looks again at once)."""
        self.node = node
        self._on_change = on_change
        self.name = node.get_fully_qualified_name()
        self._publisher = node.create_publisher(String, topics.HANDSHAKE, QOS)
        self._watched: dict[str, Any] = {}  # resolved topic name -> own subscription
        self._sent: dict[str, frozenset[str]] = {}  # resolved topic -> writer gids confirmed last
        self._matched: dict[str, int] = {}  # resolved topic -> matched publishers when last confirmed
        self._confirmed: dict[tuple[str, str], frozenset[str]] = {}  # (reader, topic) -> writer gids
        node.create_subscription(String, topics.HANDSHAKE, self._on_confirmation, QOS)

    # ------------------------------------------------------------------------------------------ reader side

    def watch(self, subscription: Any) -> None:
        """Confirm the writers this subscription matches (from the next `poll` on)."""
        self._watched[subscription.topic_name] = subscription

    def poll(self) -> None:
        """Publish a confirmation for every watched topic whose set of matched writers changed.

        Cheap once confirmed: the graph is only read when a subscription's matched count changes."""
        for topic, subscription in self._watched.items():
            matched = subscription.get_publisher_count()
            if self._matched.get(topic) == matched:
                continue
            writers = frozenset(gid_text(i.endpoint_gid) for i in self.node.get_publishers_info_by_topic(topic))
            if not writers or matched < len(writers):
                continue  # the graph and the match disagree yet: look again next time
            self._matched[topic] = matched
            if self._sent.get(topic) == writers:
                continue
            self._sent[topic] = writers
            text = json.dumps({"reader": self.name, "topic": topic, "writers": sorted(writers)})
            self._publisher.publish(String(data=text))

    # ------------------------------------------------------------------------------------------ writer side

    def _on_confirmation(self, msg: Any) -> None:
        try:
            data = json.loads(msg.data)
            key = (str(data["reader"]), str(data["topic"]))
            self._confirmed[key] = frozenset(str(w) for w in data["writers"])
            if self._on_change is not None:
                self._on_change()
        except (ValueError, KeyError, TypeError):
            self.node.get_logger().warning(f"{topics.HANDSHAKE}: ignoring a malformed confirmation {msg.data!r}")

    def own_writer(self, topic: str) -> str | None:
        """The gid of this node's publisher on the resolved `topic` (None until the graph lists it)."""
        name, namespace = self.node.get_name(), self.node.get_namespace()
        for info in self.node.get_publishers_info_by_topic(topic):
            if info.node_name == name and info.node_namespace == namespace:
                return gid_text(info.endpoint_gid)
        return None

    def readers_of(self, topic: str, writer: str) -> int:
        """How many readers have confirmed that they match `writer` on the resolved `topic`."""
        return sum(1 for (_, t), writers in self._confirmed.items() if t == topic and writer in writers)
