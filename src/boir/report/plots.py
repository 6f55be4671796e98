"""Figures of an evaluation, drawn with matplotlib (the ``plot`` extra).

matplotlib is imported inside the functions, so ``import boir`` stays light; without the
extra, a :class:`~boir.errors.MissingExtraError` says what to install. Figures are
``matplotlib.figure.Figure`` objects drawn without pyplot, so the caller's backend and
pyplot state are left alone; one Figure can be reused for many plots (:func:`figure`).
Method colours and labels come from the registry (:func:`boir.filters.methods.method_colour`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from boir.errors import MissingExtraError, ParameterError
from boir.filters.methods import method_colour, method_label
from boir.scoring.stats import Table1Row

__all__ = [
    "GOAL_PALETTE",
    "LOG_LOSS_TICKS",
    "bar_charts",
    "figure",
    "goal_style",
    "layout",
    "log_loss_axis",
    "method_colours",
    "metric_charts",
    "save_figure",
    "set_margins",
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


def method_colours(
    methods: Sequence[str], colours: Mapping[str, str] | None = None
) -> dict[str, str]:
    """The colour of each of ``methods``: ``colours`` where it names one, else the registry's
    (:func:`boir.filters.methods.method_colour`); variants (unregistered names) take
    ``_VARIANT_COLOURS`` in order."""
    given = colours or {}
    out: dict[str, str] = {}
    n_variants = 0
    for method in dict.fromkeys(methods):
        colour = given.get(method) or method_colour(method)
        if colour is None:
            colour = _VARIANT_COLOURS[n_variants % len(_VARIANT_COLOURS)]
            n_variants += 1
        out[method] = colour
    return out


def goal_style(index: int) -> tuple[str, str]:
    """``(colour, marker)`` of goal ``index`` (:data:`GOAL_PALETTE`, cycling after 20)."""
    return GOAL_PALETTE[index % len(GOAL_PALETTE)]


def save_figure(fig: Any, path: Path, formats: Sequence[str] | None = None) -> list[Path]:
    """Save ``fig`` as ``path`` with each suffix of ``formats`` (``path`` itself if None).

    PNGs get light compression (flat plots compress well anyway); vector formats are as
    matplotlib writes them, with the layers marked ``rasterized`` embedded as images.
    Returns the files written.
    """
    path = Path(path)
    suffixes = [path.suffix.lstrip(".")] if formats is None else list(dict.fromkeys(formats))
    written = []
    for fmt in suffixes:
        target = path.with_suffix(f".{fmt}")
        if fmt.lower() == "png":
            fig.savefig(target, format="png", pil_kwargs={"compress_level": 1})
        else:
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


def figure(width_in: float, height_in: float, dpi: float, reuse: Any = None) -> Any:
    """A blank ``matplotlib.figure.Figure`` of that size: ``reuse`` cleared, or a new one.

    No pyplot: nothing global changes (no backend switch, no figure manager); ``savefig``
    picks the writer from the file name. MissingExtraError without matplotlib.
    """
    if reuse is not None:
        reuse.clear()
        reuse.set_size_inches(width_in, height_in)
        reuse.set_dpi(dpi)
        return reuse
    try:
        import matplotlib  # noqa: F401  (the package first: a blocked matplotlib fails here)
        from matplotlib.figure import Figure
    except ImportError as err:
        raise MissingExtraError("plots need matplotlib: pip install 'boir[plot]'") from err
    return Figure(figsize=(width_in, height_in), dpi=dpi)


def layout(
    reuse: Any,
    key: str,
    width_in: float,
    height_in: float,
    dpi: float,
    make_axes: Callable[[Any], Any],
) -> tuple[Any, Any]:
    """``(figure, axes)`` for a plot of layout ``key``, reusing what ``reuse`` already holds.

    A figure last drawn with the same layout keeps its axes (and their ticks, the costly
    part of a matplotlib figure): only the data artists and legends are removed. Otherwise
    the figure is cleared (or made, :func:`figure`) and ``make_axes(fig)`` builds the axes.
    The layout is remembered as the figure's label.
    """
    if reuse is not None and reuse.get_label() == key:
        reuse.set_size_inches(width_in, height_in)
        for ax in reuse.axes:
            for container in list(ax.containers):
                container.remove()
            for artist in (*ax.lines, *ax.collections, *ax.images, *ax.patches, *ax.texts):
                artist.remove()
            legend = ax.get_legend()
            if legend is not None:
                legend.remove()
        return reuse, reuse.axes if len(reuse.axes) != 1 else reuse.axes[0]
    fig = figure(width_in, height_in, dpi, reuse)
    axes = make_axes(fig)
    fig.set_label(key)
    return fig, axes


def set_margins(
    fig: Any, left_in: float, right_in: float, bottom_in: float, top_in: float, **spacing: float
) -> None:
    """Fixed margins in inches (``subplots_adjust``): unlike ``tight_layout``, no extra draw.

    The report's layouts are known in advance (titles, labels, legends outside the axes), so
    fixed margins place them as well, and each figure is drawn once, when it is saved.
    """
    width_in, height_in = fig.get_size_inches()
    fig.subplots_adjust(
        left=left_in / width_in,
        right=1.0 - right_in / width_in,
        bottom=bottom_in / height_in,
        top=1.0 - top_in / height_in,
        **spacing,
    )


def _bars_axes(reuse: Any, height_in: float) -> tuple[Any, Any]:
    # One layout for every bar chart: the axes (and their ticks) are kept between charts, the
    # scale, limits and grid reset (a log-loss chart leaves a log scale, fixed limits and a
    # grid behind; the previous chart's data limits would widen the next one's), so a chart
    # looks the same whichever chart the axes last showed.
    fig, ax = layout(reuse, "bars", 7.5, height_in, 110, lambda f: f.subplots())
    ax.set_yscale("linear")
    ax.grid(False)
    ax.relim()
    ax.autoscale(enable=True, axis="y")
    return fig, ax


def _legend_below(fig: Any, ax: Any, n_entries: int) -> None:
    # Below the axes, never over bars; the bottom margin grows with the legend's rows.
    columns = min(max(n_entries, 1), 5)
    ax.legend(
        fontsize="small",
        ncols=columns,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.1),
        frameon=False,
    )
    rows = -(-max(n_entries, 1) // columns)
    set_margins(fig, 0.8, 0.15, 0.8 + 0.22 * (rows - 1), 0.4)


def metric_charts(
    table1: Sequence[Table1Row],
    folder: Path,
    *,
    formats: Sequence[str] = ("png",),
    error_bars: str = "ci",
    metrics: Sequence[str] = ("accuracy", "logloss", "earliness"),
    colours: Mapping[str, str] | None = None,
    reuse: Any = None,
) -> list[Path]:
    """Bar charts of the means per scenario and method, one per metric, in each format.

    Error bars are the 95 % bootstrap intervals of Table I (``error_bars="ci"``; the SD where
    a row has no interval) or the SD (``"sd"``; earliness too). The log-loss axis is
    logarithmic with labelled ticks from 0.01 to 20 (:func:`log_loss_axis`); the earliness
    chart is left out when no row has earliness. Legends sit below the axes, never over bars.
    Writes ``accuracy.*``, ``logloss.*`` and ``earliness.*``; returns the paths.
    ``colours`` overrides the registry's method colours (:func:`method_colours`); ``reuse``
    is a Figure to draw on (see :func:`figure`).
    """
    if error_bars not in ("ci", "sd"):
        raise ParameterError(f"error_bars: expected 'ci' or 'sd', got {error_bars!r}")
    scenarios = list(dict.fromkeys(r.scenario for r in table1))
    methods = list(dict.fromkeys(r.method for r in table1))
    by_key = {(r.scenario, r.method): r for r in table1}
    # Registered methods keep their colours; variants (unregistered names) take others, in
    # order, hatched so they stay apart from the built-ins.
    palette = method_colours(methods, colours)
    hatches = {m: "//" if method_colour(m) is None else None for m in methods}
    written: list[Path] = []
    for metric in metrics:
        if not any(getattr(r, f"{metric}_mean") is not None for r in table1):
            continue
        fig, ax = _bars_axes(reuse, 4.2)
        reuse = fig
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
                color=palette[method],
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
        _legend_below(fig, ax, len(methods))
        what = "95 % BCa bootstrap interval" if shown_ci else "± SD"
        ax.set_title(f"mean over trials, {what}", y=1.0)
        written += save_figure(fig, folder / f"{metric}.png", formats)
    return written


def bar_charts(
    table1: Sequence[Table1Row],
    folder: Path,
    *,
    formats: Sequence[str] | None = None,
    error_bars: str | None = None,
    metrics: Sequence[str] | None = None,
    colours: Mapping[str, str] | None = None,
    reuse: Any = None,
) -> list[Path]:
    """Bar charts of accuracy and log-loss, mean ± SD per scenario and method (paper Fig. 4, 5).

    Writes ``accuracy.png`` and ``logloss.png`` into ``folder`` and returns their paths. With
    ``formats``, ``error_bars`` or ``metrics``, the charts of :func:`metric_charts` instead
    (earliness too, intervals, a labelled log axis, each format). ``colours`` overrides the
    registry's method colours (:func:`method_colours`); ``reuse`` is a Figure to draw on
    (see :func:`figure`).
    """
    if formats is not None or error_bars is not None or metrics is not None:
        return metric_charts(
            table1,
            folder,
            formats=formats or ("png",),
            error_bars=error_bars or "ci",
            metrics=metrics or ("accuracy", "logloss"),
            colours=colours,
            reuse=reuse,
        )
    scenarios = list(dict.fromkeys(r.scenario for r in table1))
    methods = list(dict.fromkeys(r.method for r in table1))
    by_key = {(r.scenario, r.method): r for r in table1}
    palette = method_colours(methods, colours)
    written = []
    for metric, label in (("accuracy", "accuracy (%)"), ("logloss", "log-loss (−log10 P)")):
        fig, ax = _bars_axes(reuse, 4.0)
        reuse = fig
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
                color=palette[method],
            )
        ax.set_xticks(range(len(scenarios)), [f"scenario {s}" for s in scenarios])
        ax.set_ylabel(label)
        if metric == "logloss":
            ax.set_yscale("symlog", linthresh=1.0)
        _legend_below(fig, ax, len(methods))
        ax.set_title("mean ± SD over trials", y=1.0)
        written += save_figure(fig, folder / f"{metric}.png")
    return written
