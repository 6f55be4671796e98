"""Evaluations to publish: earliness, confidence intervals, any comparison, named variants,
run records, vector figures and your own recordings."""

from __future__ import annotations

import csv
import json
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from boir.cli.main import main
from boir.errors import ParameterError, TrajectoryError
from boir.filters.params import BOIRParams
from boir.io.paramsfile import read_params_file, read_variants, write_variants
from boir.io.results import write_evaluation
from boir.io.trials import load_trials
from boir.scoring.evaluation import MethodConfig, Variant, evaluate
from boir.scoring.metrics import TrialScore, earliness, settle_segments, switches
from boir.scoring.stats import bootstrap_ci, describe, paired_comparisons
from tests.builders import SHARED

AUTHORS = SHARED / "erl" / "data_collection"


def _lines(path: Path) -> list[list[str]]:
    with path.open(encoding="utf-8", newline="") as handle:
        return list(csv.reader(handle))


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(encoding="utf-8", newline="") as handle:
        return list(csv.DictReader(handle))


# ---- earliness: hand-computed ---------------------------------------------------------------


def test_settle_fraction_by_hand_with_irregular_times_and_a_one_step_segment() -> None:
    # truth 0 | 1 | 0 0 0 at t = 0, 1, 3, 4, 7 (median period 1.5 s)
    # estimate 1 | 1 | 1 0 0: segment 1 never right, 2 right at once, 3 settles at step 3.
    segs = settle_segments([1, 1, 1, 0, 0], [0, 1, 0, 0, 0], [0.0, 1.0, 3.0, 4.0, 7.0])
    assert [(s.segment, s.goal, s.start_step, s.end_step) for s in segs] == [
        (1, 0, 0, 0),
        (2, 1, 1, 1),  # a one-step segment: it ends where the next begins (t = 3)
        (3, 0, 2, 4),
    ]
    assert [s.duration_s for s in segs] == [1.0, 2.0, 7.0 + 1.5 - 3.0]
    assert [s.settled for s in segs] == [False, True, True]
    assert segs[0].settle_fraction == 1.0
    assert segs[0].settle_s == 1.0
    assert segs[1].settle_fraction == 0.0
    assert segs[2].settle_s == 1.0  # t[3] - t[2]
    assert segs[2].settle_fraction == pytest.approx(1.0 / 5.5)
    assert earliness(segs) == pytest.approx((1.0 + 0.0 + 1.0 / 5.5) / 3)
    assert switches([1, 1, 1, 0, 0]) == 1


def test_settle_needs_the_true_goal_to_the_segment_end_and_ties_go_to_the_lowest_index() -> None:
    # Right at step 0, wrong at 1, right again from 2: the settle step is 2, not 0.
    (seg,) = settle_segments([0, 1, 0, 0], [0, 0, 0, 0], [0.0, 1.0, 2.0, 3.0])
    assert seg.settle_s == 2.0
    assert seg.settle_fraction == pytest.approx(2.0 / 4.0)
    # Ties: P = (0.5, 0.5) is goal 0 (as accuracy): wrong for truth 1 at the last step.
    log_belief = np.log([[0.2, 0.8], [0.5, 0.5]])
    estimate = np.argmax(log_belief, axis=1)
    (tied,) = settle_segments(estimate, [1, 1], [0.0, 1.0])
    assert not tied.settled
    assert tied.settle_fraction == 1.0
    (right,) = settle_segments(estimate, [0, 0], [0.0, 1.0])
    assert right.settled
    assert right.settle_fraction == 0.5


def test_single_step_trial_and_bad_input() -> None:
    (seg,) = settle_segments([0], [0], [5.0])
    assert (seg.duration_s, seg.settle_fraction, seg.settled) == (0.0, 0.0, True)
    (wrong,) = settle_segments([1], [0], [5.0])
    assert wrong.settle_fraction == 1.0
    with pytest.raises(Exception, match="non-decreasing"):
        settle_segments([0, 0], [0, 0], [1.0, 0.0])
    with pytest.raises(Exception, match="one length"):
        settle_segments([0, 0], [0], [0.0, 1.0])


# ---- confidence intervals ---------------------------------------------------------------------


def _direct_bca(x: np.ndarray, n: int, seed: int, confidence: float = 0.95) -> tuple[float, float]:
    """BCa interval of the mean, written out from Efron & Tibshirani (1993), ch. 14."""
    from scipy.stats import norm

    rng = np.random.default_rng(seed)
    theta = float(np.mean(x))
    boot = x[rng.integers(0, x.size, size=(n, x.size))].mean(axis=1)
    z0 = norm.ppf(np.mean(boot < theta))
    jack = np.array([np.mean(np.delete(x, i)) for i in range(x.size)])
    d = jack.mean() - jack
    a = np.sum(d**3) / (6.0 * np.sum(d**2) ** 1.5)
    out = []
    for tail in ((1 - confidence) / 2, (1 + confidence) / 2):
        z = norm.ppf(tail)
        q = norm.cdf(z0 + (z0 + z) / (1 - a * (z0 + z)))
        out.append(float(np.quantile(boot, q)))
    return out[0], out[1]


def test_bootstrap_interval_matches_a_direct_bca_computation() -> None:
    x = np.random.default_rng(7).gamma(2.0, 0.2, size=40)  # skewed, as log-loss is
    low, high = bootstrap_ci(x, n_resamples=20_000, seed=1)
    d_low, d_high = _direct_bca(x, 40_000, seed=2)
    width = d_high - d_low
    assert abs(low - d_low) < 0.03 * width
    assert abs(high - d_high) < 0.03 * width
    assert low < float(np.mean(x)) < high
    # Seeded: the same seed gives the same interval.
    assert bootstrap_ci(x, n_resamples=2000, seed=3) == bootstrap_ci(x, n_resamples=2000, seed=3)
    assert bootstrap_ci([2.0, 2.0, 2.0]) == (2.0, 2.0)
    assert bootstrap_ci([4.0]) == (4.0, 4.0)


def test_every_table1_interval_contains_its_mean() -> None:
    rng = np.random.default_rng(0)
    scores = [
        TrialScore(
            s,
            t,
            m,
            10,
            float(rng.uniform(40, 90)),
            float(rng.gamma(2, 0.2)),
            float(rng.uniform(0, 1)),
            int(rng.integers(0, 4)),
        )
        for s in ("1", "2")
        for t in range(1, 13)
        for m in ("BOIR", "ECF")
    ]
    rows = describe(scores, ci_resamples=2000)
    for r in rows:
        for metric in ("accuracy", "logloss", "earliness"):
            low = getattr(r, f"{metric}_ci_low")
            high = getattr(r, f"{metric}_ci_high")
            assert low <= getattr(r, f"{metric}_mean") <= high
        assert r.switches_mean is not None


# ---- Table II: better, effect, family ---------------------------------------------------------


def test_table2_says_who_won_with_an_effect_size() -> None:
    # Log-loss a - b = -0.1, -0.2, -0.3, -0.4, -0.5 plus noise: normal, so a t-test; d_z by hand.
    diffs = np.array([-0.1, -0.25, -0.3, -0.42, -0.5])
    scores = []
    for t, d in enumerate(diffs, start=1):
        scores.append(TrialScore("1", t, "BOIR", 9, 50.0 + t, 0.6 + 0.01 * t + d, 0.2, 1))
        scores.append(TrialScore("1", t, "ECF", 9, 50.0, 0.6 + 0.01 * t, 0.2 + 0.1 * t, 2))
    rows = {r.metric: r for r in paired_comparisons(scores, pairs=[("BOIR", "ECF")])}
    ll = rows["logloss"]
    assert ll.better == "BOIR"
    assert ll.family_size == 1
    if ll.test == "t":
        assert ll.effect_kind == "cohen_dz"
        assert ll.effect == pytest.approx(diffs.mean() / diffs.std(ddof=1))
    acc = rows["accuracy"]  # a - b = 1..5 > 0: higher accuracy is better
    assert acc.better == "BOIR"
    early = rows["earliness"]  # BOIR 0.2 vs ECF 0.3 .. 0.7: lower is better
    assert early.better == "BOIR"
    if early.test == "wilcoxon":
        assert early.effect_kind == "rank_biserial"
        assert early.effect == -1.0  # every difference negative
    assert ll.p_raw == ll.p_uncorrected


# ---- the command line on simulated trials -----------------------------------------------------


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


def _sharp_file(tmp_path: Path) -> Path:
    path = tmp_path / "params.yaml"
    variant = Variant(
        "BOIR-sharp", "BOIR", {"switch_probability": 0.05}, {"3": {"weight_angle": 1.2}}
    )
    write_variants(path, [variant])
    return path


def test_a_variant_appears_in_every_output_under_its_name(simulated: Path, tmp_path: Path) -> None:
    params = _sharp_file(tmp_path)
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
    params = _sharp_file(tmp_path)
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


# ---- figures ----------------------------------------------------------------------------------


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


def test_log_loss_axis_palette_and_legend_placement(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    from boir.report.plots import GOAL_PALETTE, figure, log_loss_axis

    fig = figure(6.4, 4.8, 100)
    ax = fig.subplots()
    ax.bar([0, 1], [0.05, 3.0])
    log_loss_axis(ax)
    fig.canvas.draw()
    low, high = ax.get_ylim()
    assert low <= 0.01
    assert high >= 20.0
    labels = [t.get_text() for t in ax.get_yticklabels() if low <= t.get_position()[1] <= high]
    for text in ("0.01", "0.1", "0.2", "0.5", "1", "10", "20"):
        assert text in labels
    assert len(set(GOAL_PALETTE[:20])) == 20
    assert len({colour for colour, _ in GOAL_PALETTE[:20]}) == 20


def test_bar_chart_legend_is_outside_the_axes(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    import matplotlib.figure

    from boir.report.plots import metric_charts

    rows = describe(
        [
            TrialScore("1", t, m, 9, 50.0 + t, 0.1 * t, 0.1 * t, 1)
            for t in range(1, 6)
            for m in ("BOIR", "ECF", "RBII-1")
        ],
        ci_resamples=200,
    )
    seen = []
    original = matplotlib.figure.Figure.savefig

    def spy(self: matplotlib.figure.Figure, *args: Any, **kwargs: Any) -> None:
        self.canvas.draw()
        for ax in self.axes:
            legend = ax.get_legend()
            assert legend is not None
            box = legend.get_window_extent()
            seen.append(box.y1 <= ax.get_window_extent().y0 + 1e-6)
        original(self, *args, **kwargs)

    matplotlib.figure.Figure.savefig = spy  # type: ignore[method-assign]
    try:
        written = metric_charts(rows, tmp_path)
    finally:
        matplotlib.figure.Figure.savefig = original  # type: ignore[method-assign]
    assert sorted(p.name for p in written) == ["accuracy.png", "earliness.png", "logloss.png"]
    assert seen
    assert all(seen)


# ---- variants file ----------------------------------------------------------------------------


def test_variants_file_round_trips_and_refuses_bad_entries(tmp_path: Path) -> None:
    path = _sharp_file(tmp_path)
    (variant,) = read_variants(path)
    assert variant.name == "BOIR-sharp"
    assert variant.base == "BOIR"
    # Every parameter is written, so defaults changing later change nothing.
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    assert set(data["variants"][0]["params"]) == {s.name for s in BOIRParams.spec()}
    assert read_variants(write_variants(tmp_path / "again.yaml", [variant])) == (variant,)
    # The earlier form (built-ins only) still reads.
    old = tmp_path / "old.yaml"
    old.write_text("methods:\n  RBII-1: {rate_per_m: 2.0}\n", encoding="utf-8")
    assert read_params_file(old).params_for("RBII-1").rate_per_m == 2.0  # type: ignore[attr-defined]
    bad = [
        ("variants: [{name: BOIR, method: BOIR}]", "registered method"),
        ("variants: [{name: X, method: Kalman}]", "unknown method 'Kalman'"),
        ("variants: [{name: X, method: BOIR, params: {speed: 1}}]", "unknown parameter 'speed'"),
        ("variants: [{name: X, method: BOIR}, {name: X, method: ECF}]", "two variants"),
        ("variants: [{method: BOIR}]", "missing key 'name'"),
        ("variants: {X: 1}", "a list"),
        (
            "variants: [{name: X, method: RBII-1, scenarios: {'3': {rate_per_m: -1}}}]",
            r"RBII-1\.rate_per_m",
        ),
    ]
    for text, message in bad:
        f = tmp_path / "bad.yaml"
        f.write_text(text, encoding="utf-8")
        with pytest.raises(ParameterError, match=message) as info:
            read_params_file(f)
        assert str(f) in str(info.value)


def test_params_file_reaches_the_live_node_and_recognize(tmp_path: Path) -> None:
    from boir.cli.bags import make_bag_recognizer
    from boir.ros.config import NodeConfig

    path = _sharp_file(tmp_path)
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


# ---- your own recordings ----------------------------------------------------------------------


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


def test_events_csv_errors_name_the_file_and_line(tmp_path: Path) -> None:
    from boir.io.events import read_events_csv

    path = tmp_path / "e.csv"
    for text, message in [
        ("trial,t,kind\n", "missing column 'goal'"),
        ("trial,t,kind,goal\n1,0,jump,a\n", "line 2, column kind"),
        ("trial,t,kind,goal\n1,x,change,a\n", "line 2, column t"),
        ("trial,t,kind,goal\n1,0,change,\n", "needs the new goal"),
        ("trial,t,kind,goal,x,y\n1,0,click,,1.0,\n", "goal name or the point"),
    ]:
        path.write_text(text, encoding="utf-8")
        with pytest.raises(TrajectoryError, match=message) as info:
            read_events_csv(path)
        assert str(path) in str(info.value)


# ---- the reference figures on the authors' recordings -----------------------------------------


@pytest.mark.skipif(not AUTHORS.is_dir(), reason="../shared/erl is not here")
def test_earliness_reference_figures_on_the_authors_trials() -> None:
    from boir.io.erl import read_recordings

    result = evaluate(read_recordings(AUTHORS), config=MethodConfig.paper(), ci_resamples=None)
    mean = {(r.scenario, r.method): r.earliness_mean for r in result.table1}
    expected = {
        "BOIR": (0.149, 0.060, 0.376, 0.325),
        "RBII-1": (0.356, 0.841, 0.377, 0.647),
        "ECF": (0.111, 0.474, 0.594, 0.405),
        "ECF-geometric": (0.111, 0.474, 0.347, 0.300),
    }
    for method, values in expected.items():
        for scenario, value in zip("1234", values, strict=True):
            assert mean[(scenario, method)] == pytest.approx(value, abs=0.01), (method, scenario)
    assert mean[("3", "BOIR-AIRM")] == pytest.approx(0.229, abs=0.01)
    assert mean[("4", "BOIR-AIRM")] == pytest.approx(0.031, abs=0.01)
    flips = {r.scenario: r.switches_mean for r in result.table1 if r.method == "BOIR"}
    for scenario, value in zip("1234", (1.0, 0.6, 3.8, 2.0), strict=True):
        assert flips[scenario] == pytest.approx(value, abs=0.05)
    assert all(math.isfinite(s.earliness or 0.0) for s in result.scores)
