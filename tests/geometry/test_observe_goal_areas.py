"""Goal areas: the observation of a disc (inside, outside, tangent) and its field."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from boir.errors import DataError, GoalError
from boir.geometry.fields import FieldSolver, GoalFields
from boir.geometry.grid import CostmapParams, OccupancyGrid
from boir.geometry.observe import Observer, area_view
from boir.io.goals import parse_goals, read_goals, write_goals
from boir.trial import Goal

_OPEN = CostmapParams(inscribed_radius=0, inflation_radius=0)


def test_goal_radius_is_validated() -> None:
    assert Goal("a", 1.0, 2.0).radius_m == 0.0
    assert Goal("a", 1.0, 2.0, radius_m=1.5).radius_m == 1.5
    for bad in (-1.0, math.nan, math.inf, True):
        with pytest.raises(DataError, match="radius_m"):
            Goal("a", 1.0, 2.0, radius_m=bad)


def test_outside_the_area_by_hand() -> None:
    # Robot at the origin heading +x; area of radius 1 centred at (0, 2): straight to the
    # left, 2 m away. The disc spans asin(1/2) = 30° either side of 90°: angle 60°, 1 m away.
    obs = Observer([Goal("area", 0.0, 2.0, radius_m=1.0), Goal("p", 3.0, 0.0)])
    angle, path, euclid, term = obs.values(0.0, 0.0, 0.0)
    assert angle == pytest.approx([60.0, 0.0], abs=1e-12)
    assert euclid == pytest.approx([1.0, 3.0], abs=1e-12)
    assert path == pytest.approx([1.0, 3.0], abs=1e-12)
    assert term[0] == pytest.approx(180.0 - 60.0, abs=1e-12)  # rot = 0


def test_heading_into_the_area_is_angle_zero() -> None:
    # Centre at bearing 20° (x = 4 cos 20°, y = 4 sin 20°), radius 2: half-width 30° > 20°.
    cx, cy = 4.0 * math.cos(math.radians(20.0)), 4.0 * math.sin(math.radians(20.0))
    obs = Observer([Goal("area", cx, cy, radius_m=2.0), Goal("p", -3.0, 0.0)])
    angle, _, euclid, _ = obs.values(0.0, 0.0, 0.0)
    assert angle[0] == 0.0
    assert euclid[0] == pytest.approx(2.0, abs=1e-12)


def test_tangent_heading_by_hand() -> None:
    # Radius 1 at distance 2 straight ahead; heading 30° to the left is exactly along a tangent
    # (asin(1/2) = 30°); 31° is 1° off it, 29° points into the disc.
    obs = Observer([Goal("area", 2.0, 0.0, radius_m=1.0), Goal("p", 0.0, 5.0)])
    for heading_deg, expected in ((30.0, 0.0), (31.0, 1.0), (29.0, 0.0), (-75.0, 45.0)):
        angle = obs.values(0.0, 0.0, math.radians(heading_deg))[0]
        assert angle[0] == pytest.approx(expected, abs=1e-9), heading_deg


def test_inside_the_area_sees_zero() -> None:
    obs = Observer([Goal("area", 1.0, 1.0, radius_m=2.0), Goal("p", 5.0, 5.0)])
    angle, path, euclid, _ = obs.values(0.0, 0.5, 3.0)  # any heading
    assert (angle[0], path[0], euclid[0]) == (0.0, 0.0, 0.0)
    assert area_view(170.0, 2.0, 0.3, 2.0) == (0.0, 0.0, 0.0)  # on the edge: inside


def test_trajectory_form_agrees_with_the_step_form() -> None:
    goals = [Goal("area", 2.0, 0.0, radius_m=1.0), Goal("p", 0.0, 5.0, radius_m=0.0)]
    obs = Observer(goals)
    rng = np.random.default_rng(4)
    poses = np.column_stack(
        [rng.uniform(-3, 4, 40), rng.uniform(-3, 4, 40), rng.uniform(-math.pi, math.pi, 40)]
    )
    batch = obs.trajectory(poses)
    for t, (x, y, yaw) in enumerate(poses):
        angle, path, euclid, term = obs.values(float(x), float(y), float(yaw))
        np.testing.assert_allclose(batch.angle_deg[t], angle, atol=1e-9)
        np.testing.assert_allclose(batch.path_m[t], path, atol=1e-9)
        np.testing.assert_allclose(batch.euclid_m[t], euclid, atol=1e-9)
        assert batch.term_deg is not None
        np.testing.assert_allclose(batch.term_deg[t], np.array(term), atol=1e-9)


def _grid(rows: int = 40, cols: int = 60) -> OccupancyGrid:
    return OccupancyGrid(np.zeros((rows, cols), dtype=np.int8), resolution_m=0.1)


@pytest.mark.parametrize("metric", ["cost", "geodesic", "euclidean"])
def test_area_field_in_the_open_is_the_distance_to_the_disc(metric: str) -> None:
    goal = Goal("area", 2.0, 2.0, radius_m=0.8)
    field = FieldSolver(_grid(), _OPEN, metric=metric).solve(goal)
    # 1.2 m from the centre straight along x: 0.4 m to the disc; 3.05 m: 2.25 m.
    assert float(field.path_length_m(3.2, 2.0)) == pytest.approx(0.4, abs=0.03)
    assert float(field.path_length_m(5.05, 2.0)) == pytest.approx(2.25, abs=0.04)
    # Inside the disc the field is 0 at cell centres.
    rows, cols = field.shape
    ys = (np.arange(rows) + 0.5) * 0.1
    xs = (np.arange(cols) + 0.5) * 0.1
    inside = np.hypot(xs[None, :] - 2.0, ys[:, None] - 2.0) <= 0.8
    assert np.all(field.length_m[inside] == 0.0)
    assert np.all(field.length_m[~inside] > 0.0)


def test_area_field_starts_from_every_free_cell_in_the_disc() -> None:
    # A wall through the disc's centre, the whole height of the map: the two halves of the map
    # are separate components, and each is reached from its own side of the disc.
    occ = np.zeros((40, 60), dtype=np.int8)
    occ[:, 29:31] = 100  # x 2.9..3.1
    grid = OccupancyGrid(occ, resolution_m=0.1)
    goal = Goal("area", 3.0, 2.0, radius_m=1.0)
    field = FieldSolver(grid, _OPEN, metric="geodesic").solve(goal)
    left = float(field.path_length_m(1.0, 2.0))  # 2 m from the centre: 1 m to the disc
    right = float(field.path_length_m(5.0, 2.0))
    assert left == pytest.approx(1.0, abs=0.05)
    assert right == pytest.approx(1.0, abs=0.05)
    # A point goal at the centre is in the wall: an error; the area is fine.
    with pytest.raises(GoalError, match="obstacle"):
        FieldSolver(grid, _OPEN, metric="geodesic").solve(Goal("p", 3.0, 2.0))


def test_area_without_free_cells_is_an_error() -> None:
    occ = np.zeros((40, 60), dtype=np.int8)
    occ[10:30, 10:30] = 100
    grid = OccupancyGrid(occ, resolution_m=0.1)
    with pytest.raises(GoalError, match="no traversable cell"):
        FieldSolver(grid, _OPEN, metric="geodesic").solve(Goal("a", 2.0, 2.0, radius_m=0.5))


def test_point_goals_are_unchanged_by_the_area_code() -> None:
    grid = _grid()
    solver = FieldSolver(grid, _OPEN, metric="cost")
    point = solver.solve(Goal("p", 2.0, 2.0))
    zero = solver.solve(Goal("p", 2.0, 2.0, radius_m=0.0))
    np.testing.assert_array_equal(point.length_m, zero.length_m)
    assert solver.cache_key(Goal("p", 2.0, 2.0)) == solver.cache_key(
        Goal("p", 2.0, 2.0, radius_m=0.0)
    )


def test_observer_with_area_fields_sees_zero_inside() -> None:
    goals = [Goal("area", 2.0, 2.0, radius_m=0.8), Goal("p", 5.0, 2.0)]
    fields = GoalFields.build(_grid(), goals, _OPEN, metric="cost")
    obs = Observer(goals, fields)
    angle, path, euclid, _ = obs.values(2.3, 2.1, 1.0)
    assert (angle[0], path[0], euclid[0]) == (0.0, 0.0, 0.0)
    angle, path, euclid, _ = obs.values(4.0, 2.0, math.pi)  # heading at the centre, 1.2 m out
    assert angle[0] == pytest.approx(0.0, abs=1e-9)
    assert euclid[0] == pytest.approx(1.2, abs=1e-9)
    assert path[0] == pytest.approx(1.2, abs=0.04)


def test_goal_files_carry_a_radius(tmp_path: Path) -> None:
    gs = parse_goals("goals: [{name: a, x: 1, y: 2, radius: 1.5}, {name: b, x: 3, y: 4}]")
    assert [g.radius_m for g in gs] == [1.5, 0.0]
    out = write_goals(gs, tmp_path / "goals.yaml")
    assert read_goals(out).goals == gs.goals
    assert "radius" not in out.read_text().split("name: b")[1]  # point goals written as before
    with pytest.raises(GoalError, match="radius"):
        parse_goals("goals: [{name: a, x: 1, y: 2, radius: -1}, {name: b, x: 3, y: 4}]")


def _two_goals(radius: object) -> str:
    return f"goals: [{{name: a, x: 1, y: 2, radius: {radius}}}, {{name: b, x: 3, y: 4}}]"


def test_goal_and_goal_file_accept_the_same_radii() -> None:
    # One rule (boir.trial.is_length) for a Goal built in code and a goal read from a file.
    for good in (0, 2, 1.5):
        assert Goal("a", 1.0, 2.0, radius_m=good).radius_m == good
        assert parse_goals(_two_goals(good))[0].radius_m == good
    for bad in ("-1.0", ".nan", ".inf", "true", "'1'", str(10**400)):
        with pytest.raises(GoalError, match="field 'radius'"):
            parse_goals(_two_goals(bad))
    for value in (-1.0, math.nan, math.inf, True, "1", 10**400):
        with pytest.raises(DataError, match="radius_m"):
            Goal("a", 1.0, 2.0, radius_m=value)  # type: ignore[arg-type]


def test_many_goals_take_the_vectorised_path_with_areas() -> None:
    from boir.trial import VECTOR_MIN_GOALS

    goals = [Goal(f"g{k}", 10.0 + k, 5.0) for k in range(VECTOR_MIN_GOALS)]
    goals[0] = Goal("area", 0.0, 2.0, radius_m=1.0)
    obs = Observer(goals)
    angle, path, euclid, _ = obs.values(0.0, 0.0, 0.0)
    assert angle[0] == pytest.approx(60.0, abs=1e-9)
    assert euclid[0] == pytest.approx(1.0, abs=1e-12)
    assert path[0] == pytest.approx(1.0, abs=1e-12)
