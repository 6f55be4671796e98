"""The ROS 1 node against a real ROS master on a free loopback port.

The test starts ``rosmaster --core`` and the node (``python -m boir.ros.ros1``) as
subprocesses, then runs this file as a driver in a third process (rospy can be initialised only
once per process, so the test process itself stays out of ROS): the driver publishes a latched
map, drives the robot towards goal ``a``, clicks near goal ``c``, then jumps back in time, and
prints what the node published as JSON. Other drivers publish a new goal set on the latched
``/boir/goals``, play a bag, send transforms, watch the markers. Every process started here is
stopped by its PID, also when the test fails. Skipped where rospy or rosmaster is missing.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from tests.builders import free_port, stop_process

GOALS = [
    {"name": "a", "x": 8.0, "y": 1.5},
    {"name": "b", "x": 8.0, "y": 6.0},
    {"name": "c", "x": 1.5, "y": 6.0},
]


def _tool(name: str, debian_package: str = "") -> str:
    """The path of the ROS command-line tool ``name``; the test is skipped where it is missing."""
    path = shutil.which(name)
    if path is None:
        where = f" (Debian: {debian_package})" if debian_package else ""
        pytest.skip(f"{name} is not installed{where}")
    return path


@pytest.fixture
def ros_env(tmp_path: Path) -> Iterator[dict[str, str]]:
    """A running ``rosmaster --core`` on a free loopback port; yields the child environment."""
    pytest.importorskip("rospy")
    pytest.importorskip("rosgraph")
    master = _tool("rosmaster")
    import xmlrpc.client

    port = free_port()
    env = dict(os.environ)
    env.update(
        ROS_MASTER_URI=f"http://127.0.0.1:{port}",
        ROS_IP="127.0.0.1",
        ROS_HOSTNAME="127.0.0.1",
        ROS_HOME=str(tmp_path / "ros_home"),
        ROS_LOG_DIR=str(tmp_path / "ros_log"),
        PYTHONUNBUFFERED="1",
        # The drivers (this file run as a script) import tests.builders: the checkout on the path.
        PYTHONPATH=os.pathsep.join(
            p for p in (str(Path(__file__).resolve().parents[2]), env.get("PYTHONPATH")) if p
        ),
    )
    env.pop("ROS_NAMESPACE", None)
    procs: list[subprocess.Popen[Any]] = []
    log = (tmp_path / "rosmaster.log").open("w")
    try:
        procs.append(
            subprocess.Popen([master, "--core", "-p", str(port)], env=env, stdout=log, stderr=log)
        )
        # Closed once the master answers: its socket would otherwise be left to the collector.
        with xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"]) as proxy:
            deadline = time.monotonic() + 15.0
            while True:
                try:
                    proxy.getPid("/boir_test")
                    break
                except OSError:
                    if time.monotonic() > deadline or procs[0].poll() is not None:
                        pytest.fail(
                            f"rosmaster did not start: {(tmp_path / 'rosmaster.log').read_text()}"
                        )
                    time.sleep(0.1)
        yield env
    finally:
        for proc in reversed(procs):
            stop_process(proc)
        log.close()


@pytest.fixture
def started(ros_env: dict[str, str]) -> Iterator[list[subprocess.Popen[Any]]]:
    """Processes the test starts; all stopped by PID at the end."""
    procs: list[subprocess.Popen[Any]] = []
    try:
        yield procs
    finally:
        for proc in reversed(procs):
            stop_process(proc)


def test_node_converges_to_the_driven_goal_and_follows_the_click(
    ros_env: dict[str, str], started: list[subprocess.Popen[Any]], tmp_path: Path
) -> None:
    log_path = tmp_path / "node.log"
    _start(ros_env, started, log_path, _node_cmd("_method:=BOIR-AIRM", "_costmap:=ros"))
    result, context = _result(_run_driver("driver", ros_env, started, 45), log_path)
    drive = result["drive"]
    assert drive, context
    assert drive[-1]["names"] == ["a", "b", "c"]
    assert drive[-1]["best"] == "a", context
    assert drive[-1]["p"][0] > 0.8, context
    assert math.isclose(sum(drive[-1]["p"]), 1.0, rel_tol=1e-5)
    # The click near c: the belief follows it although the robot still heads for a.
    assert result["click"][-1]["best"] == "c", context
    assert result["click"][-1]["p"][2] > 0.5, context
    # A jump back in time resets the belief: the click is forgotten.
    assert result["jump"][-1]["best"] == "a", context
    assert "time went back" in log_path.read_text()
    assert result["goal_topic"] in ("a", "b", "c")
    assert result["n_markers"] == 6


def test_map_file_fixed_rate_and_bad_parameters(
    ros_env: dict[str, str], started: list[subprocess.Popen[Any]], tmp_path: Path
) -> None:
    # A misspelt parameter stops the node at start-up, saying which.
    bad = subprocess.run(
        _node_cmd("_colour:=red", "__name:=boir_bad"),
        env=ros_env,
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert bad.returncode == 1
    assert "unknown parameters colour" in bad.stdout + bad.stderr
    # ... says how to clear it, and clears what came from the command line itself.
    assert "rosparam delete /boir_bad/colour" in bad.stdout + bad.stderr
    assert not _has_param(ros_env, "/boir_bad/colour")
    assert not _has_param(ros_env, "/boir_bad/goals")
    log_path = tmp_path / "node.log"
    params = (f"_map_file:={_small_map(tmp_path)}", "_rate_hz:=4.0", "_method:=BOIR")
    _start(ros_env, started, log_path, _node_cmd(*params))
    result, context = _result(_run_driver("driver-rate", ros_env, started, 40), log_path)
    # 2 s of poses at 20 Hz give about 8 beliefs at 4 Hz, not 40.
    assert 4 <= result["n_beliefs"] <= 14, context
    assert result["best"] == "a", context


REPO = Path(__file__).resolve().parents[2]


def _node_cmd(*params: str) -> list[str]:
    return [sys.executable, "-m", "boir.ros.ros1", f"_goals:={json.dumps(GOALS)}", *params]


def _run_driver(
    mode: str,
    env: dict[str, str],
    started: list[subprocess.Popen[Any]],
    timeout_s: float,
    *args: str,
    script: str = __file__,
) -> tuple[int, str, str]:
    """Run ``script``'s driver ``mode`` against the node; returns (exit code, stdout, stderr)."""
    driver = _start_driver(mode, env, started, *args, script=script)
    try:
        out, err = driver.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        stop_process(driver)
        out, err = driver.communicate()
    return driver.returncode, out, err


def _start(
    env: dict[str, str], started: list[subprocess.Popen[Any]], log_path: Path, cmd: list[str]
) -> subprocess.Popen[Any]:
    """Start ``cmd`` (the node, or roslaunch) with its output in ``log_path``."""
    with log_path.open("w") as log:
        proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT)
    started.append(proc)
    return proc


def _start_driver(
    mode: str,
    env: dict[str, str],
    started: list[subprocess.Popen[Any]],
    *args: str,
    script: str = __file__,
) -> subprocess.Popen[str]:
    """Start ``script``'s driver ``mode``, its output piped here."""
    driver = subprocess.Popen(
        [sys.executable, script, mode, *args],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    started.append(driver)
    return driver


def _result(run: tuple[int, str, str], log_path: Path) -> tuple[dict[str, Any], str]:
    """A driver ``run`` (exit code, stdout, stderr) that must have succeeded: what it printed
    last (JSON), and a failure context, its stderr and the log in ``log_path``."""
    rc, out, err = run
    context = f"driver stderr:\n{err}\n{log_path.name}:\n{log_path.read_text()}"
    assert rc == 0, context
    result: dict[str, Any] = json.loads(out.strip().splitlines()[-1])
    return result, context


def _wait_for_text(path: Path, text: str, timeout_s: float) -> bool:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if path.exists() and text in path.read_text(errors="replace"):
            return True
        time.sleep(0.05)
    return False


def _has_param(env: dict[str, str], name: str) -> bool:
    import xmlrpc.client

    with xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"]) as proxy:  # closed: no stray socket
        reply: Any = proxy.hasParam("/boir_test", name)
    assert reply[0] == 1
    return bool(reply[2])


def _small_map(tmp_path: Path) -> Path:
    import numpy as np

    from boir.geometry.grid import OccupancyGrid
    from boir.io.mapfile import write_map

    occ = np.zeros((32, 40), dtype=np.int8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 100
    return Path(write_map(OccupancyGrid(occ, resolution_m=0.25), tmp_path / "map.yaml"))


def test_clicks_stamped_ahead_of_the_poses_are_honoured(
    ros_env: dict[str, str], started: list[subprocess.Popen[Any]], tmp_path: Path
) -> None:
    # AMCL stamps poses with the laser scan's time, RViz stamps clicks with "now": here every
    # pose is stamped 0.1 s behind the click. The click near c must win at the next update and
    # keep winning while the robot drives towards c.
    log_path = tmp_path / "node.log"
    _start(ros_env, started, log_path, _node_cmd())
    result, context = _result(_run_driver("driver-stamps", ros_env, started, 45), log_path)
    text = log_path.read_text()
    assert result["before"][-1]["best"] == "a", context
    after = result["after"]
    assert len(after) >= 10, context
    assert after[0]["best"] == "c", context  # the very next update ...
    assert after[0]["p"][2] > 0.9, context  # ... with AIRM's activated belief, not a reset
    assert all(b["best"] == "c" for b in after), context
    assert "belief reset" not in text
    assert "click selects goal 'c'" in text


def test_fixed_rate_with_a_bag_played_without_clock_honours_the_click(
    ros_env: dict[str, str], started: list[subprocess.Popen[Any]], tmp_path: Path
) -> None:
    # rosbag play without --clock: the poses and the click keep their recorded stamps (1000 s),
    # the node's 4 Hz timer runs on wall time. Every click used to reset the belief.
    rosbag = _tool("rosbag", "python3-rosbag")
    bag = tmp_path / "drive.bag"
    rc, _, err = _run_driver("write-bag", ros_env, started, 30, str(bag))
    assert rc == 0, err
    log_path = tmp_path / "node.log"
    _start(
        ros_env, started, log_path, _node_cmd(f"_map_file:={_small_map(tmp_path)}", "_rate_hz:=4")
    )
    assert _wait_for_text(log_path, "map #1 ready", 30), log_path.read_text()
    recorder = _start_driver("record", ros_env, started)
    assert recorder.stdout is not None
    assert recorder.stdout.readline().strip() == "ready"
    play = subprocess.run(
        [rosbag, "play", "--quiet", "-d", "1", str(bag)],
        env=ros_env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert play.returncode == 0, play.stderr
    out, err = recorder.communicate(timeout=20)
    text = log_path.read_text()
    context = f"recorder stderr:\n{err}\nnode log:\n{text}"
    beliefs = json.loads(out.strip().splitlines()[-1])
    best = [b["best"] for b in beliefs]
    assert 15 <= len(best) <= 40, context  # about 4 Hz over 6 s of poses (plus the idle tail)
    assert best[:4] == ["a"] * 4, context  # driving towards a
    assert "c" in best, context
    first_c = best.index("c")
    assert all(b == "c" for b in best[first_c:]), context
    assert "belief reset" not in text, context


def test_poses_in_odom_are_transformed_with_tf(
    ros_env: dict[str, str], started: list[subprocess.Popen[Any]], tmp_path: Path
) -> None:
    pytest.importorskip("tf2_ros")
    log_path = tmp_path / "node.log"
    _start(ros_env, started, log_path, _node_cmd("_method:=BOIR"))
    result, context = _result(_run_driver("driver-tf", ros_env, started, 45), log_path)
    text = log_path.read_text()
    # Driven along odom's -y axis, which is map's +x (towards a) with odom at (1.5, 1.5, 90°).
    assert len(result["beliefs"]) >= 15, context
    assert result["beliefs"][-1]["best"] == "a", context
    assert result["beliefs"][-1]["p"][0] > 0.8, context
    assert "dropped" not in text, context


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_during_map_processing_ends_the_node_at_once(
    ros_env: dict[str, str], started: list[subprocess.Popen[Any]], tmp_path: Path, sig: int
) -> None:
    import numpy as np

    from boir.geometry.grid import OccupancyGrid
    from boir.io.mapfile import write_map

    occ = np.zeros((1400, 1400), dtype=np.int8)  # 70 m × 70 m: seconds of field solving
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 100
    occ[700, :700] = 100
    map_yaml = write_map(OccupancyGrid(occ, resolution_m=0.05), tmp_path / "big.yaml")
    log_path = tmp_path / "node.log"
    node = _start(ros_env, started, log_path, _node_cmd(f"_map_file:={map_yaml}"))
    assert _wait_for_text(log_path, "being solved by process", 30), log_path.read_text()
    time.sleep(0.5)
    text = log_path.read_text()
    solver_pid = int(text.split("being solved by process ")[1].split()[0])
    assert "ready" not in text.split("being solved by process")[1]  # still solving
    node.send_signal(sig)
    try:
        rc = node.wait(60)  # a hang guard only
    except subprocess.TimeoutExpired:
        rc = None
    text = log_path.read_text()
    assert rc == 0, text
    # The node stopped the solve: it did not wait for it to finish.
    assert f"field solver process {solver_pid} stopped before it finished" in text, text
    assert "Exception ignored" not in text
    assert "Traceback" not in text
    for _ in range(600):  # the solver is gone with the node (a hang guard of 60 s)
        try:
            state = Path(f"/proc/{solver_pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except FileNotFoundError:
            break
        if state == "Z":  # exited, not reaped yet
            break
        time.sleep(0.1)
    else:
        raise AssertionError(f"the field solver {solver_pid} outlived the node")
    # Command-line parameters do not outlive the run.
    assert not _has_param(ros_env, "/boir/map_file")
    assert not _has_param(ros_env, "/boir/goals")


def test_markers_expire_and_are_deleted_when_the_node_exits(
    ros_env: dict[str, str], started: list[subprocess.Popen[Any]], tmp_path: Path
) -> None:
    log_path = tmp_path / "node.log"
    params = (f"_map_file:={_small_map(tmp_path)}", "_marker_lifetime_s:=2.5")
    node = _start(ros_env, started, log_path, _node_cmd(*params))
    watcher = _start_driver("watch-markers", ros_env, started)
    assert watcher.stdout is not None
    line = watcher.stdout.readline().strip()
    assert line == "ready", f"{line}\n{log_path.read_text()}"
    node.send_signal(signal.SIGINT)
    assert node.wait(10) == 0
    out, err = watcher.communicate(timeout=20)
    result = json.loads(out.strip().splitlines()[-1])
    context = f"watcher stderr:\n{err}\nnode log:\n{log_path.read_text()}"
    assert result["lifetimes"] == [2.5], context
    assert result["deleteall"], context


def _wait_for_subscriber(env: dict[str, str], topic: str, prefix: str, timeout_s: float) -> bool:
    """Whether a node whose name starts with ``prefix`` subscribes to ``topic`` in time."""
    import xmlrpc.client

    end = time.monotonic() + timeout_s
    with xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"]) as proxy:
        while time.monotonic() < end:
            reply: Any = proxy.getSystemState("/boir_test")
            subscribers = dict(reply[2][1])
            if any(n.startswith(prefix) for n in subscribers.get(topic, [])):
                return True
            time.sleep(0.1)
    return False


def test_rostopic_echo_p_gives_one_csv_column_per_field(
    ros_env: dict[str, str], started: list[subprocess.Popen[Any]], tmp_path: Path
) -> None:
    # The goal names in the belief's label must not split it into columns.
    rostopic = _tool("rostopic", "python3-rostopic")
    log_path = tmp_path / "node.log"
    _start(ros_env, started, log_path, _node_cmd(f"_map_file:={_small_map(tmp_path)}"))
    echoes: dict[str, subprocess.Popen[str]] = {}
    for topic in ("/boir/belief", "/boir/belief_stamped"):
        echo = subprocess.Popen(
            [rostopic, "echo", "-p", "-n", "5", topic],
            env=ros_env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        started.append(echo)
        echoes[topic] = echo
        assert _wait_for_subscriber(ros_env, topic, "/rostopic", 20), topic
    _result(_run_driver("driver-ns", ros_env, started, 60, "/"), log_path)
    tables: dict[str, list[dict[str, str]]] = {}
    for topic, echo in echoes.items():
        out, err = echo.communicate(timeout=20)
        assert echo.returncode == 0, err
        rows = list(csv.reader(io.StringIO(out)))
        header, data = rows[0], rows[1:]
        assert len(data) == 5, out
        # As many cells in every row as the header names: nothing split a field in two.
        assert all(len(row) == len(header) for row in data), out
        tables[topic] = [dict(zip(header, row, strict=True)) for row in data]
    for row in tables["/boir/belief"]:
        assert row["field.layout.dim0.label"] == "a|b|c"
        assert row["field.layout.dim0.size"] == "3"
        assert math.isclose(sum(float(row[f"field.data{k}"]) for k in range(3)), 1.0, abs_tol=1e-5)
    for row in tables["/boir/belief_stamped"]:
        assert [row[f"field.name{k}"] for k in range(3)] == ["a", "b", "c"]
        assert int(row["field.header.stamp"]) > 0
        p = [float(row[f"field.position{k}"]) for k in range(3)]
        assert math.isclose(sum(p), 1.0, abs_tol=1e-9)


def _launch_env(ros_env: dict[str, str]) -> dict[str, str]:
    _tool("roslaunch", "python3-roslaunch")
    env = dict(ros_env)
    env["ROS_PACKAGE_PATH"] = str(REPO)
    # The node script runs with the python3 on PATH: this interpreter's, with boir importable.
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    src = str(REPO / "src")
    env["PYTHONPATH"] = os.pathsep.join(p for p in (src, env.get("PYTHONPATH")) if p)
    return env


@pytest.mark.parametrize(
    ("namespace", "variant"),
    [("", False), ("robot1", False), ("", True)],
    ids=["root", "ROS_NAMESPACE=robot1", "params_file variant"],
)
def test_roslaunch_starts_the_node_from_the_launch_file(
    ros_env: dict[str, str],
    started: list[subprocess.Popen[Any]],
    tmp_path: Path,
    namespace: str,
    variant: bool,
) -> None:
    env = _launch_env(ros_env)
    if namespace:
        env["ROS_NAMESPACE"] = namespace
    goals = tmp_path / "goals.yaml"  # boir's goal file (JSON is YAML)
    goals.write_text(json.dumps({"frame_id": "map", "goals": GOALS}))
    method = ["method:=BOIR"]
    if variant:  # boir's parameter file through the launch file's params_file
        variants = tmp_path / "variants.yaml"
        variants.write_text(
            "variants: [{name: BOIR-sharp, method: BOIR, params: {switch_probability: 0.05}}]\n"
        )
        method = ["method:=BOIR-sharp", f"params_file:={variants}"]
    log_path = tmp_path / "roslaunch.log"
    launch = ["roslaunch", "boir", "boir.launch", f"goals:={goals}", f"map:={_small_map(tmp_path)}"]
    _start(env, started, log_path, [*launch, *method])
    driver_env = dict(ros_env)
    result, context = _result(
        _run_driver("driver-ns", driver_env, started, 60, namespace or "/"), log_path
    )
    prefix = f"/{namespace}" if namespace else ""
    for topic in ("boir/belief", "boir/belief_stamped", "boir/most_probable_goal", "boir/markers"):
        assert f"{prefix}/{topic}" in result["topics"], context
    assert result["best"] == "a", context
    assert result["n_beliefs"] >= 10, context
    assert result["stamped_names"] == ["a", "b", "c"], context
    assert _has_param(ros_env, f"{prefix}/boir/method")  # set by roslaunch, not the node
    if variant:
        assert _has_param(ros_env, f"{prefix}/boir/params_file")
        assert "BOIR-sharp (a variant of BOIR from params_file" in log_path.read_text(), context


# ---- the driver (runs in its own process) ---------------------------------------------------


def _driver() -> int:
    import rospy
    from geometry_msgs.msg import PointStamped, PoseWithCovarianceStamped
    from nav_msgs.msg import OccupancyGrid
    from std_msgs.msg import String
    from visualization_msgs.msg import MarkerArray

    rospy.init_node("boir_test_driver", disable_signals=True)
    beliefs = _belief_recorder()
    last_goal: list[str] = []
    markers: list[int] = []
    rospy.Subscriber("/boir/most_probable_goal", String, lambda m: last_goal.append(m.data))
    rospy.Subscriber("/boir/markers", MarkerArray, lambda m: markers.append(len(m.markers)))
    map_pub = rospy.Publisher("/map", OccupancyGrid, queue_size=1, latch=True)
    pose_pub = rospy.Publisher("/amcl_pose", PoseWithCovarianceStamped, queue_size=50)
    click_pub = rospy.Publisher("/clicked_point", PointStamped, queue_size=5)
    map_pub.publish(_map_msg())

    def pose(x: float, y: float, yaw: float, stamp: Any) -> None:
        pose_pub.publish(_pose_msg(x, y, yaw, stamp))

    # Wait for the node: subscribed to our poses and publishing beliefs (map ready).
    start = rospy.Time.now()
    if not _until_beliefs(pose_pub, beliefs, lambda: _pose_msg(1.5, 1.5, 0.0, start)):
        return 3
    # Drive towards a along y = 1.5, 4 Hz in message time.
    beliefs.clear()
    for k in range(24):
        t = 1.0 + 0.25 * k
        pose(1.5 + 0.25 * k, 1.5, 0.0, start + rospy.Duration(t))
        time.sleep(0.03)
    _wait(lambda: len(beliefs) >= 24, 5.0)
    drive = list(beliefs)
    # Click near c, keep driving towards a.
    beliefs.clear()
    click = _click_msg(1.8, 5.7, start + rospy.Duration(t + 0.1))
    click_pub_wait = _wait(lambda: click_pub.get_num_connections() > 0, 10.0)
    click_pub.publish(click)
    time.sleep(0.3)
    for _ in range(4):
        t += 0.25
        pose(7.5, 1.5, 0.0, start + rospy.Duration(t))
        time.sleep(0.05)
    _wait(lambda: len(beliefs) >= 4, 5.0)
    after_click = list(beliefs)
    # A bag loop: time jumps back; the belief starts again from uniform.
    beliefs.clear()
    for k in range(6):
        pose(7.0 + 0.1 * k, 1.5, 0.0, start + rospy.Duration(0.25 * k))
        time.sleep(0.03)
    _wait(lambda: len(beliefs) >= 6, 5.0)
    jump = list(beliefs)
    print(
        json.dumps(
            {
                "drive": drive,
                "click": after_click,
                "jump": jump,
                "click_connected": click_pub_wait,
                "goal_topic": last_goal[-1] if last_goal else None,
                "n_markers": markers[-1] if markers else 0,
            }
        )
    )
    rospy.signal_shutdown("done")
    return 0


def _driver_rate() -> int:
    import rospy
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from std_msgs.msg import Float32MultiArray

    rospy.init_node("boir_test_driver_rate", disable_signals=True)
    beliefs: list[list[float]] = []
    rospy.Subscriber("/boir/belief", Float32MultiArray, lambda m: beliefs.append(list(m.data)))
    pose_pub = rospy.Publisher("/amcl_pose", PoseWithCovarianceStamped, queue_size=50)
    if not _until_beliefs(pose_pub, beliefs, lambda: _pose_msg(1.5, 1.5, 0.0, rospy.Time.now())):
        return 3
    beliefs.clear()
    for k in range(40):  # 2 s at 20 Hz, heading for a
        pose_pub.publish(_pose_msg(1.5 + 0.1 * k, 1.5, 0.0, rospy.Time.now()))
        time.sleep(0.05)
    p = beliefs[-1] if beliefs else [0.0]
    print(json.dumps({"n_beliefs": len(beliefs), "best": "abc"[p.index(max(p))]}))
    rospy.signal_shutdown("done")
    return 0


def _map_msg() -> Any:
    from nav_msgs.msg import OccupancyGrid

    grid = OccupancyGrid()
    grid.header.frame_id = "map"
    grid.info.resolution = 0.25
    grid.info.width, grid.info.height = 40, 32
    grid.info.origin.orientation.w = 1.0
    grid.data = [100 if r in (0, 31) or c in (0, 39) else 0 for r in range(32) for c in range(40)]
    return grid


def _pose_msg(x: float, y: float, yaw: float, stamp: Any, frame: str = "map") -> Any:
    from geometry_msgs.msg import PoseWithCovarianceStamped

    msg = PoseWithCovarianceStamped()
    msg.header.frame_id = frame
    msg.header.stamp = stamp
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    msg.pose.pose.orientation.z = math.sin(yaw / 2)
    msg.pose.pose.orientation.w = math.cos(yaw / 2)
    return msg


def _click_msg(x: float, y: float, stamp: Any) -> Any:
    from geometry_msgs.msg import PointStamped

    click = PointStamped()
    click.header.frame_id = "map"
    click.header.stamp = stamp
    click.point.x, click.point.y = x, y
    return click


def _wait(cond: Any, timeout_s: float) -> bool:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.02)
    return False


def _belief_recorder(topic: str = "/boir/belief") -> list[dict[str, Any]]:
    import rospy
    from std_msgs.msg import Float32MultiArray

    from boir.ros.messages import goal_names_from_label

    beliefs: list[dict[str, Any]] = []

    def on_belief(msg: Any) -> None:
        names = goal_names_from_label(msg.layout.dim[0].label, msg.layout.dim[0].size)
        p = list(msg.data)
        beliefs.append({"names": names, "p": p, "best": names[p.index(max(p))]})

    rospy.Subscriber(topic, Float32MultiArray, on_belief)
    return beliefs


def _until_beliefs(pose_pub: Any, beliefs: list[Any], make: Any) -> bool:
    """Publish poses until the node answers (it drops poses before its map is ready)."""
    if not _wait(lambda: pose_pub.get_num_connections() > 0, 20.0):
        sys.stderr.write("node never subscribed to the pose topic\n")
        return False
    end = time.monotonic() + 30.0
    while not beliefs and time.monotonic() < end:
        pose_pub.publish(make())
        time.sleep(0.1)
    if not beliefs:
        sys.stderr.write("no belief ever published (map never ready?)\n")
    return bool(beliefs)


def _driver_stamps() -> int:
    import rospy
    from geometry_msgs.msg import PointStamped, PoseWithCovarianceStamped
    from nav_msgs.msg import OccupancyGrid

    rospy.init_node("boir_test_driver_stamps", disable_signals=True)
    beliefs = _belief_recorder()
    map_pub = rospy.Publisher("/map", OccupancyGrid, queue_size=1, latch=True)
    pose_pub = rospy.Publisher("/amcl_pose", PoseWithCovarianceStamped, queue_size=50)
    click_pub = rospy.Publisher("/clicked_point", PointStamped, queue_size=5)
    map_pub.publish(_map_msg())
    lag = rospy.Duration(0.1)  # AMCL: the pose is as old as its laser scan
    if not _until_beliefs(
        pose_pub, beliefs, lambda: _pose_msg(1.5, 1.5, 0.0, rospy.Time.now() - lag)
    ):
        return 3
    # From here on, message time: pose k is stamped start + 0.1 k (10 Hz).
    start = rospy.Time.now()
    beliefs.clear()
    for k in range(12):  # towards a
        pose_pub.publish(_pose_msg(1.5 + 0.2 * k, 1.5, 0.0, start + rospy.Duration(0.1 * k)))
        time.sleep(0.05)
    _wait(lambda: len(beliefs) >= 12, 5.0)
    before = list(beliefs)
    if not _wait(lambda: click_pub.get_num_connections() > 0, 10.0):
        sys.stderr.write("node never subscribed to /clicked_point\n")
        return 4
    # RViz stamps the click "now"; AMCL's next pose is stamped 0.1 s before it (its scan's
    # time), and so on: every pose arrives after the click with an older stamp than it had.
    click_pub.publish(_click_msg(1.8, 5.7, start + rospy.Duration(0.1 * 12 + 0.1)))
    time.sleep(0.3)  # the click reaches the node before the next pose
    beliefs.clear()
    x, y = 3.7, 1.5
    for k in range(12, 24):  # now towards c
        yaw = math.atan2(6.0 - y, 1.5 - x)
        x, y = x + 0.15 * math.cos(yaw), y + 0.15 * math.sin(yaw)
        pose_pub.publish(_pose_msg(x, y, yaw, start + rospy.Duration(0.1 * k)))
        time.sleep(0.05)
    _wait(lambda: len(beliefs) >= 12, 5.0)
    print(json.dumps({"before": before, "after": list(beliefs)}))
    rospy.signal_shutdown("done")
    return 0


def _write_bag(path: str) -> int:
    # Debian's rosbag API: no node, no master needed.
    import rosbag
    import rospy

    t0 = 1000.0  # recorded long ago: far behind the wall clock the node's timer runs on
    with rosbag.Bag(path, "w") as bag:
        x, y, yaw = 1.5, 1.5, 0.0
        for k in range(120):  # 6 s at 20 Hz
            t = rospy.Time.from_sec(t0 + 0.05 * k)
            if k < 60:  # towards a
                x = 1.5 + 0.05 * k
            else:  # after the click, towards c
                yaw = math.atan2(6.0 - y, 1.5 - x)
                x, y = x + 0.04 * math.cos(yaw), y + 0.04 * math.sin(yaw)
            bag.write("/amcl_pose", _pose_msg(x, y, yaw, t - rospy.Duration(0.1)), t)
            if k == 60:
                bag.write("/clicked_point", _click_msg(1.8, 5.7, t), t)
    return 0


def _record() -> int:
    import rospy

    rospy.init_node("boir_test_recorder", disable_signals=True)
    beliefs = _belief_recorder()
    # Ready once the node's belief publisher is connected to us.
    if not _wait(lambda: any(t == "/boir/belief" for t, _ in rospy.get_published_topics()), 20.0):
        sys.stderr.write("the node never advertised /boir/belief\n")
        return 2
    time.sleep(0.5)
    print("ready", flush=True)
    # The test plays the bag now: 1 s of delay, then 6 s of poses; the node's timer goes on
    # publishing the last pose after that. Record a fixed window from the first belief.
    if not _wait(lambda: bool(beliefs), 30.0):
        sys.stderr.write("no belief while the bag played\n")
        return 3
    time.sleep(7.2)  # 1 s delay + 6 s of bag, measured from the first belief
    print(json.dumps(list(beliefs)))
    rospy.signal_shutdown("done")
    return 0


def _driver_tf() -> int:
    import rospy
    import tf2_ros
    from geometry_msgs.msg import PoseWithCovarianceStamped, TransformStamped
    from nav_msgs.msg import OccupancyGrid

    rospy.init_node("boir_test_driver_tf", disable_signals=True)
    beliefs = _belief_recorder()
    map_pub = rospy.Publisher("/map", OccupancyGrid, queue_size=1, latch=True)
    pose_pub = rospy.Publisher("/amcl_pose", PoseWithCovarianceStamped, queue_size=50)
    map_pub.publish(_map_msg())
    # odom's origin at (1.5, 1.5) in map, turned +90°: odom (0, -s) is map (1.5 + s, 1.5).
    broadcaster = tf2_ros.StaticTransformBroadcaster()
    tf = TransformStamped()
    tf.header.stamp = rospy.Time.now()
    tf.header.frame_id = "map"
    tf.child_frame_id = "odom"
    tf.transform.translation.x = tf.transform.translation.y = 1.5
    tf.transform.rotation.z = math.sin(math.pi / 4)
    tf.transform.rotation.w = math.cos(math.pi / 4)
    broadcaster.sendTransform(tf)
    # The node's tf listener and its pose subscriber connect independently: poses sent before
    # the listener has the (latched) transform would be dropped, rightly. Wait for it.
    if not _wait(lambda: broadcaster.pub_tf.get_num_connections() > 0, 20.0):
        return 4
    time.sleep(0.5)
    # Heading -90° in odom is 0° in map: towards a.
    if not _until_beliefs(
        pose_pub, beliefs, lambda: _pose_msg(0.0, 0.0, -math.pi / 2, rospy.Time.now(), "odom")
    ):
        return 3
    beliefs.clear()
    for k in range(24):
        pose_pub.publish(_pose_msg(0.0, -0.25 * k, -math.pi / 2, rospy.Time.now(), "odom"))
        time.sleep(0.05)
    _wait(lambda: len(beliefs) >= 24, 5.0)
    print(json.dumps({"beliefs": list(beliefs)}))
    rospy.signal_shutdown("done")
    return 0


def _driver_ns(namespace: str) -> int:
    import rospy
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from sensor_msgs.msg import JointState

    ns = "/" + namespace.strip("/") if namespace.strip("/") else ""
    rospy.init_node("boir_test_driver_ns", disable_signals=True)
    beliefs = _belief_recorder(f"{ns}/boir/belief")
    stamped: list[Any] = []
    rospy.Subscriber(f"{ns}/boir/belief_stamped", JointState, stamped.append)
    pose_pub = rospy.Publisher(f"{ns}/amcl_pose", PoseWithCovarianceStamped, queue_size=50)
    if not _until_beliefs(pose_pub, beliefs, lambda: _pose_msg(1.5, 1.5, 0.0, rospy.Time.now())):
        return 3
    beliefs.clear()
    for k in range(20):
        pose_pub.publish(_pose_msg(1.5 + 0.25 * k, 1.5, 0.0, rospy.Time.now()))
        time.sleep(0.05)
    _wait(lambda: len(beliefs) >= 20, 5.0)
    topics = sorted(t for t, _ in rospy.get_published_topics())
    print(
        json.dumps(
            {
                "topics": topics,
                "n_beliefs": len(beliefs),
                "best": beliefs[-1]["best"] if beliefs else None,
                "stamped_names": list(stamped[-1].name) if stamped else None,
            }
        )
    )
    rospy.signal_shutdown("done")
    return 0


def _watch_markers() -> int:
    import rospy
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from visualization_msgs.msg import Marker, MarkerArray

    rospy.init_node("boir_test_marker_watcher", disable_signals=True)
    arrays: list[Any] = []
    rospy.Subscriber("/boir/markers", MarkerArray, arrays.append)
    pose_pub = rospy.Publisher("/amcl_pose", PoseWithCovarianceStamped, queue_size=50)
    if not _until_beliefs(pose_pub, arrays, lambda: _pose_msg(1.5, 1.5, 0.0, rospy.Time.now())):
        return 3
    print("ready", flush=True)  # the test stops the node now
    deleted = _wait(
        lambda: any(m.action == Marker.DELETEALL for a in arrays for m in a.markers), 10.0
    )
    lifetimes = sorted(
        {round(m.lifetime.to_sec(), 3) for a in arrays for m in a.markers if m.action == Marker.ADD}
    )
    print(json.dumps({"lifetimes": lifetimes, "deleteall": deleted}))
    rospy.signal_shutdown("done")
    return 0


# ---- the latched ~goals topic --------------------------------------------------------------

NEW_GOALS = """frame_id: map
goals:
  - {name: b, x: 8.0, y: 6.0}
  - {name: d, x: 8.0, y: 4.0}
"""


def test_a_new_goal_set_on_the_goals_topic_changes_the_belief_names(
    ros_env: dict[str, str], started: list[subprocess.Popen[Any]], tmp_path: Path
) -> None:
    log_path = tmp_path / "node.log"
    params = (f"_map_file:={_small_map(tmp_path)}", "_method:=BOIR")
    _start(ros_env, started, log_path, _node_cmd(*params))
    result, context = _result(_run_driver("driver-goals", ros_env, started, 60), log_path)
    assert result["before"]["names"] == ["a", "b", "c"], context
    assert result["before"]["best"] == "a", context
    assert result["after"]["names"] == ["b", "d"], context
    assert abs(sum(result["after"]["p"]) - 1.0) < 1e-5, context
    assert result["after"]["best"] == "d", context
    assert "goal set from /boir/goals: b, d (added d) (removed a, c)" in log_path.read_text()


def _driver_goals() -> int:
    import rospy
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from std_msgs.msg import String

    rospy.init_node("boir_test_driver_goals", disable_signals=True)
    beliefs = _belief_recorder("/boir/belief")
    pose_pub = rospy.Publisher("/amcl_pose", PoseWithCovarianceStamped, queue_size=50)
    goals_pub = rospy.Publisher("/boir/goals", String, queue_size=1, latch=True)
    if not _until_beliefs(pose_pub, beliefs, lambda: _pose_msg(1.5, 1.5, 0.0, rospy.Time.now())):
        return 3
    for k in range(10):  # towards a (8, 1.5)
        pose_pub.publish(_pose_msg(1.5 + 0.3 * k, 1.5, 0.0, rospy.Time.now()))
        time.sleep(0.05)
    _wait(lambda: len(beliefs) >= 10, 5.0)
    before = beliefs[-1]
    if not _wait(lambda: goals_pub.get_num_connections() > 0, 20.0):
        sys.stderr.write("node never subscribed to /boir/goals\n")
        return 4
    goals_pub.publish(String(data=NEW_GOALS))
    # Keep driving, now towards d (8, 4); the node includes the new goals once their fields
    # are solved, so poll until the belief names change.
    x, y = 4.2, 1.5
    end = time.monotonic() + 30.0
    while time.monotonic() < end and not (beliefs and beliefs[-1]["names"] == ["b", "d"]):
        pose_pub.publish(_pose_msg(x, y, 0.6, rospy.Time.now()))
        time.sleep(0.1)
    for k in range(10):
        pose_pub.publish(_pose_msg(x + 0.3 * k, y + 0.2 * k, 0.6, rospy.Time.now()))
        time.sleep(0.05)
    _wait(lambda: beliefs[-1]["names"] == ["b", "d"], 5.0)
    time.sleep(0.3)
    print(json.dumps({"before": before, "after": beliefs[-1]}))
    rospy.signal_shutdown("done")
    return 0


_DRIVERS: dict[str, Any] = {
    "driver": _driver,
    "driver-rate": _driver_rate,
    "driver-stamps": _driver_stamps,
    "write-bag": _write_bag,
    "record": _record,
    "driver-tf": _driver_tf,
    "driver-ns": _driver_ns,
    "watch-markers": _watch_markers,
    "driver-goals": _driver_goals,
}

if __name__ == "__main__" and len(sys.argv) > 1 and sys.argv[1] in _DRIVERS:
    with contextlib.suppress(KeyboardInterrupt):
        sys.exit(_DRIVERS[sys.argv[1]](*sys.argv[2:]))
