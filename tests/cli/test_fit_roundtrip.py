"""A fitted params.yaml round-trips: ``boir reproduce --params`` gives the fit's own in-sample
figures."""

from __future__ import annotations

import csv
import json
from collections import defaultdict
from pathlib import Path

import pytest

from boir.cli.main import main
from tests.builders import SHARED

DATA = SHARED / "erl" / "data_collection"


@pytest.mark.shared
@pytest.mark.slow
def test_reproduce_with_the_fitted_params_gives_the_in_sample_figures(tmp_path: Path) -> None:
    if not DATA.is_dir():
        pytest.skip("../shared/erl is not available")
    fit_dir, out = tmp_path / "fit", tmp_path / "reproduce"
    assert (
        main(
            [
                "fit",
                str(DATA),
                "--methods",
                "BOIR",
                "--by",
                "scenario",
                "--cv",
                "2",
                "--starts",
                "2",
                "--out",
                str(fit_dir),
                "--quiet",
            ]
        )
        == 0
    )
    assert (
        main(
            [
                "reproduce",
                str(DATA),
                "--params",
                str(fit_dir / "params.yaml"),
                "--methods",
                "BOIR",
                "BOIR-fit",
                "--out",
                str(out),
                "--quiet",
            ]
        )
        == 0
    )
    with (out / "per_trial.csv").open(encoding="utf-8") as handle:
        per_trial = list(csv.DictReader(handle))
    groups: dict[tuple[str, str], list[dict[str, str]]] = defaultdict(list)
    for row in per_trial:
        groups[(row["scenario"], row["method"])].append(row)
    record = json.loads((fit_dir / "fit.json").read_text(encoding="utf-8"))
    in_sample = record["in_sample"]
    assert {(r["scenario"], r["variant"]) for r in in_sample} == set(groups)
    for r in in_sample:
        rows = groups[(r["scenario"], r["variant"])]
        assert r["n_trials"] == len(rows)
        for metric in ("accuracy", "logloss", "earliness"):
            mean = sum(float(x[metric]) for x in rows) / len(rows)
            assert r[metric] == pytest.approx(mean, rel=1e-9, abs=1e-12), (r["scenario"], metric)
    # The fit's training objective (log-loss over every step) too.
    for f in record["fits"]:
        if f["fold"] != "all":
            continue
        rows = groups[(f["scenario"], "BOIR-fit")]
        steps = sum(int(x["n_steps"]) for x in rows)
        pooled = sum(float(x["logloss"]) * int(x["n_steps"]) for x in rows) / steps
        assert f["objective"] == pytest.approx(pooled, rel=1e-9)
