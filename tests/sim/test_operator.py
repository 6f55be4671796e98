"""The simulated operator: stays in free space, reaches its goals, reproducible from the seed,
and the paper's qualitative findings arise from the built-in scenarios' geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy import ndimage

from boir.errors import GoalError, ParameterError
from boir.geometry.fields import FieldSolver
from boir.geometry.grid import ERL_COSTMAP, CostmapParams, OccupancyGrid
from boir.scoring.evaluation import evaluate
from boir.sim.arenas import Arena, IntentScript, StartPose, builtin_arena, builtin_arenas
from boir.sim.operator import (
    OperatorParams,
    SimulatedEvent,
    Simulator,
    simulate_trials,
)
from boir.sim.routes import descent_pointers, roots
from boir.trial import Goal, Trial

TINY_COSTMAP = CostmapParams(inscribed_radius=0.12, inflation_radius=0.3, cost_scaling_factor=10.0)
TINY_OPERATOR = OperatorParams(goal_radius_m=0.25, max_duration_s=300.0)


def _same(a: Trial, b: Trial) -> bool:
    assert a.poses is not None
    assert b.poses is not None
    return (
        np.array_equal(a.poses, b.poses)
        and np.array_equal(a.time_s, b.time_s)
        and np.array_equal(a.observations.path_m, b.observations.path_m)
        and np.array_equal(a.observations.angle_deg, b.observations.angle_deg)
        and a.truth_sequence == b.truth_sequence
        and a.change_steps == b.change_steps
        and a.clicks == b.clicks
    )


def _check_trial(
    sim: Simulator, trial: Trial, events: list[SimulatedEvent], radius_m: float
) -> None:
    assert trial.poses is not None
    for x, y, yaw in trial.poses:
        assert sim.is_free(float(x), float(y)), f"pose ({x}, {y}) outside free space"
        assert -math.pi <= yaw <= math.pi
    reached = [e for e in events if e.kind == "reached"]
    script = sim.arena.script
    if script.switch_at_progress is None:
        assert [e.goal for e in reached] == list(trial.truth_sequence)
    else:
        assert reached[-1].goal == trial.truth_sequence[-1]
    for event in reached:
        gx, gy = sim.goal_fields.sources_m[event.goal]
        assert math.hypot(event.x_m - gx, event.y_m - gy) <= radius_m + 1e-9
    last = trial.poses[-1]
    gx, gy = sim.goal_fields.sources_m[trial.truth_sequence[-1]]
    assert math.hypot(last[0] - gx, last[1] - gy) <= radius_m + 1e-9
    assert np.all(np.diff(trial.time_s) > 0)


@pytest.mark.parametrize("name", ["1", "2", "3", "4"])
def test_builtin_trials_stay_free_and_reach_goals(name: str) -> None:
    sim = Simulator(builtin_arena(name))
    trial, events = sim.run_with_events(np.random.default_rng(11), trial=1)
    _check_trial(sim, trial, events, sim.params.goal_radius_m)
    assert trial.scenario == name
    assert trial.source == "simulated"
    assert trial.observations.term_deg is not None
    # Sampling period as configured (jitter aside; the last sample is taken on arrival).
    assert np.median(np.diff(trial.time_s)) == pytest.approx(0.6, abs=0.05)


def test_same_seed_same_trials_bit_for_bit() -> None:
    arena = builtin_arena("4")
    sim = Simulator(arena)  # the fields once; the trials depend only on the generator
    a = simulate_trials(arena, 3, np.random.default_rng(42), simulator=sim)
    b = simulate_trials(arena, 3, np.random.default_rng(42), simulator=Simulator(arena))
    assert all(_same(x, y) for x, y in zip(a, b, strict=True))
    c = simulate_trials(arena, 1, np.random.default_rng(43), simulator=sim)[0]
    assert c.poses is not None
    assert a[0].poses is not None
    assert c.n_steps != a[0].n_steps or not np.array_equal(c.poses, a[0].poses)
    # Trial k does not depend on how many trials were asked for.
    assert _same(simulate_trials(arena, 1, np.random.default_rng(42), simulator=sim)[0], a[0])


def test_clicks_and_changes() -> None:
    arena = builtin_arena("3")
    trials = simulate_trials(
        arena, 6, np.random.default_rng(0), OperatorParams(click_probability=1.0, click_noise_m=0.0)
    )
    for t in trials:
        assert t.truth_sequence == (0, 1, 2)
        assert len(t.change_steps) == 2
        assert [c.goal for c in t.clicks] == [0, 1, 2]
        assert t.clicks[0].step == 0
        for click, change in zip(t.clicks[1:], t.change_steps, strict=True):
            assert change <= click.step <= change + 3  # a little late, never early
    none = simulate_trials(
        arena, 2, np.random.default_rng(0), OperatorParams(click_probability=0.0)
    )
    assert all(not t.clicks for t in none)
    assert all(
        not t.clicks for t in simulate_trials(builtin_arena("1"), 2, np.random.default_rng(0))
    )


def test_scenario1_changes_midway() -> None:
    for t in simulate_trials(builtin_arena("1"), 5, np.random.default_rng(2)):
        assert t.truth_sequence == (1, 0)
        assert len(t.change_steps) == 1
        assert 0.2 * t.n_steps < t.change_steps[0] < 0.8 * t.n_steps


@pytest.mark.parametrize(
    "kwargs",
    [
        {"period_s": 0.0},
        {"speed_mps": -1.0},
        {"click_probability": 1.5},
        {"pause_s": (2.0, 1.0)},
        {"period_jitter_s": 0.4},
        {"turn_in_place_deg": 0.0},
    ],
)
def test_bad_operator_params(kwargs: dict[str, object]) -> None:
    with pytest.raises(ParameterError, match="operator parameter"):
        OperatorParams(**kwargs)  # type: ignore[arg-type]


def test_zero_trials_is_an_error() -> None:
    with pytest.raises(ParameterError, match="number of trials"):
        simulate_trials(builtin_arena("1"), 0, np.random.default_rng(0))


def test_unreachable_goal_is_a_goal_error() -> None:
    occ = np.zeros((30, 60), dtype=np.int8)
    occ[:, 28:32] = 100  # a wall cuts the map in two
    grid = OccupancyGrid(occ, resolution_m=0.1)
    arena = Arena(
        "x",
        "",
        grid,
        (Goal("a", 1.0, 1.5), Goal("b", 5.0, 1.5)),
        StartPose(1.5, 1.0, 0.0),
        IntentScript(sequence=("b",)),
        TINY_COSTMAP,
    )
    with pytest.raises(GoalError, match="cannot be reached"):
        Simulator(arena)


def _narrow_passage(gap_m: float, resolution_m: float = 0.1) -> Arena:
    """4 × 3 m, a wall from the bottom leaving a ``gap_m`` gap at the top; a left, b right."""
    scale = round(0.1 / resolution_m)
    occ = np.zeros((30 * scale, 40 * scale), dtype=np.int8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 100
    wall_top = round((3.0 - 0.1 - gap_m) / resolution_m)
    occ[:wall_top, 20 * scale : 22 * scale] = 100
    return Arena(
        "narrow",
        "",
        OccupancyGrid(occ, resolution_m=resolution_m),
        (Goal("a", 0.8, 0.8), Goal("b", 3.2, 1.0)),
        StartPose(1.0, 2.0, 0.0),
        IntentScript(sequence=("a", "b")),
        ERL_COSTMAP,  # the inscribed radius leaves a corridor of a few cells through the gap
    )


@pytest.mark.parametrize(("gap_m", "resolution_m"), [(0.8, 0.1), (0.9, 0.1), (0.9, 0.05)])
def test_narrow_passage_goals_are_reached(gap_m: float, resolution_m: float) -> None:
    sim = Simulator(_narrow_passage(gap_m, resolution_m))
    for seed in range(8):
        trial, events = sim.run_with_events(np.random.default_rng(seed))
        _check_trial(sim, trial, events, sim.params.goal_radius_m)
        # Not by luck after minutes of bumping: about the time the route takes.
        route_m = sum(sim.goal_fields.path_m(1.0, 2.0))
        assert trial.time_s[-1] < 4.0 * route_m / sim.params.speed_mps + 10.0


def test_sloppy_operator_recovers_in_a_narrow_passage() -> None:
    """Heading errors that keep bumping the robot into the walls, and no turning on the spot
    of its own: the operator recovers (turns towards the route, drives carefully)."""
    sloppy = OperatorParams(heading_noise_deg=60.0, turn_in_place_deg=180.0, max_duration_s=300.0)
    sim = Simulator(_narrow_passage(0.9), sloppy)
    for seed in range(4):
        trial, events = sim.run_with_events(np.random.default_rng(seed))
        _check_trial(sim, trial, events, sloppy.goal_radius_m)


@pytest.mark.parametrize("name", ["1", "2", "3", "4"])
def test_every_route_leads_to_its_goal(name: str) -> None:
    """The route traced down a path-length field ends at the goal from every reachable cell,
    even where the numerical field has a spurious dip (scenario 1, goal c, by a crate)."""
    sim = Simulator(builtin_arena(name))
    for field in sim.path_fields:
        pointer = descent_pointers(field.length_m, field.resolution_m)
        finite = np.isfinite(field.length_m).ravel()
        ends = roots(pointer)[finite]
        rows = ends // field.shape[1]
        cols = ends % field.shape[1]
        x = field.origin_x_m + (cols + 0.5) * field.resolution_m
        y = field.origin_y_m + (rows + 0.5) * field.resolution_m
        assert np.all(np.hypot(x - field.source_x_m, y - field.source_y_m) < field.resolution_m)


def test_segment_check_never_cuts_a_corner() -> None:
    occ = np.zeros((12, 12), dtype=np.int8)
    occ[6:, :6] = 100  # the quadrant x < 0.6, y >= 0.6 is blocked (and the map border is)
    arena = Arena(
        "c",
        "",
        OccupancyGrid(occ, resolution_m=0.1),
        (Goal("a", 0.25, 0.25), Goal("b", 0.85, 0.85)),
        StartPose(0.85, 0.25, 0.0),
        IntentScript(sequence=("a",)),
        CostmapParams(inscribed_radius=0.0, inflation_radius=0.0),
    )
    sim = Simulator(arena)
    assert sim.routes.clear(0.15, 0.25, 1.05, 0.25)
    assert sim.routes.clear(0.25, 0.15, 0.35, 0.25)  # diagonal through a corner, both sides free
    assert not sim.routes.clear(0.55, 0.55, 0.65, 0.65)  # through the blocked quadrant's corner
    assert not sim.routes.clear(0.35, 0.55, 0.85, 1.05)  # grazes the blocked quadrant
    assert not sim.routes.clear(0.15, 0.35, 0.15, 0.85)  # into it
    assert not sim.routes.clear(1.05, 0.25, 1.25, 0.25)  # off the free space


@st.composite
def tiny_arenas(draw: st.DrawFn) -> tuple[Arena, int]:
    """Random 4 × 3 m maps with a few boxes and maybe a wall with a narrow gap, a start and 2-3
    goals in one free region."""
    rows, cols = 30, 40
    occ = np.zeros((rows, cols), dtype=np.int8)
    for _ in range(draw(st.integers(0, 3))):
        r = draw(st.integers(0, rows - 4))
        c = draw(st.integers(0, cols - 4))
        occ[r : r + draw(st.integers(2, 8)), c : c + draw(st.integers(2, 8))] = 100
    if draw(st.booleans()):
        # A wall across the map, 0.2 m thick, with one gap of 0.5 .. 1.1 m: a narrow passage.
        gap = draw(st.integers(5, 11))
        if draw(st.booleans()):
            c = draw(st.integers(8, cols - 10))
            g = draw(st.integers(0, rows - gap))
            occ[:, c : c + 2] = 100
            occ[g : g + gap, c : c + 2] = 0
        else:
            r = draw(st.integers(8, rows - 10))
            g = draw(st.integers(0, cols - gap))
            occ[r : r + 2, :] = 100
            occ[r : r + 2, g : g + gap] = 0
    grid = OccupancyGrid(occ, resolution_m=0.1)
    traversable = FieldSolver(grid, TINY_COSTMAP).traversable
    labels, n = ndimage.label(traversable)
    assume(n >= 1)
    biggest = 1 + int(np.argmax(ndimage.sum(traversable, labels, range(1, n + 1))))
    # Start and goals keep away from the inflated walls so small start noise stays free.
    cells = np.argwhere((labels == biggest) & ndimage.binary_erosion(traversable, iterations=2))
    assume(len(cells) >= 40)
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    n_goals = draw(st.integers(2, 3))
    picks = cells[rng.choice(len(cells), size=n_goals + 1, replace=False)]
    points = [grid.cell_center(int(r), int(c)) for r, c in picks]
    for i, p in enumerate(points):
        for q in points[i + 1 :]:
            assume(math.dist(p, q) > 0.8)
    goals = tuple(Goal("abc"[k], points[k + 1][0], points[k + 1][1]) for k in range(n_goals))
    start = StartPose(points[0][0], points[0][1], float(rng.uniform(-math.pi, math.pi)))
    arena = Arena(
        "t", "tiny", grid, goals, start, IntentScript(random_goals=2, clicks=True), TINY_COSTMAP
    )
    return arena, seed


@settings(
    max_examples=40,
    deadline=None,
    derandomize=True,  # the same varied maps on every run, so CI is deterministic
    suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow],
)
@given(tiny_arenas())
def test_random_maps_free_space_goals_reproducible(case: tuple[Arena, int]) -> None:
    arena, seed = case
    sim = Simulator(
        arena, OperatorParams(goal_radius_m=0.25, max_duration_s=300.0, start_noise_m=0.0)
    )
    trial, events = sim.run_with_events(np.random.default_rng(seed))
    _check_trial(sim, trial, events, 0.25)
    again, _ = sim.run_with_events(np.random.default_rng(seed))
    assert _same(trial, again)


@pytest.mark.slow
def test_paper_findings_arise_from_the_geometry() -> None:
    """BOIR beats RBII-1 on log-loss everywhere; AIRM beats BOIR in S3 and S4 (fixed seed)."""
    from boir.cli.simulate import simulate_arenas

    trials = simulate_arenas(builtin_arenas(), 20, seed=0)
    result = evaluate(trials, ("BOIR", "BOIR-AIRM", "RBII-1"))
    ll = {(r.scenario, r.method): r.logloss_mean for r in result.table1}
    for s in ("1", "2", "3", "4"):
        assert ll[(s, "BOIR")] < ll[(s, "RBII-1")], s
    for s in ("3", "4"):
        assert ll[(s, "BOIR-AIRM")] < ll[(s, "BOIR")], s
    assert ("1", "BOIR-AIRM") not in ll
    assert ("2", "BOIR-AIRM") not in ll
