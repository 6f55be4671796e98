"""``boir reproduce``: the paper's Table I and II from the published recordings."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from boir.cli.options import InputPaths, add_evaluation_options, add_subcommand
from boir.cli.output import progress_bar
from boir.cli.pipeline import evaluation_request, finish_evaluation
from boir.io.erl import discover, read_recordings, read_truth_csv
from boir.io.outdir import check_output_folder
from boir.scoring.evaluation import MethodConfig

__all__ = ["add_parser", "run"]


_INPUTS = InputPaths(
    "data_dir", "DATA_DIR", "the authors' data_collection folder (data1 .. data4 inside)"
)


def add_parser(sub: Any) -> None:
    """Register the subcommand."""
    parser = add_subcommand(sub, "reproduce", run, _INPUTS)
    parser.add_argument(
        "--truth",
        type=Path,
        metavar="CSV",
        help="ground truth (scenario,trial,goals); default: the published table",
    )
    add_evaluation_options(parser)


def run(args: argparse.Namespace) -> int:
    """Run ``boir reproduce``.

    Run BOIR, BOIR-AIRM, RBII-1, ECF and ECF-geometric on the authors' recordings
    (data_collection layout), print Table I and Table II and write per_trial.csv, table1.csv,
    table2.csv, effect_sizes.csv, segments.csv and boir-run.json. Table II has the paper's
    pairs and family unless --compare names others.
    """
    # The authors' recordings: their settings (AIRM over 10 steps, RBII-1 per scenario),
    # with a --params file on top.
    request = evaluation_request(args, MethodConfig.paper())
    check_output_folder(args.out, force=args.force)
    truth = None if args.truth is None else read_truth_csv(args.truth)
    total = sum(len(t) for t in discover(args.data_dir).values())
    with progress_bar(total, "reading", quiet=args.quiet) as bar:
        trials = read_recordings(args.data_dir, truth=truth, progress=lambda _t: bar.update(1))
    inputs = (
        [args.data_dir]
        + ([args.truth] if args.truth else [])
        + ([args.params] if args.params else [])
    )
    return finish_evaluation(args, request, trials, inputs=inputs)
