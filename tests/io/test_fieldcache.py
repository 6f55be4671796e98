"""Tests of boir.io.fieldcache: the on-disk store of solved path-length fields."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from boir.errors import ParameterError
from boir.geometry.fields import FieldSolver
from boir.geometry.grid import CostmapParams, OccupancyGrid
from boir.io.fieldcache import FieldCache
from boir.trial import Goal

NONE = CostmapParams(inscribed_radius=0, inflation_radius=0)


def test_store_and_load_round_trip(tmp_path: Path) -> None:
    cache = FieldCache(tmp_path / "new" / "folder")  # created
    field = np.arange(6, dtype=np.float32).reshape(2, 3)
    cache.save("ab12", field)
    assert cache.path("ab12").name == "field-ab12.npz"
    np.testing.assert_array_equal(cache.load("ab12", (2, 3)), field)
    assert cache.load("ab12", (3, 2)) is None  # another shape is not trusted
    assert cache.load("cd34", (2, 3)) is None  # absent
    assert list(cache.folder.glob("*.tmp*")) == []  # nothing half-written left behind
    with pytest.raises(ParameterError, match="expected hex digits"):
        cache.path("../escape")


def test_solver_keys_differ_by_goal_and_parameters() -> None:
    grid = OccupancyGrid(np.zeros((8, 8), dtype=np.int8), resolution_m=0.25)
    a, b = Goal("a", 0.6, 0.6), Goal("b", 1.1, 0.6)
    solver = FieldSolver(grid, NONE)
    keys = {
        solver.cache_key(a),
        solver.cache_key(b),
        FieldSolver(grid, NONE, metric="geodesic").cache_key(a),
        FieldSolver(grid, CostmapParams()).cache_key(a),
    }
    assert len(keys) == 4
    assert solver.cache_key(a) == FieldSolver(grid, NONE).cache_key(a)  # stable across solvers


def test_solver_uses_any_store_without_touching_files() -> None:
    # The core talks to a FieldStore; here one in memory.
    class Memory:
        def __init__(self) -> None:
            self.saved: dict[str, np.ndarray] = {}

        def load(self, key: str, shape: tuple[int, int]) -> np.ndarray | None:
            return self.saved.get(key)

        def save(self, key: str, length_m: np.ndarray) -> None:
            self.saved[key] = length_m

    grid = OccupancyGrid(np.zeros((8, 8), dtype=np.int8), resolution_m=0.25)
    store = Memory()
    goal = Goal("a", 0.6, 0.6)
    first = FieldSolver(grid, NONE, cache=store).solve(goal)
    assert list(store.saved) == [FieldSolver(grid, NONE).cache_key(goal)]
    store.saved[next(iter(store.saved))] = np.full((8, 8), 7.0, dtype=np.float32)
    again = FieldSolver(grid, NONE, cache=store).solve(goal)
    assert float(again.length_m[0, 0]) == 7.0  # came from the store
    assert float(first.length_m[0, 0]) != 7.0


def test_other_arrays_round_trip(tmp_path: Path) -> None:
    cache = FieldCache(tmp_path)
    arrays: dict[str, np.ndarray] = {"a": np.arange(4, dtype=np.int32), "b": np.eye(2)}
    cache.save_arrays("routes", "ab12", arrays)
    loaded = cache.load_arrays("routes", "ab12")
    assert loaded is not None
    assert sorted(loaded) == ["a", "b"]
    np.testing.assert_array_equal(loaded["a"], arrays["a"])
    assert loaded["a"].dtype == np.int32
    assert cache.load_arrays("routes", "cd34") is None
    assert cache.load("ab12", (2, 2)) is None  # not a field
    (tmp_path / "routes-ab12.npz").write_bytes(b"not a zip")
    assert cache.load_arrays("routes", "ab12") is None  # unreadable: absent
    for kind in ("field", "../x", "Routes"):
        with pytest.raises(ParameterError, match="cache kind"):
            cache.save_arrays(kind, "ab12", arrays)


def test_route_tables_come_from_the_cache_the_second_time(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from boir.sim import routes

    occupancy = np.zeros((20, 30), dtype=np.int8)
    occupancy[5:15, 14] = 100  # a wall: the routes bend round it
    grid = OccupancyGrid(occupancy, resolution_m=0.1)
    solver = FieldSolver(grid, NONE)
    fields = [solver.solve(Goal("a", 2.75, 1.05)), solver.solve(Goal("b", 0.35, 0.45))]
    sources = [(f.source_x_m, f.source_y_m) for f in fields]
    fresh = routes.RouteFollower(solver.traversable, fields, sources, 1.0)
    cache = FieldCache(tmp_path)
    first = routes.RouteFollower(solver.traversable, fields, sources, 1.0, store=cache)
    assert len(list(tmp_path.glob("routes-*.npz"))) == 1

    def no_descent(*_args: object) -> np.ndarray:
        raise AssertionError("the descent tables were computed although they are cached")

    monkeypatch.setattr(routes, "descent_pointers", no_descent)
    second = routes.RouteFollower(solver.traversable, fields, sources, 1.0, store=cache)
    for built in (first, second):
        for mine, theirs in zip(built._lookahead, fresh._lookahead, strict=True):
            for a, b in zip(mine, theirs, strict=True):
                np.testing.assert_array_equal(a, b)
        assert [list(r) for r in built._clear_sq] == [list(r) for r in fresh._clear_sq]
    # Another field on the same cells is another key; a table of the wrong size is not used.
    other = [fields[1], fields[0]]
    assert routes.routes_key(solver.traversable, other, 0.1) != routes.routes_key(
        solver.traversable, fields, 0.1
    )
    key = routes.routes_key(solver.traversable, fields, 0.1)
    cache.save_arrays("routes", key, {"clearance_sq": np.zeros((2, 2))})
    with pytest.raises(AssertionError, match="computed"):
        routes.RouteFollower(solver.traversable, fields, sources, 1.0, store=cache)
