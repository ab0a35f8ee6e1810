"""`roadheader-twin up`: start the twin's nodes as separate processes, supervise them, stop them cleanly.

Order: the recorder first (with --record), then the virtual accelerometer, the rotor simulator and the load
generator. The producers start right after the recorder, without waiting for its ready file (with --dashboard
they wait for it, and the monitor and the dashboard start in between): they import while it does, and no
stream starts before the recorder has confirmed it (the handshake, extra_subscribers = 1); the supervisor
still waits for the ready file and fails the run if the recorder dies or is not ready in ready_timeout s.
Every node runs in its own session and process group (`python -m roadheader_twin.ros.<node> --ros-args
--params-file ...`), on the inherited ROS_DOMAIN_ID (or a private one, 1 + pid % 101, when none is set), with
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and the twin's Fast DDS profile unless those are set. Each node's output goes to
<log_dir>/<node>.log; its summary to <log_dir>/<node>.json. With --record every node waits for one extra
subscriber (the recorder) on each of its topics before it publishes, so the bag misses nothing.

The run ends by itself: the load generator sends the end-of-run marker after warm-up + duration, each node
flushes and exits 0, then the recorder is stopped last (SIGINT: the bag is finalised). A node that exits
with another code stops the run: its code and the tail of its log are reported. A node whose summary file
(rewritten every 0.5 s, ros/common.py) stops changing for `silence_timeout` s - stopped (SIGSTOP) or hung -
is killed and reported. A run that ends short of warm-up + duration of sim time is a failure. Ctrl-C (or
SIGTERM) sends SIGINT to the load generator, which ends the run early the same way; whatever is still
running after `drain_timeout` s gets SIGINT, then SIGTERM, then SIGKILL, by process group. Children also
get SIGKILL if this process dies (PR_SET_PDEATHSIG), so nothing is left behind.

duration = inf (paced mode only; fast mode is refused before anything starts) is an unbounded run: the load
generator streams its loads (A-N5s, docs/model.md) and the run goes on until Ctrl-C / SIGTERM, which ends it as
above (the bag's tail kept, the sim time reached reported, exit 130); the heartbeat watch is the same.

Exit codes (RunReport.exit_code): 0 the run completed; 1 a node failed, stopped responding, or the run
ended short of its sim time or past --timeout; 2 a node refused its parameters (or, before anything starts,
a bad configuration or an existing --record bag); 3 the simulation diverged (the data until then kept);
130 interrupted (Ctrl-C / SIGTERM).
"""

from __future__ import annotations

import ctypes
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from roadheader_twin import topics
from roadheader_twin.core.config import load_config
from roadheader_twin.core.model.scenario import check_scenario, read_scenario
from roadheader_twin.errors import ArgumentError, BagError
from roadheader_twin.ros.bringup_options import BringupOptions
from roadheader_twin.ros.machine_bringup import MACHINE_NODES, check_machine_options, start_follower, start_machine
from roadheader_twin.ros.registry import RECORDER, STAGES, entry
from roadheader_twin.topics import NAMESPACE, in_namespace

PRODUCERS = STAGES  # start order: downstream first
RUN_MODULE = "roadheader_twin.ros.run"  # quiet on a signal while the node still imports
SIMULATED = ("rotor_simulator", "virtual_accelerometer")  # stages whose sim time is that of computed states
MONITOR = "monitor"
MACHINE_MONITOR, RESIDUAL_MONITOR = "machine_monitor", "residual_monitor"  # with --machine-pairs (docs/sync.md)
MONITORING = (MONITOR, MACHINE_MONITOR, RESIDUAL_MONITOR, "dashboard")  # started before the stages, stopped after
DASHBOARD_READY = "dashboard_ready.json"
ESTIMATOR = "load_estimator"  # up --estimator: started (and waited for) before the stages, stopped after them
ESTIMATOR_READY = "load_estimator_ready.json"
READY_FILE = ".recorder_ready"  # written by the recorder node into its out_dir
RUN_ID_ENV = "ROADHEADER_TWIN_RUN_ID"  # marks every process of one bring-up (tests look for it in /proc)
FASTDDS_XML = "fastdds_twin.xml"
PARAMS_YAML = "twin_params.yaml"  # the shipped defaults, passed before the run's own params file
PACKAGE = "roadheader_twin"
_PR_SET_PDEATHSIG = 1
RECORDER_GRACE_S = 130.0  # s from SIGINT to SIGTERM for the recorder: its drain and backlog (recorder.py)



@dataclass
class NodeProcess:
    """One supervised node process."""

    name: str
    proc: subprocess.Popen[bytes]
    log: Path
    summary: Path

    def tail(self, lines: int = 15) -> str:
        """The last lines of the node's log."""
        try:
            text = self.log.read_text(encoding="utf-8", errors="replace")
        except OSError:
            text = ""
        return "\n".join(text.splitlines()[-lines:]) or "(empty log)"


@dataclass
class RunReport:
    """What a bring-up did."""

    exit_code: int = 0
    interrupted: bool = False
    failures: list[str] = field(default_factory=list)
    wall_s: float = 0.0
    stream_wall_s: float = 0.0
    sim_time_s: float = 0.0
    published: dict[str, int] = field(default_factory=dict)
    recorded: dict[str, int] = field(default_factory=dict)
    lost_samples: int = 0
    samples_per_channel: int = 0
    sim_time_asked_s: float = 0.0  # inf: an unbounded run
    log_dir: str = ""
    domain_id: int = 0

    @property
    def real_time_factor(self) -> float:
        """Sim time reached / wall time from the first block published to the last."""
        return self.sim_time_s / self.stream_wall_s if self.stream_wall_s > 0 else float("nan")

    def lines(self) -> list[str]:
        """The short run report printed at the end."""
        state = "interrupted" if self.interrupted else ("failed" if self.failures else "complete")
        if self.interrupted and math.isinf(self.sim_time_asked_s):
            state = "ended by Ctrl-C (unbounded run)"
        out = [
            f"run {state}: sim time {self.sim_time_s:.3f} s in {self.wall_s:.2f} s wall "
            f"(streaming {self.stream_wall_s:.2f} s, {self.real_time_factor:.2f}x real time), "
            f"lost samples {self.lost_samples}, ROS_DOMAIN_ID={self.domain_id}",
            f"  {'topic':40s} {'published':>10s}" + (f" {'recorded':>10s}" if self.recorded else ""),
        ]
        for topic, count in sorted(self.published.items()):
            rec = f" {self.recorded.get(topic, 0):10d}" if self.recorded else ""
            out.append(f"  {topic:40s} {count:10d}{rec}")
        out += [f"  FAILED: {f}" for f in self.failures]
        out.append(f"  logs: {self.log_dir}")
        return out


def _process_state(pid: int) -> str:
    """The state letter of /proc/<pid>/stat with its meaning, e.g. 'T (stopped)'."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return "unknown"
    return f"{state} ({_STATES.get(state, 'other')})"


_STATES = {"R": "running", "S": "sleeping", "D": "disk wait", "T": "stopped", "t": "traced", "Z": "zombie"}


def _pdeathsig() -> None:  # runs in the child between fork and exec
    with suppress(OSError, AttributeError):
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)


def shipped_file(name: str) -> Path | None:
    """A file of config/ in the source tree or in <prefix>/share/roadheader_twin/config/."""
    for directory in (Path(__file__).resolve().parents[2] / "config", Path(sys.prefix) / "share" / PACKAGE / "config"):
        if (directory / name).is_file():
            return directory / name
    return None


def node_env(options: BringupOptions, run_id: str, log_dir: Path) -> tuple[dict[str, str], int]:
    """Environment of the node processes and the domain id they use."""
    env = dict(os.environ)
    if options.domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(options.domain_id)
    elif not env.get("ROS_DOMAIN_ID"):
        env["ROS_DOMAIN_ID"] = str(1 + os.getpid() % 101)
    if not env.get("ROS_LOCALHOST_ONLY"):
        env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    xml = shipped_file(FASTDDS_XML)
    if xml is not None:
        env.setdefault("FASTDDS_DEFAULT_PROFILES_FILE", str(xml))
    env["PYTHONUNBUFFERED"] = "1"
    env.setdefault("ROS_LOG_DIR", str(log_dir / "ros"))  # rcl log files, node tracebacks: with the run
    env[RUN_ID_ENV] = run_id
    return env, int(env["ROS_DOMAIN_ID"])


def params_document(options: BringupOptions) -> dict[str, Any]:
    """The ROS params file of the run: the shared run parameters for every node (`/**`, after the shipped
    file's, so they win; each node's summary file is a -p of its own command line)."""
    shared = {
        "condition": options.condition,
        "seed": options.seed,
        "duration": float(options.duration),
        "random": options.random,
        "mode": options.mode,
        "overrides": list(options.overrides),
        "scenario": str(Path(options.scenario).resolve()) if options.scenario is not None else "",
        "extra_subscribers": 1 if options.record_dir is not None else 0,
        "wait_timeout": float(options.ready_timeout),
    }
    document: dict[str, Any] = {"/**": {"ros__parameters": shared}}
    if options.monitor_params:
        document[f"/**/{MONITOR}"] = {"ros__parameters": parse_monitor_params(options.monitor_params)}
    return document


def parse_monitor_params(items: list[str]) -> dict[str, Any]:
    """`up --monitor-param NAME=VALUE` items as {name: value}, the value read as YAML (28, 0.5, true, [2, 500]);
    ArgumentError naming the item for a missing '=' or a value that is not YAML."""
    values: dict[str, Any] = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name.strip():
            raise ArgumentError(f"--monitor-param {item!r}: expected NAME=VALUE, e.g. alert_mm_s=30")
        try:
            values[name.strip()] = yaml.safe_load(text)
        except yaml.YAMLError:
            raise ArgumentError(f"--monitor-param {item!r}: the value is not a number, word or list") from None
    return values


def check_monitor_params(items: list[str], mesh_teeth: int) -> None:
    """Refuse, before anything starts, what the monitor node would refuse at its start (ArgumentError: an
    unknown name, a wrong type, inconsistent settings such as alert above trip)."""
    from roadheader_twin.ros.monitor import MONITOR_PARAMS, coerce_parameter, settings_from

    values = {name: default for name, (default, _text) in MONITOR_PARAMS.items()}
    for name, value in parse_monitor_params(items).items():
        if name not in MONITOR_PARAMS:
            raise ArgumentError(f"--monitor-param {name}: no such monitor parameter ({', '.join(MONITOR_PARAMS)})")
        try:
            values[name] = coerce_parameter(name, value)
        except ValueError as error:
            raise ArgumentError(f"--monitor-param {name}={value!r}: {error}") from None
    try:
        settings_from(values, mesh_teeth)
    except ValueError as error:  # MonitorSettingsError
        raise ArgumentError(f"--monitor-param: {error}") from None


class Supervisor:
    """Starts, watches and stops the node processes of one run."""

    def __init__(self, options: BringupOptions, log_dir: Path, echo: Callable[[str], None]) -> None:
        self.options = options
        self.log_dir = log_dir
        self.echo = echo
        self.run_id = f"{os.getpid()}-{time.time_ns()}"
        self.env, self.domain_id = node_env(options, self.run_id, log_dir)
        self.started_at: dict[str, float] = {}
        self.nodes: dict[str, NodeProcess] = {}
        self.params = log_dir / "params.yaml"

    def start(
        self, name: str, extra_args: list[str], command: list[str] | None = None, node: str | None = None
    ) -> NodeProcess:
        """Start one node in its own session, output to <log_dir>/<name>.log; `command`: a plain command
        (no ROS arguments) to run instead, such as the dashboard; `node`: the node to run under `name`."""
        log = self.log_dir / f"{name}.log"
        if command is not None:
            params: list[str] = []
        elif name == RECORDER:
            params = []
        else:
            shipped = shipped_file(PARAMS_YAML)
            params = ["--params-file", str(shipped)] if shipped is not None else []
            params += ["--params-file", str(self.params), "-p", f"summary_file:={self.log_dir / f'{name}.json'}"]
        if command is not None:
            args = [sys.executable, *command, *extra_args]
        else:
            args = [sys.executable, "-m", RUN_MODULE, entry(node or name).name, "--ros-args", *params, *extra_args,
                    "-r", f"__ns:={self.options.namespace}"]
        with log.open("wb") as out:
            proc = subprocess.Popen(
                args,
                env=self.env,
                stdin=subprocess.DEVNULL,
                stdout=out,
                stderr=subprocess.STDOUT,
                start_new_session=True,
                preexec_fn=_pdeathsig,  # noqa: PLW1509 - no threads in this process
            )
        started = NodeProcess(name, proc, log, self.log_dir / f"{name}.json")
        self.nodes[name] = started
        self.started_at[name] = time.monotonic()
        (self.log_dir / "processes.json").write_text(
            json.dumps({n.name: n.proc.pid for n in self.nodes.values()}, indent=1)
        )
        return started

    def failed(self) -> list[NodeProcess]:
        """Nodes that exited with a code other than 0."""
        return [n for n in self.nodes.values() if n.proc.poll() not in (None, 0)]

    def running(self, names: tuple[str, ...] = PRODUCERS) -> list[NodeProcess]:
        """Nodes among `names` that are still running."""
        return [n for n in self.nodes.values() if n.name in names and n.proc.poll() is None]

    def wait_recorder(self, bag_dir: Path) -> None:
        """Until the recorder's ready file exists (RuntimeError if it dies or times out)."""
        deadline = time.monotonic() + self.options.ready_timeout
        recorder = self.nodes[RECORDER]
        while not (bag_dir / READY_FILE).exists():
            if recorder.proc.poll() is not None:
                raise RuntimeError(f"recorder exited with code {recorder.proc.returncode}")
            if time.monotonic() > deadline:
                raise RuntimeError(f"recorder not ready after {self.options.ready_timeout:g} s")
            time.sleep(0.05)

    def wait(self, names: tuple[str, ...], timeout: float, silent: list[str] | None = None) -> bool:
        """Wait up to `timeout` s for the nodes `names` to exit; False on timeout, a failure or (when `silent`
        is given) a node that stopped responding, which is killed and added to `silent`."""
        deadline = time.monotonic() + timeout
        while self.running(names):
            if self.failed() or time.monotonic() > deadline:
                return False
            if silent is not None:
                found = self.silent()
                if found:
                    silent.extend(found)
                    return False
            time.sleep(0.05)
        return not self.failed()

    def silent(self) -> list[str]:
        """Running producers without a heartbeat for silence_timeout s (or none ready_timeout s after start),
        each killed (SIGKILL by process group) and described."""
        found = []
        now_wall, now = time.time(), time.monotonic()
        for node in self.running():
            try:
                quiet = now_wall - node.summary.stat().st_mtime
                limit, what = self.options.silence_timeout, "no heartbeat"
            except OSError:  # not written yet: still starting (imports, kernels, discovery)
                quiet = now - self.started_at[node.name]
                limit, what = self.options.ready_timeout, "not started"
            if quiet > limit:
                state = _process_state(node.proc.pid)
                with suppress(ProcessLookupError):
                    os.killpg(node.proc.pid, signal.SIGKILL)
                node.proc.wait()
                found.append(f"{node.name} stopped responding ({what} for {quiet:.1f} s, state {state}); killed")
        return found

    def signal(self, name: str, sig: signal.Signals) -> None:
        """Send `sig` to a node's process group."""
        node = self.nodes.get(name)
        if node is not None and node.proc.poll() is None:
            with suppress(ProcessLookupError):
                os.killpg(node.proc.pid, sig)

    def stop(self, names: tuple[str, ...], grace: float | None = None) -> None:
        """SIGINT, then SIGTERM, then SIGKILL (stop_timeout s apart; `grace` s after the SIGINT if given) to
        each node still running, in order."""
        for name in names:
            node = self.nodes.get(name)
            if node is None:
                continue
            for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
                if node.proc.poll() is not None:
                    break
                self.signal(name, sig)
                wait = grace if grace is not None and sig == signal.SIGINT else self.options.stop_timeout
                with suppress(subprocess.TimeoutExpired):
                    node.proc.wait(timeout=wait)
            with suppress(ProcessLookupError):  # anything the node left in its group
                os.killpg(node.proc.pid, signal.SIGKILL)


@contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM to the supervisor behaves like Ctrl-C (the nodes are stopped, not orphaned)."""

    def handler(_signum: int, _frame: Any) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, handler)
    previous_int = signal.signal(signal.SIGINT, signal.default_int_handler)  # also when started with `&`
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
        signal.signal(signal.SIGINT, previous_int)


@contextmanager
def _stopping(echo: Callable[[str], None]) -> Iterator[None]:
    """While the supervisor stops the nodes, Ctrl-C or SIGTERM cannot abort it (it escalates by itself)."""

    def handler(_signum: int, _frame: Any) -> None:
        echo("roadheader-twin up: already stopping the nodes (SIGINT, SIGTERM, then SIGKILL)")

    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


def run_bringup(options: BringupOptions, echo: Callable[[str], None] = print) -> RunReport:
    """Run the twin's nodes until the end of the run (or Ctrl-C); the report. ConfigError, or BagError for an
    existing DIR/bag of --record, before any start."""
    if math.isinf(options.duration) and options.mode == "fast":
        raise ArgumentError(
            "--duration inf --mode fast: an unbounded run is paced only (fast mode needs a finite duration)"
        )
    config = load_config(options.condition, options.overrides)  # fail fast, one line, exit 2
    check_machine_options(options)
    if options.scenario is not None:  # the nodes check it too; here it is one line before anything starts
        check_scenario(config, read_scenario(Path(options.scenario)), f"--scenario {options.scenario}")
    if options.monitor_params:
        if not options.dashboard:
            raise ArgumentError("--monitor-param needs --dashboard (the monitor runs with the dashboard)")
        check_monitor_params(options.monitor_params, config.rotor.spline_teeth)
    if options.record_dir is not None and (Path(options.record_dir) / "bag").exists():
        # before DIR/logs is written: an earlier run's logs stay with its bag
        raise BagError(Path(options.record_dir) / "bag", "exists already, not overwriting (use another --record DIR)")
    base = options.log_dir or (options.record_dir / "logs" if options.record_dir else None)
    log_dir = Path(base) if base else Path(tempfile.mkdtemp(prefix="roadheader_twin_up_"))
    set_aside_previous_logs(log_dir)
    log_dir.mkdir(parents=True, exist_ok=True)
    sup = Supervisor(options, log_dir, echo)
    sup.params.write_text(yaml.safe_dump(params_document(options), sort_keys=False))
    report = RunReport(log_dir=str(log_dir), domain_id=sup.domain_id)
    total = config.integrator.warmup + options.duration
    report.sim_time_asked_s = total
    length = "until Ctrl-C" if math.isinf(total) else f"{options.duration:g} s"
    echo(
        f"roadheader-twin up: {config.condition}, {length} (+{config.integrator.warmup:g} s warm-up), "
        f"{options.mode}, ROS_DOMAIN_ID={sup.domain_id}, logs in {log_dir}"
    )
    start = time.monotonic()
    try:
        with _sigterm_as_interrupt():
            try:
                _start_all(sup, options, log_dir)
                # paced: the run takes `total` s of wall time; fast: much less. The nodes end by themselves.
                fast_limit = options.run_timeout if options.run_timeout else max(600.0, 10 * total)
                limit = float("inf") if options.mode == "paced" else fast_limit
                silent: list[str] = []
                finished = sup.wait(PRODUCERS, timeout=limit, silent=silent)
                report.failures.extend(silent)
                if not finished and not silent and not sup.failed():
                    report.failures.append(f"the nodes did not finish within {limit:g} s of wall time")
            except KeyboardInterrupt:
                with _stopping(echo):  # before the message: a Ctrl-C once it is shown cannot abort the stop
                    report.interrupted = True
                    echo("roadheader-twin up: interrupted, ending the run")
                    sup.signal(PRODUCERS[-1], signal.SIGINT)
                    sup.wait(PRODUCERS, options.drain_timeout)
            except RuntimeError as error:
                report.failures.append(str(error))
            finally:
                with _stopping(echo):
                    _shutdown(sup, options, report)
    finally:
        report.wall_s = time.monotonic() - start
    with _stopping(echo):
        _collect(sup, options, report)
    report.exit_code = exit_code(sup, report)
    asked = report.sim_time_asked_s if math.isfinite(report.sim_time_asked_s) else None  # null: unbounded
    document = {**report.__dict__, "sim_time_asked_s": asked, "rtf": report.real_time_factor}
    (log_dir / "report.json").write_text(json.dumps(document, indent=1))
    for line in report.lines():
        echo(line)
    return report


def set_aside_previous_logs(log_dir: Path) -> Path | None:
    """Rename a non-empty `log_dir` of an earlier run to `<log_dir>.<n>` (its heartbeat files would read as
    this run's stale nodes); the earlier logs are kept, never overwritten. Returns the new name, if any."""
    if not log_dir.is_dir() or not any(log_dir.iterdir()):
        return None
    n = 1
    while (aside := log_dir.with_name(f"{log_dir.name}.{n}")).exists():
        n += 1
    log_dir.rename(aside)
    return aside


def _start_all(sup: Supervisor, options: BringupOptions, log_dir: Path) -> None:
    if options.record_dir is not None:
        bag_dir = Path(options.record_dir) / "bag"
        config_file = log_dir / "config.yaml"
        config = load_config(options.condition, options.overrides)
        config_file.write_text(yaml.safe_dump(config.to_dict(), sort_keys=False))
        sup.start(RECORDER, ["-p", f"out_dir:={bag_dir}", "-p", f"config_file:={config_file}"])
        if options.dashboard:  # the monitor's outputs wait for no reader: the recorder must be subscribed
            sup.wait_recorder(bag_dir)
    if options.dashboard:
        _start_monitoring(sup, options)
    if options.estimator:
        _start_estimator(sup, options)
    if options.machine_emulator is not None:
        start_machine(sup, options, shipped_file(PARAMS_YAML))
    elif options.follow:
        start_follower(sup)
    for name in PRODUCERS:  # with --record they import alongside the recorder: their streams wait for it
        sup.start(name, [])
    if options.record_dir is not None:
        sup.wait_recorder(Path(options.record_dir) / "bag")


def _start_estimator(sup: Supervisor, options: BringupOptions) -> None:
    """The load_estimator, waited for until it has built its model and subscribed (its ready file; ~10 s), so
    that it sees the whole run; RuntimeError if it exits or is not ready within ready_timeout."""
    ready = sup.log_dir / ESTIMATOR_READY
    node = sup.start(ESTIMATOR, ["-p", f"ready_file:={ready}"])
    deadline = time.monotonic() + options.ready_timeout
    while not ready.exists():
        if node.proc.poll() is not None:
            raise RuntimeError(f"{ESTIMATOR} exited with code {node.proc.returncode}: {node.tail(3)}")
        if time.monotonic() > deadline:
            raise RuntimeError(f"{ESTIMATOR} not subscribed after {options.ready_timeout:g} s")
        time.sleep(0.05)


def _start_monitoring(sup: Supervisor, options: BringupOptions) -> None:
    """The monitor node and the dashboard process, before the stages so that they see the whole run; waits
    until the dashboard serves (RuntimeError if not). Neither takes part in the start-up handshake, so
    neither can stand in for a missing stage (ros/handshake.py)."""
    deadline = time.monotonic() + options.ready_timeout
    sup.start(MONITOR, [])
    if options.machine_pairs is not None:  # the same monitor on the machine's namespace, and the residuals
        sup.start(MACHINE_MONITOR, ["-r", f"__ns:={topics.MACHINE_NAMESPACE}", "-r", f"__node:={MACHINE_MONITOR}"],
                  node=MONITOR)
        baseline = str(parse_monitor_params(options.monitor_params).get("baseline") or "")
        pairs = ["-p", f"pairs:={','.join(options.machine_pairs)}"] if options.machine_pairs else []
        sup.start(RESIDUAL_MONITOR, ["-p", f"baseline:={baseline}", *pairs])
    ready = sup.log_dir / DASHBOARD_READY
    ws_port, http_port = options.dashboard_ports
    dashboard = sup.start(
        "dashboard",
        ["dashboard", "--port", str(ws_port), "--http-port", str(http_port), "--ready-file", str(ready),
         "--namespace", options.namespace],
        command=["-m", "roadheader_twin.cli"],
    )
    while not ready.exists():
        if dashboard.proc.poll() is not None:
            raise RuntimeError(f"dashboard exited with code {dashboard.proc.returncode}: {dashboard.tail(3)}")
        if time.monotonic() > deadline:
            raise RuntimeError(f"dashboard not serving after {options.ready_timeout:g} s")
        time.sleep(0.05)
    serving = json.loads(ready.read_text())  # the ports actually bound (0 asks for any free one)
    sup.echo(
        f"roadheader-twin up: live page http://127.0.0.1:{serving['http_port']}/, "
        f"Foxglove ws://127.0.0.1:{serving['ws_port']}"
    )


def _shutdown(sup: Supervisor, options: BringupOptions, report: RunReport) -> None:
    """Report failures, stop what still runs (producers upstream first), the recorder last."""
    for node in sup.failed():
        report.failures.append(f"{node.name} exited with code {node.proc.returncode}; last lines of {node.log}:")
        report.failures.append("    " + node.tail().replace("\n", "\n    "))
    if sup.running():
        sup.signal(PRODUCERS[-1], signal.SIGINT)
        sup.wait(PRODUCERS, options.drain_timeout if not report.failures else 2.0)
    sup.stop(tuple(reversed(PRODUCERS)))
    sup.stop(MACHINE_NODES)  # up --machine-emulator: the machine and the follower after the twin
    sup.stop((ESTIMATOR,))  # up --estimator: SIGINT writes its summary
    sup.stop(MONITORING)  # running until stopped (SIGINT: last diagnostics, summary)
    # the recorder drains: up to 4 s for the producers to go, then its readers' backlog (long on a busy machine)
    sup.stop((RECORDER,), grace=RECORDER_GRACE_S)
    if RECORDER in sup.nodes and sup.nodes[RECORDER].proc.returncode not in (0, None):
        report.failures.append(f"recorder exited with code {sup.nodes[RECORDER].proc.returncode}")


def exit_code(sup: Supervisor, report: RunReport) -> int:
    """The run's exit code (module text): 130, else 3 / 2 for a node that exited so, else 1 for a failure."""
    if report.interrupted:
        return 130
    codes = {n.proc.returncode for n in sup.nodes.values()}
    for code in (3, 2):
        if code in codes:
            return code
    return 1 if report.failures else 0


def _collect(sup: Supervisor, options: BringupOptions, report: RunReport) -> None:
    """Fill the report from the nodes' summary files (and the bag's message counts)."""
    summaries = {}
    for node in sup.nodes.values():
        with suppress(OSError, ValueError):
            summaries[node.name] = json.loads(node.summary.read_text())
    firsts = [s["wall_first_publish"] for s in summaries.values() if s.get("wall_first_publish")]
    lasts = [s["wall_last_publish"] for s in summaries.values() if s.get("wall_last_publish")]
    if firsts and lasts:
        report.stream_wall_s = max(lasts) - min(firsts)
    for summary in summaries.values():  # a machine twin's canonical topics under its own namespace
        namespace = summary.get("namespace", NAMESPACE)
        report.published.update({in_namespace(t, namespace): n for t, n in summary.get("published", {}).items()})
        report.lost_samples += int(summary.get("lost_samples", 0))
    # the sim time the *simulation* reached (the load generator runs ahead of it), even when a node was
    # killed mid-run: its summary is its last heartbeat (<= 0.5 s old)
    reached = [float(summaries.get(name, {}).get("sim_time_s", 0.0)) for name in SIMULATED]
    report.sim_time_s = max(reached)
    report.samples_per_channel = int(summaries.get("virtual_accelerometer", {}).get("samples_per_channel", 0))
    if options.record_dir is not None:
        # metadata.yaml's counts (the recorder writes them from what it wrote; `bag info` reads the same):
        # opening every MCAP file's summary here cost the command ~0.5 s of imports and reading
        from roadheader_twin.io.bag.metadata import read_metadata

        with suppress(Exception):
            report.recorded = {t.name: t.count for t in read_metadata(Path(options.record_dir) / "bag").topics}
    short = report.sim_time_asked_s - report.sim_time_s
    if not report.interrupted and not report.failures and math.isinf(short):
        report.failures.append(f"the unbounded run ended by itself at sim time {report.sim_time_s:.3f} s")
    elif not report.interrupted and not report.failures and short > 1e-6:
        report.failures.append(
            f"the run ended at sim time {report.sim_time_s:.3f} s, short of the {report.sim_time_asked_s:.3f} s "
            "asked for (warm-up + duration)"
        )
