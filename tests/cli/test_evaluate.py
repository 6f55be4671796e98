"""``boir evaluate`` on simulated trials: click methods, comparisons, named variants, run
records, several trial folders, vector figures, parameter files in the node, replay's events."""

from __future__ import annotations

import csv
import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from boir.cli.main import main
from boir.errors import ParameterError
from boir.filters.params import BOIRParams
from boir.io.paramsfile import read_params_file
from boir.io.results import write_evaluation
from boir.io.trials import load_trials
from boir.scoring.evaluation import MethodConfig, evaluate
from tests.builders import sharp_variant_file


def _lines(path: Path) -> list[list[str]]:
    with path.open(encoding="utf-8", newline="") as handle:
        return list(csv.reader(handle))


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(encoding="utf-8", newline="") as handle:
        return list(csv.DictReader(handle))


@pytest.fixture(scope="module")
def simulated(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("sim") / "s"
    # A low click probability leaves some trials of scenario 3 without any click.
    argv = ["simulate", "--scenario", "1", "3", "--trials", "6", "--seed", "3"]
    assert main([*argv, "--click-probability", "0.3", "--out", str(out), "--quiet"]) == 0
    return out


def test_evaluate_runs_click_methods_on_every_trial_of_a_scenario_with_clicks(
    simulated: Path, tmp_path: Path
) -> None:
    events = _rows(simulated / "events.csv")
    clicked = {int(r["trial"]) for r in events if r["scenario"] == "3" and r["kind"] == "click"}
    assert clicked, "the fixture needs trials with clicks"
    assert clicked != set(range(1, 7)), "the fixture needs a trial without clicks"
    out = tmp_path / "r"
    assert main(["evaluate", str(simulated), "--out", str(out), "--quiet"]) == 0
    per_trial = _rows(out / "per_trial.csv")
    airm = {int(r["trial"]) for r in per_trial if r["method"] == "BOIR-AIRM"}
    assert airm == set(range(1, 7))
    assert not [r for r in per_trial if r["method"] == "BOIR-AIRM" and r["scenario"] == "1"]
    table1 = {(r["scenario"], r["method"]): r for r in _rows(out / "table1.csv")}
    assert table1[("3", "BOIR-AIRM")]["n_trials"] == "6"
    pairs = {(r["scenario"], r["method_a"], r["method_b"]) for r in _rows(out / "table2.csv")}
    assert ("3", "BOIR", "BOIR-AIRM") in pairs
    # Every pair of the methods run, per scenario: 4 methods in S1 (6 pairs), 5 in S3 (10).
    family = {r["scenario"]: int(r["family_size"]) for r in _rows(out / "table2.csv")}
    assert family == {"1": 6, "3": 10}
    segs = _rows(out / "segments.csv")
    for r in per_trial:
        mine = [
            float(s["settle_fraction"])
            for s in segs
            if (s["scenario"], s["trial"], s["method"]) == (r["scenario"], r["trial"], r["method"])
        ]
        assert float(r["earliness"]) == pytest.approx(sum(mine) / len(mine))


def test_compare_one_pair_has_a_family_of_one(simulated: Path, tmp_path: Path) -> None:
    out = tmp_path / "r"
    argv = ["evaluate", str(simulated), "--methods", "BOIR", "ECF-geometric", "--quiet"]
    assert main([*argv, "--out", str(out)]) == 0
    rows = _rows(out / "table2.csv")
    assert {(r["method_a"], r["method_b"]) for r in rows} == {("BOIR", "ECF-geometric")}
    assert {r["family_size"] for r in rows} == {"1"}
    assert {r["metric"] for r in rows} == {"accuracy", "logloss", "earliness"}
    for r in rows:
        assert float(r["p_corrected"]) == float(r["p_raw"])
        assert r["better"] in ("BOIR", "ECF-geometric", "")
        assert r["effect_kind"] in ("cohen_dz", "rank_biserial")
    out2 = tmp_path / "r2"
    argv = ["evaluate", str(simulated), "--compare", "RBII-1:BOIR", "BOIR:ECF", "--quiet"]
    assert main([*argv, "--out", str(out2)]) == 0
    rows = _rows(out2 / "table2.csv")
    assert {(r["method_a"], r["method_b"]) for r in rows} == {("RBII-1", "BOIR"), ("BOIR", "ECF")}
    assert {r["family_size"] for r in rows} == {"2"}


def test_a_variant_appears_in_every_output_under_its_name(simulated: Path, tmp_path: Path) -> None:
    params = sharp_variant_file(tmp_path)
    out = tmp_path / "r"
    argv = ["evaluate", str(simulated), "--params", str(params), "--methods", "BOIR", "BOIR-sharp"]
    assert main([*argv, "--report", "--out", str(out), "--quiet"]) == 0
    for name in ("per_trial.csv", "table1.csv", "segments.csv"):
        assert "BOIR-sharp" in {r["method"] for r in _rows(out / name)}, name
    assert {(r["method_a"], r["method_b"]) for r in _rows(out / "table2.csv")} == {
        ("BOIR", "BOIR-sharp")
    }
    page = (out / "index.html").read_text(encoding="utf-8")
    assert "BOIR-sharp" in page
    record = json.loads((out / "boir-run.json").read_text(encoding="utf-8"))
    sharp = record["methods"]["BOIR-sharp"]
    assert sharp["method"] == "BOIR"
    assert sharp["params"]["switch_probability"] == 0.05
    assert sharp["scenarios"]["3"]["weight_angle"] == 1.2
    # It really runs with those parameters: the library gives the same log-loss.
    trials = load_trials(simulated).trials
    config = read_params_file(params)
    result = evaluate(trials, ["BOIR-sharp"], config=config, ci_resamples=None)
    mine = [
        float(r["logloss"]) for r in _rows(out / "per_trial.csv") if r["method"] == "BOIR-sharp"
    ]
    assert mine == [s.logloss for s in result.scores]
    assert config.params_for("BOIR-sharp", "3") == BOIRParams(
        switch_probability=0.05, weight_angle=1.2
    )


def test_run_record_rebuilds_the_evaluation(simulated: Path, tmp_path: Path) -> None:
    params = sharp_variant_file(tmp_path)
    out = tmp_path / "r"
    argv = ["evaluate", str(simulated), "--params", str(params), "--bootstrap-resamples", "500"]
    assert main([*argv, "--seed", "4", "--out", str(out), "--quiet"]) == 0
    record = json.loads((out / "boir-run.json").read_text(encoding="utf-8"))
    for key in ("boir", "python", "dependencies", "command", "started", "duration_s", "files"):
        assert key in record, key
    assert record["command"][:2] == ["boir", "evaluate"]
    assert "numpy" in record["dependencies"]
    assert set(record["files"]) >= {"per_trial.csv", "table1.csv", "table2.csv", "segments.csv"}
    inputs = {Path(i["path"]).name: i["sha256"] for i in record["inputs"]}
    import hashlib

    assert inputs["steps.csv"] == hashlib.sha256((simulated / "steps.csv").read_bytes()).hexdigest()
    assert inputs["params.yaml"] == hashlib.sha256(params.read_bytes()).hexdigest()
    # Rebuild from the record alone: the config, the methods, the pairs, the seeds.
    config = MethodConfig.from_dict(record["config"])
    for name, entry in record["methods"].items():
        assert config.params_for(name).to_dict() == entry["params"]
    folder = Path(record["inputs"][0]["path"]).parent
    again = evaluate(
        load_trials(folder).trials,
        record["methods_run"],
        config=config,
        compare=[tuple(p) for p in record["compare"]],
        paper_rounding=record["paper_rounding"],
        ci_resamples=record["bootstrap"]["resamples"],
        seed=record["seeds"]["bootstrap"],
    )
    rebuilt = tmp_path / "rebuilt"
    rebuilt.mkdir()
    write_evaluation(
        rebuilt,
        scores=again.scores,
        table1=again.table1,
        table2=again.table2,
        effect_sizes=again.effect_sizes,
        segments=[(r.scenario, r.trial, r.method, r.goal, r.segment) for r in again.segments],
    )
    for name in ("per_trial.csv", "table1.csv", "table2.csv", "effect_sizes.csv", "segments.csv"):
        assert (rebuilt / name).read_bytes() == (out / name).read_bytes(), name


def test_simulate_records_its_seed_and_the_name_does_not_change_trajectories(
    simulated: Path, tmp_path: Path
) -> None:
    record = json.loads((simulated / "boir-run.json").read_text(encoding="utf-8"))
    assert record["seeds"]["seed"] == 3
    assert record["operator"]["click_probability"] == 0.3
    assert "period_s" in record["operator"]
    maps = simulated / "maps"
    base = [
        "simulate",
        "--map",
        str(maps / "scenario1.yaml"),
        "--goals",
        str(maps / "scenario1_goals.yaml"),
        "--start",
        str(maps / "scenario1_start.yaml"),
        "--trials",
        "2",
        "--seed",
        "5",
        "--quiet",
    ]
    steps = []
    for name in ("lab", "7"):
        out = tmp_path / name
        assert main([*base, "--name", name, "--out", str(out)]) == 0
        steps.append([r[1:] for r in _lines(out / "steps.csv")][1:])
    assert steps[0] == steps[1]
    # That folder's steps.csv (scenario "lab", a name) replays with an events CSV, no scenario
    # column: the trial folder itself is the pose table.
    lab = load_trials(tmp_path / "lab").trials
    events = tmp_path / "events.csv"
    with events.open("w", newline="", encoding="utf-8") as handle:
        w = csv.writer(handle)
        w.writerow(["trial", "t", "kind", "goal"])
        for trial in lab:
            names = trial.goal_names
            w.writerow([trial.trial, 0.0, "change", names[trial.truth_sequence[0]]])
            for step, goal in zip(trial.change_steps, trial.truth_sequence[1:], strict=True):
                w.writerow([trial.trial, trial.time_s[step], "change", names[goal]])
    out = tmp_path / "replayed"
    argv = ["replay", str(tmp_path / "lab"), "--map", str(maps / "scenario1.yaml"), "--goals"]
    argv += [str(maps / "scenario1_goals.yaml"), "--events", str(events), "--costmap", "ros"]
    assert main([*argv, "--out", str(out), "--quiet", "--bootstrap-resamples", "0"]) == 0
    assert {r["scenario"] for r in _rows(out / "per_trial.csv")} == {"lab"}


def test_trial_folders_together_and_a_clash(simulated: Path, tmp_path: Path) -> None:
    other = tmp_path / "other"
    argv = ["simulate", "--scenario", "2", "--trials", "2", "--seed", "1", "--quiet"]
    assert main([*argv, "--out", str(other)]) == 0
    out = tmp_path / "r"
    assert main(["evaluate", str(simulated), str(other), "--out", str(out), "--quiet"]) == 0
    assert {r["scenario"] for r in _rows(out / "table1.csv")} == {"1", "2", "3"}
    assert main(["evaluate", str(simulated), str(simulated), "--out", str(tmp_path / "x")]) == 1


def _check_pdf(path: Path) -> int:
    """Parse a PDF's cross-reference table: every object where it says; returns the page count."""
    data = path.read_bytes()
    assert data.startswith(b"%PDF-1.")
    assert data.rstrip().endswith(b"%%EOF")
    start = int(re.findall(rb"startxref\s+(\d+)", data)[-1])
    assert data[start : start + 4] == b"xref"
    lines = data[start:].split(b"\n")
    first, count = (int(v) for v in lines[1].split())
    for k, line in enumerate(lines[2 : 2 + count]):
        offset, _gen, kind = line.split()[:3]
        if kind == b"n":
            number = first + k
            assert re.match(rb"%d 0 obj" % number, data[int(offset) :]), number
    return len(re.findall(rb"/Type\s*/Page[^s]", data))


def test_vector_figures_parse(simulated: Path, tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    out = tmp_path / "r"
    argv = ["evaluate", str(simulated), "--report", "--figure-format", "png,pdf,svg"]
    assert main([*argv, "--out", str(out), "--quiet"]) == 0
    names = {p.name for p in out.iterdir()}
    for stem in ("accuracy", "logloss", "earliness", "map_1", "belief_3"):
        for fmt in ("png", "pdf", "svg"):
            assert f"{stem}.{fmt}" in names, f"{stem}.{fmt}"
        assert _check_pdf(out / f"{stem}.pdf") == 1
        root = ET.parse(out / f"{stem}.svg").getroot()
        assert root.tag.endswith("svg")
        assert root.findall(".//{http://www.w3.org/2000/svg}path")
    record = json.loads((out / "boir-run.json").read_text(encoding="utf-8"))
    assert "earliness.pdf" in record["files"]
    assert main([*argv[:-1], "png,tiff", "--out", str(tmp_path / "bad"), "--quiet"]) == 1


def test_params_file_reaches_the_live_node_and_recognize(tmp_path: Path) -> None:
    from boir.cli.bags import make_bag_recognizer
    from boir.ros.config import NodeConfig

    path = sharp_variant_file(tmp_path)
    goals = [{"name": "a", "x": 1.0, "y": 2.0}, {"name": "b", "x": 3.0, "y": 4.0}]
    node = NodeConfig.from_params(
        {"goals": goals, "method": "BOIR-sharp", "params_file": str(path)}
    )
    stream = node.make_stream(lambda x, y, yaw: None)  # type: ignore[arg-type,return-value]
    assert stream.recognizer.params.switch_probability == 0.05  # type: ignore[attr-defined]
    with pytest.raises(ParameterError, match="BOIR-sharp"):
        NodeConfig.from_params({"goals": goals, "method": "BOIR-sharp"})
    rec = make_bag_recognizer("BOIR-sharp", config=read_params_file(path))
    assert rec.params.switch_probability == 0.05  # type: ignore[attr-defined]


def test_replay_with_an_events_csv_and_boirs_steps_format(simulated: Path, tmp_path: Path) -> None:
    # boir's own steps.csv as the pose table, the events by time in the new CSV format.
    trials = {(t.scenario, t.trial): t for t in load_trials(simulated).trials}
    goals_file = simulated / "maps" / "scenario3_goals.yaml"
    names = trials[("3", 1)].goal_names
    events = tmp_path / "events.csv"
    with events.open("w", newline="", encoding="utf-8") as handle:
        w = csv.writer(handle)
        w.writerow(["scenario", "trial", "t", "kind", "goal", "x", "y"])
        for (scenario, number), trial in trials.items():
            if scenario != "3":
                continue
            goals = trial.truth_sequence
            w.writerow([scenario, number, 0.0, "change", names[goals[0]], "", ""])
            for step, goal in zip(trial.change_steps, goals[1:], strict=True):
                w.writerow([scenario, number, trial.time_s[step], "change", names[goal], "", ""])
            for click in trial.clicks:
                w.writerow(
                    [scenario, number, trial.time_s[click.step], "click", names[click.goal], "", ""]
                )
    steps = tmp_path / "steps.csv"
    with steps.open("w", newline="", encoding="utf-8") as handle:
        rows = [r for r in _lines(simulated / "steps.csv") if r[0] in ("scenario", "3")]
        csv.writer(handle).writerows(rows)
    out = tmp_path / "r"
    argv = ["replay", str(steps), "--map", str(simulated / "maps" / "scenario3.yaml")]
    argv += ["--goals", str(goals_file), "--events", str(events), "--costmap", "ros"]
    assert main([*argv, "--out", str(out), "--quiet", "--bootstrap-resamples", "0"]) == 0
    per_trial = _rows(out / "per_trial.csv")
    assert {(r["scenario"], int(r["trial"])) for r in per_trial} == {("3", k) for k in range(1, 7)}
    assert "BOIR-AIRM" in {r["method"] for r in per_trial}
    segs = _rows(out / "segments.csv")
    for (scenario, number), trial in trials.items():
        if scenario != "3":
            continue
        mine = [s for s in segs if s["trial"] == str(number) and s["method"] == "BOIR"]
        assert [int(s["start_step"]) for s in mine] == [0, *trial.change_steps]
        assert [s["goal"] for s in mine] == [names[g] for g in trial.truth_sequence]
