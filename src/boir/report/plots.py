"""Figures of an evaluation, drawn with matplotlib (the ``plot`` extra).

matplotlib is imported inside the functions, so ``import boir`` stays light; without the
extra, a :class:`~boir.errors.MissingExtraError` says what to install. Figures are
``matplotlib.figure.Figure`` objects drawn without pyplot, so the caller's backend and
pyplot state are left alone; one Figure can be reused for many plots (:func:`figure`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from boir.errors import MissingExtraError
from boir.stats import Table1Row

__all__ = ["METHOD_COLOURS", "bar_charts", "figure"]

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
        fig = reuse = figure(7.5, 4.0, 110, reuse)
        ax = fig.subplots()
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
        ax.set_title("mean ± SD over trials")
        fig.tight_layout()
        path = folder / f"{metric}.png"
        fig.savefig(path)
        written.append(path)
    return written
