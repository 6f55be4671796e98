"""``sweep.csv``: the scores of every setting of a parameter sweep (``boir sweep``).

One row per setting, scenario and method; the swept parameters have a column each, between
``setting`` and ``scenario``, and numbers are written with Python's shortest round-trip
representation::

    setting,angle_rate,switch_probability,scenario,method,n_trials,accuracy,logloss,earliness

Examples
--------
>>> import tempfile, pathlib
>>> from types import SimpleNamespace
>>> path = pathlib.Path(tempfile.mkdtemp()) / "sweep.csv"
>>> row = SimpleNamespace(setting=0, point={"angle_rate": 0.02}, scenario="1", method="BOIR",
...                       n_trials=3, accuracy=80.0, logloss=0.3, earliness=0.4)
>>> names, rows = read_sweep_csv(write_sweep_csv(path, ["angle_rate"], [row]))
>>> names, rows[0]["point"], rows[0]["logloss"]
(['angle_rate'], {'angle_rate': 0.02}, 0.3)
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from boir.errors import DataError
from boir.io.files import Columns, read_regular_text, read_typed_csv
from boir.io.fitfiles import SCORE_COLUMNS

__all__ = ["SWEEP_SCORE_COLUMNS", "read_sweep_csv", "write_sweep_csv"]

#: The columns after the swept parameters', and their types.
SWEEP_SCORE_COLUMNS: Columns = (("scenario", str), ("method", str), *SCORE_COLUMNS)


def write_sweep_csv(path: Path, names: Sequence[str], rows: Iterable[Any]) -> Path:
    """``sweep.csv`` for ``rows`` (records with ``setting``, ``point`` — the swept values by
    name — and the score columns), the parameters ``names`` in that order; returns ``path``."""
    with path.open("w", encoding="utf-8", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(["setting", *names, *(name for name, _ in SWEEP_SCORE_COLUMNS)])
        for r in rows:
            writer.writerow(
                [
                    r.setting,
                    *(repr(r.point[n]) for n in names),
                    r.scenario,
                    r.method,
                    r.n_trials,
                    repr(r.accuracy),
                    repr(r.logloss),
                    repr(r.earliness),
                ]
            )
    return path


def read_sweep_csv(path: Path | str) -> tuple[list[str], list[dict[str, Any]]]:
    """The swept parameters' names and the rows of a ``sweep.csv``.

    Each row is a dict of the score columns, ``setting`` and ``point`` (name -> value).

    Raises
    ------
    DataError
        The file is not a regular file within the size limit, its header is not
        ``setting,NAME...,scenario,method,n_trials,accuracy,logloss,earliness``, or a field
        is not of its column's type (naming the file, line and column).
    """
    path = Path(path)
    text = read_regular_text(path, error=DataError, what="sweep file")
    try:
        header = next(csv.reader(io.StringIO(text, newline="")), [])
    except csv.Error as err:
        raise DataError(f"{path}: cannot read ({err})") from err
    scores = [name for name, _ in SWEEP_SCORE_COLUMNS]
    names = header[1 : len(header) - len(scores)]
    if header[:1] != ["setting"] or header[len(names) + 1 :] != scores:
        raise DataError(
            f"{path}: header {','.join(header)[:200]!r}: expected "
            f"setting,NAME...,{','.join(scores)}"
        )
    if len(set(names)) != len(names) or set(names) & {"setting", *scores}:
        raise DataError(f"{path}: header names a swept parameter twice or like a score column")
    columns = [("setting", int), *((n, float) for n in names), *SWEEP_SCORE_COLUMNS]
    rows = read_typed_csv(path, columns, error=DataError, what="sweep file")
    out = []
    for row in rows:
        point = {n: row.pop(n) for n in names}
        out.append({**row, "point": point})
    return names, out
