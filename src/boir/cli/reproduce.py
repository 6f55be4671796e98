"""``boir reproduce``: the paper's Table I and II from the published recordings."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from boir.cli.common import (
    DEFAULT_CLI_METHODS,
    add_evaluation_options,
    add_subcommand,
    evaluation_record,
    load_config,
    output_folder,
    parse_compare,
    parse_figure_formats,
    parse_methods,
    print_summary,
    progress_bar,
    run_evaluation,
    write_outputs,
)
from boir.evaluation import MethodConfig
from boir.io.erl import discover, read_recordings, read_truth_csv
from boir.io.outdir import check_output_folder

__all__ = ["add_parser", "run"]


_SUMMARY = "reproduce the paper's Table I and II from the published recordings"


def add_parser(sub: Any) -> None:
    """Register the subcommand."""
    parser = add_subcommand(sub, "reproduce", run, _SUMMARY)
    parser.add_argument(
        "data_dir",
        type=Path,
        metavar="DATA_DIR",
        help="the authors' data_collection folder (data1 .. data4 inside)",
    )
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
    config = load_config(args, MethodConfig.paper())
    methods = parse_methods(args.methods, config, DEFAULT_CLI_METHODS)
    compare = parse_compare(args.compare, methods)
    formats = parse_figure_formats(args.figure_format)
    check_output_folder(args.out, force=args.force)
    truth = None if args.truth is None else read_truth_csv(args.truth)
    total = sum(len(t) for t in discover(args.data_dir).values())
    with progress_bar(total, "reading", quiet=args.quiet) as bar:
        trials = read_recordings(args.data_dir, truth=truth, progress=lambda _t: bar.update(1))
    result = run_evaluation(trials, methods, args, config, compare)
    inputs = (
        [args.data_dir]
        + ([args.truth] if args.truth else [])
        + ([args.params] if args.params else [])
    )
    with output_folder(
        args,
        inputs=inputs,
        config=config,
        methods=methods,
        seeds={"bootstrap": args.seed},
        extra=evaluation_record(args, methods),
    ) as staging:
        write_outputs(
            staging, result, plots=args.plots, formats=formats, error_bars=args.error_bars
        )
    print_summary(args, result)
    return 0
