"""Figures of an evaluation, drawn with matplotlib (the ``plot`` extra).

matplotlib is imported inside the functions, so ``import boir`` stays light; without the
extra, a :class:`~boir.errors.MissingExtraError` says what to install.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from boir.errors import MissingExtraError
from boir.methods import method_colour, method_label
from boir.stats import Table1Row

__all__ = ["bar_charts", "pyplot"]


def pyplot() -> Any:
    """matplotlib.pyplot on the non-interactive Agg backend; MissingExtraError without it."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as err:
        raise MissingExtraError("plots need matplotlib: pip install 'boir[plot]'") from err
    return plt


def bar_charts(table1: Sequence[Table1Row], folder: Path) -> list[Path]:
    """Bar charts of accuracy and log-loss, mean ± SD per scenario and method (paper Fig. 4, 5).

    Writes ``accuracy.png`` and ``logloss.png`` into ``folder`` and returns their paths.
    """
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
