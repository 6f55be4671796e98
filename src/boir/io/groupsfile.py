"""Groups CSV: the cross-validation group of each trial (``boir fit --groups``).

One row per trial; ``boir fit`` then holds out one group at a time::

    scenario,trial,group
    1,1,early
    1,2,late

Examples
--------
>>> import tempfile, pathlib
>>> path = pathlib.Path(tempfile.mkdtemp()) / "groups.csv"
>>> _ = write_groups_csv(path, {("1", 1): "early", ("1", 2): "late"})
>>> read_groups_csv(path)
{('1', 1): 'early', ('1', 2): 'late'}
"""

from __future__ import annotations

import csv
from collections.abc import Mapping
from pathlib import Path

from boir.errors import DataError, short_repr
from boir.io.files import read_csv_rows

__all__ = ["GROUPS_COLUMNS", "read_groups_csv", "write_groups_csv"]

#: The columns of a groups CSV (others are ignored).
GROUPS_COLUMNS = ("scenario", "trial", "group")


def read_groups_csv(path: Path | str) -> dict[tuple[str, int], str]:
    """``(scenario, trial) -> group`` from a CSV with columns ``scenario,trial,group``.

    Only a regular file within :data:`boir.io.files.MAX_INPUT_FILE_BYTES` is read (never a
    device such as ``/dev/zero``); a UTF-8 byte-order mark is allowed.

    Raises
    ------
    DataError
        Naming the file (and line) of an unreadable file, a missing column, a bad trial
        number, an empty group or a trial given twice.
    """
    path = Path(path)
    rows = read_csv_rows(
        path, GROUPS_COLUMNS, error=DataError, what="groups file", encoding="utf-8-sig"
    )
    out: dict[tuple[str, int], str] = {}
    for line, row in enumerate(rows, start=2):
        try:
            key = ((row["scenario"] or "").strip(), int(row["trial"] or ""))
        except ValueError:
            raise DataError(
                f"{path}, line {line}: trial: expected an integer, got {short_repr(row['trial'])}"
            ) from None
        group = (row["group"] or "").strip()
        if not group:
            raise DataError(f"{path}, line {line}: group: expected a name, got nothing")
        if key in out:
            raise DataError(f"{path}, line {line}: scenario {key[0]} trial {key[1]} appears twice")
        out[key] = group
    return out


def write_groups_csv(path: Path, groups: Mapping[tuple[str, int], str]) -> Path:
    """Write ``(scenario, trial) -> group`` as a groups CSV; returns ``path``."""
    with path.open("w", encoding="utf-8", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(GROUPS_COLUMNS)
        for (scenario, trial), group in groups.items():
            writer.writerow([scenario, trial, group])
    return path
