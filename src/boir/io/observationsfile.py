"""``observations.csv`` of ``boir replay``: what each recorded pose observes of every goal.

One row per step and goal (goals numbered from 1), the unsigned bearing in degrees, the path
length (``inf`` where the goal cannot be reached) and the straight-line distance in metres,
each with Python's shortest round-trip representation::

    scenario,trial,step,goal,angle_deg,path_m,euclid_m

Examples
--------
>>> import tempfile, pathlib
>>> import numpy as np
>>> from boir.trial import Observations
>>> obs = Observations(angle_deg=np.array([[10.0, 90.0]]), path_m=np.array([[2.0, np.inf]]),
...                    euclid_m=np.array([[2.0, 5.0]]))
>>> path = pathlib.Path(tempfile.mkdtemp()) / "observations.csv"
>>> _ = write_observations_csv(path, [("1", 4, obs)])
>>> back = read_observations_csv(path)
>>> back[("1", 4)].path_m.tolist()
[[2.0, inf]]
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from boir.errors import DataError
from boir.io.files import Columns, read_typed_csv
from boir.trial import Observations

__all__ = ["OBSERVATIONS_COLUMNS", "read_observations_csv", "write_observations_csv"]

#: The columns of ``observations.csv`` and their types, in order.
OBSERVATIONS_COLUMNS: Columns = (
    ("scenario", str),
    ("trial", int),
    ("step", int),
    ("goal", int),
    ("angle_deg", float),
    ("path_m", float),
    ("euclid_m", float),
)


def write_observations_csv(path: Path, trials: Iterable[tuple[str, int, Observations]]) -> Path:
    """Write ``(scenario, trial, observations)`` of each trial; returns ``path``."""
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(name for name, _ in OBSERVATIONS_COLUMNS)
        for scenario, trial, obs in trials:
            n_steps, n_goals = obs.angle_deg.shape
            for step in range(n_steps):
                for goal in range(n_goals):
                    path_m = float(obs.path_m[step, goal])
                    writer.writerow(
                        [
                            scenario,
                            trial,
                            step,
                            goal + 1,
                            repr(float(obs.angle_deg[step, goal])),
                            "inf" if math.isinf(path_m) else repr(path_m),
                            repr(float(obs.euclid_m[step, goal])),
                        ]
                    )
    return path


def read_observations_csv(path: Path | str) -> dict[tuple[str, int], Observations]:
    """``(scenario, trial) -> Observations`` from an ``observations.csv``.

    Every trial must have one row for each step 0..n-1 and goal 1..k.

    Raises
    ------
    DataError
        The file is not a regular file within the size limit, a field is not of its
        column's type, a trial's rows do not cover its steps and goals exactly once, or the
        values are not observations (NaN, negative, an angle beyond 180°).
    """
    path = Path(path)
    rows = read_typed_csv(path, OBSERVATIONS_COLUMNS, error=DataError, what="observations file")
    by_trial: dict[tuple[str, int], list[dict[str, str | int | float]]] = {}
    for row in rows:
        by_trial.setdefault((str(row["scenario"]), int(row["trial"])), []).append(row)
    out: dict[tuple[str, int], Observations] = {}
    for key, mine in by_trial.items():
        steps = [int(r["step"]) for r in mine]
        goals = [int(r["goal"]) for r in mine]
        n_steps, n_goals = max(steps) + 1, max(goals)
        # Dense arrays only once the rows are known to fill them: never larger than the file.
        if min(steps) < 0 or min(goals) < 1 or n_steps * n_goals != len(mine):
            raise DataError(
                f"{path}: scenario {key[0]} trial {key[1]}: expected one row per step 0.. and "
                f"goal 1..; {len(mine)} rows for steps up to {max(steps)} and goals up to "
                f"{max(goals)}"
            )
        index = np.array([s * n_goals + g - 1 for s, g in zip(steps, goals, strict=True)])
        if len(np.unique(index)) != len(mine):
            raise DataError(f"{path}: scenario {key[0]} trial {key[1]}: a step and goal twice")
        arrays: dict[str, np.ndarray] = {}
        for name in ("angle_deg", "path_m", "euclid_m"):
            values = np.empty(len(mine))
            values[index] = [r[name] for r in mine]
            arrays[name] = values.reshape(n_steps, n_goals)
        try:
            out[key] = Observations(**arrays)
        except DataError as err:
            raise DataError(f"{path}: scenario {key[0]} trial {key[1]}: {err}") from None
    return out
