"""``sweep.csv``: the swept values and scores read back exactly."""

from __future__ import annotations

from pathlib import Path

import pytest

from boir.errors import DataError
from boir.fitting.sweep import SweepRow
from boir.io.sweepfile import read_sweep_csv, write_sweep_csv


def test_sweep_csv_reads_back_exactly(tmp_path: Path) -> None:
    rows = [
        SweepRow(
            k,
            {"angle_rate": 0.1 / 3 * k, "switch_probability": 0.2},
            "1",
            "BOIR",
            4,
            70.0 + k,
            0.1 + 0.2,
            0.5,
        )
        for k in range(3)
    ]
    path = write_sweep_csv(tmp_path / "sweep.csv", ["angle_rate", "switch_probability"], rows)
    names, back = read_sweep_csv(path)
    assert names == ["angle_rate", "switch_probability"]
    assert [SweepRow(**r) for r in back] == rows  # repr round-trips every float bit for bit


@pytest.mark.parametrize(
    ("header", "message"),
    [
        ("setting,a,scenario,method,n_trials,accuracy,logloss", "expected setting,NAME...,"),
        ("a,setting,scenario,method,n_trials,accuracy,logloss,earliness", "expected setting,"),
        ("setting,a,a,scenario,method,n_trials,accuracy,logloss,earliness", "twice"),
    ],
)
def test_sweep_csv_refuses_a_foreign_header(tmp_path: Path, header: str, message: str) -> None:
    path = tmp_path / "sweep.csv"
    path.write_text(header + "\n", "utf-8")
    with pytest.raises(DataError, match=message):
        read_sweep_csv(path)
