"""The path-length solver against its own output from before its memory rewrite.

``tests/data/field_reference.npz`` holds the ``"cost"`` fields that the solver of commit
09ee313 produced on five maps (written by ``tests/data/make_field_reference.py`` before the
solver was changed). The current solver must reproduce them to 1 mm, with the same unreachable
(``inf``) cells.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from boir.geometry.fields import FieldSolver
from boir.geometry.grid import CostmapParams, OccupancyGrid
from boir.trial import Goal

REFERENCE = Path(__file__).resolve().parents[1] / "data" / "field_reference.npz"
TOLERANCE_M = 1e-3


def _cases() -> list[tuple[str, int]]:
    with np.load(REFERENCE) as data:
        index = json.loads(str(data["index"]))
    return [(m["name"], k) for m in index["maps"] for k in range(len(m["goals"]))]


@pytest.fixture(scope="module")
def reference() -> dict[str, Any]:
    with np.load(REFERENCE) as data:
        arrays = {name: data[name] for name in data.files}
    index = json.loads(str(arrays.pop("index")))
    return {"maps": {m["name"]: m for m in index["maps"]}, "arrays": arrays}


@pytest.mark.parametrize(("name", "k"), _cases())
def test_solver_matches_the_reference_to_1_mm(reference: dict[str, Any], name: str, k: int) -> None:
    meta = reference["maps"][name]
    arrays = reference["arrays"]
    grid = OccupancyGrid(arrays[f"{name}/occupancy"], meta["resolution_m"])
    solver = FieldSolver(grid, CostmapParams(**meta["params"]))
    gx, gy = meta["goals"][k]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        got = np.asarray(solver.solve(Goal(f"g{k}", gx, gy)).length_m, dtype=np.float64)
    want = np.asarray(arrays[f"{name}/g{k}/length_m"], dtype=np.float64)
    cells_key = f"{name}/g{k}/cells"
    got = got.ravel()[arrays[cells_key]] if cells_key in arrays else got.ravel()
    want = want.ravel()
    assert np.isfinite(want).sum() > 0.5 * want.size  # the reference is not degenerate
    np.testing.assert_array_equal(np.isinf(got), np.isinf(want))
    finite = np.isfinite(want)
    error = np.abs(got[finite] - want[finite])
    assert error.max() <= TOLERANCE_M, f"{name}/g{k}: max error {error.max():.2e} m"


def test_reference_covers_unreachable_cells(reference: dict[str, Any]) -> None:
    """The rooms map's closed pocket is traversable but unreachable: inf in the reference."""
    length = reference["arrays"]["rooms/g0/length_m"]
    assert np.isinf(length[8:12, 56:62]).all()
