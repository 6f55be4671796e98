"""Simulated goals that come and go: parsing, the simulated trials, the CLI, the settle time."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from boir.cli.main import main
from boir.cli.simulate import arena_seed
from boir.errors import GoalError, ParameterError
from boir.filters.methods import make_recognizer
from boir.filters.recognizers import (
    run,
)
from boir.io.trials import load_trials
from boir.sim.arenas import GOAL_EVENT_ARENA, builtin_arena
from boir.sim.goal_events import GoalEventSpec, parse_goal_events
from boir.sim.operator import OperatorParams, Simulator, simulate_trials

README = Path(__file__).resolve().parents[2] / "README.md"


def test_parse_goal_events() -> None:
    assert parse_goal_events(" remove:b@35, add:d@20 ") == (
        GoalEventSpec("add", "d", 20.0),
        GoalEventSpec("remove", "b", 35.0),
    )
    for bad in ("add:d", "grow:d@3", "add:@3", "add:d@-1", "add:d@x", ""):
        with pytest.raises(ParameterError, match="goal-events"):
            parse_goal_events(bad)


def test_events_are_checked_against_the_goals() -> None:
    arena = builtin_arena("4")
    sim = Simulator(arena)
    rng = np.random.default_rng(1)
    with pytest.raises(GoalError, match="no goal named 'z'"):
        sim.run(rng, goal_events=parse_goal_events("add:z@3"))
    with pytest.raises(GoalError, match="already absent"):
        sim.run(rng, goal_events=parse_goal_events("remove:a@3,remove:a@4"))
    three = builtin_arena("3")
    with pytest.raises(GoalError, match="fewer than 2"):
        Simulator(three).run(rng, goal_events=parse_goal_events("remove:a@1,remove:b@2"))


def test_simulated_trials_record_the_goal_set() -> None:
    arena = builtin_arena("4")
    params = OperatorParams(turn_to_new_goal_probability=1.0)
    events = parse_goal_events("add:d@6,remove:b@12")
    trials = simulate_trials(arena, 6, np.random.default_rng(3), params, goal_events=events)
    d, b = arena.goal_names.index("d"), arena.goal_names.index("b")
    for trial in trials:
        present = trial.present_per_step
        t_end = trial.time_s[-1]
        assert not present[0, d]  # absent at the start
        if t_end > 7.0:
            added = [e for e in trial.goal_events if e.kind == "added"]
            assert [e.goal for e in added] == [d]
            step = added[0].step
            assert trial.time_s[step] >= 6.0 - 0.7
            # The operator turns to the goal that has just appeared (probability 1 here).
            assert trial.truth_per_step[step] == d
        if t_end > 13.0:
            assert not present[-1, b]
        # Observations only for goals present; the true goal always present.
        obs = trial.observations
        assert np.isnan(obs.angle_deg[~present]).all()
        assert np.isfinite(obs.angle_deg[present]).all()
        assert present[np.arange(trial.n_steps), trial.truth_per_step].all()


def test_the_same_seed_gives_the_same_trials_with_events() -> None:
    arena = builtin_arena(GOAL_EVENT_ARENA)
    a = simulate_trials(arena, 2, np.random.default_rng(7))
    b = simulate_trials(arena, 2, np.random.default_rng(7))
    assert [t.goal_events for t in a] == [t.goal_events for t in b]
    np.testing.assert_array_equal(a[1].poses, b[1].poses)


def test_cli_simulate_with_goal_events(tmp_path: Path) -> None:
    out = tmp_path / "sim"
    args = ["simulate", "--scenario", "4", "--trials", "2", "--out", str(out), "--quiet"]
    assert main([*args, "--goal-events", "add:d@5,remove:e@9"]) == 0
    trials = load_trials(out).trials
    assert all(t.goal_events for t in trials)
    assert "goal_added" in (out / "events.csv").read_text()
    assert main(["evaluate", str(out), "--out", str(tmp_path / "ev"), "--quiet"]) == 0


def test_cli_simulate_with_goal_events_on_a_map(tmp_path: Path) -> None:
    from boir.sim.arenas import export_arena

    paths = export_arena(builtin_arena("1"), tmp_path / "maps")
    out = tmp_path / "sim"
    assert (
        main(
            [
                "simulate",
                "--map",
                str(paths["map"]),
                "--goals",
                str(paths["goals"]),
                "--start",
                str(paths["start"]),
                "--trials",
                "1",
                "--out",
                str(out),
                "--quiet",
                "--goal-events",
                "add:c@4",
            ]
        )
        == 0
    )
    trial = load_trials(out).trials[0]
    assert not trial.present_per_step[0, trial.goal_names.index("c")]


def _readme_settle_time_s() -> float:
    match = re.search(r"settle time[^\n]*?(\d+(?:\.\d+)?) s\b", README.read_text())
    assert match, "README.md states no settle time"
    return float(match.group(1))


def test_boir_settles_on_a_goal_that_appears_within_the_readme_settle_time() -> None:
    """Scenario 5: goal d appears at 8 s and the operator turns to it; BOIR ranks d first
    within the settle time the README states, in every trial."""
    settle_s = _readme_settle_time_s()
    arena = builtin_arena(GOAL_EVENT_ARENA)
    params = OperatorParams(turn_to_new_goal_probability=1.0)
    trials = simulate_trials(arena, 10, arena_seed(0, arena), params)
    d = arena.goal_names.index("d")
    checked = 0
    for trial in trials:
        step = next(e.step for e in trial.goal_events if e.kind == "added")
        assert trial.truth_per_step[step] == d
        belief = np.exp(run(make_recognizer("BOIR"), trial).log_belief)
        first = next(k for k in range(step, trial.n_steps) if np.argmax(belief[k]) == d)
        assert trial.time_s[first] - trial.time_s[step] <= settle_s, trial.trial
        # Before d appears, BOIR gives it nothing; it enters with 1/N of the mass.
        assert belief[step - 1, d] == 0.0
        checked += 1
    assert checked == 10
