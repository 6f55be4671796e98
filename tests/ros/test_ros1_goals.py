"""The ROS 1 node's latched ``~goals`` topic against a real ROS master on a free loopback port.

As ``tests/test_ros1_node.py`` (whose fixtures start ``rosmaster --core`` and stop every process
by its PID): the node runs as a subprocess, this file runs as the driver in another one. The
driver drives towards goal ``a``, then publishes a new goal set on the latched ``/boir/goals``
(``b`` kept, ``a`` and ``c`` gone, ``d`` new) and drives towards ``d``; it prints what the node
published as JSON. Skipped where rospy or rosmaster is missing.
"""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from tests.ros.test_ros1 import (  # the fixtures and helpers of the node's tests
    _belief_recorder,
    _node_cmd,
    _pose_msg,
    _run_driver,
    _small_map,
    _until_beliefs,
    _wait,
    ros_env,
    started,
)

__all__ = ["ros_env", "started"]  # pytest finds the fixtures here

NEW_GOALS = """frame_id: map
goals:
  - {name: b, x: 8.0, y: 6.0}
  - {name: d, x: 8.0, y: 4.0}
"""


def test_a_new_goal_set_on_the_goals_topic_changes_the_belief_names(
    ros_env: dict[str, str], started: list[subprocess.Popen[Any]], tmp_path: Path
) -> None:
    log_path = tmp_path / "node.log"
    node_log = log_path.open("w")
    started.append(
        subprocess.Popen(
            _node_cmd(f"_map_file:={_small_map(tmp_path)}", "_method:=BOIR"),
            env=ros_env,
            stdout=node_log,
            stderr=subprocess.STDOUT,
        )
    )
    rc, out, err = _run_driver_here(ros_env, started)
    node_log.close()
    context = f"driver stderr:\n{err}\nnode log:\n{log_path.read_text()}"
    assert rc == 0, context
    result = json.loads(out.strip().splitlines()[-1])
    assert result["before"]["names"] == ["a", "b", "c"], context
    assert result["before"]["best"] == "a", context
    assert result["after"]["names"] == ["b", "d"], context
    assert abs(sum(result["after"]["p"]) - 1.0) < 1e-5, context
    assert result["after"]["best"] == "d", context
    assert "goal set from /boir/goals: b, d (added d) (removed a, c)" in log_path.read_text()


def _run_driver_here(
    env: dict[str, str], started: list[subprocess.Popen[Any]]
) -> tuple[int, str, str]:
    # The driver imports this file's helpers from the test package: the checkout on its path.
    root = str(Path(__file__).resolve().parents[2])
    driver_env = {
        **env,
        "PYTHONPATH": os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p),
    }
    return _run_driver("driver-goals", driver_env, started, 60, script=__file__)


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


if __name__ == "__main__" and len(sys.argv) > 1 and sys.argv[1] == "driver-goals":
    with contextlib.suppress(KeyboardInterrupt):
        sys.exit(_driver_goals())
