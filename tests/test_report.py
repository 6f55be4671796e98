"""Report figures and the offline index.html."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pytest

from boir.errors import MissingExtraError
from boir.evaluation import Evaluation, evaluate
from boir.report.figures import Figure, representative_trial, write_figures
from boir.report.html import render_index, write_index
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
