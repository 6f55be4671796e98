"""The arrival-order sweep that solves the path-length transport equation (boir.geometry.fields,
2.).

Hand-computed rows of the upwind scheme on tiny travel-time grids, the degenerate cases, and
the compiled form (numba) against the plain-Python form on real fields.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest

import boir
from boir.geometry.fields import FieldSolver, _length_sweep, _sweep_lengths
from boir.geometry.grid import CostmapParams, OccupancyGrid
from boir.trial import Goal


def _sweep(
    t: list[list[float]], h: float = 1.0, seeds: dict[int, float] | None = None
) -> npt.NDArray[np.float64]:
    grid = np.array(t, dtype=np.float64)
    out = np.full(grid.shape, np.inf, dtype=np.float32)
    for cell, length in (seeds or {}).items():
        out.ravel()[cell] = length
    order = np.argsort(grid, axis=None)
    n = int(np.count_nonzero(np.isfinite(grid)))
    _sweep_lengths(grid, order[:n], h, out)
    return out.astype(np.float64)


def test_first_then_second_order_along_a_row() -> None:
    # cell 1: first order from the seed (its minus side has no second cell): L = h + L0;
    # cell 2: T keeps decreasing two cells out, second order:
    # g = 1.5·1 − 2·0 + 0.5·(−1) = 1, L = (h·1 + 1·(2·L1 − 0.5·L0)) / 1.5 = (2 + 2·2 − 0.5·1) / 1.5
    got = _sweep([[-1.0, 0.0, 1.0, math.inf]], h=2.0, seeds={0: 1.0})
    assert got[0, 0] == 1.0  # a seed keeps its length
    assert got[0, 1] == pytest.approx(3.0)
    assert got[0, 2] == pytest.approx((2.0 + 2.0 * 3.0 - 0.5 * 1.0) / 1.5)
    assert np.isinf(got[0, 3])  # unreachable (T = inf): never swept


def test_two_axes_combine_as_the_gradient_norm() -> None:
    # (1, 1) has upwind neighbours on both axes, each first order with g = 1:
    # L = (h·√(1 + 1) + L(1,0) + L(0,1)) / 2; (0, 1) and (1, 0): g = 2 on one axis, L = h
    got = _sweep([[-1.0, 1.0], [1.0, 2.0]], h=0.5, seeds={0: 0.0})
    assert got[0, 1] == pytest.approx(0.5)
    assert got[1, 0] == pytest.approx(0.5)
    assert got[1, 1] == pytest.approx((0.5 * math.sqrt(2.0) + 0.5 + 0.5) / 2.0)


def test_a_cell_without_a_downhill_neighbour_and_its_downstream_are_inf() -> None:
    # T = 0 is not a seed (T < 0 marks them) and no neighbour is lower: no direction, no length
    got = _sweep([[0.0, 1.0, 2.0]])
    assert np.isinf(got).all()
    assert not np.isnan(got).any()


def test_ties_carry_no_weight() -> None:
    # (0, 1) and (1, 0) tie with (1, 1)'s other neighbour: only strictly smaller T is upwind
    got = _sweep([[-1.0, 1.0], [1.0, 1.0]], seeds={0: 0.0})
    assert got[1, 1] == np.inf  # both its neighbours tie with it: degenerate


def _field_inputs(solver: FieldSolver, goal: Goal) -> tuple[np.ndarray, np.ndarray, float]:
    """The travel time and arrival order the solver sweeps, from a solved field's geometry."""
    import skfmm

    g = solver.grid
    h = g.resolution_m
    xs = g.origin_x_m + (np.arange(g.cols) + 0.5) * h
    ys = g.origin_y_m + (np.arange(g.rows) + 0.5) * h
    dist = np.hypot(xs[None, :] - goal.x, ys[:, None] - goal.y)
    speed = np.ones(g.shape)
    np.divide(1.0, solver.cost, out=speed, where=solver.traversable)
    t = np.ma.filled(
        skfmm.travel_time(
            np.ma.MaskedArray(dist - 2 * h, mask=~solver.traversable), speed, dx=h, order=2
        ),
        np.inf,
    ).astype(np.float64)
    seeds = solver.traversable & (dist < 2 * h)
    t[seeds] = (dist[seeds] - 2 * h) * solver.cost[seeds]
    return t, dist, h


@pytest.mark.parametrize("seed", [0, 1])
def test_compiled_and_plain_python_forms_agree(seed: int) -> None:
    rng = np.random.default_rng(seed)
    occupancy = np.zeros((60, 80), dtype=np.int8)
    for _ in range(6):
        r, c = rng.integers(5, 50), rng.integers(5, 70)
        occupancy[r : r + rng.integers(2, 8), c : c + rng.integers(2, 8)] = 100
    grid = OccupancyGrid(occupancy, resolution_m=0.05)
    solver = FieldSolver(grid, CostmapParams(inscribed_radius=0.05, inflation_radius=0.3))
    goal = Goal("g", 0.52, 0.53)
    t, dist, h = _field_inputs(solver, goal)
    order = np.argsort(t, axis=None)[: int(np.count_nonzero(np.isfinite(t)))]
    plain = np.full(t.shape, np.inf, dtype=np.float32)
    seeds = t < 0
    plain[seeds] = dist[seeds]
    compiled = plain.copy()
    _sweep_lengths(t, order, h, plain)
    _length_sweep()(t, order, h, compiled)
    assert np.isfinite(plain).sum() > 0.5 * plain.size
    np.testing.assert_array_equal(np.isinf(plain), np.isinf(compiled))
    finite = np.isfinite(plain)
    np.testing.assert_allclose(compiled[finite], plain[finite], rtol=0, atol=1e-6)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a goal snapped out of the inflation: not the point
        solved = np.asarray(solver.solve(goal).length_m)
    np.testing.assert_allclose(solved[finite], compiled[finite], rtol=0, atol=1e-6)


def test_a_machine_without_a_writable_cache_folder_compiles_in_memory(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import numba

    real_njit = numba.njit
    calls: list[bool] = []

    def njit(*args: object, **options: object) -> object:
        if args:  # numba's own uses (@njit on a function) while it compiles
            return real_njit(*args, **options)
        calls.append(bool(options.get("cache")))
        if options.get("cache"):
            raise RuntimeError("cannot cache function: no locator available")
        return real_njit(**options)

    monkeypatch.setattr(numba, "njit", njit)
    _length_sweep.cache_clear()
    try:
        sweep = _length_sweep()
        t = np.array([[-1.0, 0.0, 1.0]])
        out = np.array([[1.0, np.inf, np.inf]], dtype=np.float32)
        sweep(t, np.argsort(t, axis=None), 2.0, out)
    finally:
        _length_sweep.cache_clear()  # the next caller compiles with the real numba again
    assert calls == [True, False]
    np.testing.assert_allclose(out, [[1.0, 3.0, (2.0 + 6.0 - 0.5) / 1.5]])


def test_fields_from_the_cache_never_import_numba(tmp_path: Path) -> None:
    # numba costs ~0.3 s and ~135 MB to import: a run whose fields are all cached skips it
    code = (
        "import sys, warnings, numpy as np\n"
        "from boir.geometry.fields import GoalFields\n"
        "from boir.geometry.grid import CostmapParams, OccupancyGrid\n"
        "from boir.io.fieldcache import FieldCache\n"
        "from boir.trial import Goal\n"
        "grid = OccupancyGrid(np.zeros((20, 30), dtype=np.int8), resolution_m=0.1)\n"
        "goals = [Goal('a', 0.55, 1.05), Goal('b', 2.45, 1.05)]\n"
        "params = CostmapParams(inscribed_radius=0.0, inflation_radius=0.0)\n"
        f"fields = GoalFields.build(grid, goals, params, cache=FieldCache({str(tmp_path)!r}))\n"
        "print(round(fields.path_m(1.55, 1.05)[0], 3), 'numba' in sys.modules)\n"
    )
    env = {**os.environ, "PYTHONPATH": str(Path(boir.__file__).resolve().parents[1])}
    first, second = (
        subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env
        ).stdout.split()
        for _ in range(2)
    )
    assert first == ["1.0", "True"]  # solved: compiled (or loaded from numba's cache)
    assert second == ["1.0", "False"]  # loaded from the field cache
