"""Absurd, malformed and huge arguments of every command end in ONE line and exit 2 before any work (issue 15 §2).

In process (roadheader_twin.cli.main), so the table stays fast: each row is refused before a simulation, a Dask
cluster or a ROS node starts. `{tmp}` in an argument is the test's folder, `{file}` a regular file in it, `{loop}`
a symbolic-link loop, `{long}` a 300-character name.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from roadheader_twin.cli import main
from roadheader_twin.core.config import load_config

LONG = "n" * 300

CASES: list[tuple[str, str, str]] = [
    # simulate: sizes, places, names
    ("simulate --duration 1e308 --out {tmp}/o", "--duration 1e+308 would need more than any machine has of memory",
     "shorten the run"),
    ("simulate --duration 1e9 --out {tmp}/o", "--duration 1e+09 would need about", "GB are available now"),
    ("simulate --duration 1e-300 --out {tmp}/o", "--duration 1e-300: shorter than 64 rotor output samples", ""),
    ("simulate --duration 1 --out {tmp}/{long}", "more than the file system's 255", ""),
    ("simulate --duration 1 --out {loop}", "--out: a loop of symbolic links", ""),
    ("simulate --duration 1 --out {loop}/run", "--out: a loop of symbolic links", ""),
    ("simulate --duration 1 --out {file}/run", "is not a folder", ""),
    ("simulate --duration 1 --out {tmp}/npzdir", "a folder where the command writes its file timeseries.npz", ""),
    ("simulate --condition '' --out {tmp}/o", "argument --condition: must not be empty", ""),
    ("simulate --set integrator.dt=1e-300 --out {tmp}/o", "integrator.dt = 1e-300 s is below 1e-09 s", ""),
    ("simulate --set sensor.cutoff_ratio=1e-308 --out {tmp}/o", "the anti-alias corner must be at least 1 Hz", ""),
    ("simulate --set load.impacts.enabled=true --set load.impacts.rate_hz=1e-308 --out {tmp}/o",
     "load.impacts.rate_hz = 1e-308 Hz: 0 (none) or at least 1e-06 Hz", ""),
    ("simulate --set 'sensor_points.my point.ax.xh=1' --out {tmp}/o", "'my point' is not a name", ""),
    ("simulate --set sensor_points.~.ax.xh=1 --out {tmp}/o", "'~' is not a name", ""),
    ("simulate --set sensor_points.a{{.ax.xh=1 --out {tmp}/o", "'a{{' is not a name", ""),
    ("simulate --set sensor_points.{long}.ax.xh=1 --out {tmp}/o", "the channel name has 303 characters, at most 64",
     ""),
    ("simulate " + " ".join(f"--set sensor_points.p{i}.ax.xh=1" for i in range(60)) + " --out {tmp}/o",
     f"sensor_points: {60 + len(load_config('fp6').sensor_points)} points, at most 64", ""),
    # compare, export-uff: places
    ("compare '' --out {tmp}/r", "argument src: must not be empty", ""),
    ("compare {loop} --out {tmp}/r", "SRC: a loop of symbolic links", ""),
    ("compare {tmp}/{long} --out {tmp}/r", "SRC: name too long for the file system", ""),
    ("compare {tmp} --reference '' --out {tmp}/r", "argument --reference: must not be empty", ""),
    ("export-uff {tmp} --out {tmp}/missing/x.uff", "the folder {tmp}/missing does not exist (create it first)", ""),
    ("export-uff {tmp} --out {tmp}/{long}.uff", "more than the file system's 255", ""),
    ("export-uff {tmp} --out {loop}", "--out: a loop of symbolic links", ""),
    # sweep: sizes, scheduler, places
    ("sweep --seeds 1-1000000000000 --out {tmp}/s", "seeds must lie in [0, 2147483647]", ""),
    ("sweep --seeds 1-1000000000 --out {tmp}/s", "more than 100000 seeds, the most one sweep runs", ""),
    ("sweep --seeds 1-1000 --sample rotor.xi_h=0.01:0.05 --samples 1000 --out {tmp}/s",
     "1000 design points x 1000 seeds = 1000000 runs, more than the 100000", ""),
    ("sweep --sample rotor.xi_h=0.01:0.05 --samples 1000000000000 --out {tmp}/s",
     "1000000000000 design points, more than the 100000", ""),
    ("sweep --sample rotor.xi_h=0.01:0.05 --samples 1073741824 --sensitivity --out {tmp}/s",
     "3221225472 design points", ""),
    ("sweep --grid rotor.xi_h=0.01,0.02,0.03,0.04,0.05,0.06,0.07,0.08,0.09,0.1 --grid load.V_Z=0.1,0.2,0.3,0.4,0.5,"
     "0.6,0.7,0.8,0.9,1 --grid load.V_Y=0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9,1 --grid load.alpha=1,2,3,4,5,6,7,8,9,10,"
     "11,12,13,14,15,16,17,18,19,20,21,22,23,24,25,26,27,28,29,30,31,32,33,34,35,36,37,38,39,40,41,42,43,44,45,46,"
     "47,48,49,50,51,52,53,54,55,56,57,58,59,60,61,62,63,64,65,66,67,68,69,70,71,72,73,74,75,76,77,78,79,80,81,82,"
     "83,84,85,86,87,88,89,90,91,92,93,94,95,96,97,98,99,100,101 --out {tmp}/s", "101000 design points", ""),
    ("sweep --workers 1000000 --out {tmp}/s", "1000000 workers with --duration 20 would need about",
     "use fewer --workers"),
    ("sweep --duration 1e308 --workers 2 --out {tmp}/s", "2 workers with --duration 1e+308 would need more than", ""),
    ("sweep --duration 1e-9 --out {tmp}/s", "--duration 1e-09: shorter than 64 rotor output samples", ""),
    ("sweep --scheduler garbage --out {tmp}/s", "argument --scheduler: expected the address of a running Dask", ""),
    ("sweep --scheduler '' --out {tmp}/s", "argument --scheduler: expected", "got ''"),
    ("sweep --scheduler inproc://nothing --out {tmp}/s", "argument --scheduler: expected", "inproc://nothing"),
    ("sweep --scheduler tcp://host:99999 --out {tmp}/s", "argument --scheduler: expected", ""),
    ("sweep --out ''", "argument --out: must not be empty", ""),
    ("sweep --out {file}/s", "is not a folder", ""),
    ("sweep --out {loop}", "--out: a loop of symbolic links", ""),
    ("sweep --out {tmp}/{long}", "more than the file system's 255", ""),
    # calibrate
    ("calibrate --reference paper --seeds 1000000000000 --out {tmp}/c",
     "--seeds 1000000000000: 31000000000000 runs at least, more than the 100000", ""),
    ("calibrate --reference paper --starts 1000000000000 --out {tmp}/c", "--starts 1000000000000 x --max-steps 30", ""),
    ("calibrate --reference paper --max-steps 1000000000000 --out {tmp}/c", "--max-steps 1000000000000 x --seeds 4",
     ""),
    ("calibrate --reference paper --workers 1000000 --out {tmp}/c", "1000000 workers with --duration 20", ""),
    ("calibrate --reference paper --duration 1e308 --workers 2 --out {tmp}/c", "would need more than any machine", ""),
    ("calibrate --reference paper --scheduler garbage --out {tmp}/c", "argument --scheduler: expected", ""),
    ("calibrate --reference paper --out ''", "argument --out: must not be empty", ""),
    ("calibrate --reference paper --out {file}/c", "is not a folder", ""),
    ("calibrate --reference paper --out {loop}", "--out: a loop of symbolic links", ""),
    ("calibrate --reference paper --out {tmp}/{long}", "more than the file system's 255", ""),
    ("calibrate --reference '' --out {tmp}/c", "argument --reference: must not be empty", ""),
    ("calibrate --reference {tmp}/{long}.uff --out {tmp}/c", "name too long for the file system", ""),
    ("calibrate --reference {loop} --out {tmp}/c", "a loop of symbolic links", ""),
    ("calibrate --reference {tmp} --out {tmp}/c", "not a regular file", ""),
    # dashboard and up: what is refused before ROS starts
    ("dashboard --namespace 'a b'", "argument --namespace: expected /NAME[/NAME...]", ""),
    ("dashboard --namespace ''", "argument --namespace: expected /NAME[/NAME...]", ""),
    ("dashboard --namespace /~x", "argument --namespace: expected /NAME[/NAME...]", ""),
    ("dashboard --topics 'a b'", "argument --topics: 'a b' is not a ROS 2 topic name", ""),
    ("dashboard --backlog 1000000000000", "argument --backlog: must lie in [1, 10000]", ""),
    ("dashboard --port 0 --http-port 0 --host 300.1.1.1", "--host 300.1.1.1: not an address of this machine", ""),
    ("up --dashboard --dashboard-port 0 --http-port 0 --monitor-param stale_after_s=-1",
     "--monitor-param: stale_after_s -1: expected a finite number of s > 0", ""),
    ("up --dashboard --dashboard-port 0 --http-port 0 --monitor-param diagnostic_period_s=0",
     "--monitor-param: diagnostic_period_s 0: expected a finite number of s > 0", ""),
    ("up --dashboard --dashboard-port 0 --http-port 0 --monitor-param band_edges_hz=[]", "band edges []", ""),
    ("up --dashboard --dashboard-port 0 --http-port 0 --monitor-param band_edges_hz=[10.0]", "band edges [10.0]", ""),
    ("up --dashboard --dashboard-port 0 --http-port 0 --monitor-param band_edges_hz=[2.0,.nan]",
     "band edges [2.0, nan]", ""),
    ("up --seed -1", "argument --seed: must lie in [0, ", ""),
    ("up --mode fast --duration 1e308", "--duration 1e+308 would need more than any machine has of memory",
     "--duration inf (paced) streams them"),
    ("up --domain-id 1000", "argument --domain-id: must lie in [0, 232]", ""),
    ("up --record ''", "argument --record: must not be empty", ""),
    ("up --record {file}/x", "--record: {file} is not a folder", ""),
    ("up --log-dir {loop}", "--log-dir: a loop of symbolic links", ""),
    # bag, record, play
    ("bag info ''", "argument bag: must not be empty", ""),
    ("bag info {loop}", "BAG: a loop of symbolic links", ""),
    ("bag info {tmp}/{long}", "BAG: name too long for the file system", ""),
    ("bag repair {loop}", "DIR: a loop of symbolic links", ""),
    ("bag repair {tmp} --out {file}/x", "--out: {file} is not a folder", ""),
    ("play {loop}", "BAG: a loop of symbolic links", ""),
    ("play {tmp} --domain-id 233", "argument --domain-id: must lie in [0, 232]", ""),
    ("record --out ''", "argument --out: must not be empty", ""),
    ("record --out {file}/x", "--out: {file} is not a folder", ""),
    ("record --out {loop}", "--out: a loop of symbolic links", ""),
    ("record --regex ( --out {tmp}/rec", "argument --regex: '(' is not a regular expression (missing )", ""),
]


def _argv(line: str, tmp: Path) -> list[str]:
    import shlex

    file = tmp / "a_file"
    text = line.format(tmp=tmp, file=file, loop=tmp / "loop_a", long=LONG)
    return shlex.split(text)


@pytest.fixture
def places(tmp_path: Path) -> Path:
    (tmp_path / "a_file").write_text("x")
    (tmp_path / "loop_a").symlink_to(tmp_path / "loop_b")
    (tmp_path / "loop_b").symlink_to(tmp_path / "loop_a")
    (tmp_path / "npzdir" / "timeseries.npz").mkdir(parents=True)
    return tmp_path


@pytest.mark.parametrize(("line", "text", "more"), CASES, ids=[c[0][:60] for c in CASES])
def test_refused_in_one_line_before_any_work(
    places: Path, capsys: pytest.CaptureFixture[str], line: str, text: str, more: str
) -> None:
    before = sorted(p.name for p in places.iterdir())
    try:
        code = main(_argv(line, places))
    except SystemExit as exit_:  # argparse errors
        code = exit_.code
    err = capsys.readouterr().err
    lines = [x for x in err.splitlines() if x.strip()]
    assert code == 2, err
    assert len(lines) == 1 and "Traceback" not in err, err
    expected = text.format(tmp=places, file=places / "a_file")
    assert expected in lines[0] and more in lines[0], lines[0]
    assert sorted(p.name for p in places.iterdir()) == before  # nothing created: no work started
