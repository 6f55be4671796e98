"""Figures (PNG, PDF, SVG) of trials: maps with trajectories, beliefs over time.

The functions take plain data — grids, goals, trials, traces, tables — never recognisers.
matplotlib is imported lazily (:func:`boir.report.plots.figure`, a ``matplotlib.figure.Figure``
without pyplot, so the caller's backend is never switched); without the ``plot`` extra a
:class:`~boir.errors.MissingExtraError` says what to install. :func:`write_figures` draws
every figure of a report, on one reused Figure per layout; each figure is a
:class:`FigureJob` (plain data), so a helper process (:mod:`boir.report.pool`) can draw some
of them, with the same files as a result.

Examples
--------
>>> import tempfile, pathlib, numpy as np
>>> from boir.geometry.grid import OccupancyGrid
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

import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from boir.errors import ParameterError
from boir.geometry.grid import OccupancyGrid
from boir.report.plots import (
    GOAL_PALETTE,
    bar_charts,
    figure,
    goal_style,
    layout,
    method_colours,
    save_figure,
    set_margins,
)
from boir.scoring.metrics import SegmentRow, TrialScore
from boir.scoring.stats import Table1Row
from boir.trial import Goal, Trace, Trial

if TYPE_CHECKING:  # only its type: the figures' helper process loads no evaluation
    from boir.scoring.evaluation import Evaluation

__all__ = [
    "GOAL_COLOURS",
    "GOAL_MARKERS",
    "Figure",
    "FigureDrawer",
    "FigureJob",
    "ReportFigures",
    "belief_figure",
    "canvas_for",
    "draw_job",
    "map_figure",
    "representative_trial",
    "write_figures",
]

#: One colour per goal index (a, b, c, d, e, ...), the same in every figure; with
#: :data:`GOAL_MARKERS` distinct for 20 goals (:data:`boir.report.plots.GOAL_PALETTE`).
GOAL_COLOURS = tuple(colour for colour, _marker in GOAL_PALETTE)
#: One marker per goal index, paired with :data:`GOAL_COLOURS`.
GOAL_MARKERS = tuple(marker for _colour, marker in GOAL_PALETTE)


@dataclass(frozen=True)
class Figure:
    """A figure written to disk, with what the report says about it."""

    path: Path
    caption: str
    section: str


def _goal_colour(index: int) -> str:
    return GOAL_COLOURS[index % len(GOAL_COLOURS)]


def _draw_map(ax: Any, grid: OccupancyGrid) -> None:
    from matplotlib import colormaps

    x0, x1, y0, y1 = grid.extent_m
    # Grey levels of occupied, unknown and free cells, as the colours the "gray" colour map
    # gives them, so that matplotlib draws an RGBA image without normalising and colour
    # mapping the map's cells at every draw.
    levels = colormaps["gray"](np.array([0.15, 0.7, 1.0]), bytes=True)
    shade = levels[np.where(grid.occupied, 0, np.where(grid.unknown, 1, 2))]
    ax.imshow(
        shade,
        origin="lower",
        extent=(x0, x1, y0, y1),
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
    formats: Sequence[str] = (),
    reuse: Any = None,
) -> Path:
    """The map with goals and each trial's trajectory, coloured by ``method``'s estimate.

    Each segment between two steps takes the colour of the goal ``method`` recognised at the
    first of them; trials without poses or without a trace of ``method`` are drawn grey or
    skipped. Start points are black dots.

    Parameters
    ----------
    path : Path
        The figure to write (PNG, PDF or SVG, by its suffix).
    grid : OccupancyGrid
    goals : sequence of Goal
    trials : sequence of Trial
    traces : mapping
        ``(scenario, trial, method) -> Trace``, as :class:`boir.scoring.evaluation.Evaluation` has.
    method : str
    title : str
    formats : sequence of str
        Also save the figure in these formats (``"pdf"``, ``"svg"``), beside ``path``.
    reuse : matplotlib Figure, optional
        Drawn on (cleared) instead of a new Figure.

    Returns
    -------
    Path
    """
    x0, x1, y0, y1 = grid.extent_m
    width_in = 7.5
    height_in = max(3.0, min(9.0, width_in * (y1 - y0) / max(x1 - x0, 1e-9) + 0.9))
    fig, ax = layout(reuse, "map", width_in, height_in, 100, lambda f: f.subplots())
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D

    _draw_map(ax, grid)
    # Every trajectory in one collection (one draw call); rasterised in vector output, where
    # thousands of segments would otherwise each be a path.
    segments: list[np.ndarray] = []
    colours: list[str] = []
    starts: list[np.ndarray] = []
    for trial in trials:
        if trial.poses is None:
            continue
        xy = trial.poses[:, :2]
        trace = traces.get((trial.scenario, trial.trial, method))
        if trace is None:
            colours += ["#888888"] * max(len(xy) - 1, 0)
        else:
            colours += [_goal_colour(int(g)) for g in trace.estimate[:-1]]
        segments.append(np.stack([xy[:-1], xy[1:]], axis=1))
        starts.append(xy[0])
    if segments:
        all_segments: Any = np.concatenate(segments)  # (M, 2, 2); matplotlib takes arrays
        ax.add_collection(
            LineCollection(
                all_segments,
                colors=colours,
                linewidths=1.6,
                alpha=0.8,
                zorder=3,
                rasterized=True,
            )
        )
        first = np.array(starts)
        ax.plot(first[:, 0], first[:, 1], "o", color="black", markersize=3, zorder=4)
    _draw_goals(ax, goals)
    handles = [
        Line2D(
            [0],
            [0],
            color=_goal_colour(k),
            marker=goal_style(k)[1],
            lw=3,
            label=f"{method} says {g.name}",
        )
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
    ax.set_title(title or f"trajectories coloured by the goal {method} recognises", y=1.0)
    rows_of_legend = -(-len(goals) // 5)
    set_margins(fig, 0.75, 0.2, 0.75 + 0.25 * rows_of_legend, 0.4)
    save_figure(fig, path, _with_suffix(path, formats))
    return path


def belief_figure(
    path: Path,
    trial: Trial,
    traces: Mapping[str, Trace],
    *,
    title: str = "",
    settle_s: Mapping[str, Sequence[float | None]] | None = None,
    formats: Sequence[str] = (),
    colours: Mapping[str, str] | None = None,
    reuse: Any = None,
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
    settle_s : mapping, optional
        ``method -> settle time (s) of each segment`` (None: never settled), marked in each
        panel as a ◆ on the top band at the segment's settle time.
    formats : sequence of str
        Also save the figure in these formats, beside ``path``.
    colours : mapping, optional
        Method name → colour of its panel title (the registry's,
        :func:`boir.filters.methods.method_colour`, where not given).
    reuse : matplotlib Figure, optional
        Drawn on (cleared) instead of a new Figure.

    Returns
    -------
    Path
    """
    methods = list(traces)
    panel_colours = method_colours(methods, colours)
    from matplotlib.ticker import MaxNLocator

    fig, axes = layout(
        reuse,
        f"belief-{len(methods)}",
        8.0,
        1.7 * len(methods) + 1.0,
        100,
        lambda f: f.subplots(len(methods), 1, sharex=True, squeeze=False),
    )
    axes = np.asarray(axes).reshape(len(methods), 1)
    t = trial.time_s
    truth = trial.truth_per_step
    # The true goal's band, the same in every panel: its runs as (start, width) per goal,
    # drawn as a few bars (a step-wise fill over every time step costs far more to build).
    # A step's goal holds until the next step's time, as a step="post" fill draws it.
    edges = np.flatnonzero(np.diff(truth)) + 1
    run_starts = np.concatenate(([0], edges))
    run_ends = np.concatenate((edges, [len(truth) - 1]))
    band: dict[int, list[tuple[float, float]]] = {}
    for a, b in zip(run_starts.tolist(), run_ends.tolist(), strict=True):
        if len(truth) and b > a:
            band.setdefault(int(truth[a]), []).append((float(t[a]), float(t[b] - t[a])))
    for ax, method in zip(axes[:, 0], methods, strict=True):
        belief = traces[method].belief
        if trial.goal_events:
            belief = np.where(trial.present_per_step, belief, np.nan)
        for k, name in enumerate(trial.goal_names):
            ax.plot(t, belief[:, k], color=_goal_colour(k), lw=1.6, label=name, rasterized=True)
        # The true goal as a band above the plot area (y 1.03 .. 1.12).
        for k, runs in band.items():
            if 0 <= k < trial.n_goals:
                ax.broken_barh(runs, (1.03, 0.09), color=_goal_colour(k), linewidth=0)
        n_marks = max(1, trial.n_steps // 12)
        for k in range(trial.n_goals):
            # A marker every few steps tells goals apart beyond their colour (20+ goals).
            ax.plot(
                t[::n_marks],
                belief[::n_marks, k],
                ls="none",
                marker=goal_style(k)[1],
                markersize=3.5,
                color=_goal_colour(k),
            )
        for step in trial.change_steps:
            ax.axvline(t[step], color="black", ls="--", lw=0.9)
        # Markers of one kind as one artist each (an artist costs more to draw than a point).
        starts = [0, *trial.change_steps]
        settled = [
            t[starts[k]] + settle
            for k, settle in enumerate((settle_s or {}).get(method, ()))
            if settle is not None and k < len(starts)
        ]
        if settled:
            ax.plot(
                settled,
                [1.075] * len(settled),
                ls="none",
                marker="D",
                color="black",
                markersize=5,
                zorder=6,
                clip_on=False,
            )
        if trial.clicks:
            ax.plot(
                [t[click.step] for click in trial.clicks],
                [1.0] * len(trial.clicks),
                ls="none",
                marker="v",
                color="black",
                markersize=8,
                zorder=5,
            )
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
        ax.set_yticks([0.0, 0.5, 1.0])
        ax.xaxis.set_major_locator(MaxNLocator(nbins=6))
        if ax is not axes[-1, 0]:  # shared time axis: its ticks only under the last panel
            ax.tick_params(axis="x", bottom=False)
        ax.set_ylabel("P(goal)")
        ax.set_title(  # (a fixed y: matplotlib then skips measuring the axis for it)
            method, loc="left", fontsize="medium", color=panel_colours[method], y=1.0
        )
    for ax in axes[:, 0]:  # the data limits of this trial only (axes may be reused)
        ax.relim()
        ax.autoscale_view()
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
        + (", ◆ = settled" if settle_s else "")
    )
    set_margins(fig, 0.75, 0.15, 0.55, 0.95, hspace=0.45)
    save_figure(fig, path, _with_suffix(path, formats))
    return path


def _with_suffix(path: Path, formats: Sequence[str]) -> list[str]:
    # ``path`` in its own format first, then the others asked for (each once).
    return list(dict.fromkeys([Path(path).suffix.lstrip(".") or "png", *formats]))


def representative_trial(
    trials: Sequence[Trial], scores: Sequence[TrialScore], method: str = "BOIR"
) -> Trial:
    """The trial whose ``method`` log-loss is the median of its scenario (a typical one)."""
    by_trial = {(s.scenario, s.trial): s.logloss for s in scores if s.method == method}
    ranked = sorted(trials, key=lambda t: (by_trial.get((t.scenario, t.trial), 0.0), t.trial))
    return ranked[(len(ranked) - 1) // 2]


@dataclass(frozen=True)
class FigureJob:
    """One figure of a report to draw: which kind, with which arguments, and its caption.

    Plain data (picklable), so that another process can draw it (:mod:`boir.report.pool`):
    :func:`draw_job` draws it there or here alike.

    Attributes
    ----------
    kind : str
        ``"bars"`` (:func:`boir.report.plots.bar_charts`, one metric), ``"map"``
        (:func:`map_figure`) or ``"belief"`` (:func:`belief_figure`); also the layout whose
        canvas it is drawn on.
    arguments : dict
        The drawing function's arguments, but ``reuse``.
    caption : str
        What the report says under it (bar charts: empty, their captions go by metric).
    section : str
        The report's section: ``"summary"`` or the scenario.
    """

    kind: str
    arguments: dict[str, Any]
    caption: str = ""
    section: str = "summary"


#: Size (inches) and resolution of each layout's canvas when it is made; each plot sets its
#: own size. The bar charts keep the 100 dpi they have always been saved at (a reused
#: Figure saves at the resolution it was made with).
_CANVASES = {"bars": (7.5, 4.0, 100), "map": (7.5, 4.0, 100), "belief": (8.0, 4.0, 100)}


def canvas_for(canvases: dict[str, Any], kind: str) -> Any:
    """The Figure that plots of layout ``kind`` are drawn on, made at its first use.

    MissingExtraError without matplotlib.
    """
    if kind not in canvases:
        canvases[kind] = figure(*_CANVASES[kind])
    return canvases[kind]


def draw_job(job: FigureJob, canvases: dict[str, Any]) -> list[Path]:
    """Draw ``job`` on its layout's Figure in ``canvases``; returns the files written.

    A plot on a reused Figure looks as on a new one (:func:`boir.report.plots.layout`), so a
    figure's files do not depend on what the Figure showed before, nor on which process drew
    it.
    """
    if job.kind not in _CANVASES:
        raise ParameterError(f"figure job: unknown kind {job.kind!r}; expected bars, map or belief")
    reuse = canvas_for(canvases, job.kind)
    if job.kind == "bars":
        return bar_charts(**job.arguments, reuse=reuse)
    if job.kind == "map":
        return [map_figure(**job.arguments, reuse=reuse)]
    return [belief_figure(**job.arguments, reuse=reuse)]


class FigureDrawer(Protocol):
    """Draws figure jobs, in another process too (:class:`boir.report.pool.FigurePool`)."""

    def add(self, jobs: Sequence[FigureJob]) -> None:
        """Start on ``jobs`` while the caller goes on (their files come with the next run)."""
        ...

    def run(
        self,
        jobs: Sequence[FigureJob],
        draw_here: Callable[[FigureJob], list[Path]],
        meanwhile: Callable[[], object] | None = None,
        *,
        share_from: int = 0,
    ) -> list[list[Path]]:
        """Draw ``jobs`` and those added since the last run (some with ``draw_here``, once
        ``share_from`` are waiting), running ``meanwhile`` once; the files of each, added
        ones first."""
        ...


_CAPTIONS = {
    "accuracy": "Accuracy per scenario and method, mean and {spread} over trials "
    "(the paper's Fig. 4).",
    "logloss": "Log-loss (−log10 of the probability given to the true goal) per "
    "scenario and method, mean and {spread} over trials (the paper's Fig. 5); log axis.",
    "earliness": "Earliness per scenario and method: the mean over trials of the "
    "fraction of each segment that passed before the method settled on the true goal "
    "(0 = at once, 1 = never), with {spread}.",
}

#: Figures waiting from which a process without matplotlib loaded imports it to draw too.
_SHARE_FROM = 4

#: The order jobs are handed out in, costliest first (a belief plot has a panel per method),
#: so that two processes drawing them finish at about the same time.
_COST_ORDER = {"belief": 0, "map": 1, "bars": 2}


class ReportFigures:
    """The figures of a report, drawn scenario by scenario as their data are ready.

    :meth:`add_scenario` plans a scenario's map and belief plot as soon as its trials are
    evaluated (a :class:`FigureDrawer`'s helper starts on them at once); :meth:`finish` adds
    the bar charts (which need every scenario's Table I rows) and whatever scenario was not
    added, draws what is left and returns the figures in the report's order: bars, then
    per scenario its map and belief plot. :func:`write_figures` is all of it at once.

    Parameters
    ----------
    folder : Path
        Where the figures go.
    maps : mapping
        ``scenario -> (grid, goals)``; scenarios without a map get no map figure.
    titles : mapping, optional
        ``scenario -> title`` for captions.
    formats, error_bars, metrics, colours
        As :func:`write_figures`'s.
    drawer : FigureDrawer, optional
        Draws with a helper process (:class:`boir.report.pool.FigurePool`).

    Raises
    ------
    MissingExtraError
        Without matplotlib: here, before any figure is drawn (with a drawer, whose helper
        imports matplotlib, when one would be drawn here).
    """

    def __init__(
        self,
        folder: Path,
        maps: Mapping[str, tuple[OccupancyGrid, Sequence[Goal]]],
        titles: Mapping[str, str] | None = None,
        *,
        formats: Sequence[str] = ("png",),
        error_bars: str = "ci",
        metrics: Sequence[str] = ("accuracy", "logloss"),
        colours: Mapping[str, str] | None = None,
        drawer: FigureDrawer | None = None,
    ) -> None:
        self.folder = Path(folder)
        self._maps = dict(maps)
        self._titles = dict(titles or {})
        self._formats = tuple(formats)
        self._shown = next((f for f in ("png", "svg") if f in formats), "png")
        self._error_bars = error_bars
        self._metrics = tuple(dict.fromkeys(metrics))
        self._colours = colours
        self._drawer = drawer
        self._canvases: dict[str, Any] = {}
        if drawer is None:  # matplotlib, or MissingExtraError, here and now
            canvas_for(self._canvases, "bars")
        self._added: dict[str, list[FigureJob]] = {}  # scenario -> its jobs
        self._early: list[FigureJob] = []  # those of add_scenario, in the order handed out

    def add_scenario(
        self,
        trials: Sequence[Trial],
        traces: Mapping[tuple[str, int, str], Trace],
        scores: Sequence[TrialScore],
        segments: Sequence[SegmentRow] = (),
    ) -> None:
        """Plan (and with a drawer, start drawing) the figures of ``trials``' scenario.

        ``trials`` are all the trials of one scenario; ``traces``, ``scores`` and
        ``segments`` may hold other scenarios' too.
        """
        scenarios = list(dict.fromkeys(t.scenario for t in trials))
        if len(scenarios) != 1 or scenarios[0] in self._added:
            raise ParameterError(
                f"add_scenario: expected the trials of one scenario not added before, got "
                f"scenarios {scenarios}"
            )
        jobs = self._scenario_jobs(scenarios[0], trials, traces, scores, segments)
        self._added[scenarios[0]] = jobs
        self._early += _costliest_first(jobs)
        if self._drawer is not None:
            self._drawer.add(_costliest_first(jobs))

    def jobs(self, trials: Sequence[Trial], evaluation: Evaluation) -> list[FigureJob]:
        """Every figure of the report on ``evaluation`` (of ``trials``) as a job, none drawn,
        in the report's order: the bars, then per scenario its map and belief plot."""
        jobs = [self._bars_job(evaluation.table1, metric) for metric in self._metrics]
        for scenario in dict.fromkeys(t.scenario for t in trials):
            mine = [t for t in trials if t.scenario == scenario]
            jobs += self._scenario_jobs(
                scenario, mine, evaluation.traces, evaluation.scores, evaluation.segments
            )
        return jobs

    def finish(
        self,
        trials: Sequence[Trial],
        traces: Mapping[tuple[str, int, str], Trace],
        table1: Sequence[Table1Row],
        scores: Sequence[TrialScore],
        segments: Sequence[SegmentRow] = (),
        meanwhile: Callable[[], object] | None = None,
    ) -> list[Figure]:
        """Draw what is left (bars; scenarios not added) and return every figure.

        ``meanwhile`` is other work for this process, run once while the drawer's helper
        draws (without a drawer: before the figures).
        """
        bars = [self._bars_job(table1, metric) for metric in self._metrics]
        order = list(dict.fromkeys(t.scenario for t in trials))
        late: list[FigureJob] = []
        for scenario in order:
            if scenario not in self._added:
                mine = [t for t in trials if t.scenario == scenario]
                self._added[scenario] = self._scenario_jobs(
                    scenario, mine, traces, scores, segments
                )
                late += self._added[scenario]
        early, self._early = self._early, []
        if self._drawer is None:
            todo = _costliest_first([*early, *late, *bars])
            if meanwhile is not None:
                meanwhile()
            drawn = [self._draw_here(job) for job in todo]
        else:
            todo = [*early, *_costliest_first([*late, *bars])]  # the drawer's order
            # This process draws too, at once where matplotlib is loaded here already, else
            # only if more figures are waiting than importing it costs (about three).
            drawn = self._drawer.run(
                todo[len(early) :],
                self._draw_here,
                meanwhile,
                share_from=0 if "matplotlib.figure" in sys.modules else _SHARE_FROM,
            )
        written = {id(job): paths for job, paths in zip(todo, drawn, strict=True)}
        spread = "95 % bootstrap interval" if self._error_bars == "ci" else "± SD"
        figures: list[Figure] = []
        for job in [*bars, *(j for s in order if s in self._added for j in self._added[s])]:
            for path in written[id(job)]:
                if path.suffix == f".{self._shown}":
                    caption = job.caption or _CAPTIONS.get(path.stem, path.stem).format(
                        spread=spread
                    )
                    figures.append(Figure(path, caption, job.section))
        return figures

    def _draw_here(self, job: FigureJob) -> list[Path]:
        return draw_job(job, self._canvases)

    def _bars_job(self, table1: Sequence[Table1Row], metric: str) -> FigureJob:
        arguments = {
            "table1": list(table1),
            "folder": self.folder,
            "formats": [self._shown, *(f for f in self._formats if f != self._shown)],
            "error_bars": self._error_bars,
            "metrics": (metric,),
            "colours": self._colours,
        }
        return FigureJob("bars", arguments)

    def _scenario_jobs(
        self,
        scenario: str,
        mine: Sequence[Trial],
        traces: Mapping[tuple[str, int, str], Trace],
        scores: Sequence[TrialScore],
        segments: Sequence[SegmentRow],
    ) -> list[FigureJob]:
        """The map (if the scenario has one) and belief plot of ``scenario``, in that order.

        Each job carries only the data its figure shows: a map the scenario's trials and
        their ``BOIR`` traces, a belief plot its trial's traces.
        """
        extra = [f for f in self._formats if f != self._shown]
        label = f"scenario {scenario}" + (
            f" ({self._titles[scenario]})" if self._titles.get(scenario) else ""
        )
        jobs: list[FigureJob] = []
        if scenario in self._maps:
            grid, goals = self._maps[scenario]
            boir = {
                key: traces[key]
                for t in mine
                if (key := (scenario, t.trial, "BOIR")) in traces  # what the map shows
            }
            arguments: dict[str, Any] = {
                "path": self.folder / f"map_{scenario}.{self._shown}",
                "grid": grid,
                "goals": tuple(goals),
                "trials": list(mine),
                "traces": boir,
                "title": f"scenario {scenario}: trajectories coloured by BOIR's estimate",
                "formats": extra,
            }
            caption = (
                f"{label}: the map, the goals (stars) and the {len(mine)} trajectories, each "
                "step coloured by the goal BOIR recognised there."
            )
            jobs.append(FigureJob("map", arguments, caption, scenario))
        chosen = representative_trial(mine, scores)
        methods = list(
            dict.fromkeys(m for (s, k, m) in traces if s == scenario and k == chosen.trial)
        )
        mine_traces = {m: traces[(scenario, chosen.trial, m)] for m in methods}
        settle: dict[str, list[float | None]] = {m: [] for m in mine_traces}
        for row in segments:
            if row.scenario == scenario and row.trial == chosen.trial and row.method in settle:
                seg = row.segment
                settle[row.method].append(seg.settle_s if seg.settled else None)
        arguments = {
            "path": self.folder / f"belief_{scenario}.{self._shown}",
            "trial": chosen,
            "traces": mine_traces,
            "title": f"scenario {scenario}, trial {chosen.trial}: band = true goal, "
            "dashed = intent change, ▼ = click" + (", ◆ = settled" if segments else ""),
            "settle_s": settle,
            "formats": extra,
            "colours": self._colours,
        }
        caption = (
            f"{label}, trial {chosen.trial} (median BOIR log-loss): the belief of each method "
            "over time; the band on top is the true goal, dashed lines are intent changes, "
            "▼ clicks."
        )
        jobs.append(FigureJob("belief", arguments, caption, scenario))
        return jobs


def _costliest_first(jobs: Sequence[FigureJob]) -> list[FigureJob]:
    return sorted(jobs, key=lambda job: _COST_ORDER.get(job.kind, 0))


def write_figures(
    folder: Path,
    trials: Sequence[Trial],
    traces: Mapping[tuple[str, int, str], Trace],
    table1: Sequence[Table1Row],
    scores: Sequence[TrialScore],
    maps: Mapping[str, tuple[OccupancyGrid, Sequence[Goal]]],
    titles: Mapping[str, str] | None = None,
    *,
    formats: Sequence[str] = ("png",),
    error_bars: str = "ci",
    segments: Sequence[SegmentRow] = (),
    metrics: Sequence[str] = ("accuracy", "logloss"),
    colours: Mapping[str, str] | None = None,
    drawer: FigureDrawer | None = None,
    meanwhile: Callable[[], object] | None = None,
) -> list[Figure]:
    """Every figure of a report: bars, and per scenario a map and a belief plot.

    They are drawn on one matplotlib Figure per layout (bars, maps, beliefs), whose axes
    are kept from one plot to the next (:func:`boir.report.plots.layout`);
    :class:`ReportFigures` draws them scenario by scenario instead.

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
    formats : sequence of str
        Formats of every figure (``png``, ``pdf``, ``svg``); the report shows the PNG (else
        the SVG) and links the others.
    error_bars : str
        ``"ci"`` (95 % bootstrap intervals) or ``"sd"`` on the bar charts.
    segments : sequence of SegmentRow
        The evaluation's segments: belief plots mark each segment's settle time.
    metrics : sequence of str
        The bar charts: ``accuracy``, ``logloss`` and, if asked, ``earliness``.
    colours : mapping, optional
        Method name → colour, where not the registry's (:func:`boir.filters.methods.method_colour`).
    drawer : FigureDrawer, optional
        Draws the figures with a helper process (:class:`boir.report.pool.FigurePool`);
        the files are the same as without it. Default: all drawn here, one after the other.
    meanwhile : callable, optional
        Other work for this process, run once while the drawer's helper draws (without a
        drawer: before the figures).

    Returns
    -------
    list of Figure
    """
    plan = ReportFigures(
        folder,
        maps,
        titles,
        formats=formats,
        error_bars=error_bars,
        metrics=metrics,
        colours=colours,
        drawer=drawer,
    )
    return plan.finish(trials, traces, table1, scores, segments, meanwhile)
