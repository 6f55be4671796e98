"""ROS bags in and out: poses, maps and clicks → :class:`~boir.trial.Trial`; beliefs → a bag.

Reads ROS 1 bags (``.bag``) and ROS 2 bags (a folder with ``metadata.yaml``; sqlite3 or MCAP
storage) with `rosbags <https://gitlab.com/ternaris/rosbags>`_, a pure-Python library installed
by the ``bag`` extra (``pip install 'boir[bag]'``). rosbags is imported inside the functions,
so ``import boir`` never pulls it in.

What is read
------------
* **Poses** from one topic (``/amcl_pose`` by default) of type
  ``geometry_msgs/msg/PoseWithCovarianceStamped``, ``geometry_msgs/msg/PoseStamped`` or
  ``nav_msgs/msg/Odometry``.
* **Maps** from ``nav_msgs/msg/OccupancyGrid`` messages (``/map``); each step uses the latest
  map recorded at or before it. A map file (``boir.io.mapfile.read_map``) can replace them.
* **Clicks** from ``geometry_msgs/msg/PointStamped`` (``/clicked_point``, RViz's *Publish
  Point*) and ``geometry_msgs/msg/PoseStamped`` (``/move_base_simple/goal``, RViz's *2D Nav
  Goal*). A click selects the nearest goal within ``click_radius_m`` (4 m, as the authors' node)
  and takes effect at the first step at or after it, as in :class:`boir.stream.StreamingRecognizer`.
* **Goal sets** from ``std_msgs/msg/String`` messages (``/boir/goals``, the live node's latched
  ``~goals``), each a goal-file YAML document that replaces the goal set by name from the first
  step at or after it: the trial records ``goal_added`` / ``goal_removed`` events and observes
  only the goals present, as the node's belief does.

Times are the bags' record (log) times, so poses, maps and clicks are ordered as the recorder saw
them, even when header stamps come from another clock.

Frames: every pose, click and map must be in the map frame (``map`` by default; a leading ``/``
is ignored). A pose in another frame is an error unless a :class:`FixedTransform` for that frame
is given. An empty ``frame_id`` is taken to be the map frame, with a warning.

The package builds Trials and writes arrays; it knows nothing of recognisers. ``boir recognize``
composes the two (:mod:`boir.cli.bags`). By job:

* :mod:`boir.io.bags.read` — opening bags and reading poses, maps and clicks
  (:func:`read_bag`);
* :mod:`boir.io.bags.trial` — from what was read to a trial (:func:`sample_poses`,
  :func:`bag_to_trial`);
* :mod:`boir.io.bags.beliefs` — beliefs into a copy of the bag and back
  (:func:`write_belief_bag`, :func:`read_beliefs`);
* :mod:`boir.io.bags.records` — the plain data they exchange (:class:`BagRecording`, ...).

The message types, frame rule and message parsing are shared with the live nodes
(:mod:`boir.ros.messages`), and so are the rate and click-radius limits (:mod:`boir.ros.limits`).

Examples
--------
>>> FixedTransform.parse("odom:1.0,2.0,0.0").apply(0.5, 0.0, 0.0)
(1.5, 2.0, 0.0)
"""

from __future__ import annotations

from boir.geometry.observe import make_observer_factory
from boir.io.bags.beliefs import (
    check_belief_bag_target,
    check_topic_names,
    read_beliefs,
    write_belief_bag,
)
from boir.io.bags.read import DEFAULT_GOALS_TOPIC, read_bag, require_rosbags
from boir.io.bags.records import (
    BagClick,
    BagGoalSet,
    BagMap,
    BagRecording,
    BagTrial,
    FixedTransform,
    RecordedBeliefs,
)
from boir.io.bags.trial import ObserverFactory, bag_to_trial, sample_poses
from boir.ros.limits import MAX_RATE_HZ, MAX_SAMPLED_STEPS, check_click_radius, check_rate
from boir.ros.messages import CLICK_TYPES, DEFAULT_CLICK_TOPICS, MAP_TYPE, POSE_TYPES

__all__ = [
    "CLICK_TYPES",
    "DEFAULT_CLICK_TOPICS",
    "DEFAULT_GOALS_TOPIC",
    "MAP_TYPE",
    "MAX_RATE_HZ",
    "MAX_SAMPLED_STEPS",
    "POSE_TYPES",
    "BagClick",
    "BagGoalSet",
    "BagMap",
    "BagRecording",
    "BagTrial",
    "FixedTransform",
    "ObserverFactory",
    "RecordedBeliefs",
    "bag_to_trial",
    "check_belief_bag_target",
    "check_click_radius",
    "check_rate",
    "check_topic_names",
    "make_observer_factory",
    "read_bag",
    "read_beliefs",
    "require_rosbags",
    "sample_poses",
    "write_belief_bag",
]
