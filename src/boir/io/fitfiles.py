"""The files of a fit: ``cv.csv`` (scores on held-out folds) and ``fit.json`` (the record).

``boir fit`` writes both beside ``params.yaml``. ``cv.csv`` has one row per fold, scenario,
method and variant (the method's defaults and the fitted variant)::

    fold,held_out,scenario,method,variant,n_trials,accuracy,logloss,earliness

``fit.json`` is a JSON object: the objective and options (``weighting``, ``by``, ``starts``,
``seed``), the ``folds`` (name and held-out trial indices), every fit (``fits``: method,
scenario, fold, fitted ``values`` in the fit space, the method's ``params``, objectives, bounds
and starts) and the ``in_sample`` rows (``cv.csv``'s columns, on the trials of each fit).

The writers take any records with the named attributes (:class:`boir.fitting.cv.CVRow`,
:class:`boir.fitting.plan.MethodFit`, :class:`boir.fitting.plan.Fold`); the readers read
through :mod:`boir.io.files` (a regular file within a size limit) and check every field.

Examples
--------
>>> import tempfile, pathlib
>>> from types import SimpleNamespace
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> row = SimpleNamespace(fold="1", held_out="3 4", scenario="1", method="BOIR",
...                       variant="BOIR-fit", n_trials=2, accuracy=75.0, logloss=0.25,
...                       earliness=0.5)
>>> read_cv_csv(write_cv_csv(folder / "cv.csv", [row]))[0]["variant"]
'BOIR-fit'
>>> record = {"objective": "logloss", "folds": [{"name": "1", "held_out": [2, 3]}], "fits": []}
>>> read_fit_json(write_fit_json(folder / "fit.json", record))["folds"]
[{'name': '1', 'held_out': [2, 3]}]
"""

from __future__ import annotations

import csv
import dataclasses
import json
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from boir.errors import DataError, short_repr
from boir.io.files import Columns, read_regular_text, read_typed_csv

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

__all__ = [
    "CV_COLUMNS",
    "CV_HEADER",
    "MAX_FIT_RECORD_BYTES",
    "SCORE_COLUMNS",
    "fit_record",
    "read_cv_csv",
    "read_fit_json",
    "write_cv_csv",
    "write_fit_json",
]

#: The mean scores of some trials, the last columns of ``cv.csv`` and ``sweep.csv``.
SCORE_COLUMNS: Columns = (
    ("n_trials", int),
    ("accuracy", float),
    ("logloss", float),
    ("earliness", float),
)

#: The columns of ``cv.csv`` and their types, in order.
CV_COLUMNS: Columns = (
    ("fold", str),
    ("held_out", str),
    ("scenario", str),
    ("method", str),
    ("variant", str),
    *SCORE_COLUMNS,
)
#: The header row of ``cv.csv``.
CV_HEADER = tuple(name for name, _ in CV_COLUMNS)

#: A ``fit.json`` larger than this is not boir's (a fit of the paper's trials writes ~100 kB).
MAX_FIT_RECORD_BYTES = 64 * 1024 * 1024


class FoldLike(Protocol):
    """A cross-validation fold as ``fit.json`` records it."""

    @property
    def name(self) -> str: ...

    @property
    def held_out(self) -> Sequence[int]: ...


def write_cv_csv(path: Path, rows: Iterable[object]) -> Path:
    """``cv.csv``: one row per record, the columns of :data:`CV_HEADER` (its attributes)."""
    with path.open("w", encoding="utf-8", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(CV_HEADER)
        for r in rows:
            writer.writerow([getattr(r, k) for k in CV_HEADER])
    return path


def read_cv_csv(path: Path | str) -> list[dict[str, str | int | float]]:
    """The rows of a ``cv.csv`` as dicts, each field of its column's type.

    Raises
    ------
    DataError
        The file is not a regular file within the size limit, a column is missing or a field
        is not of its column's type (naming the file, line and column).
    """
    return read_typed_csv(Path(path), CV_COLUMNS, error=DataError, what="cv file")


def fit_record(
    fits: Sequence[DataclassInstance],
    folds: Sequence[FoldLike],
    *,
    weighting: str,
    by: str | None,
    starts: int,
    seed: int,
    in_sample: Sequence[DataclassInstance] = (),
) -> dict[str, Any]:
    """The content of ``fit.json`` for ``fits`` (dataclass records) on ``folds``."""
    return {
        "objective": "logloss (mean -log10 P(true goal))",
        "weighting": weighting,
        "by": by,
        "starts": starts,
        "seed": seed,
        "folds": [{"name": f.name, "held_out": list(f.held_out)} for f in folds],
        "fits": [dataclasses.asdict(f) for f in fits],
        "in_sample": [dataclasses.asdict(r) for r in in_sample],
    }


def write_fit_json(path: Path, record: Mapping[str, Any]) -> Path:
    """Write ``record`` (:func:`fit_record`) as indented JSON; returns ``path``."""
    path.write_text(json.dumps(record, indent=2) + "\n", "utf-8")
    return path


def _fail(path: Path, where: str, expected: str, value: object) -> DataError:
    return DataError(f"{path}: {where}: expected {expected}, got {short_repr(value)}")


def _number(value: object) -> bool:
    # JSON numbers (Python writes inf as Infinity), never booleans.
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _check_list(path: Path, record: Mapping[str, Any], key: str) -> list[dict[str, Any]]:
    items = record.get(key, [])
    if not isinstance(items, list) or not all(isinstance(i, dict) for i in items):
        raise _fail(path, key, "a list of objects", items)
    return items


def _check_fit(path: Path, where: str, fit: Mapping[str, Any]) -> None:
    for key in ("method", "scenario", "fold"):
        if not isinstance(fit.get(key), str):
            raise _fail(path, f"{where}.{key}", "text", fit.get(key))
    for key in ("values", "params"):
        values = fit.get(key)
        if not isinstance(values, dict) or not all(_number(v) for v in values.values()):
            raise _fail(path, f"{where}.{key}", "an object of numbers", values)
    for key in ("objective", "default_objective"):
        if key in fit and not _number(fit[key]):
            raise _fail(path, f"{where}.{key}", "a number", fit[key])


def read_fit_json(path: Path | str) -> dict[str, Any]:
    """A ``fit.json`` as a dict, its structure checked.

    Raises
    ------
    DataError
        The file is not a regular file of at most :data:`MAX_FIT_RECORD_BYTES`, not UTF-8
        JSON, or a field is not what ``boir fit`` writes (naming the field).
    """
    path = Path(path)
    text = read_regular_text(
        path, error=DataError, what="fit record", max_bytes=MAX_FIT_RECORD_BYTES
    )
    try:
        record = json.loads(text)
    except (ValueError, RecursionError) as err:
        raise DataError(f"{path}: not JSON ({' '.join(str(err).split())[:200]})") from None
    if not isinstance(record, dict):
        raise _fail(path, "the document", "a JSON object", record)
    if not isinstance(record.get("objective"), str):
        raise _fail(path, "objective", "text", record.get("objective"))
    for number, fold in enumerate(_check_list(path, record, "folds")):
        held_out = fold.get("held_out")
        if not isinstance(fold.get("name"), str):
            raise _fail(path, f"folds[{number}].name", "text", fold.get("name"))
        if not isinstance(held_out, list) or not all(
            isinstance(i, int) and not isinstance(i, bool) and i >= 0 for i in held_out
        ):
            raise _fail(path, f"folds[{number}].held_out", "a list of trial indices", held_out)
    for number, fit in enumerate(_check_list(path, record, "fits")):
        _check_fit(path, f"fits[{number}]", fit)
    for number, row in enumerate(_check_list(path, record, "in_sample")):
        for name, kind in CV_COLUMNS:
            value = row.get(name)
            valid = isinstance(value, str) if kind is str else _number(value)
            if kind is int:
                valid = valid and isinstance(value, int)
            if not valid:
                raise _fail(path, f"in_sample[{number}].{name}", kind.__name__, value)
    return record
