"""Figures of an evaluation, drawn with matplotlib (the ``plot`` extra).

matplotlib is imported inside the functions, so ``import boir`` stays light; without the
extra, a :class:`~boir.errors.MissingExtraError` says what to install.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from boir.errors import MissingExtraError, ParameterError
from boir.methods import method_colour, method_label
from boir.stats import Table1Row

__all__ = [
    "GOAL_PALETTE",
    "LOG_LOSS_TICKS",
    "bar_charts",
    "goal_style",
    "log_loss_axis",
    "metric_charts",
    "pyplot",
    "save_figure",
]

#: Colour and marker per goal index: 20 pairs, all distinct, before the cycle repeats. The
#: colours are matplotlib's tab20 reordered so neighbours differ in hue; the markers change
#: too, so goals stay apart in grey print and for colour-blind readers.
GOAL_PALETTE: tuple[tuple[str, str], ...] = (
    ("#1b9e77", "o"),
    ("#d95f02", "s"),
    ("#7570b3", "^"),
    ("#e7298a", "D"),
    ("#66a61e", "v"),
    ("#e6ab02", "P"),
    ("#a6761d", "X"),
    ("#666666", "<"),
    ("#1f77b4", ">"),
    ("#ff7f0e", "p"),
    ("#2ca02c", "h"),
    ("#d62728", "*"),
    ("#9467bd", "d"),
    ("#8c564b", "H"),
    ("#17becf", "8"),
    ("#bcbd22", "o"),
    ("#aec7e8", "s"),
    ("#ff9896", "^"),
    ("#98df8a", "D"),
    ("#c5b0d5", "v"),
)

#: Labelled ticks of the log-loss axis (log scale), readable from 0.01 to 20.
LOG_LOSS_TICKS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0)

#: Colours of variants (methods not in the registry) in the bar charts.
_VARIANT_COLOURS = ("#8c564b", "#e377c2", "#bcbd22", "#17becf", "#7f7f7f")

_METRIC_LABELS = {
    "accuracy": "accuracy (%)",
    "logloss": "log-loss (−log10 P)",
    "earliness": "earliness (mean settle fraction; 0 = at once)",
}


def goal_style(index: int) -> tuple[str, str]:
    """``(colour, marker)`` of goal ``index`` (:data:`GOAL_PALETTE`, cycling after 20)."""
    return GOAL_PALETTE[index % len(GOAL_PALETTE)]


def save_figure(fig: Any, path: Path, formats: Sequence[str] = ("png",)) -> list[Path]:
    """Save ``fig`` as ``path`` with each suffix of ``formats``; returns the files written."""
    written = []
    for fmt in dict.fromkeys(formats):
        target = path.with_suffix(f".{fmt}")
        fig.savefig(target, format=fmt)
        written.append(target)
    return written


def log_loss_axis(ax: Any, low: float = 0.01, high: float = 20.0) -> None:
    """A log y axis over at least ``low``..``high`` with the labelled :data:`LOG_LOSS_TICKS`."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

    ax.set_yscale("log")
    bottom, top = ax.get_ylim()
    ax.set_ylim(min(low, bottom) if bottom > 0 else low, max(high, top))
    ax.yaxis.set_major_locator(FixedLocator(LOG_LOSS_TICKS))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:g}"))
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.grid(axis="y", which="major", lw=0.4, alpha=0.5)


def metric_charts(
    table1: Sequence[Table1Row],
    folder: Path,
    *,
    formats: Sequence[str] = ("png",),
    error_bars: str = "ci",
    metrics: Sequence[str] = ("accuracy", "logloss", "earliness"),
) -> list[Path]:
    """Bar charts of the means per scenario and method, one per metric, in each format.

    Error bars are the 95 % bootstrap intervals of Table I (``error_bars="ci"``; the SD where
    a row has no interval) or the SD (``"sd"``; earliness too). The log-loss axis is
    logarithmic with labelled ticks from 0.01 to 20 (:func:`log_loss_axis`); the earliness
    chart is left out when no row has earliness. Legends sit below the axes, never over bars.
    Writes ``accuracy.*``, ``logloss.*`` and ``earliness.*``; returns the paths.
    """
    if error_bars not in ("ci", "sd"):
        raise ParameterError(f"error_bars: expected 'ci' or 'sd', got {error_bars!r}")
    plt = pyplot()
    scenarios = list(dict.fromkeys(r.scenario for r in table1))
    methods = list(dict.fromkeys(r.method for r in table1))
    by_key = {(r.scenario, r.method): r for r in table1}
    # Registered methods keep their colours; variants (unregistered names) take others, in
    # order, hatched so they stay apart from the built-ins.
    variants = [m for m in methods if method_colour(m) is None]
    colours = {m: method_colour(m) or _VARIANT_COLOURS[variants.index(m) % 5] for m in methods}
    hatches = {m: "//" if m in variants else None for m in methods}
    written: list[Path] = []
    for metric in metrics:
        if not any(getattr(r, f"{metric}_mean") is not None for r in table1):
            continue
        fig, ax = plt.subplots(figsize=(7.5, 4.2), dpi=110)
        width = 0.8 / max(len(methods), 1)
        shown_ci = False
        for m_index, method in enumerate(methods):
            xs: list[float] = []
            means: list[float] = []
            below: list[float] = []
            above: list[float] = []
            for s_index, scenario in enumerate(scenarios):
                row = by_key.get((scenario, method))
                mean = None if row is None else getattr(row, f"{metric}_mean")
                if row is None or mean is None:
                    continue
                low = getattr(row, f"{metric}_ci_low", None)
                high = getattr(row, f"{metric}_ci_high", None)
                if error_bars == "ci" and low is not None and high is not None:
                    shown_ci = True
                    err_low, err_high = mean - low, high - mean
                else:
                    sd = getattr(row, f"{metric}_sd", None) or 0.0
                    err_low, err_high = sd, sd
                if metric == "logloss":
                    err_low = min(err_low, mean * 0.999)  # a log axis cannot reach 0
                xs.append(s_index - 0.4 + width * (m_index + 0.5))
                means.append(mean)
                below.append(max(err_low, 0.0))
                above.append(max(err_high, 0.0))
            if not xs:
                continue
            ax.bar(
                xs,
                means,
                width=width,
                yerr=[below, above],
                capsize=3,
                label=method_label(method),
                color=colours[method],
                hatch=hatches[method],
                edgecolor="black",
                linewidth=0.4,
            )
        ax.set_xticks(range(len(scenarios)), [f"scenario {s}" for s in scenarios])
        ax.set_ylabel(_METRIC_LABELS.get(metric, metric))
        if metric == "logloss":
            log_loss_axis(ax)
        elif metric == "earliness":
            ax.set_ylim(0.0, 1.05)
        ax.legend(
            fontsize="small",
            ncols=min(len(methods), 5),
            loc="upper center",
            bbox_to_anchor=(0.5, -0.1),
            frameon=False,
        )
        what = "95 % BCa bootstrap interval" if shown_ci else "± SD"
        ax.set_title(f"mean over trials, {what}")
        fig.tight_layout()
        written += save_figure(fig, folder / f"{metric}.png", formats)
        plt.close(fig)
    return written


def pyplot() -> Any:
    """matplotlib.pyplot on the non-interactive Agg backend; MissingExtraError without it."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as err:
        raise MissingExtraError("plots need matplotlib: pip install 'boir[plot]'") from err
    return plt


def bar_charts(
    table1: Sequence[Table1Row],
    folder: Path,
    *,
    formats: Sequence[str] | None = None,
    error_bars: str | None = None,
    metrics: Sequence[str] | None = None,
) -> list[Path]:
    """Bar charts of accuracy and log-loss, mean ± SD per scenario and method (paper Fig. 4, 5).

    Writes ``accuracy.png`` and ``logloss.png`` into ``folder`` and returns their paths. With
    ``formats`` or ``error_bars``, the charts of :func:`metric_charts` instead (earliness too,
    intervals, a labelled log axis, each format).
    """
    if formats is not None or error_bars is not None or metrics is not None:
        return metric_charts(
            table1,
            folder,
            formats=formats or ("png",),
            error_bars=error_bars or "ci",
            metrics=metrics or ("accuracy", "logloss"),
        )
    plt = pyplot()
    scenarios = list(dict.fromkeys(r.scenario for r in table1))
    methods = list(dict.fromkeys(r.method for r in table1))
    by_key = {(r.scenario, r.method): r for r in table1}
    written = []
    for metric, label in (("accuracy", "accuracy (%)"), ("logloss", "log-loss (−log10 P)")):
        fig, ax = plt.subplots(figsize=(7.5, 4.0), dpi=110)
        width = 0.8 / max(len(methods), 1)
        for m_index, method in enumerate(methods):
            xs, means, sds = [], [], []
            for s_index, scenario in enumerate(scenarios):
                row = by_key.get((scenario, method))
                if row is None:
                    continue
                xs.append(s_index - 0.4 + width * (m_index + 0.5))
                means.append(getattr(row, f"{metric}_mean"))
                sds.append(getattr(row, f"{metric}_sd"))
            ax.bar(
                xs,
                means,
                width=width,
                yerr=sds,
                capsize=3,
                label=method_label(method),
                color=method_colour(method),
            )
        ax.set_xticks(range(len(scenarios)), [f"scenario {s}" for s in scenarios])
        ax.set_ylabel(label)
        if metric == "logloss":
            ax.set_yscale("symlog", linthresh=1.0)
        ax.legend(
            fontsize="small",
            ncols=min(len(methods), 5),
            loc="upper center",
            bbox_to_anchor=(0.5, -0.1),
            frameon=False,
        )
        ax.set_title("mean ± SD over trials")
        fig.tight_layout()
        path = folder / f"{metric}.png"
        fig.savefig(path)
        plt.close(fig)
        written.append(path)
    return written
