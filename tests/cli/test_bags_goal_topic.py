"""Bags replay the live node's goals topic: goal sets change during ``bag2trial`` and ``recognize``.

The bag holds the standard drive (tests.cli.test_bags) and, on ``/boir/goals``, a goal-file YAML
document (``std_msgs/String``) between steps 10 and 11 that keeps a and b, drops c and adds d.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags")

from boir.cli.main import main
from boir.geometry.fields import GoalFields
from boir.geometry.grid import CostmapParams
from boir.geometry.observe import Observer
from boir.io.bags import read_bag, read_beliefs
from boir.io.goals import GoalSet, write_goals
from boir.io.trials import load_trials
from boir.scoring.evaluation import evaluate
from boir.stream import StreamingRecognizer
from boir.trial import Click, Goal, GoalEvent
from tests.builders import (
    BAG_GOALS,
    BAG_KINDS,
    N_POSES,
    PERIOD_NS,
    T0_NS,
    Msg,
    point_msg,
    recognize_live,
    standard_messages,
    string_msg,
    tiny_grid,
    write_bag,
)

D = Goal("d", 7.0, 3.75)  # 5 m from the click near c at (1.8, 6.2): that click selects nothing
NEW_SET = "frame_id: map\ngoals:\n- {name: b, x: 8.5, y: 6.0}\n- {name: a, x: 8.5, y: 1.5}\n"
NEW_SET += f"- {{name: d, x: {D.x}, y: {D.y}}}\n"
CHANGE_STEP = 11  # the document is recorded 100 ms after step 10's pose


def goals_msg(t_ns: int, text: str = NEW_SET, topic: str = "/boir/goals") -> Msg:
    return string_msg(t_ns, text, topic)


def changing_messages() -> list[Msg]:
    return [*standard_messages(), goals_msg(T0_NS + 10 * PERIOD_NS + 100_000_000)]


@pytest.fixture
def goals_path(tmp_path: Path) -> Path:
    return write_goals(GoalSet(BAG_GOALS), tmp_path / "goals.yaml")


@pytest.mark.parametrize("kind", BAG_KINDS)
def test_bag2trial_turns_the_goals_topic_into_goal_events(
    tmp_path: Path, kind: str, goals_path: Path
) -> None:
    bag = write_bag(tmp_path / "run", kind, changing_messages())
    out = tmp_path / "trial"
    argv = ["bag2trial", str(bag), "--goals", str(goals_path), "--out", str(out)]
    assert main([*argv, "--truth", "a>b"]) == 0
    loaded = load_trials(out)
    [trial] = loaded.trials
    assert trial.goal_names == ("a", "b", "c", "d")
    assert trial.goal_events == (
        GoalEvent(CHANGE_STEP, "removed", 2),
        GoalEvent(CHANGE_STEP, "added", 3),
    )
    present = trial.present_per_step
    assert present[:CHANGE_STEP].tolist() == [[True, True, True, False]] * CHANGE_STEP
    assert present[CHANGE_STEP:].tolist() == [[True, True, False, True]] * (N_POSES - CHANGE_STEP)
    # The manifest holds every goal the trial has, d included.
    assert [(g.name, g.x, g.y) for g in loaded.scenarios[trial.scenario].goals] == [
        ("a", 8.5, 1.5),
        ("b", 8.5, 6.0),
        ("c", 1.5, 6.0),
        ("d", 7.0, 3.75),
    ]
    # Steps observe the goals present, computed here by an observer over that set alone.
    grid, poses = tiny_grid(), trial.poses
    assert poses is not None
    for step, goals, cols in [
        (5, BAG_GOALS, [0, 1, 2]),
        (20, (BAG_GOALS[0], BAG_GOALS[1], D), [0, 1, 3]),
    ]:
        want = Observer(goals, GoalFields.build(grid, goals, CostmapParams())).step(*poses[step])
        np.testing.assert_allclose(trial.observations.path_m[step, cols], want.path_m, atol=1e-9)
        np.testing.assert_allclose(
            trial.observations.angle_deg[step, cols], want.angle_deg, atol=1e-9
        )
    # The click near b selects b; the click near c comes after c has left and d is too far.
    assert trial.clicks == (Click(step=19, goal=1),)


def test_recognize_beliefs_name_the_goal_set_of_each_step(tmp_path: Path, goals_path: Path) -> None:
    bag = write_bag(tmp_path / "run", "ros1", changing_messages())
    out = tmp_path / "out.bag"
    assert main(["recognize", str(bag), "--goals", str(goals_path), "--out", str(out)]) == 0
    beliefs = read_beliefs(out)
    assert beliefs.names_per_step == (("a", "b", "c"),) * CHANGE_STEP + (("a", "b", "d"),) * (
        N_POSES - CHANGE_STEP
    )
    assert beliefs.goal_names == ("a", "b", "c", "d")
    probs = beliefs.probabilities
    np.testing.assert_allclose(probs.sum(axis=1), 1.0, atol=1e-6)
    assert (probs[:CHANGE_STEP, 3] == 0).all()
    assert (probs[CHANGE_STEP:, 2] == 0).all()
    assert (probs[CHANGE_STEP:, 3] > 0).all()
    assert all(
        m in names for m, names in zip(beliefs.most_probable, beliefs.names_per_step, strict=True)
    )
    # The goals topic is copied into the output like every other input topic.
    assert len(read_bag(out).goal_sets) == 1


@pytest.mark.parametrize("method", ["BOIR-AIRM", "BOIR", "RBII-1", "ECF", "CTG"])
def test_recognize_equals_bag2trial_and_evaluate_with_goal_changes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, method: str, goals_path: Path
) -> None:
    bag = write_bag(tmp_path / "run", "ros1", changing_messages())
    argv = ["recognize", str(bag), "--goals", str(goals_path), "--out", str(tmp_path / "o.bag")]
    live = recognize_live(monkeypatch, [*argv, "--methods", method])
    folder = tmp_path / "trial"
    argv = ["bag2trial", str(bag), "--goals", str(goals_path), "--out", str(folder)]
    assert main([*argv, "--truth", "a>b"]) == 0
    [trial] = load_trials(folder).trials
    assert trial.goal_events
    offline = evaluate([trial], (method,)).traces[(trial.scenario, trial.trial, method)].belief
    assert live["probabilities"].shape == offline.shape == (N_POSES, 4)
    np.testing.assert_allclose(live["probabilities"], offline, rtol=0, atol=1e-9)
    # Absent goals hold probability 0 on both paths.
    assert (offline[CHANGE_STEP:, 2] == 0).all()
    assert (offline[:CHANGE_STEP, 3] == 0).all()


def test_goals_topic_none_ignores_it(tmp_path: Path, goals_path: Path) -> None:
    bag = write_bag(tmp_path / "run", "ros1", changing_messages())
    out = tmp_path / "trial"
    argv = ["bag2trial", str(bag), "--goals", str(goals_path), "--out", str(out)]
    assert main([*argv, "--goals-topic", "none"]) == 0
    [trial] = load_trials(out).trials
    assert trial.goal_names == ("a", "b", "c")
    assert trial.goal_events == ()


def test_goal_set_before_the_first_pose_is_the_first_set(tmp_path: Path, goals_path: Path) -> None:
    bag = write_bag(tmp_path / "run", "ros1", [*standard_messages(), goals_msg(T0_NS - 500)])
    recording = read_bag(bag)
    assert [g.name for g in recording.goal_sets[0].goals] == ["b", "a", "d"]
    out = tmp_path / "trial"
    assert main(["bag2trial", str(bag), "--goals", str(goals_path), "--out", str(out)]) == 0
    [trial] = load_trials(out).trials
    # Matched by name: a and b keep the --goals order, d joins last; c is never in the set.
    assert trial.goal_names == ("a", "b", "d")
    assert trial.goal_events == ()


def test_unusable_goal_documents_are_dropped_as_the_node_drops_them(
    tmp_path: Path, goals_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    bad = [
        goals_msg(T0_NS + 2 * PERIOD_NS + 1, "not: [a goal file"),
        goals_msg(T0_NS + 3 * PERIOD_NS + 1, "goals: [{name: a, x: 1, y: 1}]"),  # one goal
        goals_msg(T0_NS + 4 * PERIOD_NS + 1, "frame_id: odom\n" + NEW_SET.split("\n", 1)[1]),
    ]
    bag = write_bag(tmp_path / "run", "ros1", [*standard_messages(), *bad])
    with caplog.at_level(logging.WARNING, logger="boir.io.bags.read"):
        recording = read_bag(bag)
    assert recording.goal_sets == ()
    text = caplog.text
    assert "/boir/goals@" in text
    assert "at least 2 goals" in text
    assert "'odom'" in text


def test_goals_topic_of_another_type_is_refused(
    tmp_path: Path, goals_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    wrong = point_msg(T0_NS + 5, 1.0, 1.0)
    wrong = Msg("/boir/goals", wrong.msgtype, wrong.t_ns, wrong.build)
    bag = write_bag(tmp_path / "run", "ros1", [*standard_messages(), wrong])
    out = tmp_path / "trial"
    assert main(["bag2trial", str(bag), "--goals", str(goals_path), "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip()
    assert "/boir/goals" in err
    assert "std_msgs/msg/String" in err
    assert "\n" not in err
    assert not out.exists()


def _stream_beliefs(trial_poses: np.ndarray, times_s: np.ndarray) -> np.ndarray:
    """BOIR-AIRM's StreamingRecognizer over the drive, the goal set changed at CHANGE_STEP:
    c removed then d added, in the order of the trial replay and the live node."""
    stream = StreamingRecognizer.from_map(tiny_grid(), BAG_GOALS, method="BOIR-AIRM")
    out = np.zeros((len(times_s), 4))
    column = {"a": 0, "b": 1, "c": 2, "d": 3}
    for step, ((x, y, yaw), t) in enumerate(zip(trial_poses, times_s, strict=True)):
        if step == CHANGE_STEP:
            at = float(times_s[step - 1])  # the node changes at the last update's time
            stream.remove_goal("c", at)
            stream.add_goal(D, at)
        if step == 19:
            stream.click("b")
        belief = stream.update(float(x), float(y), float(yaw), float(t))
        for name, p in belief.as_dict().items():
            out[step, column[name]] = p
    stream.close()
    return out


def test_the_streaming_recognizer_replays_recognize(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, goals_path: Path
) -> None:
    bag = write_bag(tmp_path / "run", "ros1", changing_messages())
    argv = ["recognize", str(bag), "--goals", str(goals_path), "--out", str(tmp_path / "o.bag")]
    live = recognize_live(monkeypatch, argv)
    times_s = (live["stamps_ns"] - live["stamps_ns"][0]) / 1e9
    streamed = _stream_beliefs(read_bag(bag).poses, times_s)
    np.testing.assert_allclose(
        streamed[:CHANGE_STEP], live["probabilities"][:CHANGE_STEP], rtol=0, atol=1e-9
    )
    np.testing.assert_allclose(streamed, live["probabilities"], rtol=0, atol=1e-9)


def test_a_goal_set_sharing_no_goal_replaces_them_all(tmp_path: Path, goals_path: Path) -> None:
    text = f"goals:\n- {{name: d, x: {D.x}, y: {D.y}}}\n- {{name: e, x: 2.0, y: 2.0}}\n"
    bag = write_bag(
        tmp_path / "run", "ros1", [*standard_messages(), goals_msg(T0_NS + 15 * PERIOD_NS, text)]
    )
    out = tmp_path / "trial"
    assert main(["bag2trial", str(bag), "--goals", str(goals_path), "--out", str(out)]) == 0
    [trial] = load_trials(out).trials
    assert trial.goal_names == ("a", "b", "c", "d", "e")
    assert [(e.kind, e.goal) for e in trial.goal_events] == [
        ("removed", 0),
        ("removed", 1),
        ("removed", 2),
        ("added", 3),
        ("added", 4),
    ]
    # No goal stays throughout, so the default truth changes with the set, at step 15: before
    # it a (nearest the pose of step 14, on y = 1.5), after it d (nearest the last pose).
    assert [trial.goal_names[g] for g in trial.truth_sequence] == ["a", "d"]
    assert trial.change_steps == (15,)
    result = tmp_path / "o.bag"
    assert main(["recognize", str(bag), "--goals", str(goals_path), "--out", str(result)]) == 0
    beliefs = read_beliefs(result)
    assert set(beliefs.names_per_step[15:]) == {("d", "e")}
    np.testing.assert_allclose(beliefs.probabilities.sum(axis=1), 1.0, atol=1e-6)
