"""Tests of boir.geometry.grid: occupancy grids, world ↔ cell, costmap inflation, planner costs."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from boir.errors import MapError, ParameterError
from boir.geometry.grid import (
    ERL_COSTMAP,
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    NO_INFORMATION,
    CostmapParams,
    OccupancyGrid,
    inflate,
    planner_costs,
)


def test_row_zero_is_the_lowest_y_row() -> None:
    # nav_msgs/OccupancyGrid: data row-major from the lower-left cell
    grid = OccupancyGrid.from_flat([100, 0, 0, 0, 0, -1], width=3, height=2, resolution_m=1.0)
    assert grid.occupancy[0, 0] == 100
    assert grid.world_to_cell(0.5, 0.5) == (0, 0)
    assert grid.occupied[grid.world_to_cell(0.5, 0.5)]
    assert grid.unknown[grid.world_to_cell(2.5, 1.5)]
    assert grid.to_flat() == [100, 0, 0, 0, 0, -1]


def test_masks() -> None:
    grid = OccupancyGrid(np.array([[0, 64, 65, 100, -1]], dtype=np.int8), resolution_m=0.1)
    assert grid.occupied.tolist() == [[False, False, True, True, False]]
    assert grid.traversable.tolist() == [[True, True, False, False, False]]
    assert grid.unknown.tolist() == [[False, False, False, False, True]]
    assert grid.traversable_mask(50).tolist() == [[True, False, False, False, False]]


def test_world_to_cell_and_back() -> None:
    grid = OccupancyGrid(np.zeros((4, 5), dtype=np.int8), 0.25, origin_x_m=-1.0, origin_y_m=3.0)
    assert grid.world_to_cell(-1.0, 3.0) == (0, 0)
    assert grid.world_to_cell(-0.01, 3.99) == (3, 3)
    assert grid.world_to_cell(-1.01, 3.0) == (0, -1)
    assert not grid.contains(-1.01, 3.0)
    assert grid.contains(0.2, 3.9)
    assert grid.cell_center(0, 0) == pytest.approx((-0.875, 3.125))
    rows, cols = grid.world_to_cells([-1.0, 0.2], [3.0, 3.9])
    assert rows.tolist() == [0, 3]
    assert cols.tolist() == [0, 4]
    assert grid.extent_m == pytest.approx((-1.0, 0.25, 3.0, 4.0))


@given(
    row=st.integers(0, 199),
    col=st.integers(0, 299),
    res=st.sampled_from([0.025, 0.05, 0.1, 0.3, 1.0]),
    ox=st.floats(-100, 100),
    oy=st.floats(-100, 100),
)
def test_cell_round_trip(row: int, col: int, res: float, ox: float, oy: float) -> None:
    grid = OccupancyGrid(np.zeros((200, 300), dtype=np.int8), res, ox, oy)
    x, y = grid.cell_center(row, col)
    assert grid.world_to_cell(x, y) == (row, col)


@given(fx=st.floats(0, 1, exclude_max=True), fy=st.floats(0, 1, exclude_max=True))
def test_point_round_trip(fx: float, fy: float) -> None:
    grid = OccupancyGrid(np.zeros((20, 30), dtype=np.int8), 0.05, -0.7, 2.3)
    x = -0.7 + fx * 30 * 0.05
    y = 2.3 + fy * 20 * 0.05
    row, col = grid.world_to_cell(x, y)
    assert grid.contains_cell(row, col) or min(fx, fy) < 1e-12 or max(fx, fy) > 1 - 1e-12
    cx, cy = grid.cell_center(row, col)
    assert abs(cx - x) <= 0.025 + 1e-9
    assert abs(cy - y) <= 0.025 + 1e-9


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"occupancy": [[0, 101]], "resolution_m": 1.0}, "0..100"),
        ({"occupancy": [[0, -2]], "resolution_m": 1.0}, "0..100"),
        ({"occupancy": [0, 1], "resolution_m": 1.0}, "2-d"),
        ({"occupancy": np.zeros((0, 3)), "resolution_m": 1.0}, "non-empty"),
        ({"occupancy": [[0.5]], "resolution_m": 1.0}, "integers"),
        ({"occupancy": [[0]], "resolution_m": 0.0}, "resolution_m"),
        ({"occupancy": [[0]], "resolution_m": float("nan")}, "resolution_m"),
        ({"occupancy": [[0]], "resolution_m": 1.0, "origin_x_m": float("inf")}, "origin_x_m"),
        ({"occupancy": [[0]], "resolution_m": 1.0, "origin_yaw_rad": 0.1}, "yaw"),
    ],
)
def test_bad_grids(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(MapError, match=match):
        OccupancyGrid(**kwargs)  # type: ignore[arg-type]


def test_from_flat_errors() -> None:
    with pytest.raises(MapError, match="width × height"):
        OccupancyGrid.from_flat([0, 0, 0], width=2, height=2, resolution_m=1.0)
    with pytest.raises(MapError, match="positive"):
        OccupancyGrid.from_flat([], width=0, height=2, resolution_m=1.0)


def test_grid_is_immutable() -> None:
    data = np.zeros((2, 2), dtype=np.int8)
    grid = OccupancyGrid(data, 1.0)
    data[0, 0] = 100
    assert grid.occupancy[0, 0] == 0
    with pytest.raises(ValueError, match="read-only"):
        grid.occupancy[0, 0] = 1


def test_inflation_matches_costmap_2d_formula() -> None:
    occ = np.zeros((41, 41), dtype=np.int8)
    occ[20, 20] = 100
    grid = OccupancyGrid(occ, 0.05)
    p = CostmapParams(inscribed_radius=0.3, inflation_radius=0.8, cost_scaling_factor=5.0)
    costs = inflate(grid, p)
    assert costs.dtype == np.uint8
    assert costs[20, 20] == LETHAL_OBSTACLE
    rows, cols = np.indices(occ.shape)
    d = np.hypot(rows - 20, cols - 20) * 0.05
    inscribed = (d > 0) & (d <= 0.3)
    assert (costs[inscribed] == INSCRIBED_INFLATED_OBSTACLE).all()
    band = (d > 0.3) & (d <= 0.8 - 1e-9)
    expected = np.floor(252 * np.exp(-5.0 * (d[band] - 0.3)))
    assert np.array_equal(costs[band], expected.astype(np.uint8))
    assert (costs[d > 0.8 + 1e-9] == 0).all()
    # monotone non-increasing with the distance
    along = costs[20, 20:]
    assert (np.diff(along.astype(int)) <= 0).all()


def test_inflation_keeps_unknown_and_no_obstacles() -> None:
    grid = OccupancyGrid(np.array([[-1, 0, 0, 0, 0, 0, 100]], dtype=np.int8), 0.1)
    costs = inflate(grid, CostmapParams(inscribed_radius=0.15, inflation_radius=0.3))
    assert costs[0, 0] == NO_INFORMATION
    assert costs[0, 6] == LETHAL_OBSTACLE
    assert costs[0, 5] == INSCRIBED_INFLATED_OBSTACLE
    empty = inflate(OccupancyGrid(np.zeros((3, 3), dtype=np.int8), 0.1))
    assert (empty == 0).all()


def test_planner_costs_like_global_planner() -> None:
    costs = np.array([[0, 10, 67, 68, 251, 252, 253, 254, 255]], dtype=np.uint8)
    pc = planner_costs(costs, CostmapParams(), outline_map=False)
    assert pc[0, :5].tolist() == [50.0, 80.0, 251.0, 252.0, 252.0]
    assert np.isinf(pc[0, 5:]).all()
    unknown_ok = planner_costs(costs, CostmapParams(allow_unknown=True), outline_map=False)
    assert unknown_ok[0, 8] == 252.0
    outlined = planner_costs(np.zeros((4, 4), dtype=np.uint8))
    assert np.isinf(outlined[0]).all()
    assert np.isinf(outlined[:, -1]).all()
    assert outlined[1:3, 1:3].tolist() == [[50.0, 50.0], [50.0, 50.0]]
    with pytest.raises(ParameterError):
        planner_costs(np.zeros((2, 2)))  # type: ignore[arg-type]


def test_erl_preset() -> None:
    assert ERL_COSTMAP.inscribed_radius == 0.35
    assert ERL_COSTMAP.inflation_radius == 1.3
    assert ERL_COSTMAP.cost_scaling_factor == 9.0
    assert ERL_COSTMAP.neutral_cost == 50.0
    assert ERL_COSTMAP.cost_factor == 3.0
    assert ERL_COSTMAP.allow_unknown is False
    assert ERL_COSTMAP.key() != CostmapParams().key()


@pytest.mark.parametrize(
    "kwargs",
    [
        {"inscribed_radius": -0.1},
        {"inscribed_radius": 1.0, "inflation_radius": 0.5},
        {"cost_scaling_factor": float("nan")},
        {"neutral_cost": 0.0},
        {"neutral_cost": 300.0},
        {"lethal_cost_threshold": 0},
        {"lethal_cost": 1},
        {"lethal_cost_threshold": 1.5},
        {"allow_unknown": "yes"},
    ],
)
def test_bad_costmap_params(kwargs: dict[str, object]) -> None:
    with pytest.raises(ParameterError):
        CostmapParams(**kwargs)  # type: ignore[arg-type]


def test_costmap_names_are_one_table() -> None:
    from boir.geometry.grid import COSTMAPS, costmap_named

    assert costmap_named("erl") is ERL_COSTMAP
    assert costmap_named("ros") == CostmapParams()
    assert sorted(COSTMAPS) == ["erl", "ros"]
    with pytest.raises(ParameterError, match=r"--costmap 'fast': expected one of erl, ros"):
        costmap_named("fast", "--costmap")
