"""ros2 launch roadheader_twin twin.launch.py [condition:=fp6] [duration:=20.0] [seed:=1] [mode:=paced]
[namespace:=/roadheader] [record:=DIR] [monitor:=true] [dashboard:=false]: the twin's stage nodes
(ros/registry.py) with config/twin_params.yaml, as `roadheader-twin up` starts them, plus the monitor node
and, on request, the dashboard (docs/monitoring.md), run by the interpreter the package was installed with
(ros/executables.py): a shell without the venv on PATH starts it too; if it cannot be found, one line and exit 1.

With record:=DIR the recorder node records every twin topic into DIR/bag, and every stage waits for it
(extra_subscribers 1). The stages end by themselves after warm-up + duration (end-of-run marker); once the
*last* of them has exited, the launch shuts down, and only the recorder is left to stop: it gets SIGINT
and finalises the bag. On Ctrl-C every node gets SIGINT (from the terminal and again from launch, which the
nodes take as one): the load generator sends its end-of-run marker, each stage forwards it after what was in
flight, the recorder keeps recording until the stages are gone (at most its drain_timeout_s, 4 s, inside
launch's 5 s before SIGTERM), and every process exits 0.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ament_index_python.packages import PackageNotFoundError, get_package_prefix, get_package_share_directory
from launch.actions import DeclareLaunchArgument, EmitEvent, ExecuteProcess, OpaqueFunction, RegisterEventHandler
from launch.conditions import IfCondition
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node

from launch import LaunchDescription
from roadheader_twin.ros.executables import twin_command
from roadheader_twin.ros.registry import PACKAGE, RECORDER, STAGES
from roadheader_twin.topics import NAMESPACE

ARGUMENTS = {
    "condition": ("fp6", "fp6, fp10 or an overlay YAML file"),
    "duration": ("20.0", "analysed sim time in s"),
    "seed": ("1", "random seed"),
    "mode": ("paced", "paced or fast"),
    "namespace": (NAMESPACE, "namespace of every node and topic (/clock stays global)"),
    "record": ("", "record every twin topic into DIR/bag (empty: no recording)"),
    "monitor": ("true", "run the monitor node (condition indicators, spectra, /diagnostics)"),
    "dashboard": ("false", "run `roadheader-twin dashboard` (Foxglove ws://localhost:8765, page http://localhost:8080)"),
}


def _dashboard(_context: Any) -> list[Any]:
    """`roadheader-twin dashboard` by the interpreter the package was installed with (ros/executables.py),
    whatever PATH holds; not found: one line, and launch exits 1 ("Caught exception in launch: ...")."""
    try:
        prefix: Path | None = Path(get_package_prefix(PACKAGE))
    except PackageNotFoundError:
        prefix = None
    return [ExecuteProcess(cmd=[*twin_command(prefix), "dashboard"], output="screen")]


def generate_launch_description() -> LaunchDescription:
    """The stage nodes (+ recorder), parameters from twin_params.yaml and the launch arguments."""
    params_file = str(Path(get_package_share_directory(PACKAGE)) / "config" / "twin_params.yaml")
    record = LaunchConfiguration("record")
    namespace = LaunchConfiguration("namespace")
    run_params = {
        "condition": LaunchConfiguration("condition"),
        "duration": LaunchConfiguration("duration"),
        "seed": LaunchConfiguration("seed"),
        "mode": LaunchConfiguration("mode"),
        "extra_subscribers": PythonExpression(["1 if '", record, "' else 0"]),
    }
    actions: list[Any] = [DeclareLaunchArgument(k, default_value=v, description=d) for k, (v, d) in ARGUMENTS.items()]
    actions.append(
        Node(
            package=PACKAGE,
            executable=RECORDER,
            name=RECORDER,
            namespace=namespace,
            parameters=[{"out_dir": [record, "/bag"]}],
            condition=IfCondition(PythonExpression(["'", record, "' != ''"])),
            output="screen",
        )
    )
    # twin_params.yaml first, then the launch arguments: launch_ros writes those into a section of the node's
    # full name, which comes after the file's sections and so wins over them
    stages = [
        Node(
            package=PACKAGE,
            executable=name,
            name=name,
            namespace=namespace,
            parameters=[params_file, run_params],
            output="screen",
        )
        for name in STAGES
    ]
    actions += stages
    actions.append(  # runs until launch shuts down; its parameters can be changed while it runs
        Node(
            package=PACKAGE,
            executable="monitor",
            name="monitor",
            namespace=namespace,
            parameters=[params_file, run_params],
            condition=IfCondition(LaunchConfiguration("monitor")),
            output="screen",
        )
    )
    actions.append(OpaqueFunction(function=_dashboard, condition=IfCondition(LaunchConfiguration("dashboard"))))
    running = {id(stage) for stage in stages}

    def stage_exited(stage: Node) -> Any:
        def on_exit(_event: Any, _context: Any) -> list[Any]:
            running.discard(id(stage))
            return [] if running else [EmitEvent(event=Shutdown(reason="end of run: every stage has exited"))]

        return on_exit

    for stage in stages:  # the run is over once the last stage is done; launch then stops the recorder
        actions.append(RegisterEventHandler(OnProcessExit(target_action=stage, on_exit=stage_exited(stage))))
    return LaunchDescription(actions)
