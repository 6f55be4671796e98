"""Table I on the shared recordings (trials 01-10) against ../shared/spec/METHODS.md §4.

Skips without them.
"""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from boir.cli.main import main
from tests.builders import SHARED

DATA = SHARED / "erl" / "data_collection"

pytestmark = [
    pytest.mark.shared,
    pytest.mark.skipif(not DATA.is_dir(), reason="../shared/erl is not present"),
]

# ../shared/spec/METHODS.md §4: trials 01-10, unrounded, accuracy mean / log-loss mean.
EXPECTED = {
    ("1", "BOIR"): (82.835, 0.23834),
    ("1", "RBII-1"): (57.914, 1.78359),
    ("1", "ECF"): (87.336, 0.19913),
    ("2", "BOIR"): (94.739, 0.13004),
    ("2", "RBII-1"): (16.596, 5.09842),
    ("2", "ECF"): (54.914, 0.41933),
    ("3", "BOIR"): (67.851, 0.34851),
    ("3", "BOIR-AIRM"): (95.247, 0.10149),
    ("3", "RBII-1"): (56.290, 13.40363),
    ("3", "ECF"): (53.549, 1.43984),
    ("3", "ECF-geometric"): (73.224, 0.81283),
    ("4", "BOIR"): (66.276, 0.42756),
    ("4", "BOIR-AIRM"): (98.824, 0.04280),
    ("4", "RBII-1"): (32.118, 13.87159),
    ("4", "ECF"): (58.298, 0.95799),
    ("4", "ECF-geometric"): (68.652, 0.79669),
}


@pytest.fixture(scope="module")
def table1(tmp_path_factory: pytest.TempPathFactory) -> dict[tuple[str, str], dict[str, str]]:
    out = tmp_path_factory.mktemp("repro") / "out"
    assert main(["reproduce", str(DATA), "--out", str(out), "--quiet"]) == 0
    with (out / "table1.csv").open(newline="") as handle:
        return {(r["scenario"], r["method"]): r for r in csv.DictReader(handle)}


@pytest.mark.parametrize("key", sorted(EXPECTED))
def test_table1_matches_methods_md(
    table1: dict[tuple[str, str], dict[str, str]], key: tuple[str, str]
) -> None:
    accuracy, logloss = EXPECTED[key]
    row = table1[key]
    assert row["n_trials"] == "10"
    assert float(row["accuracy_mean"]) == pytest.approx(accuracy, abs=6e-4)
    assert float(row["logloss_mean"]) == pytest.approx(logloss, abs=1e-5)


def test_boir_airm_only_in_scenarios_with_clicks(
    table1: dict[tuple[str, str], dict[str, str]],
) -> None:
    assert {s for s, m in table1 if m == "BOIR-AIRM"} == {"3", "4"}


def test_paper_rounding_rounds_each_trial(tmp_path: Path) -> None:
    out = tmp_path / "out"
    assert (
        main(
            [
                "reproduce",
                str(DATA),
                "--out",
                str(out),
                "--quiet",
                "--paper-rounding",
                "--methods",
                "BOIR",
            ]
        )
        == 0
    )
    with (out / "per_trial.csv").open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert all(float(r["accuracy"]).is_integer() for r in rows)
