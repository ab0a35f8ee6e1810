"""What the three stage nodes share: the base node, the input-driven stage, and main().

A node is a thin adapter: its core object (LoadGenerator, RotorIntegrator, VirtualAccelerometer) gets the
same blocks as in the offline driver; one block travels per message.

Start: every output topic waits for its pipeline subscribers (+ `extra_subscribers`, e.g. a recorder) to be
matched, and then `settle` s more (the reader side's discovery lags the writer's), before the node publishes
its first block, so a volatile topic loses nothing at start-up; input that arrives meanwhile is queued in order.
A stage subscribes to its input only once its own outputs are ready, so the load generator starts when the
whole chain downstream is connected and no stage bursts a backlog.

End of run (the end-of-run marker): a block with **zero samples**, `first_index` = the next index. The load
generator sends one after its last block (or on SIGINT); a stage that receives it flushes its core object
(VirtualAccelerometer.flush()), publishes what that gives, forwards its own empty block, waits up to
`ack_timeout` s for every reliable subscriber to acknowledge everything (`Publisher.wait_for_all_acked`) and
exits 0. As a fallback, a stage whose upstream publisher leaves the graph without a marker ends the same way.
A gap in an input's sample index (a lost block) is fatal: the core objects cannot skip samples.
"""

from __future__ import annotations

import json
import signal
import time
from collections import deque
from collections.abc import Callable
from contextlib import suppress
from dataclasses import replace
from pathlib import Path
from typing import Any

import rclpy
from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from roadheader_twin.errors import TwinError
from roadheader_twin.ros import qos
from roadheader_twin.ros.convert import to_msg
from roadheader_twin.ros.params import NodeSettings, ParameterError, ParamSpec, declare_settings

POLL_S = 0.01  # s, period of the steady-clock housekeeping timer (readiness, pacing, end detection)
UPSTREAM_GRACE_S = 2.0  # s an upstream publisher must be gone, with no input, before the stage ends


class StageFailedError(TwinError):
    """The node cannot go on (lost input, a subscriber that never came, a diverged run)."""

    exit_code = 1


class TwinNode(Node):
    """Base of the stage nodes: validated settings, counted publishers, start-up wait, end of run, summary."""

    OWN_PARAMS: tuple[ParamSpec, ...] = ()

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.settings: NodeSettings = declare_settings(self, self.OWN_PARAMS)
        self.fast = self.settings.fast
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.counts: dict[str, int] = {}
        self.lost_samples = 0
        self.sim_time_s = 0.0  # s, sim time of the last sample this node handled
        self.exit_code = 0
        self.done = False  # the spin loop in run_node() stops when True
        self.ending = False  # the end-of-run marker was received or sent
        self._pubs: dict[str, Publisher[Any]] = {}
        self._needed: dict[str, int] = {}
        self._ready = False
        self._wait_since = time.monotonic()
        self._matched_at: float | None = None
        self._waiting_logged = False
        self._t_start = time.time()
        self._t_first: float | None = None
        self._t_last: float | None = None

    # ----------------------------------------------------------------------------------------- outputs

    def add_output(self, topic: str, msg_type: type[Any], kind: str, pipeline_subscribers: int) -> Publisher[Any]:
        """A publisher with the mode's QoS for `kind`; it must see `pipeline_subscribers` + extra before use."""
        publisher = self.create_publisher(msg_type, topic, qos.profile(kind, self.fast))
        self._pubs[topic] = publisher
        self._needed[topic] = pipeline_subscribers + self.settings.extra_subscribers
        self.counts[topic] = 0
        return publisher

    def publish(self, topic: str, msg_type: type[Any], fields: dict[str, Any]) -> None:
        """Publish one message built from io.messages field values on one of this node's outputs."""
        self._pubs[topic].publish(to_msg(msg_type, fields))
        self.counts[topic] += 1
        now = time.time()
        if self._t_first is None:
            self._t_first = now
        self._t_last = now

    def outputs_ready(self) -> bool:
        """True once every output has its subscribers; raises StageFailedError after `wait_timeout` s."""
        if self._ready:
            return True
        missing = {
            topic: need for topic, need in self._needed.items() if self._pubs[topic].get_subscription_count() < need
        }
        if not missing:
            now = time.monotonic()
            if self._matched_at is None:
                self._matched_at = now
                self.get_logger().info(f"subscribers matched after {now - self._wait_since:.2f} s")
            # The writer sees a reader before that reader has matched the writer; a burst sent in between is
            # lost to it (seen under load: 9 blocks). `settle` s cover the reader side's discovery.
            if now - self._matched_at < self.settings.settle:
                return False
            self._ready = True
            return True
        text = ", ".join(f"{need} on {topic}" for topic, need in missing.items())
        timeout = self.settings.wait_timeout
        if timeout > 0 and time.monotonic() - self._wait_since > timeout:
            raise StageFailedError(f"no subscribers after {timeout:g} s (wait_timeout): expected {text}")
        if not self._waiting_logged and time.monotonic() - self._wait_since > 1.0:
            self.get_logger().info(f"waiting for subscribers: {text}")
            self._waiting_logged = True
        return False

    # ----------------------------------------------------------------------------------------- end of run

    def end_run(self) -> None:
        """Wait for reliable subscribers to acknowledge, linger for best-effort ones, write the summary."""
        deadline = time.monotonic() + self.settings.ack_timeout
        for topic, publisher in self._pubs.items():
            if publisher.qos_profile.reliability != ReliabilityPolicy.RELIABLE:
                continue
            left = max(deadline - time.monotonic(), 0.0)
            if not publisher.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9))):
                self.get_logger().warning(f"{topic}: not every subscriber acknowledged within ack_timeout")
        time.sleep(self.settings.linger)  # best-effort subscribers get no acknowledgement to wait for
        self.write_summary()
        self.done = True

    def fail(self, error: TwinError) -> None:
        """Log one line, remember the exit code; the caller then ends the run downstream."""
        self.get_logger().error(str(error))
        self.exit_code = error.exit_code

    def interrupt(self) -> None:
        """SIGINT: end the run early but cleanly (subclasses send their end-of-run marker first)."""
        self.settings = replace(self.settings, ack_timeout=min(self.settings.ack_timeout, 2.0))
        if not self.done:
            self.end_run()

    def summary(self) -> dict[str, Any]:
        """What this node did: messages per topic, sim time, lost samples, wall times (s, time.time())."""
        return {
            "node": self.get_name(),
            "mode": self.settings.mode,
            "published": dict(self.counts),
            "sim_time_s": self.sim_time_s,
            "lost_samples": self.lost_samples,
            "exit_code": self.exit_code,
            "wall_start": self._t_start,
            "wall_first_publish": self._t_first,
            "wall_last_publish": self._t_last,
            "wall_end": time.time(),
        }

    def write_summary(self) -> None:
        """Write summary() as JSON to `summary_file` if set."""
        if self.settings.summary_file:
            path = Path(self.settings.summary_file)
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(path.suffix + ".tmp")
            tmp.write_text(json.dumps(self.summary(), indent=1))
            tmp.replace(path)


class BlockStage(TwinNode):
    """A node driven by one block input: queue in order, check continuity, process, end on the marker."""

    def __init__(
        self,
        name: str,
        input_topic: str,
        input_type: type[Any],
        from_msg: Callable[[Any], Any],
    ) -> None:
        super().__init__(name)
        self.input_topic = input_topic
        self._from_msg = from_msg
        self._queue: deque[Any] = deque()
        self._next_index: int | None = None
        self._upstream_seen: float | None = None  # monotonic s when the upstream publisher was last seen
        self._last_input = 0.0
        self.received = 0  # input samples
        self._input_type = input_type
        self._subscribed = False
        self.create_timer(POLL_S * 5, self._on_timer, clock=self.steady)

    def subscribe_when_ready(self) -> None:
        """Subscribe to the input only once this stage's outputs are ready (matched + settled).

        Upstream waits for this subscription, so the source starts only when the whole chain downstream of it
        is connected: no stage queues input while it waits, and none bursts a backlog at its readers.
        """
        if not self._subscribed and self.outputs_ready():
            self._subscribed = True
            self.create_subscription(
                self._input_type, self.input_topic, self._on_message, qos.profile("block", self.fast)
            )

    def process(self, block: Any) -> None:
        """Handle one non-empty input block (publish what it gives)."""
        raise NotImplementedError

    def finish(self, next_index: int) -> None:
        """The input has ended at `next_index`: flush and send this stage's own end-of-run marker."""
        raise NotImplementedError

    def _on_message(self, msg: Any) -> None:
        self._queue.append(msg)
        self._last_input = time.monotonic()
        self.pump()

    def _on_timer(self) -> None:
        if self.ending:
            return
        self.subscribe_when_ready()
        now = time.monotonic()
        if self.count_publishers(self.input_topic) > 0:
            self._upstream_seen = now
        elif (
            self._upstream_seen is not None
            and not self._queue
            and self._ready
            and now - max(self._upstream_seen, self._last_input) > UPSTREAM_GRACE_S
        ):  # the samples already in the reader's cache have been taken by then
            self.get_logger().warning(f"{self.input_topic}: publisher left without an end-of-run marker")
            self._end(self._next_index or 0)
            return
        self.pump()

    def pump(self) -> None:
        """Process queued input while the outputs are ready."""
        while self._queue and not self.ending and self.outputs_ready():
            block = self._from_msg(self._queue.popleft())
            if self._next_index is not None and block.first_index != self._next_index:
                lost = block.first_index - self._next_index
                self.lost_samples += max(lost, 0)
                self.fail(
                    StageFailedError(
                        f"{self.input_topic}: {lost} samples lost before index {block.first_index} "
                        "(the run cannot continue)"
                    )
                )
                self._end(self._next_index)
                return
            self._next_index = block.first_index + len(block)
            if len(block) == 0:
                self._end(block.first_index)
                return
            self.received += len(block)
            self.process(block)

    def _end(self, next_index: int) -> None:
        self.ending = True
        self.finish(next_index)
        self.end_run()

    def interrupt(self) -> None:
        """SIGINT: flush what was received and pass the end-of-run marker on."""
        if not self.ending and self._ready:
            self.ending = True
            self.finish(self._next_index or 0)
        super().interrupt()


def run_node(node_class: Callable[[], TwinNode], name: str, args: list[str] | None = None) -> int:
    """main() of a node: init, spin until the run ends, shut down; the exit code (2: bad parameter)."""
    signal.signal(signal.SIGINT, signal.default_int_handler)  # even if started with SIGINT ignored (`cmd &`)
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)  # SIGINT -> KeyboardInterrupt
    node: TwinNode | None = None
    try:
        node = node_class()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while not node.done:
            executor.spin_once(timeout_sec=0.1)
        return node.exit_code
    except ParameterError as error:
        rclpy.logging.get_logger(name).error(str(error))
        return error.exit_code
    except TwinError as error:
        rclpy.logging.get_logger(name).error(str(error))
        if node is not None:
            node.write_summary()
        return error.exit_code
    except KeyboardInterrupt:
        if node is not None:
            with suppress(KeyboardInterrupt):  # a second Ctrl-C: stop now
                node.interrupt()
        return 0
    except ExternalShutdownException:
        return 0
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
