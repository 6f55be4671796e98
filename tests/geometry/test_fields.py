"""Tests of boir.geometry.fields on small maps drawn as ASCII art, against brute-force oracles."""

from __future__ import annotations

import gc
import math
import warnings
import weakref
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import skfmm
from scipy import ndimage
from scipy.optimize import minimize_scalar
from scipy.sparse.csgraph import dijkstra

from boir.errors import GoalError, ParameterError
from boir.geometry import fields as fields_module
from boir.geometry.fields import FieldSolver, GoalFields, PathField, length_field
from boir.geometry.grid import CostmapParams, OccupancyGrid
from boir.io.fieldcache import FieldCache
from boir.trial import Goal

RES = 0.1
NO_INFLATION = CostmapParams(inscribed_radius=0.0, inflation_radius=0.0)


def ascii_grid(art: str, resolution_m: float = RES) -> OccupancyGrid:
    """``#`` obstacle, ``.`` free, ``?`` unknown; the first text line is the top of the map."""
    lines = [line.strip() for line in art.strip().splitlines()]
    table = {"#": 100, ".": 0, "?": -1}
    occ = np.array([[table[ch] for ch in line] for line in lines], dtype=np.int8)
    return OccupancyGrid(occ[::-1], resolution_m)


def centre(grid: OccupancyGrid, row_from_top: int, col: int) -> tuple[float, float]:
    """World centre of a cell addressed as in the ASCII art (row counted from the top)."""
    return grid.cell_center(grid.rows - 1 - row_from_top, col)


OPEN = "\n".join(["#" * 60] + ["#" + "." * 58 + "#"] * 38 + ["#" * 60])

CORRIDOR = """
##############################
#............................#
#............................#
#............................#
#............................#
#............................#
##############################
"""

# An L-shaped corridor 6 cells wide: from the bottom-left leg up the right leg.
L_SHAPE = """
##############################
########################......
########################......
########################......
########################......
########################......
########################......
########################......
..............................
..............................
..............................
..............................
..............................
..............................
##############################
"""

ROOMS = """
########################################
#.................#....................#
#.................#....................#
#.................#.......####.........#
#........##########.......####.........#
#.........................####.........#
#......................................#
#...............#########..............#
#...............#.......#..............#
#...............#.......#..............#
#...............#########..............#
#......................................#
########################################
"""


def test_corridor_geodesic_is_exact() -> None:
    grid = ascii_grid(CORRIDOR)
    gx, gy = centre(grid, 3, 2)
    f = FieldSolver(grid, NO_INFLATION, metric="geodesic").solve(Goal("g", gx, gy))
    for col in (5, 10, 20, 27):
        x, y = centre(grid, 3, col)
        assert float(f.path_length_m(x, y)) == pytest.approx(x - gx, abs=0.05 * RES)
    assert float(f.path_length_m(gx, gy)) == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("metric", ["geodesic", "cost"])
def test_open_map_equals_euclidean(metric: str) -> None:
    grid = ascii_grid(OPEN)
    goal = Goal("g", 2.03, 1.96)
    f = FieldSolver(grid, NO_INFLATION, metric=metric).solve(goal)
    rows, cols = np.indices(grid.shape)
    xs = grid.origin_x_m + (cols + 0.5) * RES
    ys = grid.origin_y_m + (rows + 0.5) * RES
    euclid = np.hypot(xs - goal.x, ys - goal.y)
    free = np.isfinite(f.length_m)
    assert free.sum() == 58 * 38
    err = f.length_m[free] - euclid[free]
    assert np.abs(err).max() < 0.4 * RES  # FMM discretisation error
    assert float(f.path_length_m(goal.x, goal.y)) == pytest.approx(0.0, abs=1e-3)


@pytest.mark.parametrize("metric", ["geodesic", "cost"])
def test_l_shaped_corridor(metric: str) -> None:
    grid = ascii_grid(L_SHAPE)
    start = centre(grid, 11, 2)  # bottom leg, left end
    goal_xy = centre(grid, 4, 27)  # right leg, upper part
    f = FieldSolver(grid, NO_INFLATION, metric=metric).solve(Goal("g", *goal_xy))
    # The shortest path through the free cell centres hugs the inner corner of the obstacle
    # block (its lower-right cell is row 7 from the top, col 23): it turns at the centre of the
    # free cell diagonal to that cell, row 8 from the top, col 24.
    corner = centre(grid, 8, 24)
    exact = math.dist(start, corner) + math.dist(corner, goal_xy)
    got = float(f.path_length_m(*start))
    assert got == pytest.approx(exact, abs=0.3 * RES)
    assert got >= math.dist(start, goal_xy)


def _visibility_oracle(
    grid: OccupancyGrid, blocked: np.ndarray, a: tuple[float, float], b: tuple[float, float]
) -> float:
    """Exact shortest path through the free cell centres (brute force).

    The domain fast marching works on is the free cell centres, i.e. the plane minus the blocked
    cells grown by half a cell (squares of side 2h around their centres). The shortest path in
    it is a polyline through corners of those squares: Dijkstra on their visibility graph.
    """
    h = grid.resolution_m
    pts = {a, b}
    rows, cols = blocked.shape

    def free(r: int, c: int) -> bool:
        return 0 <= r < rows and 0 <= c < cols and not blocked[r, c]

    for r, c in zip(*np.nonzero(blocked), strict=True):
        for dr in (-1, 1):
            for dc in (-1, 1):
                # a convex corner: the diagonal cell and both cells beside it are free
                if free(r + dr, c + dc) and free(r + dr, c) and free(r, c + dc):
                    pts.add(grid.cell_center(int(r + dr), int(c + dc)))
    points = [a, b, *sorted(pts - {a, b})]

    def visible(p: tuple[float, float], q: tuple[float, float]) -> bool:
        n = max(2, int(math.dist(p, q) / (h / 20)))
        t = np.linspace(0.0, 1.0, n)
        u = (p[0] + t * (q[0] - p[0]) - grid.origin_x_m) / h - 0.5  # cell-centre units
        v = (p[1] + t * (q[1] - p[1]) - grid.origin_y_m) / h - 0.5
        hit = np.zeros(n, dtype=bool)
        for cu in (np.floor(u), np.floor(u) + 1):
            for cv in (np.floor(v), np.floor(v) + 1):
                inside = (np.abs(u - cu) < 1 - 1e-6) & (np.abs(v - cv) < 1 - 1e-6)
                ci = np.clip(cu.astype(int), 0, grid.cols - 1)
                ri = np.clip(cv.astype(int), 0, grid.rows - 1)
                hit |= inside & blocked[ri, ci]
        return not hit.any()

    m = len(points)
    weights = np.zeros((m, m))
    for i in range(m):
        for j in range(i + 1, m):
            if visible(points[i], points[j]):
                weights[i, j] = weights[j, i] = math.dist(points[i], points[j])
    dist = dijkstra(weights, directed=False, indices=0)
    return float(dist[1])


def test_geodesic_against_visibility_graph_oracle() -> None:
    grid = ascii_grid(ROOMS)
    goal_xy = centre(grid, 2, 2)
    solver = FieldSolver(grid, NO_INFLATION, metric="geodesic")
    f = solver.solve(Goal("g", *goal_xy))
    for row, col in [(2, 30), (9, 20), (11, 37), (6, 12), (1, 25), (11, 1)]:
        start = centre(grid, row, col)
        exact = _visibility_oracle(grid, grid.occupied, start, goal_xy)
        got = float(f.path_length_m(*start))
        assert got == pytest.approx(exact, abs=0.3 * RES), (row, col)
        assert got >= math.dist(start, goal_xy) - 0.05 * RES


def test_cost_metric_against_refraction_oracle() -> None:
    # Two media: cost 1 left of x = 3 m, cost 3 right of it. The cost-optimal path bends at the
    # interface (Snell's law); its geometric length is the oracle.
    rows, cols, h = 60, 80, 0.1
    cost = np.ones((rows, cols))
    cost[:, 30:] = 3.0
    goal = (1.05, 1.05)
    lengths = length_field(cost, *goal, resolution_m=h, metric="cost")
    geo = length_field(cost, *goal, resolution_m=h, metric="geodesic")
    for start in [(6.55, 4.85), (7.45, 2.05), (4.05, 5.55)]:

        def travel(y: float, start: tuple[float, float] = start, x_if: float = 3.0) -> float:
            return math.dist(goal, (x_if, y)) * 1.0 + math.dist((x_if, y), start) * 3.0

        y_best = float(minimize_scalar(travel, bounds=(0.0, 6.0), method="bounded").x)
        exact = math.dist(goal, (3.0, y_best)) + math.dist((3.0, y_best), start)
        r = int(start[1] / h)
        c = int(start[0] / h)
        assert float(lengths[r, c]) == pytest.approx(exact, rel=0.01)
        assert float(lengths[r, c]) > float(geo[r, c]) + 0.01  # longer than the straight line
    assert length_field(cost, *goal, resolution_m=h, metric="euclidean")[0, 0] == pytest.approx(
        math.hypot(1.0, 1.0)
    )


def test_never_below_euclidean_and_zero_at_goal() -> None:
    grid = ascii_grid(ROOMS)
    goal = Goal("g", *centre(grid, 6, 20))
    params = CostmapParams(inscribed_radius=0.05, inflation_radius=0.3, cost_scaling_factor=5.0)
    for metric in ("cost", "geodesic"):
        f = FieldSolver(grid, params, metric=metric).solve(goal)
        rows, cols = np.indices(grid.shape)
        euclid = np.hypot(
            grid.origin_x_m + (cols + 0.5) * RES - goal.x,
            grid.origin_y_m + (rows + 0.5) * RES - goal.y,
        )
        finite = np.isfinite(f.length_m)
        assert finite.sum() > 100
        assert (f.length_m[finite] >= euclid[finite] - 0.25 * RES).all()
        assert float(f.path_length_m(goal.x, goal.y)) == pytest.approx(0.0, abs=1e-6)
    cost_f = FieldSolver(grid, params, metric="cost").solve(goal)
    geo_f = FieldSolver(grid, params, metric="geodesic").solve(goal)
    finite = np.isfinite(cost_f.length_m)
    # the cost-optimal path is never shorter than the shortest path
    assert (cost_f.length_m[finite] >= geo_f.length_m[finite] - 0.25 * RES).all()


def test_infinite_behind_walls() -> None:
    grid = ascii_grid(ROOMS)
    solver = FieldSolver(grid, NO_INFLATION, metric="cost")
    outside = solver.solve(Goal("out", *centre(grid, 2, 5)))
    inside_xy = centre(grid, 8, 20)  # the sealed room
    assert math.isinf(float(outside.path_length_m(*inside_xy)))
    inside = solver.solve(Goal("in", *inside_xy))
    assert math.isinf(float(inside.path_length_m(*centre(grid, 2, 5))))
    assert float(inside.path_length_m(*centre(grid, 9, 22))) == pytest.approx(
        math.dist(inside_xy, centre(grid, 9, 22)), abs=0.3 * RES
    )
    gf = GoalFields([outside, inside])
    assert gf.path_m(*centre(grid, 2, 5))[1] == math.inf


def test_goal_rules() -> None:
    grid = ascii_grid(ROOMS)
    params = CostmapParams(inscribed_radius=0.15, inflation_radius=0.5, cost_scaling_factor=5.0)
    solver = FieldSolver(grid, params)
    with pytest.raises(GoalError, match="off the map"):
        solver.solve(Goal("far", 100.0, 0.5))
    with pytest.raises(GoalError, match="obstacle"):
        solver.solve(Goal("wall", *centre(grid, 0, 5)))
    # 0.1 m from the wall (inside the inscribed radius): snapped, with a warning
    near = Goal("near", centre(grid, 1, 5)[0], centre(grid, 1, 5)[1] - 0.03)
    with pytest.warns(UserWarning, match="'near'.*moved"):
        f = solver.solve(near)
    assert 0 < f.snap_m <= 0.5
    assert (f.source_x_m, f.source_y_m) != (near.x, near.y)
    assert float(f.path_length_m(f.source_x_m, f.source_y_m)) == pytest.approx(0.0, abs=1e-6)
    strict = FieldSolver(grid, params, snap_tolerance_m=0.01)
    with pytest.raises(GoalError, match="inflated"):
        strict.solve(near)


def test_pose_in_inflated_zone_uses_nearest_traversable_cell() -> None:
    big_block = "\n".join(
        ["#" * 70]
        + ["#" + "." * 68 + "#"] * 5
        + ["#" + "." * 20 + "#" * 30 + "." * 18 + "#"] * 30
        + ["#" + "." * 68 + "#"] * 5
        + ["#" * 70]
    )
    grid = ascii_grid(big_block)
    params = CostmapParams(inscribed_radius=0.25, inflation_radius=0.3)
    gf = GoalFields.build(
        grid, [Goal("a", *centre(grid, 3, 3)), Goal("b", *centre(grid, 38, 66))], params
    )
    # inside the inscribed zone, 0.15 m from the block: nearest traversable cell is used
    x, y = centre(grid, 20, 19)
    values = gf.path_m(x, y)
    assert all(math.isfinite(v) for v in values)
    # deep inside the 3 m wide block: more than 1 m from any traversable cell
    assert gf.path_m(*centre(grid, 20, 36)) == [math.inf, math.inf]
    # off the map
    assert gf.path_m(-5.0, -5.0) == [math.inf, math.inf]
    many = gf.path_m_many([x, -5.0], [y, -5.0])
    assert many[0].tolist() == pytest.approx(values)
    assert np.isinf(many[1]).all()


def test_fast_lookup_matches_vectorised_and_single_field() -> None:
    grid = ascii_grid(ROOMS)
    goals = [
        Goal("a", *centre(grid, 2, 2)),
        Goal("b", *centre(grid, 11, 37)),
        Goal("c", *centre(grid, 5, 14)),
    ]
    solver = FieldSolver(grid, CostmapParams(inscribed_radius=0.05, inflation_radius=0.3))
    fields = [solver.solve(g) for g in goals]
    gf = GoalFields(fields)
    rng = np.random.default_rng(3)
    xs = rng.uniform(-0.1, grid.cols * RES + 0.1, 300)
    ys = rng.uniform(-0.1, grid.rows * RES + 0.1, 300)
    many = gf.path_m_many(xs, ys)
    for k in range(300):
        one = gf.path_m(float(xs[k]), float(ys[k]))
        assert one == pytest.approx(many[k].tolist(), rel=1e-5, abs=1e-6)
    for j, f in enumerate(fields):
        np.testing.assert_allclose(f.path_length_m(xs, ys), many[:, j], rtol=1e-5, atol=1e-6)


def test_euclidean_metric() -> None:
    grid = ascii_grid(ROOMS)
    gf = GoalFields.build(grid, [Goal("a", 0.5, 0.5), Goal("b", 3.0, 1.0)], metric="euclidean")
    assert gf.path_m(1.0, 1.0) == pytest.approx([math.hypot(0.5, 0.5), 2.0])
    assert gf.path_m_many([1.0], [1.0])[0].tolist() == pytest.approx([math.hypot(0.5, 0.5), 2.0])


def test_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    grid = ascii_grid(ROOMS)
    goal = Goal("g", *centre(grid, 2, 2))
    first = FieldSolver(grid, NO_INFLATION, cache=FieldCache(tmp_path)).solve(goal)
    files = list(tmp_path.glob("field-*.npz"))
    assert len(files) == 1

    def fail(*args: object, **kwargs: object) -> None:
        raise AssertionError("should have come from the cache")

    monkeypatch.setattr(fields_module, "_solve_component", fail)
    again = FieldSolver(grid, NO_INFLATION, cache=FieldCache(tmp_path)).solve(goal)
    np.testing.assert_array_equal(first.length_m, again.length_m)
    monkeypatch.undo()
    FieldSolver(
        grid, CostmapParams(inscribed_radius=0.05, inflation_radius=0.2), cache=FieldCache(tmp_path)
    ).solve(goal)
    FieldSolver(grid, NO_INFLATION, metric="geodesic", cache=FieldCache(tmp_path)).solve(goal)
    assert len(list(tmp_path.glob("field-*.npz"))) == 3
    # a corrupt cache file is recomputed, not trusted
    files[0].write_bytes(b"garbage")
    third = FieldSolver(grid, NO_INFLATION, cache=FieldCache(tmp_path)).solve(goal)
    np.testing.assert_array_equal(first.length_m, third.length_m)
    # no cache unless asked
    nothing = tmp_path / "none"
    FieldSolver(grid, NO_INFLATION).solve(goal)
    assert not nothing.exists()


def test_parameter_errors() -> None:
    grid = ascii_grid(ROOMS)
    with pytest.raises(ParameterError, match="metric"):
        FieldSolver(grid, metric="manhattan")
    with pytest.raises(ParameterError, match="snap_tolerance_m"):
        FieldSolver(grid, snap_tolerance_m=-1.0)
    with pytest.raises(ParameterError, match="workers"):
        FieldSolver(grid, NO_INFLATION).solve_all([Goal("a", 0.5, 0.5)], workers=0)
    with pytest.raises(GoalError, match="unique"):
        GoalFields.build(grid, [Goal("a", 0.5, 0.5), Goal("a", 1.5, 0.5)], NO_INFLATION)
    with pytest.raises(ParameterError):
        GoalFields([])
    with pytest.raises(GoalError):
        length_field(np.ones((3, 3)), 5.0, 5.0, resolution_m=1.0)
    blocked = np.ones((3, 3))
    blocked[1, 1] = np.inf
    with pytest.raises(GoalError, match="blocked"):
        length_field(blocked, 1.5, 1.5, resolution_m=1.0)


def test_threads_give_the_same_fields() -> None:
    grid = ascii_grid(ROOMS)
    goals = [Goal("a", *centre(grid, 2, 2)), Goal("b", *centre(grid, 11, 37))]
    serial = GoalFields.build(grid, goals, NO_INFLATION)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        threaded = GoalFields.build(grid, goals, NO_INFLATION, workers=2)
    np.testing.assert_array_equal(serial.stack, threaded.stack)


def _trace_descent(
    t: np.ndarray, h: float, start: tuple[float, float], goal: tuple[float, float], step: float
) -> float:
    """Length of the path down −∇T (bilinear gradient, small fixed steps) until the goal."""
    gy, gx = np.gradient(t, h)

    def grad(x: float, y: float) -> tuple[float, float]:
        u, v = x / h - 0.5, y / h - 0.5
        j, i = math.floor(u), math.floor(v)
        fx, fy = u - j, v - i
        out = []
        for arr in (gx, gy):
            a, b = arr[i, j], arr[i, j + 1]
            c, d = arr[i + 1, j], arr[i + 1, j + 1]
            out.append(
                (1 - fx) * (1 - fy) * a + fx * (1 - fy) * b + (1 - fx) * fy * c + fx * fy * d
            )
        return out[0], out[1]

    x, y = start
    length = 0.0
    for _ in range(100000):
        if math.dist((x, y), goal) < 2 * step:
            return length + math.dist((x, y), goal)
        dx, dy = grad(x, y)
        norm = math.hypot(dx, dy)
        x -= step * dx / norm
        y -= step * dy / norm
        length += step
    raise AssertionError("descent did not reach the goal")


def test_cost_length_equals_traced_gradient_descent_path() -> None:
    # Inflated obstacles make the cost-optimal path bend away from walls; its geometric length,
    # traced down the travel-time gradient, is what the field must hold. The ROOMS map drawn at
    # the experiment's resolution (0.025 m: each character is 4 × 4 cells).
    res = RES / 4
    coarse = ascii_grid(ROOMS)
    occ = np.kron(coarse.occupancy, np.ones((4, 4), dtype=np.int8)).astype(np.int8)
    grid = OccupancyGrid(occ, res)
    params = CostmapParams(inscribed_radius=0.0, inflation_radius=0.4, cost_scaling_factor=4.0)
    solver = FieldSolver(grid, params)
    goal_xy = centre(coarse, 2, 2)
    f = solver.solve(Goal("g", *goal_xy))
    cost = solver.cost
    ok = np.isfinite(cost)
    rows, cols = np.indices(grid.shape)
    dist = np.hypot((cols + 0.5) * res - goal_xy[0], (rows + 0.5) * res - goal_xy[1])
    phi = np.ma.MaskedArray(dist - 2 * res, mask=~ok)
    t = np.ma.filled(
        skfmm.travel_time(phi, np.where(ok, 1.0 / np.where(ok, cost, 1.0), 1.0), dx=res, order=2),
        np.nan,
    )
    t = np.where(dist < 2 * res, (dist - 2 * res) * cost, t)
    # walls: continue the potential outwards, rising steeply, so the gradient stays smooth
    wall_dist, (ri, ci) = ndimage.distance_transform_edt(np.isnan(t), return_indices=True)
    t = np.where(np.isnan(t), t[ri, ci] + wall_dist * res * 252.0, t)
    for row, col in [(10, 35), (6, 12), (2, 30), (10, 5), (2, 25)]:
        start = centre(coarse, row, col)
        traced = _trace_descent(t, res, start, goal_xy, step=res / 20)
        got = float(f.path_length_m(*start))
        assert got == pytest.approx(traced, rel=0.015), (row, col)


def test_unusable_cache_dir_is_one_clear_error(tmp_path: Path) -> None:
    from boir.errors import ParameterError
    from boir.geometry.fields import FieldSolver
    from boir.geometry.grid import OccupancyGrid

    grid = OccupancyGrid(np.zeros((5, 5), dtype=np.int8), resolution_m=1.0)
    blocker = tmp_path / "file.txt"
    blocker.write_text("x")
    with pytest.raises(ParameterError, match=r"cache_dir .*file\.txt: cannot create"):
        FieldSolver(grid, cache=FieldCache(blocker))


@pytest.mark.parametrize("block", [64, 1 << 15])
def test_nearest_cell_and_excess_in_blocks_equal_whole_array_formulas(
    block: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    # the blocked forms (they bound the node's peak memory) against the formulas on whole
    # arrays: a block of 64 cells is under one row here, so every row is a block edge
    monkeypatch.setattr(fields_module, "_CELL_BLOCK", block)
    grid = ascii_grid(ROOMS)
    params = CostmapParams(inscribed_radius=0.15, inflation_radius=0.3)
    solver = FieldSolver(grid, params, pose_tolerance_m=0.2)
    dist, (ri, ci) = ndimage.distance_transform_edt(~solver.traversable, return_indices=True)
    oracle = (ri.astype(np.int64) * grid.cols + ci).ravel()
    oracle[(dist * RES).ravel() > 0.2] = -1
    near = solver.nearest_cell
    assert near.dtype == np.int64
    assert (near == -1).any()
    assert (near >= 0).any()
    np.testing.assert_array_equal(near, oracle)

    field = solver.solve(Goal("a", *centre(grid, 2, 2)))
    xs = (np.arange(grid.cols) + 0.5) * RES
    ys = (np.arange(grid.rows) + 0.5) * RES
    straight = np.hypot(xs[None, :] - field.source_x_m, ys[:, None] - field.source_y_m)
    excess = np.asarray(field.length_m - straight, dtype=np.float32)
    expected = np.append(excess.ravel(), np.float32(np.inf))[oracle].reshape(excess.shape)
    got = field.excess_m()
    assert got.dtype == np.float32
    np.testing.assert_array_equal(got, expected)


def test_build_holds_one_field_at_a_time_and_equals_the_list_form() -> None:
    grid = ascii_grid(ROOMS)
    goals = [Goal("a", *centre(grid, 2, 2)), Goal("b", *centre(grid, 11, 37))]
    solver = FieldSolver(grid, NO_INFLATION)
    listed = GoalFields(solver.solve_all(goals))
    earlier: list[weakref.ref[PathField]] = []
    still_alive: list[int] = []
    built = GoalFields.__new__(GoalFields)

    def watched() -> Iterator[PathField]:
        for f in solver.iter_solve(goals):
            gc.collect()
            still_alive.append(sum(ref() is not None for ref in earlier))
            earlier.append(weakref.ref(f))
            yield f
            del f  # (this generator's own reference)

    built._stack_fields(watched(), len(goals))
    assert still_alive == [0, 0]  # the first field was freed before the second was solved
    np.testing.assert_array_equal(built.stack, listed.stack)
    assert built.goals == listed.goals
    assert built.sources_m == listed.sources_m
    via_build = GoalFields.build(grid, goals, NO_INFLATION)
    np.testing.assert_array_equal(via_build.stack, listed.stack)
    with pytest.raises(ParameterError, match="at least one field"):
        GoalFields.build(grid, [], NO_INFLATION)


def test_store_all_fills_the_cache_without_the_nearest_cell_table(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    grid = ascii_grid(ROOMS)
    goals = [Goal("a", *centre(grid, 2, 2)), Goal("b", *centre(grid, 11, 37))]
    with pytest.raises(ParameterError, match="no cache"):
        FieldSolver(grid, NO_INFLATION).store_all(goals)
    writer = FieldSolver(grid, NO_INFLATION, cache=FieldCache(tmp_path))
    writer.store_all(goals)
    assert writer._nearest is None  # never needed to store lengths
    assert len(list(tmp_path.iterdir())) == len(goals)

    def no_solving(*args: object, **kwargs: object) -> None:
        raise AssertionError("solved again although the cache holds the field")

    monkeypatch.setattr(fields_module, "_solve_cost_length", no_solving)
    loaded = GoalFields.build(grid, goals, NO_INFLATION, cache=FieldCache(tmp_path))
    monkeypatch.undo()
    fresh = GoalFields.build(grid, goals, NO_INFLATION)
    np.testing.assert_array_equal(loaded.stack, fresh.stack)


@pytest.mark.parametrize("metric", ["cost", "geodesic"])
def test_the_solver_keeps_no_float64_grid_and_its_cost_is_the_planners(metric: str) -> None:
    from boir.geometry.grid import inflate, planner_costs

    grid = ascii_grid(ROOMS)
    params = CostmapParams(inscribed_radius=0.15, inflation_radius=0.4, cost_factor=0.55)
    solver = FieldSolver(grid, params, metric=metric)
    want = planner_costs(inflate(grid, params), params)
    if metric == "geodesic":
        want = np.where(np.isfinite(want), 1.0, np.inf)
    np.testing.assert_array_equal(solver.cost, want)
    kept = [v for v in vars(solver).values() if isinstance(v, np.ndarray) and v.shape == grid.shape]
    assert kept  # the costmap and the traversable mask
    assert all(v.itemsize == 1 for v in kept)
    # the speed of a box is 1 / cost exactly where the planner may go
    box = (slice(2, 9), slice(3, 40))
    ok = np.isfinite(want[box])
    np.testing.assert_array_equal(solver._speed_of(*box)[ok], 1.0 / want[box][ok])


def test_labels_take_the_smallest_unsigned_type_that_holds_their_count() -> None:
    few = FieldSolver(ascii_grid(ROOMS), CostmapParams(inscribed_radius=0.0, inflation_radius=0.0))
    assert few.labels.dtype == np.uint8
    # a chequerboard of 1-cell islands between walls: 300 components, more than uint8 holds
    occupancy = np.full((3, 601), 100, dtype=np.int8)
    occupancy[1, 1::2] = 0
    many = FieldSolver(
        OccupancyGrid(occupancy, resolution_m=RES),
        CostmapParams(inscribed_radius=0.0, inflation_radius=0.0),
    )
    assert int(many.labels.max()) == 300
    assert many.labels.dtype == np.uint16
    reference, count = ndimage.label(many.traversable)
    assert count == 300
    np.testing.assert_array_equal(many.labels, reference)
