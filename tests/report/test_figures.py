"""Report figures and the offline index.html."""

from __future__ import annotations

import dataclasses
import html
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from boir.errors import MissingExtraError
from boir.report.figures import Figure, representative_trial, write_figures
from boir.report.html import render_index, write_index
from boir.scoring.evaluation import Evaluation, evaluate
from boir.scoring.metrics import TrialScore
from boir.scoring.stats import EffectSize, Table1Row, Table2Row
from boir.sim.arenas import builtin_arena
from boir.sim.operator import simulate_trials
from boir.trial import Trial


@pytest.fixture(scope="module")
def evaluated() -> tuple[list[Trial], Evaluation]:
    trials = simulate_trials(builtin_arena("1"), 2, np.random.default_rng(0)) + simulate_trials(
        builtin_arena("3"), 2, np.random.default_rng(0)
    )
    return trials, evaluate(trials)


def test_figures_and_page(tmp_path: Path, evaluated: tuple[list[Trial], Evaluation]) -> None:
    pytest.importorskip("matplotlib")
    trials, result = evaluated
    arenas = {s: builtin_arena(s) for s in ("1", "3")}
    figures = write_figures(
        tmp_path,
        trials,
        result.traces,
        result.table1,
        result.scores,
        {s: (a.grid, a.goals) for s, a in arenas.items()},
        {s: a.title for s, a in arenas.items()},
    )
    names = sorted(f.path.name for f in figures)
    assert names == [
        "accuracy.png",
        "belief_1.png",
        "belief_3.png",
        "logloss.png",
        "map_1.png",
        "map_3.png",
    ]
    for fig in figures:
        assert fig.path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    page = write_index(
        tmp_path,
        title="t <&>",
        table1=result.table1,
        table2=result.table2,
        effect_sizes=result.effect_sizes,
        figures=figures,
        files=["table1.csv"],
    )
    html = page.read_text(encoding="utf-8")
    assert "t &lt;&amp;&gt;" in html
    sources = re.findall(r'src="([^"]+)"', html)
    assert sorted(sources) == names
    assert all((tmp_path / s).exists() for s in sources)
    # Offline: nothing fetched from anywhere else, no scripts.
    assert "http" not in html
    assert "<script" not in html
    assert "//" not in html.replace("<!DOCTYPE html>", "")
    assert "BOIR-AIRM" in html
    assert "Table II" in html
    assert html.index("Scenario 1") < html.index("Scenario 3")


def test_representative_trial_is_the_median(evaluated: tuple[list[Trial], Evaluation]) -> None:
    trials, result = evaluated
    mine = [t for t in trials if t.scenario == "3"]
    chosen = representative_trial(mine, result.scores)
    assert chosen in mine
    # Five trials whose log-losses are known; each method ranks them its own way.
    base = mine[0]
    five = [dataclasses.replace(base, trial=k) for k in range(1, 6)]
    boir_ll = {1: 0.9, 2: 0.1, 3: 0.5, 4: 0.7, 5: 0.3}  # sorted: 2, 5, [3], 4, 1
    scores = [TrialScore("3", k, "BOIR", 10, 50.0, ll) for k, ll in boir_ll.items()]
    ecf_ll = {1: 0.1, 2: 0.2, 3: 0.9, 4: 0.8, 5: 0.3}  # sorted: 1, 2, [5], 4, 3
    scores += [TrialScore("3", k, "ECF", 10, 50.0, ll) for k, ll in ecf_ll.items()]
    assert representative_trial(five, scores).trial == 3
    assert representative_trial(five, scores, method="ECF").trial == 5
    # With an even count, the lower of the two middle trials: 2, [5], 3, 4.
    assert representative_trial(five[1:], scores).trial == 5
    # The trials' order does not matter, only their log-loss.
    assert representative_trial(five[::-1], scores).trial == 3


def test_page_without_figures_shows_notes(
    tmp_path: Path, evaluated: tuple[list[Trial], Evaluation]
) -> None:
    _, result = evaluated
    html = render_index(tmp_path, table1=result.table1, notes=["figures need boir[plot]"])
    assert "figures need boir[plot]" in html
    assert "<img" not in html
    fig = Figure(tmp_path / "sub" / "x.png", "cap", "7")
    assert 'src="sub/x.png"' in render_index(tmp_path, figures=[fig])


def test_missing_matplotlib_is_a_missing_extra_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, evaluated: tuple[list[Trial], Evaluation]
) -> None:
    trials, result = evaluated
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(MissingExtraError, match=r"boir\[plot\]"):
        write_figures(tmp_path, trials, result.traces, result.table1, result.scores, {})


def test_terminal_and_page_show_the_same_numbers(tmp_path: Path) -> None:
    from boir.cli.output import format_table1, format_table2

    row = Table1Row("2", "ECF", 20, 54.005, 5.42, 0.4635, 0.1236)
    effects = [EffectSize("2", "accuracy", 0.9683)]
    pair = Table2Row("2", "BOIR", "ECF", "logloss", "wilcoxon", -3.924, 0.0004, 20)
    page = render_index(tmp_path, table1=[row], table2=[pair], effect_sizes=effects)
    text = format_table1([row], effects) + "\n" + format_table2([pair])
    # 0.4635 is stored as 0.46349999...: both round it half up, as the paper did.
    for cell in ("54.01 (5.42)", "0.464 (0.124)", "0.968", "Z = -3.92", "< .001"):
        assert cell in text
        assert f'<td class="num">{html.escape(cell)}</td>' in page
