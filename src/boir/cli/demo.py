"""``boir demo``: simulate the four built-in scenarios, compare every method, write a report.

The README's first command. It needs nothing but boir: the scenarios are generated, the trials
simulated, the recognisers run, and a report folder written — ``per_trial.csv``,
``table1.csv``, ``table2.csv``, ``effect_sizes.csv`` (as ``boir reproduce``), the simulated
trials in ``trials/`` (``boir evaluate boir-demo/trials`` runs them again), the figures and
``index.html``. Without matplotlib (the ``plot`` extra) the CSV files and the page with the
tables are still written, and the command says how to get the figures.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from boir.cli.evaluate import REPORT_METRICS, write_report
from boir.cli.options import (
    DEFAULT_CLI_METHODS,
    add_figure_format_option,
    add_output_options,
    add_subcommand,
    default_cache_dir,
    parse_figure_formats,
    usable_cache_dir,
)
from boir.cli.output import format_table1, output_folder, progress_bar, write_outputs
from boir.cli.simulate import (
    add_trial_options,
    check_seed,
    check_trials,
    simulate_arenas,
    write_trial_folder,
)
from boir.errors import MissingExtraError
from boir.geometry.grid import OccupancyGrid
from boir.io.outdir import check_output_folder
from boir.report.pool import FigurePool, figure_pool
from boir.scoring.evaluation import MethodConfig, TrialResults, evaluate_trials, summarize
from boir.sim.arenas import GOAL_EVENT_ARENA, Arena, builtin_arena, builtin_arenas
from boir.sim.operator import OperatorParams
from boir.trial import Goal, Trial

if TYPE_CHECKING:
    from boir.report.figures import ReportFigures

__all__ = ["DEMO_METHODS", "add_parser", "run"]

#: The methods the demo compares: the paper's five (``boir evaluate boir-demo/trials --methods
#: all`` adds CTG and BOIR-CTG).
DEMO_METHODS = DEFAULT_CLI_METHODS


_TITLE = "boir demo: intent recognition on simulated teleoperation"


def add_parser(sub: Any) -> None:
    """Register the subcommand."""
    parser = add_subcommand(sub, "demo", run, quiet="no progress bar, no tables")
    add_output_options(parser, "report folder", metavar="DIR", default=Path("boir-demo"))
    add_trial_options(
        parser, seed_help="random seed (default 0); the same seed gives the same report"
    )
    parser.add_argument(
        "--scenario",
        nargs="+",
        default=None,
        metavar="S",
        help="built-in scenarios to simulate (default the paper's four, 1 2 3 4; "
        f"{GOAL_EVENT_ARENA} has goals that appear and disappear; 'all' for 1 .. "
        f"{GOAL_EVENT_ARENA})",
    )
    add_figure_format_option(parser)
    parser.add_argument(
        "--cache-dir",
        type=Path,
        default=None,
        metavar="DIR",
        help="where the scenarios' path-length fields (and route tables) are kept between "
        "runs (default $BOIR_CACHE_DIR, else $XDG_CACHE_HOME/boir/fields or "
        "~/.cache/boir/fields)",
    )
    parser.add_argument(
        "--no-cache", action="store_true", help="solve the fields afresh and keep nothing"
    )


def run(args: argparse.Namespace) -> int:
    """Run ``boir demo``.

    Simulate 20 teleoperation trials in each of the four built-in scenarios (modelled on the
    paper's; ``--scenario 1 2 3 4 5`` adds goals that come and go), run BOIR, BOIR-AIRM,
    RBII-1, ECF and ECF-geometric, print the Table I-style summary and write a report folder:
    CSV tables, the simulated trials, figures and index.html.
    """
    started = time.perf_counter()
    check_trials(args.trials)
    check_seed(args.seed)
    formats = parse_figure_formats(args.figure_format)
    check_output_folder(args.out, force=args.force)
    names = getattr(args, "scenario", None)
    if names is None:
        arenas = builtin_arenas()
    elif any(n.lower() == "all" for n in names):
        arenas = [*builtin_arenas(), builtin_arena(GOAL_EVENT_ARENA)]
    else:
        arenas = list({a.name: a for a in (builtin_arena(n) for n in names)}.values())
    # The fields of the built-in arenas never change: a second demo loads them. A folder
    # the user named must work (FieldCache says why not); the default one is best effort.
    cache_dir = None
    if not args.no_cache:
        cache_dir = args.cache_dir or usable_cache_dir(default_cache_dir())
    # The figures' helper process starts now: it imports matplotlib on the other core while
    # the trials are simulated, and draws half the figures while this process draws the rest.
    with figure_pool() as pool:
        return _run(args, arenas, cache_dir, formats, pool, started)


def _run(
    args: argparse.Namespace,
    arenas: list[Arena],
    cache_dir: Path | None,
    formats: tuple[str, ...],
    pool: FigurePool | None,
    started: float,
) -> int:
    config = MethodConfig()
    maps = {a.name: (a.grid, a.goals) for a in arenas}
    titles = {a.name: a.title for a in arenas}
    with output_folder(
        args,
        config=config,
        methods=DEMO_METHODS,
        seeds={"simulation": args.seed, "bootstrap": 0},
        extra={
            "trials_per_scenario": args.trials,
            "operator": dataclasses.asdict(OperatorParams()),
        },
    ) as staging:
        figures = _start_figures(staging, maps, titles, formats, pool)
        # One scenario after the other, simulated then evaluated: the helper process draws
        # a scenario's map and belief plot while the next one is simulated.
        trials: list[Trial] = []
        parts: list[TrialResults] = []
        n_trials = args.trials * len(arenas)
        with progress_bar(2 * n_trials, "simulating, evaluating", quiet=args.quiet) as bar:
            for arena in arenas:
                mine = simulate_arenas(
                    [arena], args.trials, args.seed, progress=bar.update, cache_dir=cache_dir
                )
                part = evaluate_trials(
                    mine, DEMO_METHODS, config=config, progress=lambda _trial: bar.update(1)
                )
                if figures is not None:
                    figures.add_scenario(mine, part.traces, part.scores, part.segments)
                trials += mine
                parts.append(part)
        result = summarize(TrialResults.join(parts))
        written = write_outputs(staging, result, plots=False)
        if not args.quiet:
            print("writing the report ...", file=sys.stderr)
        intro = (
            f"{args.trials} simulated trials in each of the scenarios "
            f"{', '.join(a.name for a in arenas)} (seed {args.seed}). The four built-in "
            "scenarios are modelled on the paper's: 1 open area with a change of "
            "intent midway, 2 goals behind obstacles, 3 three sub-areas visited in "
            "sequence, 4 five dispersed goals with two drawn per trial; the operator "
            "clicks (AIRM) in scenarios 3 and 4."
            + (
                f" Scenario {GOAL_EVENT_ARENA}: goals that come and go (a goal appears "
                "mid-way and the operator may turn to it; another disappears)."
                if any(a.name == GOAL_EVENT_ARENA for a in arenas)
                else ""
            )
        )
        files = [p.name for p in written] + ["trials/manifest.json"]
        notes = write_report(
            staging,
            trials,
            result,
            maps,
            titles,
            title=_TITLE,
            intro=intro,
            files=files,
            formats=formats,
            drawer=pool,
            figures=figures,
            # written while the helper draws
            meanwhile=lambda: write_trial_folder(staging / "trials", arenas, trials),
        )
    if not args.quiet:
        print(format_table1(result.table1, result.effect_sizes))
        print("(Table II, the paired comparisons, is in table2.csv and index.html)")
        for note in notes:
            print(f"\nnote: {note}")
        elapsed = time.perf_counter() - started
        print(f"\nwrote {args.out} in {elapsed:.1f} s; open {args.out / 'index.html'}")
    return 0


def _start_figures(
    staging: Path,
    maps: dict[str, tuple[OccupancyGrid, tuple[Goal, ...]]],
    titles: dict[str, str],
    formats: tuple[str, ...],
    pool: FigurePool | None,
) -> ReportFigures | None:
    """The report's figures, to be drawn scenario by scenario; None without matplotlib
    (write_report then says how to get them)."""
    from boir.report.figures import ReportFigures

    try:
        return ReportFigures(
            staging,
            maps,
            titles,
            formats=formats,
            metrics=REPORT_METRICS,
            drawer=pool,
        )
    except MissingExtraError:
        return None
