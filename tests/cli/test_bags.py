"""ROS bags: ROS 1, ROS 2 sqlite3 and ROS 2 MCAP round trips through the CLI, and bad input."""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("rosbags")

from rosbags.highlevel import AnyReader

from boir.cli.bags import make_bag_recognizer
from boir.cli.main import main
from boir.errors import BagError, MissingExtraError, OutputError, ParameterError
from boir.filters.recognizers import run
from boir.geometry.fields import GoalFields
from boir.geometry.grid import CostmapParams, OccupancyGrid
from boir.geometry.observe import Observer
from boir.io.bags import (
    MAX_RATE_HZ,
    MAX_SAMPLED_STEPS,
    BagRecording,
    FixedTransform,
    bag_to_trial,
    read_bag,
    read_beliefs,
    sample_poses,
    write_belief_bag,
)
from boir.io.goals import GoalSet, write_goals
from boir.io.mapfile import write_map
from boir.io.trials import load_trials
from tests.builders import (
    BAG_GOALS,
    BAG_KINDS,
    N_POSES,
    PERIOD_NS,
    T0_NS,
    Msg,
    amcl_msg,
    driven_poses,
    map_msg,
    odom_msg,
    point_msg,
    pose_stamped_msg,
    standard_messages,
    string_msg,
    tiny_grid,
    write_bag,
)

NO_INFLATION = CostmapParams(inscribed_radius=0.0, inflation_radius=0.0)


@pytest.fixture
def goals_file(tmp_path: Path) -> Path:
    return write_goals(GoalSet(BAG_GOALS), tmp_path / "goals.yaml")


def expected_observer(grid: OccupancyGrid) -> Observer:
    return Observer(BAG_GOALS, GoalFields.build(grid, BAG_GOALS, CostmapParams()))


# ---- round trips ---------------------------------------------------------------------------


@pytest.mark.parametrize("kind", BAG_KINDS)
def test_read_bag_and_trial_match_the_in_memory_data(tmp_path: Path, kind: str) -> None:
    bag = write_bag(tmp_path / "run", kind, standard_messages())
    rec = read_bag(bag)
    assert rec.ros_version == (1 if kind == "ros1" else 2)
    assert rec.storage == ("rosbag1" if kind == "ros1" else kind)
    np.testing.assert_allclose(rec.poses, driven_poses(), atol=1e-12)
    assert len(rec.maps) == 1
    assert rec.maps[0].grid.geometry_key() == tiny_grid().geometry_key()
    assert [c.topic for c in rec.clicks] == ["/clicked_point", "/move_base_simple/goal"]

    made = bag_to_trial(rec, BAG_GOALS)
    trial = made.trial
    assert trial.n_steps == N_POSES
    np.testing.assert_allclose(trial.time_s, np.arange(N_POSES) * 0.2)
    expected = expected_observer(tiny_grid()).trajectory(driven_poses())
    np.testing.assert_allclose(trial.observations.path_m, expected.path_m, rtol=1e-9)
    np.testing.assert_allclose(trial.observations.angle_deg, expected.angle_deg, atol=1e-9)
    # A click takes effect at the first step at or after it.
    assert [(c.step, trial.goal_names[c.goal]) for c in trial.clicks] == [(19, "b"), (26, "c")]
    assert trial.truth_sequence == (1,)  # nearest goal to the last pose, by default


def belief_msg(t_ns: int, label: str, probabilities: Sequence[float]) -> Msg:
    def build(store: Any, ros1: bool) -> Any:
        t = store.types
        n = len(probabilities)
        layout = t["std_msgs/msg/MultiArrayLayout"](
            dim=[t["std_msgs/msg/MultiArrayDimension"](label=label, size=n, stride=n)],
            data_offset=0,
        )
        return t["std_msgs/msg/Float32MultiArray"](
            layout=layout, data=np.asarray(probabilities, dtype=np.float32)
        )

    return Msg("/boir/belief", "std_msgs/msg/Float32MultiArray", t_ns, build)


def _recognize(bag: Path, goals_file: Path, *options: str) -> int:
    """``boir recognize BAG --goals GOALS_FILE OPTIONS...``: its exit code."""
    return main(["recognize", str(bag), "--goals", str(goals_file), *options])


def _recognized(tmp_path: Path, kind: str, goals_file: Path) -> tuple[Path, Path]:
    """``boir recognize`` on the standard drive: (the input bag, the belief bag)."""
    bag = write_bag(tmp_path / "run", kind, standard_messages())
    out = tmp_path / ("out.bag" if kind == "ros1" else "out")
    assert main(["recognize", str(bag), "--goals", str(goals_file), "--out", str(out)]) == 0
    return bag, out


@pytest.mark.parametrize("kind", BAG_KINDS)
def test_belief_labels_are_pipe_joined_and_old_comma_labels_still_read(
    tmp_path: Path, kind: str, goals_file: Path
) -> None:
    # "a|b|c", so that rostopic echo -p keeps the label in one CSV column.
    bag, out = _recognized(tmp_path, kind, goals_file)
    with AnyReader([out]) as reader:
        conns = [c for c in reader.connections if c.topic == "/boir/belief"]
        messages: list[Any] = [
            reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(connections=conns)
        ]
    labels = {str(m.layout.dim[0].label) for m in messages}
    assert labels == {"a|b|c"}
    # A bag written by boir 0.1, whose labels joined the names with commas.
    old = write_bag(
        tmp_path / "old",
        kind,
        [belief_msg(T0_NS, "a,b,c", [0.5, 0.25, 0.25]), belief_msg(T0_NS + 1, "a,b,c", [1, 0, 0])],
    )
    got = read_beliefs(old)
    assert got.goal_names == ("a", "b", "c")
    np.testing.assert_allclose(got.probabilities, [[0.5, 0.25, 0.25], [1.0, 0.0, 0.0]])
    # Goal names that would break the label or the CSV are refused before anything is written.
    for bad in ("x|y", "x,y"):
        with pytest.raises(BagError, match=f"goal {bad!r} contains"):
            write_belief_bag(
                bag,
                tmp_path / ("bad.bag" if kind == "ros1" else "bad"),
                stamps_ns=[T0_NS],
                goal_names=[bad, "b"],
                probabilities=[[0.5, 0.5]],
            )
        assert not (tmp_path / ("bad.bag" if kind == "ros1" else "bad")).exists()


@pytest.mark.parametrize("kind", BAG_KINDS)
def test_recognize_writes_the_in_memory_beliefs(
    tmp_path: Path, kind: str, goals_file: Path
) -> None:
    bag, out = _recognized(tmp_path, kind, goals_file)
    trial = bag_to_trial(read_bag(bag), BAG_GOALS).trial
    trace = run(make_bag_recognizer("BOIR-AIRM"), trial)
    got = read_beliefs(out)
    assert got.goal_names == ("a", "b", "c")
    np.testing.assert_array_equal(got.stamps_ns, T0_NS + np.arange(N_POSES) * PERIOD_NS)
    np.testing.assert_allclose(got.probabilities, trace.belief, atol=1e-6)  # float32
    assert got.most_probable == tuple(trial.goal_names[k] for k in trace.estimate)
    # The clicks move the estimate: b after the first click, c after the second.
    assert got.most_probable[19] == "b"
    assert got.most_probable[26] == "c"
    # Every input message is copied, with its type and time.
    with AnyReader([bag]) as src, AnyReader([out]) as dst:
        original = [(c.topic, t, bytes(raw)) for c, t, raw in src.messages()]
        copied = [
            (c.topic, t, bytes(raw))
            for c, t, raw in dst.messages()
            if not c.topic.startswith("/boir/")
        ]
        types = {c.topic: c.msgtype for c in dst.connections}
    assert copied == original
    assert types["/boir/belief"] == "std_msgs/msg/Float32MultiArray"
    assert types["/boir/most_probable_goal"] == "std_msgs/msg/String"
    # Never overwrite without --force.
    assert main(["recognize", str(bag), "--goals", str(goals_file), "--out", str(out)]) == 1
    assert _recognize(bag, goals_file, "--out", str(out), "--methods", "BOIR", "--force") == 0
    assert read_beliefs(out).probabilities.shape == (N_POSES, 3)


@pytest.mark.parametrize("kind", BAG_KINDS)
def test_bag2trial_writes_a_trial_file(tmp_path: Path, kind: str, goals_file: Path) -> None:
    bag = write_bag(tmp_path / "run", kind, standard_messages())
    out = tmp_path / "run.trial"
    assert (
        main(
            [
                "bag2trial",
                str(bag),
                "--goals",
                str(goals_file),
                "--out",
                str(out),
                "--truth",
                "a>b>c",
            ]
        )
        == 0
    )
    loaded = load_trials(out)
    [written] = loaded.trials
    assert loaded.scenarios["bag"].goals == BAG_GOALS
    grid = loaded.map_grid("bag")
    assert grid is not None
    assert grid.geometry_key() == tiny_grid().geometry_key()
    expected = bag_to_trial(read_bag(bag), BAG_GOALS, truth=["a", "b", "c"]).trial
    assert written.truth_sequence == (0, 1, 2)
    assert written.change_steps == (19, 26)
    np.testing.assert_allclose(written.observations.path_m, expected.observations.path_m, rtol=1e-6)
    np.testing.assert_allclose(
        run(make_bag_recognizer("BOIR"), written).belief,
        run(make_bag_recognizer("BOIR"), expected).belief,
        atol=1e-6,
    )
    assert main(["bag2trial", str(bag), "--goals", str(goals_file), "--out", str(out)]) == 1


def test_fixed_rate_sampling_and_map_file(tmp_path: Path, goals_file: Path) -> None:
    messages = [m for m in standard_messages() if m.topic != "/map"]
    bag = write_bag(tmp_path / "run", "ros1", messages)
    map_yaml = tmp_path / "map.yaml"
    write_map(tiny_grid(), map_yaml)
    rec = read_bag(bag, map_topic=None)
    stamps, _ = sample_poses(rec, rate_hz=4.0)
    assert stamps[1] - stamps[0] == 250_000_000
    assert len(stamps) == 1 + int(5.8 * 4)  # 5.8 s of poses
    made = bag_to_trial(rec, BAG_GOALS, grid=tiny_grid(), rate_hz=4.0)
    np.testing.assert_allclose(made.trial.time_s, np.arange(len(stamps)) * 0.25)
    out = tmp_path / "out.bag"
    assert (
        _recognize(
            bag,
            goals_file,
            "--map",
            str(map_yaml),
            "--rate",
            "4",
            "--out",
            str(out),
            "--methods",
            "RBII-1",
        )
        == 0
    )
    got = read_beliefs(out)
    np.testing.assert_array_equal(got.stamps_ns, made.stamps_ns)
    np.testing.assert_allclose(
        got.probabilities, run(make_bag_recognizer("RBII-1"), made.trial).belief, atol=1e-6
    )


def _recording(span_s: float) -> BagRecording:
    stamps = np.array([T0_NS, T0_NS + round(span_s * 1e9)], dtype=np.int64)
    return BagRecording("long.bag", 1, "rosbag1", "/amcl_pose", stamps, np.zeros((2, 3)))


@pytest.mark.parametrize("rate", [0.0, -4.0, math.nan, math.inf, -math.inf])
def test_fixed_rate_must_be_positive_and_finite(rate: float) -> None:
    with pytest.raises(ParameterError, match=r"rate_hz \(--rate\): expected a positive number"):
        sample_poses(_recording(5.0), rate_hz=rate)


def test_fixed_rate_is_bounded(tmp_path: Path, goals_file: Path) -> None:
    # Above the rate limit: refused before anything is allocated (1e9 Hz asked for 43 GiB).
    with pytest.raises(ParameterError, match=r"rate_hz \(--rate\).*at most 1000 Hz.*1000000000\.0"):
        sample_poses(_recording(5.8), rate_hz=1e9)
    # Within the rate limit but too many steps for the recording's length: refused, naming
    # the value, the step limit and the highest usable rate.
    span_s = 2 * MAX_SAMPLED_STEPS / MAX_RATE_HZ
    with pytest.raises(
        ParameterError,
        match=rf"rate_hz \(--rate\) 1000.0 Hz over the {span_s:.1f} s.*"
        rf"{2 * MAX_SAMPLED_STEPS + 1} steps.*limit of {MAX_SAMPLED_STEPS} steps.*at most 500 Hz",
    ):
        sample_poses(_recording(span_s), rate_hz=MAX_RATE_HZ)
    with pytest.raises(ParameterError, match="at most 1000 Hz"):
        bag_to_trial(_recording(5.0), BAG_GOALS, grid=tiny_grid(), rate_hz=1e9)
    # The limits themselves are fine; a rate slower than the recording gives one step.
    stamps, _ = sample_poses(_recording(1.0), rate_hz=MAX_RATE_HZ)
    assert len(stamps) == 1001
    assert len(sample_poses(_recording(999.999), rate_hz=MAX_RATE_HZ)[0]) == MAX_SAMPLED_STEPS
    stamps, _ = sample_poses(_recording(5.0), rate_hz=5e-324)  # its period overflows to inf
    assert stamps.tolist() == [T0_NS]


@pytest.mark.parametrize("radius", [-1.0, 0.0, math.nan, math.inf])
def test_click_radius_must_be_positive_and_finite(tmp_path: Path, radius: float) -> None:
    rec = read_bag(write_bag(tmp_path / "run", "ros1", standard_messages()))
    # The same check, and the same message, as boir.stream.StreamingRecognizer's.
    with pytest.raises(ParameterError, match=r"click_radius_m: expected a positive distance"):
        bag_to_trial(rec, BAG_GOALS, click_radius_m=radius)


# (input kind, output name): names that ask for another format than the copy's.
MISMATCHED_OUTPUTS = [
    ("ros1", "out.mcap", r"ROS 1 bag file, which must be named \*\.bag"),
    ("ros1", "out.db3", r"ROS 1 bag file, which must be named \*\.bag"),
    ("ros1", "out", r"ROS 1 bag file, which must be named \*\.bag \(e\.g\. out\.bag\)"),
    ("ros1", "out.BAG", r"ROS 1 bag file, which must be named \*\.bag"),
    ("sqlite3", "out.bag", r"names a ROS 1 bag file.*ROS 2 bag folder with sqlite3 storage"),
    ("sqlite3", "out.mcap", r"names an MCAP file.*ROS 2 bag folder with sqlite3 storage"),
    ("sqlite3", "out.db3", r"names a sqlite3 file.*folder name without \.db3 \(e\.g\. out\)"),
    ("mcap", "out.bag", r"names a ROS 1 bag file.*ROS 2 bag folder with mcap storage"),
    ("mcap", "out.mcap", r"names an MCAP file.*ROS 2 bag folder with mcap storage"),
    ("mcap", "out.db3", r"names a sqlite3 file.*ROS 2 bag folder with mcap storage"),
]


@pytest.mark.parametrize(("kind", "name", "message"), MISMATCHED_OUTPUTS)
def test_output_named_for_another_format_is_refused(
    tmp_path: Path,
    goals_file: Path,
    capsys: pytest.CaptureFixture[str],
    kind: str,
    name: str,
    message: str,
) -> None:
    bag = write_bag(tmp_path / "run", kind, standard_messages())
    out = tmp_path / name
    with pytest.raises(ParameterError, match=rf"{out}: .*{message}"):
        write_belief_bag(
            bag, out, stamps_ns=[T0_NS], goal_names=["a", "b"], probabilities=[[0.5, 0.5]]
        )
    assert main(["recognize", str(bag), "--goals", str(goals_file), "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert str(out) in err[0]
    assert err[0].startswith("boir recognize: error:")
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no staging


# (command, option, value, what the one-line error says)
BAD_OPTIONS = [
    (
        "bag2trial",
        "--rate",
        "1e9",
        r"--rate: expected a rate of at most 1000 Hz, got 1000000000\.0",
    ),
    ("recognize", "--rate", "1e9", r"--rate: expected a rate of at most 1000 Hz"),
    ("bag2trial", "--rate", "0", r"--rate: expected a positive number of Hz, got '0'"),
    ("bag2trial", "--rate", "-4", r"--rate: expected a positive number of Hz, got '-4'"),
    ("bag2trial", "--rate", "nan", r"--rate: expected a positive number of Hz, got 'nan'"),
    ("recognize", "--rate", "inf", r"--rate: expected a positive number of Hz, got 'inf'"),
    ("bag2trial", "--rate", "fast", r"--rate: expected a positive number of Hz, got 'fast'"),
    ("bag2trial", "--click-radius", "-1", r"--click-radius: expected a positive distance"),
    ("recognize", "--click-radius", "0", r"--click-radius: expected a positive distance"),
    ("bag2trial", "--click-radius", "nan", r"--click-radius: expected a positive distance"),
    ("recognize", "--click-radius", "inf", r"--click-radius: expected a positive distance"),
    ("recognize", "--airm-window", "-1", r"--airm-window: expected a positive number of sec"),
    ("recognize", "--airm-window", "0", r"--airm-window: expected a positive number of sec"),
    ("recognize", "--airm-window", "inf", r"--airm-window: expected a positive number of sec"),
    ("recognize", "--airm-window", "ten", r"--airm-window: expected a positive number of sec"),
    ("bag2trial", "--trial", "0", r"--trial: expected a whole number >= 1, got '0'"),
    ("bag2trial", "--trial", "-3", r"--trial: expected a whole number >= 1, got '-3'"),
    ("bag2trial", "--trial", "1.5", r"--trial: expected a whole number >= 1, got '1\.5'"),
    ("bag2trial", "--transform", "bad", r"transform 'bad': expected FRAME:X,Y,YAW"),
    ("recognize", "--transform", "odom:1,x,0", r"transform 'odom:1,x,0': X, Y and YAW must be"),
    ("bag2trial", "--transform", ":1,2,3", r"transform: the frame id must not be empty"),
]


@pytest.mark.parametrize(("command", "option", "value", "message"), BAD_OPTIONS)
def test_bad_option_values_end_with_one_line(
    tmp_path: Path,
    goals_file: Path,
    capsys: pytest.CaptureFixture[str],
    command: str,
    option: str,
    value: str,
    message: str,
) -> None:
    import re

    bag = write_bag(tmp_path / "run", "ros1", standard_messages())
    out = tmp_path / ("out.bag" if command == "recognize" else "trial")
    argv = [command, str(bag), "--goals", str(goals_file), "--out", str(out), option, value]
    assert main(argv) == 1  # a BoirError, not an argparse usage error (SystemExit 2)
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith(f"boir {command}: error: ")
    assert re.search(message, err[0]), err[0]
    assert not out.exists()


def test_latest_map_before_each_step_is_used(tmp_path: Path) -> None:
    grid2 = OccupancyGrid(
        np.where(np.arange(40)[None, :] == 30, 100, tiny_grid().occupancy).astype(np.int8),
        resolution_m=0.25,
    )  # a wall at x = 7.5 m
    messages = standard_messages()
    messages.append(map_msg(T0_NS + 10 * PERIOD_NS - 1, grid2))
    bag = write_bag(tmp_path / "run", "mcap", messages)
    trial = bag_to_trial(read_bag(bag), BAG_GOALS).trial
    before = expected_observer(tiny_grid()).trajectory(driven_poses()[:10])
    after = expected_observer(grid2).trajectory(driven_poses()[10:])
    np.testing.assert_allclose(trial.observations.path_m[:10], before.path_m, rtol=1e-9)
    np.testing.assert_allclose(trial.observations.path_m[10:], after.path_m, rtol=1e-9)


def test_poses_before_the_first_map_are_dropped(tmp_path: Path) -> None:
    messages = [m for m in standard_messages() if m.topic != "/map"]
    messages.append(map_msg(T0_NS + 5 * PERIOD_NS, tiny_grid()))
    bag = write_bag(tmp_path / "run", "sqlite3", messages)
    made = bag_to_trial(read_bag(bag), BAG_GOALS)
    assert made.trial.n_steps == N_POSES - 5
    assert made.stamps_ns[0] == T0_NS + 5 * PERIOD_NS


def test_other_pose_types_and_fixed_transforms(tmp_path: Path) -> None:
    poses = driven_poses()
    # Odometry in "odom", whose origin sits at (1, 0.5) in the map, rotated by 90°.
    tf = FixedTransform("odom", 1.0, 0.5, math.pi / 2)
    inv = [((y - 0.5), -(x - 1.0), yaw - math.pi / 2) for x, y, yaw in poses]
    messages = [map_msg(T0_NS - 1, tiny_grid())]
    messages += [odom_msg(T0_NS + k * PERIOD_NS, *inv[k]) for k in range(N_POSES)]
    bag = write_bag(tmp_path / "odom", "ros1", messages)
    with pytest.raises(BagError, match=r"topic /odom.*frame 'odom'.*--transform"):
        read_bag(bag, pose_topic="/odom")
    rec = read_bag(bag, pose_topic="/odom", transforms=[tf])
    np.testing.assert_allclose(rec.poses[:, :2], poses[:, :2], atol=1e-9)
    np.testing.assert_allclose(np.cos(rec.poses[:, 2] - poses[:, 2]), 1.0, atol=1e-12)
    # PoseStamped poses, with ROS 1's leading-slash frame.
    messages = [map_msg(T0_NS - 1, tiny_grid())]
    messages += [
        pose_stamped_msg(
            T0_NS + k * PERIOD_NS,
            poses[k, 0],
            poses[k, 1],
            poses[k, 2],
            topic="/robot_pose",
            frame="/map",
        )
        for k in range(N_POSES)
    ]
    bag = write_bag(tmp_path / "ps", "sqlite3", messages)
    np.testing.assert_allclose(read_bag(bag, pose_topic="/robot_pose").poses, poses, atol=1e-12)


# ---- bad input -----------------------------------------------------------------------------


def test_bag_without_the_pose_topic(
    tmp_path: Path, goals_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = write_bag(tmp_path / "run", "ros1", standard_messages())
    with pytest.raises(BagError, match=r"no topic /robot_pose.*/amcl_pose"):
        read_bag(bag, pose_topic="/robot_pose")
    code = main(
        [
            "bag2trial",
            str(bag),
            "--goals",
            str(goals_file),
            "--out",
            str(tmp_path / "t"),
            "--pose-topic",
            "/robot_pose",
        ]
    )
    assert code == 1
    assert "/robot_pose" in capsys.readouterr().err


def test_unknown_message_type_on_the_pose_topic(tmp_path: Path) -> None:
    bag = write_bag(
        tmp_path / "run",
        "mcap",
        [map_msg(T0_NS, tiny_grid()), string_msg(T0_NS + 1, "x", "/amcl_pose")],
    )
    with pytest.raises(BagError, match=r"topic /amcl_pose: message type std_msgs/msg/String"):
        read_bag(bag)


def test_unknown_message_type_on_the_map_topic(tmp_path: Path) -> None:
    bag = write_bag(
        tmp_path / "run",
        "ros1",
        [amcl_msg(T0_NS, 1.0, 1.0, 0.0), string_msg(T0_NS + 1, "x", "/map")],
    )
    with pytest.raises(BagError, match=r"topic /map: message type std_msgs/msg/String"):
        read_bag(bag)


@pytest.mark.parametrize("kind", BAG_KINDS)
def test_empty_bag(tmp_path: Path, kind: str) -> None:
    bag = write_bag(
        tmp_path / "empty",
        kind,
        [],
        topics=[("/amcl_pose", "geometry_msgs/msg/PoseWithCovarianceStamped")],
    )
    with pytest.raises(BagError, match=r"empty.*/amcl_pose"):
        read_bag(bag)


def test_map_topic_that_never_arrives(tmp_path: Path) -> None:
    poses = [amcl_msg(T0_NS + k, 1.0, 1.0, 0.0) for k in range(3)]
    bag = write_bag(tmp_path / "nomap", "sqlite3", poses)
    with pytest.raises(BagError, match=r"map topic /map never arrives"):
        read_bag(bag)
    bag2 = write_bag(
        tmp_path / "nomap2", "ros1", poses, topics=[("/map", "nav_msgs/msg/OccupancyGrid")]
    )
    with pytest.raises(BagError, match=r"map topic /map never arrives"):
        read_bag(bag2)
    # ... but a map file makes it usable.
    assert read_bag(bag, map_topic=None).poses.shape == (3, 3)


def test_poses_in_another_frame(tmp_path: Path) -> None:
    messages = [map_msg(T0_NS, tiny_grid())]
    messages += [amcl_msg(T0_NS + k, 1.0, 1.0, 0.0, frame="odom") for k in range(1, 4)]
    bag = write_bag(tmp_path / "frame", "ros1", messages)
    with pytest.raises(BagError, match=r"topic /amcl_pose.*frame 'odom'.*'map'"):
        read_bag(bag)


def test_clicks_in_another_frame(tmp_path: Path) -> None:
    messages = [*standard_messages(), point_msg(T0_NS + 2, 1.0, 1.0, frame="base_link")]
    bag = write_bag(tmp_path / "frame", "mcap", messages)
    with pytest.raises(BagError, match=r"topic /clicked_point.*frame 'base_link'"):
        read_bag(bag)


def test_not_a_bag(tmp_path: Path) -> None:
    with pytest.raises(BagError, match="no such bag"):
        read_bag(tmp_path / "missing.bag")
    (tmp_path / "folder").mkdir()
    with pytest.raises(BagError, match="not a ROS bag"):
        read_bag(tmp_path / "folder")
    (tmp_path / "junk.bag").write_bytes(b"not a bag at all")
    with pytest.raises(BagError, match="cannot open"):
        read_bag(tmp_path / "junk.bag")


def test_write_belief_bag_refuses_to_overwrite(tmp_path: Path) -> None:
    bag = write_bag(tmp_path / "run", "ros1", standard_messages())
    out = tmp_path / "taken.bag"
    out.write_text("mine")
    with pytest.raises(OutputError, match="exists"):
        write_belief_bag(
            bag, out, stamps_ns=[T0_NS], goal_names=["a", "b"], probabilities=[[0.5, 0.5]]
        )
    assert out.read_text() == "mine"
    folder = tmp_path / "folder"
    folder.mkdir()
    (folder / "keep.txt").write_text("mine")
    bag2 = write_bag(tmp_path / "run2", "sqlite3", standard_messages())
    with pytest.raises(OutputError, match="not a ROS 2 bag"):
        write_belief_bag(
            bag2,
            folder,
            stamps_ns=[T0_NS],
            goal_names=["a", "b"],
            probabilities=[[0.5, 0.5]],
            force=True,
        )
    assert (folder / "keep.txt").read_text() == "mine"


def test_import_boir_io_bags_does_not_import_rosbags() -> None:
    import subprocess

    code = "import sys, boir.io.bags, boir.ros.node; print('rosbags' in sys.modules)"
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == "False"


def test_missing_rosbags_says_how_to_install(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    bag = write_bag(tmp_path / "run", "ros1", standard_messages())
    monkeypatch.setitem(sys.modules, "rosbags", None)  # import rosbags now fails
    with pytest.raises(MissingExtraError, match=r"pip install 'boir\[bag\]'"):
        read_bag(bag)


def test_recognize_checks_output_topics_and_refuses_its_input(tmp_path: Path) -> None:
    from boir.io.bags import check_belief_bag_target, check_topic_names

    with pytest.raises(ParameterError, match="is not a ROS topic name"):
        check_topic_names(belief_topic="")
    with pytest.raises(ParameterError, match="must differ"):
        check_topic_names(belief_topic="/boir/belief", goal_topic="/boir/belief")
    bag = tmp_path / "in.bag"
    bag.write_bytes(b"")
    with pytest.raises(ParameterError, match="is the input bag itself"):
        check_belief_bag_target(bag, tmp_path / "." / "in.bag")
