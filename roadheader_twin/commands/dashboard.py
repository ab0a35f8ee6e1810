"""`roadheader-twin dashboard`: the Foxglove endpoint and the twin's live page (roadheader_twin.dashboard)."""

from __future__ import annotations

import argparse
import errno
import signal
import socket
import sys
from pathlib import Path

from roadheader_twin.commands.common import bounded_int, ros_namespace, tcp_port, topic_name
from roadheader_twin.errors import TwinError
from roadheader_twin.topics import NAMESPACE

MAX_BACKLOG = 10_000  # messages per client: a RotorState is ~0.3 MB, so a full queue of them stays under ~3 GB


class PortInUseError(TwinError):
    """A port the dashboard must listen on is taken (exit 2)."""


def check_port(host: str, port: int, what: str) -> None:
    """Raise PortInUseError (one line) if `port` cannot be bound on `host` (0: any free port, which checks the
    host: an address this machine does not have is refused here rather than by the servers)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind((host, port))
        except OSError as error:
            option = "--port" if what == "ws" else "--http-port"
            if isinstance(error, socket.gaierror) or error.errno == errno.EADDRNOTAVAIL:
                raise PortInUseError(f"--host {host}: not an address of this machine ({error.strerror})") from None
            text = f"{what} port {port} on {host}: {error.strerror} (choose another with {option})"
            raise PortInUseError(text) from None


def _interrupt(_signum: int, _frame: object) -> None:
    raise KeyboardInterrupt


def cmd_dashboard(args: argparse.Namespace) -> int:
    """Serve until Ctrl-C or SIGTERM (exit 0); a port in use is one line and exit 2."""
    signal.signal(signal.SIGINT, signal.default_int_handler)  # even when started with SIGINT ignored (`cmd &`)
    signal.signal(signal.SIGTERM, _interrupt)
    check_port(args.host, args.port, "ws")  # before the (slow) ROS imports: a bad --host or port at once
    check_port(args.host, args.http_port, "http")
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from roadheader_twin.dashboard.assets import UPLOT_JS, PageServer
    from roadheader_twin.dashboard.bridge import DashboardNode, DashboardOptions, start_server

    options = DashboardOptions(
        namespace=args.namespace,
        host=args.host,
        port=args.port,
        http_port=args.http_port,
        topics=tuple(args.topics or ()),
        rotor_state=args.rotor_state,
        machine_namespace=args.machine_namespace,
        backlog=args.backlog,
    )
    if not UPLOT_JS.is_file():
        print(f"roadheader-twin dashboard: warning: {UPLOT_JS} missing (run tools/vendor_uplot.sh): "
              "the page will show no plots", file=sys.stderr)
    rclpy.init(args=["--ros-args", "-r", f"__ns:={options.namespace}"], signal_handler_options=SignalHandlerOptions.NO)
    node = DashboardNode(options)
    server = None
    page = None
    try:
        try:
            server = start_server(node)
        except Exception as error:  # the SDK's bind error (a port taken between the check and now)
            raise PortInUseError(f"ws port {args.port} on {args.host}: {error}") from None
        page = PageServer(args.host, args.http_port, {"ws_port": server.port, "namespace": options.namespace,
                                                      "machine_namespace": options.machine_namespace})
        page.start()
        ready = f"ws://{args.host}:{server.port} (foxglove.sdk.v1), page http://{args.host}:{page.port}/"
        print(f"roadheader-twin dashboard: serving {ready}", flush=True)
        if args.ready_file:
            ready_file = Path(args.ready_file)  # written whole, then renamed: a reader never sees half of it
            partial = ready_file.with_name(ready_file.name + ".partial")
            partial.write_text(f'{{"ws_port": {server.port}, "http_port": {page.port}}}\n')
            partial.replace(ready_file)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while True:
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        if page is not None:
            page.stop()
        if server is not None:
            server.stop()
        node.destroy_node()
        rclpy.try_shutdown()


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the `dashboard` subcommand."""
    p = sub.add_parser("dashboard", help="Foxglove WebSocket endpoint (foxglove.sdk.v1) + the twin's live page")
    p.add_argument("--port", type=tcp_port, default=8765, help="WebSocket port (default 8765; 0: any free port)")
    p.add_argument("--http-port", type=tcp_port, default=8080, help="port of the page (default 8080; 0: any free port)")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1; 0.0.0.0: all)")
    p.add_argument("--namespace", type=ros_namespace, default=NAMESPACE,
                   help=f"the twin's namespace (default {NAMESPACE})")
    p.add_argument(
        "--topics", nargs="+", metavar="TOPIC", type=topic_name,
        help="forward only these topics (relative names in the namespace), e.g. acceleration condition /diagnostics",
    )
    p.add_argument("--rotor-state", action="store_true", help="also forward RotorState (~2.8 MB/s)")
    p.add_argument("--machine-namespace", default="/machine",
                   help="the machine's topics shown beside the twin's (default /machine; '': none)")
    p.add_argument(
        "--backlog", type=bounded_int(1, MAX_BACKLOG, "messages held per client"), default=1024,
        help=f"messages queued per client before the oldest drop (at most {MAX_BACKLOG})",
    )
    p.add_argument("--ready-file", help=argparse.SUPPRESS)  # written once serving (bring-up, tests)
    p.set_defaults(handler=cmd_dashboard)
