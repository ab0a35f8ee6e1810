"""load_estimator node: AccelerationBlock -> OnlineEstimator -> estimated head loads, bearing loads, bearing
life (docs/estimation.md).

Topics (relative names, in the node's namespace, /roadheader unless remapped with `-r __ns:=/other`):
in `acceleration` (AccelerationBlock: the machine's or the twin's), best effort with a 64-block reader history
unless `reliable_input`;
out `estimated_load` (LoadEstimate, one per estimated block, with the std and the 3 x 3 covariance),
`estimated_load/wrench` (WrenchStamped of each block's last estimate: force x, y and torque z),
`estimated_bearing_load` (BearingLoadEstimate), `bearing_life` (BearingLife, every `life_period_s` of
sim time) and `rock_estimate` (RockEstimate, every whole second of estimates, X-R6..X-R8). In
`operating_point/applied` (latched): an accepted point with another speed or swing rebuilds the model at it (in
a worker thread, the old model estimating until the new one is ready; the rock stays the configured one: it
is what is estimated), the bearing damage carries over (X-L5) and the rock estimate takes that point's table.
Parameters: the twin's run parameters (condition, overrides: the model to invert), `channels`
(the measured channels used, default shell.ax, shell.ay), `lag_samples` (the smoother's fixed lag),
`noise_fraction` (X-K7), `rock_tables` (X-R7). The linear model is built at start; the filter is tuned on the
first second of data.
"""

from __future__ import annotations

import json
import sys
import time
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import ParameterDescriptor  # type: ignore[import-untyped]
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from roadheader_twin_msgs.msg import (
    AccelerationBlock,
    BearingLife,
    BearingLoadEstimate,
    LoadEstimate,
    OperatingPoint,
    RockEstimate,
)

from roadheader_twin import topics
from roadheader_twin.core.model.operating import OperatingPoint as Point
from roadheader_twin.core.model.operating import point_config
from roadheader_twin.errors import ConfigError
from roadheader_twin.estimation.life import BEARING_NAMES
from roadheader_twin.estimation.online import EstimateBlock, OnlineEstimator, RockTracker
from roadheader_twin.estimation.rock import CLASS_EDGES, CLASS_LABELS
from roadheader_twin.estimation.rock_scenario import PACKAGED_TABLES, read_tables
from roadheader_twin.io.wire.messages import sensor_block_from_msg
from roadheader_twin.ros import qos
from roadheader_twin.ros.common import ToolNode, run_node
from roadheader_twin.ros.convert import to_msg
from roadheader_twin.ros.params import declare_settings

NAME = "load_estimator"
NAMESPACE = topics.NAMESPACE
# relative names (topics.SPECS): the node watches and publishes in its own namespace
ACCELERATION, ESTIMATED_LOAD, ESTIMATED_WRENCH, ESTIMATED_BEARING_LOAD, BEARING_LIFE, ROCK_ESTIMATE, APPLIED = (
    topics.relative(t) for t in (topics.ACCELERATION, topics.ESTIMATED_LOAD, topics.ESTIMATED_LOAD_WRENCH,
                                 topics.ESTIMATED_BEARING_LOAD, topics.BEARING_LIFE, topics.ROCK_ESTIMATE,
                                 topics.OPERATING_POINT_APPLIED))
ESTIMATOR_PARAMS: dict[str, tuple[Any, str]] = {
    "channels": (["shell.ax", "shell.ay"], "measured channels the estimate uses (sensor point names)"),
    "lag_samples": (256, "fixed lag of the smoother in samples (0: the filter alone)"),
    "noise_fraction": (0.02, "measurement noise std per channel as a fraction of its RMS over the first second"),
    "life_period_s": (1.0, "s of sim time between two bearing_life messages"),
    "reliable_input": (False, "subscribe reliable (lock-step runs, tests); default best effort, keep last 64"),
    "background_tuning": (True, "solve the tuning in a worker thread while blocks are buffered (false: in line, "
                                "deterministic message boundaries)"),
    "rock_tables": ("", "rock likelihood tables (rock_scenario table; '': the packaged ones, 'off': no rock "
                        "estimate)"),
    "ready_file": ("", "written once the model is built and the input subscribed (up --estimator waits for it)"),
}


def stamp(t: float) -> dict[str, int]:
    """builtin_interfaces/Time fields of t s."""
    sec = int(np.floor(t))
    return {"sec": sec, "nanosec": round((t - sec) * 1e9) % 1_000_000_000}


def load_fields(block: EstimateBlock, channels: list[str]) -> dict[str, Any]:
    """LoadEstimate fields of a block."""
    return {
        "header": {"stamp": stamp(block.first_index / block.sample_rate)},
        "sample_period": 1.0 / block.sample_rate, "first_sample_index": block.first_index, "samples": len(block),
        "force": block.force.reshape(-1).tolist(), "force_std": np.tile(block.force_std, len(block)).tolist(),
        "covariance": block.force_covariance.reshape(-1).tolist(), "channels": channels,
    }


def bearing_fields(block: EstimateBlock) -> dict[str, Any]:
    """BearingLoadEstimate fields of a block."""
    return {
        "header": {"stamp": stamp(block.first_index / block.sample_rate)},
        "sample_period": 1.0 / block.sample_rate, "first_sample_index": block.first_index, "samples": len(block),
        "bearing_force": block.bearing_force.reshape(-1).tolist(),
        "bearing_force_std": np.tile(block.bearing_force_std, len(block)).tolist(),
    }


def rock_fields(tracker: RockTracker, t: float) -> dict[str, Any]:
    """RockEstimate fields of the tracker's posterior at sim time t (its last sample)."""
    est = tracker.estimator
    return {"header": {"stamp": stamp(t)}, "rock_f": est.mean(), "rock_f_std": est.std(),
            "class_labels": list(CLASS_LABELS), "class_f_edges": [float(e) for e in CLASS_EDGES],
            "class_probability": est.class_probabilities().tolist()}


def wrench_fields(block: EstimateBlock) -> dict[str, Any]:
    """WrenchStamped of the block's last estimate (force x, y in N, torque z in N*m)."""
    fx, fy, m = (float(v) for v in block.force[-1])
    t = (block.first_index + len(block) - 1) / block.sample_rate
    return {"header": {"stamp": stamp(t), "frame_id": "cutting_head"},
            "wrench": {"force": {"x": fx, "y": fy, "z": 0.0}, "torque": {"x": 0.0, "y": 0.0, "z": m}}}


class LoadEstimatorNode(ToolNode):
    """Thin adapter over OnlineEstimator (see the module docstring)."""

    def __init__(self) -> None:
        super().__init__(NAME, NAMESPACE)
        self.values: dict[str, Any] = {}
        for name, (default, text) in ESTIMATOR_PARAMS.items():
            descriptor = ParameterDescriptor(description=text, dynamic_typing=True, read_only=True)
            self.values[name] = self.declare_parameter(name, default, descriptor).value
        self.settings = declare_settings(self)
        self.summary_file = self.settings.summary_file
        self.channels = [str(c) for c in self.values["channels"]]
        lag = self.values["lag_samples"]
        if isinstance(lag, bool) or not isinstance(lag, int) or lag < 0:
            raise ConfigError(f"parameter lag_samples = {lag!r}: expected a whole number >= 0")
        self.lag = int(lag)
        config = self.settings.config
        self.point = Point.from_config(config)  # the model's operating point
        self.estimator: OnlineEstimator | None = self._new_estimator(config.sensor.sample_rate)
        tables = str(self.values["rock_tables"])
        self.rock: RockTracker | None = None if tables == "off" else RockTracker(
            read_tables(Path(tables) if tables else PACKAGED_TABLES), self.point.speed_rpm,
            self.point.swing_m_per_min)
        self._pool = ThreadPoolExecutor(max_workers=1)
        self._rebuild: tuple[Point, Future[OnlineEstimator]] | None = None
        self.rebuilds = 0
        fast = self.settings.fast
        self.pub_load = self.create_publisher(
            LoadEstimate, ESTIMATED_LOAD, qos.topic_profile(topics.ESTIMATED_LOAD, fast))
        self.pub_wrench = self.create_publisher(
            WrenchStamped, ESTIMATED_WRENCH, qos.topic_profile(topics.ESTIMATED_LOAD_WRENCH, fast))
        self.pub_bearing = self.create_publisher(
            BearingLoadEstimate, ESTIMATED_BEARING_LOAD, qos.topic_profile(topics.ESTIMATED_BEARING_LOAD, fast))
        self.pub_life = self.create_publisher(BearingLife, BEARING_LIFE, qos.topic_profile(topics.BEARING_LIFE, fast))
        self.pub_rock = self.create_publisher(RockEstimate, ROCK_ESTIMATE,
                                              qos.topic_profile(topics.ROCK_ESTIMATE, fast))
        self.create_subscription(OperatingPoint, APPLIED, self._on_operating_point, qos.latched_events())
        # best effort (never holds the twin back) with a deep reader history: 64 blocks = 4 s at 16 Hz, so a
        # process starved for a moment on a loaded machine loses nothing (the sensor-data profile keeps 5)
        in_qos = qos.keep_all_reliable() if self.values["reliable_input"] else QoSProfile(
            depth=64, reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST)
        self.create_subscription(AccelerationBlock, ACCELERATION, self._on_acceleration, in_qos)
        if self.values["ready_file"]:
            ready = Path(str(self.values["ready_file"]))
            ready.parent.mkdir(parents=True, exist_ok=True)
            ready.write_text(json.dumps({"node": self.get_name(), "subscribed": self.resolve_topic_name(ACCELERATION)}))
        self.counts = {ESTIMATED_LOAD: 0, ESTIMATED_WRENCH: 0, ESTIMATED_BEARING_LOAD: 0, BEARING_LIFE: 0,
                       ROCK_ESTIMATE: 0}
        self.blocks = 0
        self.totals = (0, 0, 0)  # lost samples, restarts, estimated samples of finished runs
        self.next_life_s = 0.0
        self.cpu_s: list[float] = []
        self.feed_s: list[float] = []  # wall time per block
        self.get_logger().info(f"estimating from {', '.join(self.channels)} of "
                               f"{self.resolve_topic_name(ACCELERATION)} -> {self.resolve_topic_name(ESTIMATED_LOAD)}")

    def _new_estimator(self, sample_rate: float, point: Point | None = None) -> OnlineEstimator:
        """The model at `point` (None: the configuration's), the rock the configured one (~10 s: before the
        first block, or in the worker thread at an operating-point change)."""
        config = self.settings.config
        if point is not None:
            config = point_config(config, point.with_values(rock_f=config.load.rock_f))
        return OnlineEstimator(config, tuple(self.channels), sample_rate, self.lag,
                               noise_fraction=float(self.values["noise_fraction"]),
                               background=bool(self.values["background_tuning"]))

    def _on_operating_point(self, msg: OperatingPoint) -> None:
        """An applied point with another speed or swing: rebuild the model there, in the worker thread."""
        if not msg.accepted:
            return
        target = self._rebuild[0] if self._rebuild is not None else self.point
        point = Point(float(msg.speed_rpm), float(msg.swing_m_per_min), self.settings.config.load.rock_f)
        if (point.speed_rpm, point.swing_m_per_min) == (target.speed_rpm, target.swing_m_per_min):
            return
        rate = self.estimator.sample_rate if self.estimator is not None else self.settings.config.sensor.sample_rate
        self.get_logger().info(f"operating point {point.speed_rpm:g} r/min, {point.swing_m_per_min:g} m/min: "
                               "rebuilding the model")
        self._rebuild = point, self._pool.submit(self._new_estimator, rate, point)

    def _swap_model(self) -> None:
        """Take the rebuilt model once it is ready: the old one's estimates out, its damage carried over."""
        if self._rebuild is None or not self._rebuild[1].done():
            return
        point, future = self._rebuild
        self._rebuild = None
        new = future.result()
        old = self.estimator
        if old is not None and old.sample_rate == new.sample_rate:
            for out in old.flush():
                self._publish(out)
            new.prior_damage = (old.life()[0].damage, old.life()[1].damage) if old.estimated_samples else \
                old.prior_damage
            self._add_totals(old)
        self.estimator, self.point = new, point
        self.rebuilds += 1
        if self.rock is not None:
            self.rock.change_point(point.speed_rpm, point.swing_m_per_min)

    def _add_totals(self, est: OnlineEstimator) -> None:
        lost, restarts, samples = self.totals
        self.totals = lost + est.lost_samples, restarts + est.restarts, samples + est.estimated_samples

    def _on_acceleration(self, msg: AccelerationBlock) -> None:
        t0 = time.thread_time()
        block = sensor_block_from_msg(msg)
        if len(block) == 0:  # end-of-run marker: smooth what is held, then start afresh
            if self.estimator is not None:
                for out in self.estimator.flush():
                    self._publish(out)
                self._publish_life(force=True)
                self._add_totals(self.estimator)
                self.estimator = None
            return
        self._swap_model()
        if self.estimator is None or self.estimator.sample_rate != block.sample_rate:
            self.estimator = self._new_estimator(block.sample_rate, self.point)
        lost = self.estimator.lost_samples
        t_feed = time.perf_counter()
        for out in self.estimator.feed(block):
            self._publish(out)
        if self.estimator.lost_samples > lost:
            self.get_logger().warning(f"{self.estimator.lost_samples - lost} samples lost before index "
                                      f"{block.first_index}: the filter restarts from its prior")
        self.feed_s.append(time.perf_counter() - t_feed)
        self.blocks += 1
        self._publish_life()
        self.cpu_s.append(time.thread_time() - t0)

    def _publish(self, block: EstimateBlock) -> None:
        self.pub_load.publish(to_msg(LoadEstimate, load_fields(block, self.channels)))
        self.pub_wrench.publish(to_msg(WrenchStamped, wrench_fields(block)))
        self.pub_bearing.publish(to_msg(BearingLoadEstimate, bearing_fields(block)))
        self.counts[ESTIMATED_LOAD] += 1
        self.counts[ESTIMATED_WRENCH] += 1
        self.counts[ESTIMATED_BEARING_LOAD] += 1
        if self.rock is not None and self.rock.feed(block):
            self.pub_rock.publish(to_msg(RockEstimate, rock_fields(self.rock, (block.first_index + len(block) - 1)
                                                               / block.sample_rate)))
            self.counts[ROCK_ESTIMATE] += 1

    def _publish_life(self, force: bool = False) -> None:
        est = self.estimator
        if est is None or est.estimated_samples == 0:
            return
        t = (self.totals[2] + est.estimated_samples) / est.sample_rate
        if not force and t < self.next_life_s:
            return
        self.next_life_s = t + float(self.values["life_period_s"])
        lives = est.life()
        self.pub_life.publish(to_msg(BearingLife, {
            "header": {"stamp": stamp(t)}, "bearing": list(BEARING_NAMES),
            "dynamic_load_rating_n": [life.rating_n for life in lives],
            "equivalent_load_n": [life.equivalent_load_n for life in lives], "l10_h": [life.l10_h for life in lives],
            "damage": [life.damage for life in lives],
            "damage_per_cutting_hour": [life.damage_per_cutting_hour for life in lives],
            "projected_life_h": [life.projected_life_h for life in lives], "cutting_time_h": t / 3600.0,
        }))
        self.counts[BEARING_LIFE] += 1

    def summary(self) -> dict[str, Any]:
        """Blocks in, lost samples, messages out, CPU time per block (ms)."""
        cpu = np.asarray(self.cpu_s) * 1e3
        est = self.estimator
        lost, restarts, samples = self.totals
        if est is not None:
            lost, restarts, samples = lost + est.lost_samples, restarts + est.restarts, samples + est.estimated_samples
        rock = self.rock.estimator if self.rock is not None and self.rock.updates else None
        return {
            "node": self.get_name(), "blocks": self.blocks, "lost_samples": lost, "restarts": restarts,
            "estimated_samples": samples, "rebuilds": self.rebuilds,
            "operating_point": {"speed_rpm": self.point.speed_rpm, "swing_m_per_min": self.point.swing_m_per_min},
            "rock": None if rock is None else {"rock_f": rock.mean(), "rock_f_std": rock.std(),
                                               "windows": self.rock.updates if self.rock else 0},
            "published": {self.resolve_topic_name(t): n for t, n in self.counts.items()},
            "cpu_ms_per_block": {"median": float(np.median(cpu)) if cpu.size else None,
                                 "p95": float(np.percentile(cpu, 95)) if cpu.size else None},
            "wall_ms_per_block_max": float(np.max(self.feed_s) * 1e3) if self.feed_s else None,
        }



def main(args: list[str] | None = None) -> int:
    """Console script / `ros2 run roadheader_twin load_estimator`."""
    return run_node(LoadEstimatorNode, NAME, args)


if __name__ == "__main__":
    sys.exit(main())
