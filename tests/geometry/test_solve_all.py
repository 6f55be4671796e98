"""FieldSolver.solve_all in threads: the process's warning filters are left as they were."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import pytest

from boir.geometry.fields import FieldSolver
from boir.geometry.grid import CostmapParams, OccupancyGrid
from boir.trial import Goal


def _room() -> OccupancyGrid:
    occ = np.zeros((40, 40), dtype=np.int8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 100
    occ[20, :25] = 100  # a wall, so the fields are not trivial
    return OccupancyGrid(occ, resolution_m=0.1)


GOALS = (Goal("a", 0.55, 0.55), Goal("b", 3.45, 3.45), Goal("c", 0.55, 3.45))


def test_a_threaded_solve_leaves_the_warning_filters_of_the_process_alone(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    solver = FieldSolver(_room())
    seen: list[list[Any]] = []
    solve_length = FieldSolver._solve_length

    def watched(self: FieldSolver, goal: Goal, **kwargs: Any) -> Any:
        seen.append(list(warnings.filters))
        warnings.warn(f"meanwhile, about {goal.name}", UserWarning, stacklevel=1)
        return solve_length(self, goal, **kwargs)

    monkeypatch.setattr(FieldSolver, "_solve_length", watched)
    with warnings.catch_warnings(record=True) as issued:
        warnings.simplefilter("always")
        before = list(warnings.filters)
        fields = solver.solve_all(list(GOALS), workers=2)
        after = list(warnings.filters)
    assert [f.goal.name for f in fields] == ["a", "b", "c"]
    assert seen == [before] * 3  # the solving threads saw the filters everybody else sees
    assert after == before
    # so a warning issued by any thread meanwhile is not swallowed
    assert sorted(str(w.message) for w in issued) == [
        "meanwhile, about a",
        "meanwhile, about b",
        "meanwhile, about c",
    ]


def test_a_snapped_goal_is_warned_of_once_by_a_threaded_solve() -> None:
    params = CostmapParams(inscribed_radius=0.15, inflation_radius=0.5, cost_scaling_factor=5.0)
    solver = FieldSolver(_room(), params)
    near = Goal("near", 0.15, 0.15)  # inside the walls' inscribed radius: snapped
    with pytest.warns(UserWarning, match="'near'.*moved") as issued:
        fields = solver.solve_all([near, *GOALS[1:]], workers=2)
    assert len([w for w in issued if "moved" in str(w.message)]) == 1
    assert fields[0].snap_m > 0
