"""``boir evaluate``: run the recognisers on a boir trial folder (simulated or converted)."""

from __future__ import annotations

import argparse
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from boir.cli.options import InputPaths, add_evaluation_options, add_subcommand
from boir.cli.pipeline import EvaluationRequest, evaluation_request, finish_evaluation
from boir.errors import BoirError, DataError, MissingExtraError
from boir.geometry.grid import OccupancyGrid
from boir.io.outdir import check_output_folder
from boir.io.trials import TrialSet, load_trials
from boir.scoring.evaluation import Evaluation
from boir.scoring.stats import all_pairs
from boir.trial import Goal, Trial

if TYPE_CHECKING:
    from boir.report.figures import Figure, FigureDrawer, ReportFigures

__all__ = [
    "PLOT_EXTRA_NOTE",
    "REPORT_METRICS",
    "add_parser",
    "run",
    "trial_set_maps",
    "write_report",
]

#: What the report says when matplotlib is missing.
PLOT_EXTRA_NOTE = (
    "Figures need matplotlib, which is not installed: pip install 'boir[plot]' "
    "and run again to get the maps, belief plots and bar charts."
)


#: The bar charts of a report.
REPORT_METRICS = ("accuracy", "logloss", "earliness")

_INPUTS = InputPaths(
    "trials_dir", "DIR", "boir trial folders (their scenario names must not clash)", many=True
)


def add_parser(sub: Any) -> None:
    """Register the subcommand."""
    parser = add_subcommand(sub, "evaluate", run, _INPUTS)
    add_evaluation_options(parser)
    parser.add_argument(
        "--report",
        action="store_true",
        help="also write the figures and index.html (figures need boir[plot])",
    )


def trial_set_maps(trial_set: TrialSet) -> dict[str, tuple[OccupancyGrid, Sequence[Goal]]]:
    """``scenario -> (grid, goals)`` for the scenarios whose map the manifest references."""
    maps: dict[str, tuple[OccupancyGrid, Sequence[Goal]]] = {}
    for name, info in trial_set.scenarios.items():
        grid = trial_set.map_grid(name)
        if grid is not None and info.goals:
            maps[name] = (grid, info.goals)
    return maps


def write_report(
    folder: Path,
    trials: Sequence[Trial],
    result: Evaluation,
    maps: Mapping[str, tuple[OccupancyGrid, Sequence[Goal]]],
    titles: Mapping[str, str],
    *,
    title: str,
    intro: str,
    files: Sequence[str],
    formats: Sequence[str] = ("png",),
    error_bars: str = "ci",
    drawer: FigureDrawer | None = None,
    figures: ReportFigures | None = None,
    meanwhile: Callable[[], object] | None = None,
) -> list[str]:
    """Figures and index.html into ``folder``; returns notes (empty if all went well).

    Without matplotlib the page still shows the tables, and says how to get the figures.
    ``drawer`` (:func:`boir.report.pool.figure_pool`) draws the figures with a helper
    process; ``figures``: the figures begun already, scenario by scenario (with ``drawer``);
    ``meanwhile`` is other work for this process, run once while the helper draws (figures
    or not).
    """
    from boir.report.html import write_index

    notes: list[str] = []
    shown: list[Figure] = []
    todo = [meanwhile] if meanwhile is not None else []

    def run_meanwhile() -> None:
        while todo:
            todo.pop()()

    try:
        from boir.report.figures import ReportFigures

        if figures is None:
            figures = ReportFigures(
                folder,
                maps,
                titles,
                formats=formats,
                error_bars=error_bars,
                metrics=REPORT_METRICS,
                drawer=drawer,
            )
        shown = figures.finish(
            trials, result.traces, result.table1, result.scores, result.segments, run_meanwhile
        )
    except MissingExtraError:
        notes.append(PLOT_EXTRA_NOTE)
    run_meanwhile()
    write_index(
        folder,
        title=title,
        intro=intro,
        table1=result.table1,
        table2=result.table2,
        effect_sizes=result.effect_sizes,
        figures=shown,
        notes=notes,
        files=files,
    )
    return notes


def load_trial_sets(folders: Sequence[Path]) -> list[TrialSet]:
    """Load each trial folder; DataError if two of them hold a scenario of the same name."""
    sets = [load_trials(folder) for folder in folders]
    seen: dict[str, Path] = {}
    for trial_set in sets:
        for scenario in dict.fromkeys(t.scenario for t in trial_set.trials):
            if scenario in seen:
                raise DataError(
                    f"scenario {scenario!r} is in both {seen[scenario]} and {trial_set.folder}; "
                    "trial folders evaluated together need distinct scenario names"
                )
            seen[scenario] = trial_set.folder
    return sets


def run(args: argparse.Namespace) -> int:
    """Run ``boir evaluate``.

    Run BOIR, BOIR-AIRM, RBII-1, ECF and ECF-geometric (and any --params variants) on the
    trials of one or more boir trial folders (as 'boir simulate' writes), print Table I and
    Table II and write per_trial.csv, table1.csv, table2.csv, effect_sizes.csv and
    segments.csv — the outputs of 'boir reproduce' — and boir-run.json. Without --compare,
    Table II compares every pair of the methods run.
    """
    request = evaluation_request(args)
    compare = request.compare or all_pairs(request.methods)
    request = EvaluationRequest(request.config, request.methods, compare, request.formats)
    check_output_folder(args.out, force=args.force)
    trial_sets = load_trial_sets(args.trials_dir)
    trials = [t for trial_set in trial_sets for t in trial_set.trials]

    def report(staging: Path, result: Evaluation, written: list[Path]) -> list[str]:
        map_note = None
        maps: dict[str, tuple[OccupancyGrid, Sequence[Goal]]] = {}
        try:
            for trial_set in trial_sets:
                maps.update(trial_set_maps(trial_set))
        except BoirError as err:
            maps = {}  # a missing map only costs the map figures: say so
            map_note = f"no map figures: {' '.join(str(err).split())}"
        titles = {n: i.title for ts in trial_sets for n, i in ts.scenarios.items()}
        where = ", ".join(str(d) for d in args.trials_dir)
        notes = write_report(
            staging,
            trials,
            result,
            maps,
            titles,
            title=f"boir evaluation of {where}",
            intro=f"{len(trials)} trials from {where}.",
            files=[p.name for p in written],
            formats=request.formats,
            error_bars=args.error_bars,
        )
        if map_note is not None:
            notes.append(map_note)
        return notes

    return finish_evaluation(
        args,
        request,
        trials,
        inputs=[*args.trials_dir, *([args.params] if args.params else [])],
        extra={"compare": [list(p) for p in compare]},
        also_write=report if args.report else None,
    )
