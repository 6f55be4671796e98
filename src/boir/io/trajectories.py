"""Pose tables: ``scenario,trial,step,t,x,y,yaw`` CSV files, one row per recorded step.

This is the format of the reconstructed poses of the BOIR experiment
(``../shared/erl/trajectories/scenario{S}.csv``): ``step`` counts from 0 within a trial, ``t``
is seconds since the trial's first step, ``x``, ``y`` are metres in the map frame and ``yaw``
is radians, counter-clockwise from the map's x axis. Extra columns are ignored.

Examples
--------
>>> import tempfile, pathlib
>>> rows = ["scenario,trial,step,t,x,y,yaw", "1,1,0,0.0,1.0,2.0,0.5", "1,1,1,0.6,1.2,2.0,0.5"]
>>> path = pathlib.Path(tempfile.mkdtemp()) / "poses.csv"
>>> _ = path.write_text("\\n".join(rows) + "\\n")
>>> (table,) = read_trajectory_csv(path)
>>> table.scenario, table.trial, table.poses.shape
('1', 1, (2, 3))
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from boir.errors import TrajectoryError, short_repr
from boir.io.files import parse_finite, read_csv_rows
from boir.trial import FloatArray

__all__ = ["TRAJECTORY_COLUMNS", "TrajectoryTable", "read_trajectory_csv"]

TRAJECTORY_COLUMNS = ("scenario", "trial", "step", "t", "x", "y", "yaw")


@dataclass(frozen=True)
class TrajectoryTable:
    """The poses of one trial.

    Attributes
    ----------
    scenario : str
    trial : int
    time_s : ndarray, shape (T,)
        Seconds since the trial's first step, non-decreasing.
    poses : ndarray, shape (T, 3)
        ``x_m, y_m, yaw_rad`` per step.
    source : str
        The file it was read from, for messages.
    """

    scenario: str
    trial: int
    time_s: FloatArray
    poses: FloatArray
    source: str = ""


def _pose_value(path: Path, line: int, column: str, text: str | None) -> float:
    """One of a pose row's t, x, y, yaw: a finite number, or TrajectoryError naming the cell."""
    return parse_finite(
        text,
        bad=lambda: TrajectoryError(
            f"{path}, line {line}, column {column}: expected a number, got {short_repr(text)}"
        ),
        not_finite=lambda: TrajectoryError(
            f"{path}, line {line}, column {column}: {short_repr(text)} is not a finite number"
        ),
    )


def read_trajectory_csv(path: Path | str, *, scenario_names: bool = False) -> list[TrajectoryTable]:
    """Read a pose table; one :class:`TrajectoryTable` per (scenario, trial), in file order.

    ``scenario_names`` accepts scenarios named by any text, as boir's own ``steps.csv`` has
    them (``"custom"``); otherwise scenarios are numbers, as in the authors' tables.

    Raises TrajectoryError naming the file, line and column for a missing file or column, a
    non-numeric or non-finite value, steps out of order, or time going backwards.
    """
    path = Path(path)
    rows = read_csv_rows(path, TRAJECTORY_COLUMNS, error=TrajectoryError, what="trajectory file")
    if not rows:
        raise TrajectoryError(f"{path}: no rows")
    groups: dict[tuple[str, int], list[tuple[int, list[float]]]] = {}
    for line, row in enumerate(rows, start=2):
        try:
            # Numbered scenarios as the authors' ("01" is "1"); boir's steps.csv may hold
            # any name ("custom").
            name = (row["scenario"] or "").strip()
            if not (name.isdigit() or (scenario_names and name)):
                raise ValueError("not a scenario number")
            key = (str(int(name)) if name.isdigit() else name, int(row["trial"]))
            step = int(row["step"])
        except (TypeError, ValueError) as err:
            raise TrajectoryError(
                f"{path}, line {line}: scenario, trial and step must be integers, got "
                f"{short_repr(row.get('scenario'))}, {short_repr(row.get('trial'))}, "
                f"{short_repr(row.get('step'))}"
            ) from err
        values = [_pose_value(path, line, c, row.get(c)) for c in ("t", "x", "y", "yaw")]
        groups.setdefault(key, []).append((step, values))
    out = []
    for (scenario, trial), items in groups.items():
        steps = [s for s, _ in items]
        if steps != list(range(len(steps))):
            raise TrajectoryError(
                f"{path}: scenario {scenario} trial {trial}: steps must run 0, 1, 2, ... in "
                f"order, got {steps[:5]}..."
            )
        data = np.array([v for _, v in items], dtype=np.float64)
        time_s = data[:, 0]
        back = np.flatnonzero(np.diff(time_s) < 0)
        if back.size:
            raise TrajectoryError(
                f"{path}: scenario {scenario} trial {trial}: time goes backwards at step "
                f"{int(back[0]) + 1} ({time_s[back[0]]} s -> {time_s[back[0] + 1]} s)"
            )
        out.append(TrajectoryTable(scenario, trial, time_s, data[:, 1:4].copy(), str(path)))
    return out
