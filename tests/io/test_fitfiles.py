"""``cv.csv`` and ``fit.json``: what ``boir fit`` writes reads back, field for field."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from boir.errors import DataError
from boir.fitting.cv import CVRow
from boir.fitting.plan import Fold
from boir.io.fitfiles import (
    CV_HEADER,
    fit_record,
    read_cv_csv,
    read_fit_json,
    write_cv_csv,
    write_fit_json,
)


def _rows() -> list[CVRow]:
    return [
        CVRow("1", "0 2", "x", "BOIR", "BOIR", 2, 75.0, 0.3125, 0.5),
        CVRow("1", "0 2", "x", "BOIR", "BOIR-fit", 2, 80.5, math.inf, 0.25),
    ]


def test_cv_csv_reads_back_every_field(tmp_path: Path) -> None:
    path = write_cv_csv(tmp_path / "cv.csv", _rows())
    assert path.read_text("utf-8").splitlines()[0] == ",".join(CV_HEADER)
    assert read_cv_csv(path) == [{k: getattr(r, k) for k in CV_HEADER} for r in _rows()]


def test_cv_csv_refuses_a_field_of_the_wrong_type(tmp_path: Path) -> None:
    path = write_cv_csv(tmp_path / "cv.csv", _rows())
    path.write_text(path.read_text("utf-8").replace(",2,", ",two,", 1), "utf-8")
    with pytest.raises(DataError, match=r"cv.csv, line 2, column n_trials: expected an integer"):
        read_cv_csv(path)


def test_fit_json_reads_back_the_record(tmp_path: Path) -> None:
    record = fit_record(
        [], [Fold("a", (0, 3))], weighting="trial", by="scenario", starts=2, seed=7,
        in_sample=_rows(),
    )  # fmt: skip
    back = read_fit_json(write_fit_json(tmp_path / "fit.json", record))
    assert back["folds"] == [{"name": "a", "held_out": [0, 3]}]
    assert (back["weighting"], back["by"], back["starts"], back["seed"]) == (
        "trial",
        "scenario",
        2,
        7,
    )
    assert back["in_sample"][1]["logloss"] == math.inf


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"folds": [{"name": "a", "held_out": [-1]}]}, r"folds\[0\].held_out: expected a list"),
        (
            {
                "fits": [
                    {
                        "method": "BOIR",
                        "scenario": "*",
                        "fold": "all",
                        "values": {"a": "x"},
                        "params": {},
                    }
                ]
            },
            r"fits\[0\].values: expected an object of numbers",
        ),
        ({"in_sample": [{"fold": 1}]}, r"in_sample\[0\].fold: expected str"),
        ({"objective": None}, "objective: expected text"),
    ],
)
def test_fit_json_names_the_field_it_refuses(
    tmp_path: Path, change: dict[str, object], message: str
) -> None:
    record = {**fit_record([], [], weighting="step", by=None, starts=1, seed=0), **change}
    path = write_fit_json(tmp_path / "fit.json", record)
    with pytest.raises(DataError, match=message):
        read_fit_json(path)


def test_fit_json_that_is_not_json_or_too_deep(tmp_path: Path) -> None:
    path = tmp_path / "fit.json"
    path.write_text("[" * 100_000, "utf-8")
    with pytest.raises(DataError, match=r"fit\.json: not JSON"):
        read_fit_json(path)
    path.write_text(json.dumps([1, 2]), "utf-8")
    with pytest.raises(DataError, match="the document: expected a JSON object"):
        read_fit_json(path)
