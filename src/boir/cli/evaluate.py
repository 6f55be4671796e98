"""``boir evaluate``: run the recognisers on a boir trial folder (simulated or converted)."""

from __future__ import annotations

import argparse
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from boir.cli.common import (
    add_evaluation_options,
    add_subcommand,
    parse_methods,
    print_summary,
    run_evaluation,
    write_outputs,
)
from boir.errors import BoirError, MissingExtraError
from boir.evaluation import Evaluation
from boir.grid import OccupancyGrid
from boir.io.outdir import OutputFolder, check_output_folder
from boir.io.trials import TrialSet, load_trials
from boir.trial import Goal, Trial

__all__ = ["PLOT_EXTRA_NOTE", "add_parser", "run", "trial_set_maps", "write_report"]

#: What the report says when matplotlib is missing.
PLOT_EXTRA_NOTE = (
    "Figures need matplotlib, which is not installed: pip install 'boir[plot]' "
    "and run again to get the maps, belief plots and bar charts."
)


_SUMMARY = "evaluate the recognisers on a boir trial folder"


def add_parser(sub: Any) -> None:
    """Register the subcommand."""
    parser = add_subcommand(sub, "evaluate", run, _SUMMARY)
    parser.add_argument("trials_dir", type=Path, metavar="DIR", help="a boir trial folder")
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
) -> list[str]:
    """Figures and index.html into ``folder``; returns notes (empty if all went well).

    Without matplotlib the page still shows the tables, and says how to get the figures.
    """
    from boir.report.html import write_index

    notes: list[str] = []
    figures = []
    try:
        from boir.report.figures import write_figures

        figures = write_figures(
            folder, trials, result.traces, result.table1, result.scores, maps, titles
        )
    except MissingExtraError:
        notes.append(PLOT_EXTRA_NOTE)
    write_index(
        folder,
        title=title,
        intro=intro,
        table1=result.table1,
        table2=result.table2,
        effect_sizes=result.effect_sizes,
        figures=figures,
        notes=notes,
        files=files,
    )
    return notes


def run(args: argparse.Namespace) -> int:
    """Run ``boir evaluate``.

    Run BOIR, BOIR-AIRM, RBII-1, ECF and ECF-geometric on the trials of a boir trial folder (as
    'boir simulate' writes), print Table I and Table II and write per_trial.csv, table1.csv,
    table2.csv and effect_sizes.csv — the outputs of 'boir reproduce'.
    """
    methods = parse_methods(args.methods)
    check_output_folder(args.out, force=args.force)
    trial_set = load_trials(args.trials_dir)
    trials = trial_set.trials
    result = run_evaluation(trials, methods, args)
    notes: list[str] = []
    with OutputFolder(args.out, force=args.force) as staging:
        written = write_outputs(staging, result, plots=args.plots and not args.report)
        if args.report:
            map_note = None
            try:
                maps = trial_set_maps(trial_set)
            except BoirError as err:
                maps = {}  # a missing map only costs the map figures: say so
                map_note = f"no map figures: {' '.join(str(err).split())}"
            titles = {n: i.title for n, i in trial_set.scenarios.items()}
            notes = write_report(
                staging,
                trials,
                result,
                maps,
                titles,
                title=f"boir evaluation of {args.trials_dir}",
                intro=f"{len(trials)} trials from {args.trials_dir}.",
                files=[p.name for p in written],
            )
            if map_note is not None:
                notes.append(map_note)
    print_summary(args, result, notes)
    return 0
