"""The bar charts: the log-loss axis, the palette and where the legend goes."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from boir.scoring.metrics import TrialScore
from boir.scoring.stats import describe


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
