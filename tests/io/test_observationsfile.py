"""Replay's ``observations.csv``: every step and goal read back, unreachable goals included."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from boir.errors import DataError
from boir.io.observationsfile import read_observations_csv, write_observations_csv
from boir.trial import Observations


def _observations(n_steps: int = 3) -> Observations:
    rng = np.random.default_rng(5)
    euclid = rng.uniform(1.0, 9.0, (n_steps, 3))
    path = euclid * 1.25
    path[1, 2] = np.inf  # a goal cut off at one step
    return Observations(angle_deg=rng.uniform(0, 180, (n_steps, 3)), path_m=path, euclid_m=euclid)


def test_observations_read_back_bit_for_bit(tmp_path: Path) -> None:
    obs = _observations()
    path = write_observations_csv(tmp_path / "observations.csv", [("1", 2, obs), ("b", 1, obs)])
    back = read_observations_csv(path)
    assert list(back) == [("1", 2), ("b", 1)]
    for name in ("angle_deg", "path_m", "euclid_m"):
        assert np.array_equal(getattr(back[("b", 1)], name), getattr(obs, name))


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda lines: lines[:-1], "expected one row per step 0.. and goal 1..; 8 rows"),
        (lambda lines: [*lines[:-1], lines[1]], "a step and goal twice"),
        (lambda lines: [lines[0], lines[1].replace("1,2,0,", "1,2,-1,"), *lines[2:]], "step"),
        (lambda lines: [*lines, "1,2,0,1,200.0,1.0,1.0"], "rows for steps up to"),
    ],
)
def test_observations_that_do_not_fill_a_trial(tmp_path: Path, edit: object, message: str) -> None:
    path = write_observations_csv(tmp_path / "observations.csv", [("1", 2, _observations(3))])
    lines = path.read_text("utf-8").splitlines()
    path.write_text("\n".join(edit(lines)) + "\n", "utf-8")  # type: ignore[operator]
    with pytest.raises(DataError, match=message):
        read_observations_csv(path)


def test_observations_that_are_not_observations(tmp_path: Path) -> None:
    path = write_observations_csv(tmp_path / "observations.csv", [("1", 2, _observations())])
    lines = path.read_text("utf-8").splitlines()
    cells = lines[1].split(",")
    cells[4] = "200.0"  # an unsigned bearing beyond 180 degrees
    path.write_text("\n".join([lines[0], ",".join(cells), *lines[2:]]) + "\n", "utf-8")
    with pytest.raises(DataError, match=r"scenario 1 trial 2: .*angle"):
        read_observations_csv(path)
