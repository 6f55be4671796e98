"""Figures of an evaluation, drawn with matplotlib (the ``plot`` extra).

matplotlib is imported inside the functions, so ``import boir`` stays light; without the
extra, a :class:`~boir.errors.MissingExtraError` says what to install. Figures are
``matplotlib.figure.Figure`` objects drawn without pyplot, so the caller's backend and
pyplot state are left alone; one Figure can be reused for many plots (:func:`figure`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from boir.errors import MissingExtraError
from boir.stats import Table1Row

__all__ = ["METHOD_COLOURS", "bar_charts", "figure", "layout", "save_figure", "set_margins"]

#: One colour per method, the same in every figure (the default of every ``colours`` argument).
METHOD_COLOURS = {
    "BOIR": "#1f77b4",
    "BOIR-AIRM": "#2ca02c",
    "RBII-1": "#d62728",
    "ECF": "#ff7f0e",
    "ECF-geometric": "#9467bd",
}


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


def save_figure(fig: Any, path: Path) -> None:
    """``fig.savefig(path)``; a PNG with light compression (flat plots compress well anyway)."""
    if Path(path).suffix.lower() == ".png":
        fig.savefig(path, pil_kwargs={"compress_level": 1})
    else:  # a vector format asked for by name: as matplotlib writes it
        fig.savefig(path)


def bar_charts(
    table1: Sequence[Table1Row],
    folder: Path,
    *,
    colours: Mapping[str, str] | None = None,
    reuse: Any = None,
) -> list[Path]:
    """Bar charts of accuracy and log-loss, mean ± SD per scenario and method (paper Fig. 4, 5).

    Writes ``accuracy.png`` and ``logloss.png`` into ``folder`` and returns their paths.
    ``colours`` maps method names to colours (:data:`METHOD_COLOURS` by default); ``reuse``
    is a Figure to draw on (see :func:`figure`).
    """
    method_colours = METHOD_COLOURS if colours is None else colours
    scenarios = list(dict.fromkeys(r.scenario for r in table1))
    methods = list(dict.fromkeys(r.method for r in table1))
    by_key = {(r.scenario, r.method): r for r in table1}
    written = []
    for metric, label in (("accuracy", "accuracy (%)"), ("logloss", "log-loss (−log10 P)")):
        fig, ax = layout(reuse, "bars", 7.5, 4.0, 110, lambda f: f.subplots())
        reuse = fig
        ax.set_yscale("linear")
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
                label=method,
                color=method_colours.get(method),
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
        ax.set_title("mean ± SD over trials", y=1.0)
        set_margins(fig, 0.75, 0.15, 0.8, 0.4)
        path = folder / f"{metric}.png"
        save_figure(fig, path)
        written.append(path)
    return written
