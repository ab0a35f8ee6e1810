"""What the nodes share: the stage nodes' base and input-driven stage, the tool nodes' base, and main().

A node is a thin adapter: its core object (LoadGenerator, RotorIntegrator, VirtualAccelerometer) gets the
same blocks as in the offline driver; one block travels per message. Nodes run in the namespace
topics.NAMESPACE (/roadheader) with relative topic names; /clock is global.

Set-up: a node compiles its kernels (or loads them from numba's cache) in its constructor, before it
publishes, subscribes or confirms anything, so a cold cache delays the start, never the stream.

Start: every output topic waits until its pipeline readers (+ `extra_subscribers`, e.g. the recorder) have
confirmed on the handshake topic that they match it (ros/handshake.py). A stage subscribes to its input only
once its own outputs are confirmed, so the load generator - which waits for the rotor's confirmation -
starts when the whole chain downstream is connected, and paced mode starts its clock only then. Until its first
message a node looks at the handshake and its input every STARTUP_POLL_S (10 ms: each hop of that chain costs at
most that) for BURST_S after each event that can change the answer (a publisher or subscription of its matching
a peer, a handshake confirmation arriving; `wake`), and otherwise every WAIT_POLL_S: a node waiting for readers
that are not there sleeps in the executor's wait set instead of polling (4 wake-ups a second, not 200). Once
streaming it looks every HOUSEKEEPING_S.

End of run (the end-of-run marker): a block with **zero samples**, `first_index` = the next index. The load
generator sends one after its last block (or on SIGINT); a stage that receives it flushes its core object
(VirtualAccelerometer.flush()), publishes what that gives, forwards its own empty block, waits up to
`ack_timeout` s for every reliable subscriber to acknowledge everything, lingers and exits 0. As a fallback,
a stage whose upstream publisher leaves the graph without a marker ends the same way. A gap in an input's
sample index (a lost block) is fatal: the core objects cannot skip samples.

Signals (ros/entry.py): SIGINT ends the run cleanly - the load generator sends its marker, a stage waits up
to INTERRUPT_GRACE_S for its upstream's marker so that what is in flight is processed and forwarded - and
the node exits 0; more SIGINTs change nothing; SIGTERM ends at once. The summary file is rewritten every
HEARTBEAT_S while the node runs: `roadheader-twin up` reads progress from it and takes a node whose file
stops changing for a stopped one.
"""

from __future__ import annotations

import json
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import rclpy
from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.duration import Duration
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import ReliabilityPolicy
from rclpy.timer import Timer

from roadheader_twin import topics
from roadheader_twin.errors import TwinError
from roadheader_twin.ros import qos
from roadheader_twin.ros.bag_qos import message_class
from roadheader_twin.ros.convert import to_msg
from roadheader_twin.ros.entry import StopSignals, guarded, init_ros
from roadheader_twin.ros.handshake import Handshake
from roadheader_twin.ros.params import NodeSettings, ParamSpec, declare_settings

POLL_S = 0.01  # s, period of the steady-clock timers (readiness, pacing, end detection)
HOUSEKEEPING_S = 0.05  # s between two handshake / end-of-run / heartbeat checks once streaming
STARTUP_POLL_S = POLL_S  # s between two handshake / input checks until the node's first message
STREAMING_TIMER_NS = round(HOUSEKEEPING_S * 1e9)  # ns between two upstream checks of a stage once streaming
WAIT_POLL_S = 0.25  # s between two checks of a starting node while nothing happens (wait_timeout, graph lag)
WAIT_POLL_NS = round(WAIT_POLL_S * 1e9)
BURST_S = 1.0  # s of STARTUP_POLL_S checks after each event (DDS graph caches lag the match by up to ~0.1 s)
HEARTBEAT_S = 0.5  # s between two rewrites of the summary file
UPSTREAM_GRACE_S = 2.0  # s an upstream publisher must be gone, with no input, before the stage ends
INTERRUPT_GRACE_S = 3.0  # s a stage waits, after SIGINT, for its upstream's end-of-run marker
ACK_POLL = Duration(nanoseconds=1_000_000)  # one non-blocking look at the acknowledgements


class StageFailedError(TwinError):
    """The node cannot go on (lost input, a subscriber that never came, a run it cannot join)."""

    exit_code = 1


class TwinNode(Node):
    """Base of the stage nodes: validated settings, counted publishers, handshake, end of run, summary."""

    OWN_PARAMS: tuple[ParamSpec, ...] = ()

    def __init__(self, name: str) -> None:
        super().__init__(name, namespace=topics.NAMESPACE)
        self.settings: NodeSettings = declare_settings(self, self.OWN_PARAMS)
        self.fast = self.settings.fast
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._poll_timers: dict[Timer, int] = {}  # timer -> its own period in ns (poll_timer)
        self._fast_cadence = True  # starting: the poll timers run at their own period (else WAIT_POLL_S)
        self._burst_until = time.monotonic() + BURST_S  # peers are being discovered right after start
        self.wakeups = 0  # spin-loop iterations (the summary reports them: a waiting node should sleep)
        self.handshake = Handshake(self, on_change=self.wake)
        self.counts: dict[str, int] = {}
        self.lost_samples = 0
        self.sim_time_s = 0.0  # s, sim time of the last sample this node handled
        self.exit_code = 0
        self.done = False  # the spin loop in run_node() stops when True
        self.ending = False  # the end-of-run marker was received or sent
        self.interrupted = False  # SIGINT: ending early
        self._pubs: dict[str, Publisher[Any]] = {}
        self._resolved: dict[str, str] = {}  # canonical topic -> resolved name
        self._needed: dict[str, int] = {}
        self._ready = False
        self._wait_since = time.monotonic()
        self._waiting_logged = False
        self._closing: tuple[float, float] | None = None  # (ack deadline, linger s) once end_run started
        self._acked_at: float | None = None
        self._next_housekeeping = 0.0
        self._next_heartbeat = 0.0
        self._t_start = time.time()
        self._t_imported: float | None = None  # wall times of the start-up phases: imports done, set up
        self._t_ready: float | None = None
        self._t_first: float | None = None
        self._t_last: float | None = None

    # ----------------------------------------------------------------------------------------- outputs

    def add_output(self, topic: str, pipeline_subscribers: int = 0) -> Publisher[Any]:
        """A publisher on the canonical `topic` (relative in this namespace) with its type and the mode's QoS
        from topics.SPECS; `pipeline_subscribers` + extra readers must confirm it before use. An event topic
        (kind "event", e.g. fault_events: rare messages long after start-up) waits for no reader."""
        spec = topics.spec_of(topic)
        if spec is None:
            raise KeyError(f"{topic!r} is not a topic of the twin (topics.SPECS)")
        publisher = self.create_publisher(
            message_class(spec.type), topics.relative(topic), qos.profile(spec.kind, self.fast),
            event_callbacks=self.wake_on_match(),
        )
        self._pubs[topic] = publisher
        self._resolved[topic] = publisher.topic_name
        self._needed[topic] = pipeline_subscribers + self.settings.extra_subscribers if spec.waits_for_readers else 0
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
        """True once every output's readers have confirmed it; StageFailedError after `wait_timeout` s."""
        if self._ready:
            return True
        missing = {topic: need for topic, need in self._needed.items() if self._confirmed(topic) < need}
        if not missing:
            self._ready = True
            self.get_logger().info(f"readers confirmed after {time.monotonic() - self._wait_since:.2f} s")
            return True
        text = ", ".join(f"{need} on {self._resolved[topic]}" for topic, need in missing.items())
        timeout = self.settings.wait_timeout
        if timeout > 0 and time.monotonic() - self._wait_since > timeout:
            raise StageFailedError(f"no readers after {timeout:g} s (wait_timeout): expected {text}")
        if not self._waiting_logged and time.monotonic() - self._wait_since > 1.0:
            self.get_logger().info(f"waiting for readers: {text}")
            self._waiting_logged = True
        return False

    def _confirmed(self, topic: str) -> int:
        """Readers both matched by our writer and confirming it on the handshake topic."""
        publisher = self._pubs[topic]
        writer = self.handshake.own_writer(self._resolved[topic])
        confirmed = self.handshake.readers_of(self._resolved[topic], writer) if writer is not None else 0
        return min(confirmed, publisher.get_subscription_count())

    # ----------------------------------------------------------------------------------------- end of run

    def end_run(self) -> None:
        """Start the end: wait (without blocking) for reliable subscribers' acknowledgements, linger, then done."""
        if self._closing is None:
            self._closing = (time.monotonic() + self.settings.ack_timeout, self.settings.linger)

    def _advance_end(self) -> None:
        if self._closing is None or self.done:
            return
        deadline, linger = self._closing
        now = time.monotonic()
        if self._acked_at is None:
            waiting = [
                topic
                for topic, publisher in self._pubs.items()
                if publisher.qos_profile.reliability == ReliabilityPolicy.RELIABLE
                and not publisher.wait_for_all_acked(ACK_POLL)
            ]
            if waiting and now < deadline:
                return
            for topic in waiting:
                self.get_logger().warning(f"{self._resolved[topic]}: not every subscriber acknowledged in time")
            self._acked_at = now
        if now - self._acked_at >= linger:  # best-effort subscribers get no acknowledgement to wait for
            self.write_summary()
            self.done = True

    def fail(self, error: TwinError) -> None:
        """Log one line, remember the exit code; the caller then ends the run downstream."""
        self.get_logger().error(str(error))
        self.exit_code = error.exit_code

    def interrupt(self) -> None:
        """SIGINT: end the run early but cleanly (subclasses send or await the end-of-run marker first)."""
        self.interrupted = True
        self.settings = replace(self.settings, ack_timeout=min(self.settings.ack_timeout, 2.0))
        self.end_run()

    def terminate(self) -> None:
        """SIGTERM: end now (no acknowledgement wait, no linger), the summary written."""
        self._closing = (0.0, 0.0)
        self._acked_at = time.monotonic() - 1.0
        self._advance_end()

    @property
    def starting(self) -> bool:
        """True until this node's first message: the start-up handshake is still under way."""
        return self._t_first is None and self._closing is None

    def housekeeping_period(self) -> float:
        """s between two housekeeping calls: STARTUP_POLL_S while starting and something happened in the last
        BURST_S, so that each hop of the handshake chain (a reader confirms, its writer counts it, subscribes
        upstream, confirms there ...) costs at most 10 ms, not 50; WAIT_POLL_S while starting and nothing
        happens (the wait blocks); HOUSEKEEPING_S once streaming."""
        if not self.starting:
            return HOUSEKEEPING_S
        return STARTUP_POLL_S if self._fast_cadence else WAIT_POLL_S

    # ----------------------------------------------------------------------------------------- waiting

    def poll_timer(self, period_s: float, callback: Callable[[], None]) -> Timer:
        """A steady-clock timer of `period_s` that, while the node is starting, runs only in bursts after
        events and every WAIT_POLL_S otherwise (`wake`); its own period once the node streams."""
        timer = self.create_timer(period_s, callback, clock=self.steady)
        self._poll_timers[timer] = round(period_s * 1e9)
        return timer

    def wake_on_match(self) -> PublisherEventCallbacks:
        """Event callbacks for a publisher: a subscription matching or leaving it wakes the node."""
        return PublisherEventCallbacks(matched=self.wake)

    def wake_on_match_sub(self) -> SubscriptionEventCallbacks:
        """Event callbacks for a subscription: a publisher matching or leaving it wakes the node."""
        return SubscriptionEventCallbacks(matched=self.wake)

    def wake(self, _event: Any = None) -> None:
        """Something that can change the start-up's answer happened: look now, then every STARTUP_POLL_S for
        BURST_S."""
        self._burst_until = time.monotonic() + BURST_S
        self._next_housekeeping = 0.0
        self._set_cadence(fast=True)

    def _set_cadence(self, *, fast: bool) -> None:
        if fast == self._fast_cadence:
            return
        self._fast_cadence = fast
        for timer, own_ns in self._poll_timers.items():
            timer.timer_period_ns = own_ns if fast else max(own_ns, WAIT_POLL_NS)
            timer.reset()

    def housekeeping(self) -> None:
        """Called by the spin loop: handshake, the end of run, the heartbeat (each at most every
        housekeeping_period() s); the start-up cadence (bursts after events, else WAIT_POLL_S)."""
        self.wakeups += 1
        now = time.monotonic()
        self._set_cadence(fast=not self.starting or now < self._burst_until)
        if now < self._next_housekeeping:
            return
        self._next_housekeeping = now + self.housekeeping_period()
        self.handshake.poll()
        self._advance_end()
        if now >= self._next_heartbeat and not self.done:
            self._next_heartbeat = now + HEARTBEAT_S
            self.write_summary()

    def set_up(self, imported_at: float) -> None:
        """Record the start-up phases (run_node): the imports ended at `imported_at`, the set-up now."""
        self._t_imported = imported_at
        self._t_ready = time.time()

    def summary(self) -> dict[str, Any]:
        """What this node did: messages per topic, sim time, lost samples, wall times (s, time.time()): imports
        done, node created, set up (kernels loaded, outputs created), first and last message published."""
        return {
            "node": self.get_name(),
            "namespace": self.get_namespace(),
            "mode": self.settings.mode,
            "published": dict(self.counts),
            "sim_time_s": self.sim_time_s,
            "lost_samples": self.lost_samples,
            "exit_code": self.exit_code,
            "spin_wakeups": self.wakeups,
            "finished": self.done or self._closing is not None,
            "wall_imported": self._t_imported,
            "wall_start": self._t_start,
            "wall_ready": self._t_ready,
            "wall_first_publish": self._t_first,
            "wall_last_publish": self._t_last,
            "wall_end": time.time(),
        }

    def write_summary(self) -> None:
        """Write summary() as JSON to `summary_file` if set (atomically: a reader never sees half a file)."""
        if self.settings.summary_file:
            write_json(Path(self.settings.summary_file), self.summary())


def write_json(path: Path, data: dict[str, Any]) -> None:
    """`data` as indented JSON to `path` (its folder made), atomically: a reader never sees half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(data, indent=1))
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
        self._input_name = self.resolve_topic_name(topics.relative(input_topic))
        self._from_msg = from_msg
        self._queue: deque[Any] = deque()
        self._next_index: int | None = None
        self._upstream_seen: float | None = None  # monotonic s when the upstream publisher was last seen
        self._last_input = 0.0
        self._interrupt_deadline: float | None = None
        self.received = 0  # input samples
        self._input_type = input_type
        self._subscribed = False
        self._timer = self.poll_timer(STARTUP_POLL_S, self._on_timer)

    def subscribe_when_ready(self) -> None:
        """Subscribe to the input only once this stage's outputs are confirmed, then confirm the input.

        Upstream waits for this stage's confirmation, so the source starts only when the whole chain
        downstream of it is connected: no stage queues input while it waits, none bursts a backlog."""
        if not self._subscribed and self.outputs_ready():
            self._subscribed = True
            subscription = self.create_subscription(
                self._input_type, topics.relative(self.input_topic), self._on_message,
                qos.topic_profile(self.input_topic, self.fast),
                event_callbacks=self.wake_on_match_sub(),
            )
            self.handshake.watch(subscription)

    def check_first(self, block: Any) -> None:
        """The first input block of this node (hook: a stage that cannot join a run in progress refuses it)."""

    def can_take(self, msg: Any) -> bool:
        """Whether the next queued input message can be processed now (hook: a stage waiting for something
        the block depends on, e.g. an operating-point event, says False and pumps again when it comes)."""
        return True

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
        if not self.starting and self._timer.timer_period_ns < STREAMING_TIMER_NS:
            self._timer.timer_period_ns = STREAMING_TIMER_NS  # streaming: the input drives pump()
        self.subscribe_when_ready()
        now = time.monotonic()
        upstream = self.count_publishers(self._input_name) > 0
        if upstream:
            self._upstream_seen = now
        if self._interrupt_deadline is not None and not self._queue:
            quiet = now - self._last_input > 0.3  # what is already in the reader's cache is taken by then
            if now > self._interrupt_deadline or (not upstream and quiet):
                self._end(self._next_index or 0)
                return
        elif (
            not upstream
            and self._upstream_seen is not None
            and not self._queue
            and self._ready
            and now - max(self._upstream_seen, self._last_input) > UPSTREAM_GRACE_S
        ):  # the samples already in the reader's cache have been taken by then
            self.get_logger().warning(f"{self._input_name}: publisher left without an end-of-run marker")
            self._end(self._next_index or 0)
            return
        self.pump()

    def pump(self) -> None:
        """Process queued input while the outputs are ready."""
        while self._queue and not self.ending and self.outputs_ready() and self.can_take(self._queue[0]):
            block = self._from_msg(self._queue.popleft())
            if self._next_index is None:
                self.check_first(block)
            elif block.first_index != self._next_index:
                self._gap(block.first_index)
                return
            self._next_index = block.first_index + len(block)
            if len(block) == 0:
                self._end(block.first_index)
                return
            self.received += len(block)
            self.process(block)

    def _gap(self, first_index: int) -> None:
        assert self._next_index is not None
        lost = first_index - self._next_index
        if lost > 0:
            self.lost_samples += lost
            text = f"{lost} samples lost before index {first_index} (the run cannot continue)"
        else:
            text = (
                f"input restarts at index {first_index} while this run is at {self._next_index}: a restarted "
                "upstream stage cannot rejoin a running pipeline (restart the whole pipeline)"
            )
        self.fail(StageFailedError(f"{self._input_name}: {text}"))
        self._end(self._next_index)

    def _end(self, next_index: int) -> None:
        self.ending = True
        self.finish(next_index)
        self.end_run()

    def interrupt(self) -> None:
        """SIGINT: keep processing until the upstream's end-of-run marker (or INTERRUPT_GRACE_S), then end."""
        if self.interrupted:
            return
        self.interrupted = True
        self.settings = replace(self.settings, ack_timeout=min(self.settings.ack_timeout, 2.0))
        if self.ending:
            return
        if not self._subscribed:  # never started: nothing to flush or forward
            self.ending = True
            self.end_run()
            return
        self._interrupt_deadline = time.monotonic() + INTERRUPT_GRACE_S

    def terminate(self) -> None:
        """SIGTERM: flush what was received, pass the marker on, end now."""
        if not self.ending and self._subscribed:
            self.ending = True
            self.finish(self._next_index or 0)
        super().terminate()


class ToolNode(Node):
    """Base of the tool nodes (monitor, load and residual monitors, machine follower and emulator): outside the
    start-up handshake, no end-of-run marker; their callbacks and timers do the work. run_node's hooks as they
    all need them: SIGINT and SIGTERM publish `last_words()`, write `summary()` to `summary_file` (if the
    subclass sets one) and end the spin loop, exit 0."""

    def __init__(self, name: str, namespace: str) -> None:
        super().__init__(name, namespace=namespace)
        self.done = False  # the spin loop in run_node() stops when True
        self.exit_code = 0
        self.interrupted = False
        self.summary_file = ""  # where write_summary() puts summary() (the subclass sets it from a parameter)

    def summary(self) -> dict[str, Any]:
        """What the node did (hook; the node's name by default)."""
        return {"node": self.get_name()}

    def last_words(self) -> None:
        """What to publish before stopping (hook: e.g. a last DiagnosticArray)."""

    def write_summary(self) -> None:
        """summary() as JSON to `summary_file`, if set."""
        if self.summary_file:
            write_json(Path(self.summary_file), self.summary())

    def interrupt(self) -> None:
        """SIGINT: last words, the summary, stop."""
        self.interrupted = True
        self.last_words()
        self.write_summary()
        self.done = True

    def terminate(self) -> None:
        """SIGTERM: as SIGINT (a tool node holds nothing that a drain would save)."""
        self.interrupt()

    def housekeeping(self) -> None:
        """Called by run_node's spin loop: nothing (the timers do the periodic work)."""

    def housekeeping_period(self) -> float:
        """run_node's spin timeout in s: the timers wake the loop, so this only bounds signal handling."""
        return HOUSEKEEPING_S

    def set_up(self, imported_at: float) -> None:
        """run_node's start-up mark: no part in the start-up handshake, nothing to time."""


def run_node(node_class: Callable[[], TwinNode | ToolNode], name: str, args: Sequence[str] | None = None) -> int:
    """main() of a stage or tool node: init, spin until the run ends, shut down; the exit code (2: bad parameter
    or ROS argument; 1: failed or unforeseen; 0 also after SIGINT / SIGTERM)."""
    imported_at = time.time()  # run_node is called once the node's module and its imports are loaded
    signals = StopSignals().install()

    def report(text: str) -> None:
        rclpy.logging.get_logger(name).error(text)

    def body() -> int:
        init_ros(args)
        node: TwinNode | ToolNode | None = None
        try:
            node = node_class()
            node.set_up(imported_at)
            executor = SingleThreadedExecutor()
            executor.add_node(node)
            while not node.done:
                if signals.terminated:
                    node.terminate()
                elif signals.interrupts and not node.interrupted:
                    node.interrupt()
                executor.spin_once(timeout_sec=node.housekeeping_period())
                node.housekeeping()
            return node.exit_code
        except TwinError:
            if node is not None:
                node.write_summary()
            raise
        except ExternalShutdownException:
            return 0
        finally:
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()

    try:
        return guarded(name, body, report)
    finally:
        signals.restore()
