"""PNG figures of simulated or recorded trials: maps with trajectories, beliefs over time.

The functions take plain data — grids, goals, trials, traces, tables — never recognisers.
matplotlib is imported lazily (:func:`boir.report.plots.pyplot`); without the ``plot`` extra a
:class:`~boir.errors.MissingExtraError` says what to install.

Examples
--------
>>> import tempfile, pathlib, numpy as np
>>> from boir.grid import OccupancyGrid
>>> from boir.trial import Goal, Observations, Trace, Trial
>>> grid = OccupancyGrid(np.zeros((40, 60), dtype=np.int8), resolution_m=0.1)
>>> goals = (Goal("a", 1.0, 3.0), Goal("b", 5.0, 3.0))
>>> obs = Observations(angle_deg=[[10.0, 40.0]] * 3, path_m=[[3.0, 4.0]] * 3,
...                    euclid_m=[[3.0, 4.0]] * 3)
>>> trial = Trial("1", 1, ("a", "b"), np.arange(3.0), obs, truth_sequence=(0,),
...               poses=[[1.0, 0.5, 1.5], [1.0, 1.0, 1.5], [1.0, 1.5, 1.5]])
>>> trace = Trace("BOIR", np.log([[0.6, 0.4]] * 3))
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> map_figure(folder / "map.png", grid, goals, [trial], {(trial.scenario, 1, "BOIR"): trace}
...            ).name
'map.png'
>>> belief_figure(folder / "belief.png", trial, {"BOIR": trace}).name
'belief.png'
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from boir.grid import OccupancyGrid
from boir.methods import method_colour
from boir.metrics import TrialScore
from boir.report.plots import bar_charts, pyplot
from boir.stats import Table1Row
from boir.trial import Goal, Trace, Trial

__all__ = [
    "GOAL_COLOURS",
    "Figure",
    "belief_figure",
    "map_figure",
    "representative_trial",
    "write_figures",
]

#: One colour per goal index (a, b, c, d, e, ...), the same in every figure.
GOAL_COLOURS = (
    "#1b9e77",
    "#d95f02",
    "#7570b3",
    "#e7298a",
    "#66a61e",
    "#e6ab02",
    "#a6761d",
    "#666666",
)


@dataclass(frozen=True)
class Figure:
    """A figure written to disk, with what the report says about it."""

    path: Path
    caption: str
    section: str


def _goal_colour(index: int) -> str:
    return GOAL_COLOURS[index % len(GOAL_COLOURS)]


def _draw_map(ax: Any, grid: OccupancyGrid) -> None:
    x0, x1, y0, y1 = grid.extent_m
    shade = np.where(grid.occupied, 0.15, np.where(grid.unknown, 0.7, 1.0))
    ax.imshow(
        shade,
        origin="lower",
        extent=(x0, x1, y0, y1),
        cmap="gray",
        vmin=0.0,
        vmax=1.0,
        interpolation="nearest",
    )
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _draw_goals(ax: Any, goals: Sequence[Goal]) -> None:
    for k, goal in enumerate(goals):
        ax.plot(
            goal.x,
            goal.y,
            marker="*",
            markersize=16,
            color=_goal_colour(k),
            markeredgecolor="black",
            zorder=5,
        )
        ax.annotate(
            goal.name,
            (goal.x, goal.y),
            xytext=(6, 6),
            textcoords="offset points",
            fontsize=12,
            fontweight="bold",
            zorder=6,
        )


def map_figure(
    path: Path,
    grid: OccupancyGrid,
    goals: Sequence[Goal],
    trials: Sequence[Trial],
    traces: Mapping[tuple[str, int, str], Trace],
    method: str = "BOIR",
    *,
    title: str = "",
) -> Path:
    """The map with goals and each trial's trajectory, coloured by ``method``'s estimate.

    Each segment between two steps takes the colour of the goal ``method`` recognised at the
    first of them; trials without poses or without a trace of ``method`` are drawn grey or
    skipped. Start points are black dots.

    Parameters
    ----------
    path : Path
        PNG to write.
    grid : OccupancyGrid
    goals : sequence of Goal
    trials : sequence of Trial
    traces : mapping
        ``(scenario, trial, method) -> Trace``, as :class:`boir.evaluation.Evaluation` has.
    method : str
    title : str

    Returns
    -------
    Path
    """
    plt = pyplot()
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D

    x0, x1, y0, y1 = grid.extent_m
    width_in = 7.5
    height_in = max(3.0, min(9.0, width_in * (y1 - y0) / max(x1 - x0, 1e-9) + 0.9))
    fig, ax = plt.subplots(figsize=(width_in, height_in), dpi=100)
    _draw_map(ax, grid)
    for trial in trials:
        if trial.poses is None:
            continue
        xy = trial.poses[:, :2]
        trace = traces.get((trial.scenario, trial.trial, method))
        if trace is None:
            colours: list[str] = ["#888888"] * max(len(xy) - 1, 0)
        else:
            colours = [_goal_colour(int(g)) for g in trace.estimate[:-1]]
        segments = np.stack([xy[:-1], xy[1:]], axis=1)
        ax.add_collection(
            LineCollection(list(segments), colors=colours, linewidths=1.6, alpha=0.8, zorder=3)
        )
        ax.plot(xy[0, 0], xy[0, 1], "o", color="black", markersize=3, zorder=4)
    _draw_goals(ax, goals)
    handles = [
        Line2D([0], [0], color=_goal_colour(k), lw=3, label=f"{method} says {g.name}")
        for k, g in enumerate(goals)
    ]
    ax.legend(
        handles=handles,
        fontsize="small",
        loc="upper center",
        ncols=min(len(goals), 5),
        bbox_to_anchor=(0.5, -0.12),
        frameon=False,
    )
    ax.set_title(title or f"trajectories coloured by the goal {method} recognises")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def belief_figure(
    path: Path, trial: Trial, traces: Mapping[str, Trace], *, title: str = ""
) -> Path:
    """The belief over time of one trial, one panel per method.

    Each panel shows P(goal) per goal; the true goal is the coloured band along the top, intent
    changes are dashed lines and clicks (AIRM) black triangles; where the goal set changes, a
    dotted line in the goal's colour marks it joining (+) or leaving (−), and a goal's curve is
    drawn only while it is in the set.

    Parameters
    ----------
    path : Path
    trial : Trial
    traces : mapping
        ``method -> Trace`` for this trial.
    title : str

    Returns
    -------
    Path
    """
    plt = pyplot()
    methods = list(traces)
    fig, axes = plt.subplots(
        len(methods),
        1,
        figsize=(8.0, 1.7 * len(methods) + 1.0),
        dpi=100,
        sharex=True,
        squeeze=False,
    )
    t = trial.time_s
    truth = trial.truth_per_step
    for ax, method in zip(axes[:, 0], methods, strict=True):
        belief = traces[method].belief
        if trial.goal_events:
            belief = np.where(trial.present_per_step, belief, np.nan)
        for k, name in enumerate(trial.goal_names):
            ax.plot(t, belief[:, k], color=_goal_colour(k), lw=1.6, label=name)
        # The true goal as a band above the plot area (y 1.03 .. 1.12).
        for k in range(trial.n_goals):
            mask = truth == k
            if mask.any():
                ax.fill_between(
                    t, 1.03, 1.12, where=mask, color=_goal_colour(k), step="post", linewidth=0
                )
        for step in trial.change_steps:
            ax.axvline(t[step], color="black", ls="--", lw=0.9)
        for click in trial.clicks:
            ax.plot(t[click.step], 1.0, marker="v", color="black", markersize=8, zorder=5)
        for event in trial.goal_events:
            # A goal joining (+) or leaving (−) the set: a dotted line in the goal's colour.
            ax.axvline(t[event.step], color=_goal_colour(event.goal), ls=":", lw=1.4)
            sign = "+" if event.kind == "added" else "\u2212"
            ax.text(
                t[event.step],
                0.92,
                f" {sign}{trial.goal_names[event.goal]}",
                color=_goal_colour(event.goal),
                fontsize="small",
            )
        ax.set_ylim(-0.02, 1.14)
        ax.set_ylabel("P(goal)")
        ax.set_title(method, loc="left", fontsize="medium", color=method_colour(method, "black"))
    axes[-1, 0].set_xlabel("time (s)")
    # Above the first panel, right of its title: the legend must not hide the curves.
    axes[0, 0].legend(
        fontsize="small",
        ncols=trial.n_goals + 1,
        loc="lower right",
        bbox_to_anchor=(1.0, 1.1),
        frameon=False,
        title="goal:",
        title_fontsize="small",
        alignment="left",
    )
    fig.suptitle(
        title
        or f"scenario {trial.scenario}, trial {trial.trial}: band = true goal, "
        "dashed = intent change, ▼ = click"
    )
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def representative_trial(
    trials: Sequence[Trial], scores: Sequence[TrialScore], method: str = "BOIR"
) -> Trial:
    """The trial whose ``method`` log-loss is the median of its scenario (a typical one)."""
    by_trial = {(s.scenario, s.trial): s.logloss for s in scores if s.method == method}
    ranked = sorted(trials, key=lambda t: (by_trial.get((t.scenario, t.trial), 0.0), t.trial))
    return ranked[(len(ranked) - 1) // 2]


def write_figures(
    folder: Path,
    trials: Sequence[Trial],
    traces: Mapping[tuple[str, int, str], Trace],
    table1: Sequence[Table1Row],
    scores: Sequence[TrialScore],
    maps: Mapping[str, tuple[OccupancyGrid, Sequence[Goal]]],
    titles: Mapping[str, str] | None = None,
) -> list[Figure]:
    """Every figure of a report: bars, and per scenario a map and a belief plot.

    Parameters
    ----------
    folder : Path
        Where the PNGs go (``accuracy.png``, ``logloss.png``, ``map_S.png``, ``belief_S.png``).
    trials, traces, table1, scores
        The trials and what an evaluation made of them.
    maps : mapping
        ``scenario -> (grid, goals)``; scenarios without a map get no map figure.
    titles : mapping, optional
        ``scenario -> title`` for captions.

    Returns
    -------
    list of Figure
    """
    names = dict(titles or {})
    figures: list[Figure] = []
    bars = bar_charts(table1, folder)
    captions = {
        "accuracy": "Accuracy per scenario and method, mean ± SD over trials (the paper's Fig. 4).",
        "logloss": "Log-loss (−log10 of the probability given to the true goal) per "
        "scenario and method, mean ± SD over trials (the paper's Fig. 5); "
        "symmetric-log axis.",
    }
    for path in bars:
        figures.append(Figure(path, captions.get(path.stem, path.stem), "summary"))
    scenarios = list(dict.fromkeys(t.scenario for t in trials))
    for scenario in scenarios:
        mine = [t for t in trials if t.scenario == scenario]
        label = f"scenario {scenario}" + (f" ({names[scenario]})" if names.get(scenario) else "")
        if scenario in maps:
            grid, goals = maps[scenario]
            path = map_figure(
                folder / f"map_{scenario}.png",
                grid,
                goals,
                mine,
                traces,
                title=f"scenario {scenario}: trajectories coloured by BOIR's estimate",
            )
            figures.append(
                Figure(
                    path,
                    f"{label}: the map, the goals (stars) and the "
                    f"{len(mine)} trajectories, each step coloured by the "
                    "goal BOIR recognised there.",
                    scenario,
                )
            )
        chosen = representative_trial(mine, scores)
        methods = list(
            dict.fromkeys(m for (s, k, m) in traces if s == scenario and k == chosen.trial)
        )
        mine_traces = {m: traces[(scenario, chosen.trial, m)] for m in methods}
        path = belief_figure(
            folder / f"belief_{scenario}.png",
            chosen,
            mine_traces,
            title=f"scenario {scenario}, trial {chosen.trial}: band = true goal, "
            "dashed = intent change, ▼ = click",
        )
        figures.append(
            Figure(
                path,
                f"{label}, trial {chosen.trial} (median BOIR log-loss): the "
                "belief of each method over time; the band on top is the "
                "true goal, dashed lines are intent changes, ▼ clicks.",
                scenario,
            )
        )
    return figures
