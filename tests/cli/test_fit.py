"""``boir fit`` and ``boir sweep`` end to end, and the acceptance fit on ../shared."""

from __future__ import annotations

import csv
import json
from collections.abc import Callable
from pathlib import Path

import pytest
import yaml

from boir.cli.main import main
from boir.cli.sweep import parse_grid
from boir.errors import ParameterError
from boir.io.trials import save_trials
from tests.builders import SHARED, simulate_boir_trials


@pytest.fixture
def trial_folder(tmp_path: Path) -> Path:
    trials = simulate_boir_trials(0.03, 0.12, 0.1, n_trials=6, n_steps=30, seed=1, scenario="x")
    trials += simulate_boir_trials(0.05, 0.1, 0.2, n_trials=6, n_steps=30, seed=2, scenario="y")
    folder = tmp_path / "trials"
    save_trials(folder, trials)
    return folder


def test_fit_writes_every_output(
    trial_folder: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "fit"
    code = main(
        [
            "fit",
            str(trial_folder),
            "--methods",
            "BOIR",
            "--by",
            "scenario",
            "--cv",
            "3",
            "--starts",
            "2",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    assert {p.name for p in out.iterdir()} >= {
        "params.yaml",
        "fit.json",
        "cv.csv",
        "boir-run.json",
        "index.html",
        "profile_BOIR_x.png",
        "profile_BOIR_y.png",
    }
    variants = yaml.safe_load((out / "params.yaml").read_text(encoding="utf-8"))["variants"]
    assert [v["name"] for v in variants] == ["BOIR-fit"]
    assert variants[0]["method"] == "BOIR"
    assert set(variants[0]["scenarios"]) == {"x", "y"}
    record = json.loads((out / "fit.json").read_text(encoding="utf-8"))
    in_sample = [f for f in record["fits"] if f["fold"] == "all"]
    assert [f["scenario"] for f in in_sample] == ["x", "y"]
    assert len(in_sample[0]["starts"]) == 2
    assert {"iterations", "objective", "gradient_norm", "converged"} <= set(
        in_sample[0]["starts"][0]
    )
    assert variants[0]["scenarios"]["x"] == in_sample[0]["params"]
    with (out / "cv.csv").open(encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == [
        "fold",
        "held_out",
        "scenario",
        "method",
        "variant",
        "n_trials",
        "accuracy",
        "logloss",
        "earliness",
    ]
    assert {r["variant"] for r in rows} == {"BOIR", "BOIR-fit"}
    assert {r["fold"] for r in rows} == {"1", "2", "3"}
    assert sum(int(r["n_trials"]) for r in rows if r["variant"] == "BOIR") == 12
    run = json.loads((out / "boir-run.json").read_text(encoding="utf-8"))
    assert all(len(i["sha256"]) == 64 for i in run["inputs"])
    assert "params.yaml" in run["files"]
    assert run["methods"]["BOIR-fit"]["scenarios"]["x"] == in_sample[0]["params"]
    page = (out / "index.html").read_text(encoding="utf-8")
    assert "angle_rate" in page
    assert "profile_BOIR_x.png" in page
    text = capsys.readouterr().out
    assert "Held-out folds" in text
    assert "BOIR-fit" in text


def test_fit_refuses_airm_on_the_authors_clicks(
    recordings: Callable[..., Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data = recordings()
    code = main(
        ["fit", str(data), "--methods", "BOIR-AIRM", "--cv", "2", "--out", str(tmp_path / "f")]
    )
    assert code == 1
    err = capsys.readouterr().err
    assert "truth label" in err
    assert err.count("\n") == 1
    assert not (tmp_path / "f").exists()


def test_fit_groups_file_errors_name_the_line(
    trial_folder: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    groups = tmp_path / "groups.csv"
    groups.write_text("scenario,trial,group\nx,one,A\n", encoding="utf-8")
    code = main(["fit", str(trial_folder), "--groups", str(groups), "--out", str(tmp_path / "f")])
    assert code == 1
    assert "groups.csv, line 2: trial" in capsys.readouterr().err


def test_sweep_writes_rows_and_heatmaps(trial_folder: Path, tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    code = main(
        [
            "sweep",
            str(trial_folder),
            "--methods",
            "BOIR",
            "--grid",
            "angle_rate=0.01:0.05:3",
            "--grid",
            "switch_probability=0.05,0.2",
            "--out",
            str(out),
            "--quiet",
        ]
    )
    assert code == 0
    with (out / "sweep.csv").open(encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 6 * 3  # settings × (x, y, all)
    assert list(rows[0])[:4] == ["setting", "angle_rate", "switch_probability", "scenario"]
    assert {r["scenario"] for r in rows} == {"x", "y", "all"}
    assert {p.name for p in out.glob("heatmap_*.png")} == {
        "heatmap_BOIR_x.png",
        "heatmap_BOIR_y.png",
        "heatmap_BOIR_all.png",
    }


def test_parse_grid() -> None:
    assert parse_grid(["a=0:1:3", "b=0.5,2"]) == {"a": [0.0, 0.5, 1.0], "b": [0.5, 2.0]}
    for bad in ("a", "a=1:2", "a=x,y", "a=0:1:0"):
        with pytest.raises(ParameterError, match="--grid"):
            parse_grid([bad])
    with pytest.raises(ParameterError, match="twice"):
        parse_grid(["a=1", "a=2"])


@pytest.mark.shared
@pytest.mark.slow
def test_acceptance_fit_beats_the_paper_on_held_out_operators(tmp_path: Path) -> None:
    data = SHARED / "erl" / "data_collection"
    if not data.is_dir():
        pytest.skip("../shared/erl is not available")
    groups = tmp_path / "groups.csv"
    lines = ["scenario,trial,group"] + [
        f"{s},{t},{'trials 1-5' if t <= 5 else 'trials 6-10'}"
        for s in range(1, 5)
        for t in range(1, 11)
    ]
    groups.write_text("\n".join(lines) + "\n", encoding="utf-8")
    out = tmp_path / "fit"
    assert (
        main(
            [
                "fit",
                str(data),
                "--methods",
                "BOIR",
                "--by",
                "scenario",
                "--groups",
                str(groups),
                "--out",
                str(out),
                "--quiet",
            ]
        )
        == 0
    )
    with (out / "cv.csv").open(encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    paper = {
        (r["fold"], r["scenario"]): float(r["logloss"]) for r in rows if r["variant"] == "BOIR"
    }
    fitted = {
        (r["fold"], r["scenario"]): float(r["logloss"]) for r in rows if r["variant"] == "BOIR-fit"
    }
    assert len(paper) == 8
    assert paper.keys() == fitted.keys()
    for key, value in fitted.items():
        assert value < paper[key], key
