"""The ROS 1 node against a real ROS master on a free loopback port.

The test starts ``rosmaster --core`` and the node (``python -m boir.ros.ros1``) as
subprocesses, then runs this file as a driver in a third process (rospy can be initialised only
once per process, so the test process itself stays out of ROS): the driver publishes a latched
map, drives the robot towards goal ``a``, clicks near goal ``c``, then jumps back in time, and
prints what the node published as JSON. Every process started here is stopped by its PID, also
when the test fails. Skipped where rospy or rosmaster is missing.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

GOALS = [
    {"name": "a", "x": 8.0, "y": 1.5},
    {"name": "b", "x": 8.0, "y": 6.0},
    {"name": "c", "x": 1.5, "y": 6.0},
]


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _stop(proc: subprocess.Popen[Any]) -> None:
    """SIGINT (rospy shuts down cleanly), then SIGTERM, then SIGKILL — this PID only."""
    if proc.poll() is not None:
        return
    steps: list[tuple[Any, float]] = [
        (lambda: proc.send_signal(signal.SIGINT), 5.0),
        (proc.terminate, 3.0),
        (proc.kill, 3.0),
    ]
    for stop, wait_s in steps:
        try:
            stop()
            proc.wait(wait_s)
            return
        except subprocess.TimeoutExpired:
            continue
        except ProcessLookupError:
            return


@pytest.fixture
def ros_env(tmp_path: Path) -> Iterator[dict[str, str]]:
    """A running ``rosmaster --core`` on a free loopback port; yields the child environment."""
    pytest.importorskip("rospy")
    pytest.importorskip("rosgraph")
    master = shutil.which("rosmaster")
    if master is None:
        pytest.skip("rosmaster is not installed")
    import xmlrpc.client

    port = _free_port()
    env = dict(os.environ)
    env.update(
        ROS_MASTER_URI=f"http://127.0.0.1:{port}",
        ROS_IP="127.0.0.1",
        ROS_HOSTNAME="127.0.0.1",
        ROS_HOME=str(tmp_path / "ros_home"),
        ROS_LOG_DIR=str(tmp_path / "ros_log"),
        PYTHONUNBUFFERED="1",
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
            _stop(proc)
        log.close()


@pytest.fixture
def started(ros_env: dict[str, str]) -> Iterator[list[subprocess.Popen[Any]]]:
    """Processes the test starts; all stopped by PID at the end."""
    procs: list[subprocess.Popen[Any]] = []
    try:
        yield procs
    finally:
        for proc in reversed(procs):
            _stop(proc)


def test_node_converges_to_the_driven_goal_and_follows_the_click(
    ros_env: dict[str, str], started: list[subprocess.Popen[Any]], tmp_path: Path
) -> None:
    node_log = (tmp_path / "node.log").open("w")
    goals_yaml = json.dumps(GOALS)  # JSON is YAML: rospy parses the parameter value
    started.append(
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "boir.ros.ros1",
                f"_goals:={goals_yaml}",
                "_method:=BOIR-AIRM",
                "_costmap:=ros",
            ],
            env=ros_env,
            stdout=node_log,
            stderr=subprocess.STDOUT,
        )
    )
    driver = subprocess.Popen(
        [sys.executable, __file__, "driver"],
        env=ros_env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    started.append(driver)
    try:
        out, err = driver.communicate(timeout=45)
    except subprocess.TimeoutExpired:
        _stop(driver)
        out, err = driver.communicate()
    node_log.close()
    context = f"driver stderr:\n{err}\nnode log:\n{(tmp_path / 'node.log').read_text()}"
    assert driver.returncode == 0, context
    result = json.loads(out.strip().splitlines()[-1])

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
    assert "time went back" in (tmp_path / "node.log").read_text()
    assert result["goal_topic"] in ("a", "b", "c")
    assert result["n_markers"] == 6


def test_map_file_fixed_rate_and_bad_parameters(
    ros_env: dict[str, str], started: list[subprocess.Popen[Any]], tmp_path: Path
) -> None:
    import numpy as np

    from boir.grid import OccupancyGrid
    from boir.io.mapfile import write_map

    occ = np.zeros((32, 40), dtype=np.int8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 100
    map_yaml = write_map(OccupancyGrid(occ, resolution_m=0.25), tmp_path / "map.yaml")
    goals_yaml = json.dumps(GOALS)
    # A misspelt parameter stops the node at start-up, saying which.
    bad = subprocess.run(
        [
            sys.executable,
            "-m",
            "boir.ros.ros1",
            f"_goals:={goals_yaml}",
            "_colour:=red",
            "__name:=boir_bad",
        ],
        env=ros_env,
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert bad.returncode == 1
    assert "unknown parameters colour" in bad.stdout + bad.stderr
    node_log = (tmp_path / "node.log").open("w")
    started.append(
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "boir.ros.ros1",
                f"_goals:={goals_yaml}",
                f"_map_file:={map_yaml}",
                "_rate_hz:=4.0",
                "_method:=BOIR",
            ],
            env=ros_env,
            stdout=node_log,
            stderr=subprocess.STDOUT,
        )
    )
    driver = subprocess.Popen(
        [sys.executable, __file__, "driver-rate"],
        env=ros_env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    started.append(driver)
    try:
        out, err = driver.communicate(timeout=40)
    except subprocess.TimeoutExpired:
        _stop(driver)
        out, err = driver.communicate()
    node_log.close()
    context = f"driver stderr:\n{err}\nnode log:\n{(tmp_path / 'node.log').read_text()}"
    assert driver.returncode == 0, context
    result = json.loads(out.strip().splitlines()[-1])
    # 2 s of poses at 20 Hz give about 8 beliefs at 4 Hz, not 40.
    assert 4 <= result["n_beliefs"] <= 14, context
    assert result["best"] == "a", context


# ---- the driver (runs in its own process) ---------------------------------------------------


def _driver() -> int:
    import rospy
    from geometry_msgs.msg import PointStamped, PoseWithCovarianceStamped
    from nav_msgs.msg import OccupancyGrid
    from std_msgs.msg import Float32MultiArray, String
    from visualization_msgs.msg import MarkerArray

    rospy.init_node("boir_test_driver", disable_signals=True)
    beliefs: list[dict[str, Any]] = []
    last_goal: list[str] = []
    markers: list[int] = []

    def on_belief(msg: Any) -> None:
        names = msg.layout.dim[0].label.split(",")
        p = list(msg.data)
        beliefs.append({"names": names, "p": p, "best": names[p.index(max(p))]})

    rospy.Subscriber("/boir/belief", Float32MultiArray, on_belief)
    rospy.Subscriber("/boir/most_probable_goal", String, lambda m: last_goal.append(m.data))
    rospy.Subscriber("/boir/markers", MarkerArray, lambda m: markers.append(len(m.markers)))
    map_pub = rospy.Publisher("/map", OccupancyGrid, queue_size=1, latch=True)
    pose_pub = rospy.Publisher("/amcl_pose", PoseWithCovarianceStamped, queue_size=50)
    click_pub = rospy.Publisher("/clicked_point", PointStamped, queue_size=5)

    grid = OccupancyGrid()
    grid.header.frame_id = "map"
    grid.info.resolution = 0.25
    grid.info.width, grid.info.height = 40, 32
    grid.info.origin.orientation.w = 1.0
    cells = [0] * (40 * 32)
    for r in range(32):
        for c in range(40):
            if r in (0, 31) or c in (0, 39):
                cells[r * 40 + c] = 100
    grid.data = cells
    map_pub.publish(grid)

    def pose(x: float, y: float, yaw: float, stamp: Any) -> None:
        msg = PoseWithCovarianceStamped()
        msg.header.frame_id = "map"
        msg.header.stamp = stamp
        msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
        msg.pose.pose.orientation.z = math.sin(yaw / 2)
        msg.pose.pose.orientation.w = math.cos(yaw / 2)
        pose_pub.publish(msg)

    def wait_for(cond: Any, timeout_s: float) -> bool:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if cond():
                return True
            time.sleep(0.02)
        return False

    # Wait for the node: subscribed to our poses and publishing beliefs (map ready).
    if not wait_for(lambda: pose_pub.get_num_connections() > 0, 20.0):
        sys.stderr.write("node never subscribed to /amcl_pose\n")
        return 2
    start = rospy.Time.now()
    end = time.monotonic() + 20.0
    while not beliefs and time.monotonic() < end:  # poses before the map is ready are dropped
        pose(1.5, 1.5, 0.0, start)
        time.sleep(0.1)
    if not beliefs:
        sys.stderr.write("no belief ever published (map never ready?)\n")
        return 3
    # Drive towards a along y = 1.5, 4 Hz in message time.
    beliefs.clear()
    for k in range(24):
        t = 1.0 + 0.25 * k
        pose(1.5 + 0.25 * k, 1.5, 0.0, start + rospy.Duration(t))
        time.sleep(0.03)
    wait_for(lambda: len(beliefs) >= 24, 5.0)
    drive = list(beliefs)
    # Click near c, keep driving towards a.
    beliefs.clear()
    click = PointStamped()
    click.header.frame_id = "map"
    click.header.stamp = start + rospy.Duration(t + 0.1)
    click.point.x, click.point.y = 1.8, 5.7
    click_pub_wait = wait_for(lambda: click_pub.get_num_connections() > 0, 10.0)
    click_pub.publish(click)
    time.sleep(0.3)
    for _ in range(4):
        t += 0.25
        pose(7.5, 1.5, 0.0, start + rospy.Duration(t))
        time.sleep(0.05)
    wait_for(lambda: len(beliefs) >= 4, 5.0)
    after_click = list(beliefs)
    # A bag loop: time jumps back; the belief starts again from uniform.
    beliefs.clear()
    for k in range(6):
        pose(7.0 + 0.1 * k, 1.5, 0.0, start + rospy.Duration(0.25 * k))
        time.sleep(0.03)
    wait_for(lambda: len(beliefs) >= 6, 5.0)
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
    end = time.monotonic() + 20.0
    while pose_pub.get_num_connections() == 0 or not beliefs:
        if time.monotonic() > end:
            sys.stderr.write("no belief from the node (map file not read?)\n")
            return 2
        msg = PoseWithCovarianceStamped()
        msg.header.frame_id = "map"
        msg.header.stamp = rospy.Time.now()
        msg.pose.pose.position.x, msg.pose.pose.position.y = 1.5, 1.5
        msg.pose.pose.orientation.w = 1.0
        pose_pub.publish(msg)
        time.sleep(0.05)
    beliefs.clear()
    for k in range(40):  # 2 s at 20 Hz, heading for a
        msg = PoseWithCovarianceStamped()
        msg.header.frame_id = "map"
        msg.header.stamp = rospy.Time.now()
        msg.pose.pose.position.x, msg.pose.pose.position.y = 1.5 + 0.1 * k, 1.5
        msg.pose.pose.orientation.w = 1.0
        pose_pub.publish(msg)
        time.sleep(0.05)
    p = beliefs[-1] if beliefs else [0.0]
    print(json.dumps({"n_beliefs": len(beliefs), "best": "abc"[p.index(max(p))]}))
    rospy.signal_shutdown("done")
    return 0


if __name__ == "__main__" and sys.argv[1:] in (["driver"], ["driver-rate"]):
    with contextlib.suppress(KeyboardInterrupt):
        sys.exit(_driver() if sys.argv[1] == "driver" else _driver_rate())
