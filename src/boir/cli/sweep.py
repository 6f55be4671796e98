"""``boir sweep``: score a grid of parameter settings on trials (batched; Dask optional)."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from boir.cli.fitdata import add_data_options, add_dist_options, load_data, runner_from_args
from boir.cli.options import InputPaths, add_subcommand, parse_methods
from boir.cli.output import output_folder
from boir.errors import MissingExtraError, ParameterError
from boir.filters.methods import get_method
from boir.fitting.sweep import SweepRow, sweep
from boir.io.outdir import check_output_folder
from boir.io.sweepfile import write_sweep_csv

__all__ = ["add_parser", "parse_grid", "run"]


def add_parser(sub: Any) -> None:
    """Register the subcommand."""
    parser = add_subcommand(
        sub, "sweep", run, InputPaths("data", "DATA", "trial folders", many=True)
    )
    add_data_options(parser, "sweep")
    parser.add_argument(
        "--grid",
        action="append",
        required=True,
        metavar="NAME=SPEC",
        help="a swept parameter: NAME=START:STOP:COUNT (evenly spaced, ends included) or "
        "NAME=V1,V2,...; names as boir fit reports them (angle_rate per degree, path_rate per "
        "metre, switch_probability, rate_per_m, heading_gain ...) or the method's own",
    )
    parser.add_argument(
        "--by",
        choices=["scenario"],
        help="rows per scenario only (default: per scenario and over all trials)",
    )
    add_dist_options(parser)
    parser.add_argument("--out", required=True, type=Path, metavar="OUT_DIR", help="output folder")
    parser.add_argument("--force", action="store_true", help="write into a non-empty OUT_DIR")


def parse_grid(specs: Sequence[str]) -> dict[str, list[float]]:
    """``["angle_rate=0.005:0.05:10", "switch_probability=0.1,0.2"]`` as name -> values.

    Raises
    ------
    ParameterError
        Naming the malformed spec.
    """
    out: dict[str, list[float]] = {}
    for spec in specs:
        name, sep, body = spec.partition("=")
        name = name.strip()
        if not sep or not name or not body.strip():
            raise ParameterError(f"--grid {spec!r}: expected NAME=START:STOP:COUNT or NAME=V1,V2")
        if name in out:
            raise ParameterError(f"--grid: {name} is swept twice")
        try:
            if ":" in body:
                start, stop, count = body.split(":")
                n = int(count)
                if n < 1:
                    raise ValueError("count")
                values = np.linspace(float(start), float(stop), n).tolist()
            else:
                values = [float(v) for v in body.split(",")]
        except ValueError:
            raise ParameterError(
                f"--grid {spec!r}: expected NAME=START:STOP:COUNT (COUNT >= 1) or NAME=V1,V2"
            ) from None
        out[name] = [float(v) for v in values]
    return out


def _heatmaps(folder: Path, grid: dict[str, list[float]], rows: Sequence[SweepRow]) -> list[Path]:
    from boir.report.fitreport import heatmap_figure

    x_name, y_name = list(grid)
    xs, ys = grid[x_name], grid[y_name]
    written = []
    for method in dict.fromkeys(r.method for r in rows):
        for scenario in dict.fromkeys(r.scenario for r in rows):
            z = np.full((len(ys), len(xs)), np.nan)
            for r in rows:
                if r.method == method and r.scenario == scenario:
                    z[ys.index(r.point[y_name]), xs.index(r.point[x_name])] = r.logloss
            path = folder / f"heatmap_{method}_{scenario}.png"
            heatmap_figure(
                path,
                xs,
                ys,
                z,
                x_name=x_name,
                y_name=y_name,
                metric="log-loss",
                title=f"{method}, scenario {scenario}: mean log-loss",
            )
            written.append(path)
    return written


def run(args: argparse.Namespace) -> int:
    """Run ``boir sweep``.

    Score every combination of the --grid values on the trials, through the batched engine.
    Writes sweep.csv (one row per setting, scenario and method) and, when exactly two
    parameters are swept, a log-loss heat-map per scenario.
    """
    methods = parse_methods(args.methods)
    grid = parse_grid(args.grid)
    check_output_folder(args.out, force=args.force)
    data = load_data(args.data, args.truth)
    rows: list[SweepRow] = []
    with runner_from_args(args) as runner:
        for method in methods:
            if get_method(method).needs_clicks and data.clicks_from_truth:
                raise ParameterError(
                    f"{method}: not swept on these trials: their clicked goal is the truth label "
                    "(the authors' recordings)"
                )
            rows += sweep(
                data.trials, method, grid, by_scenario=args.by == "scenario", runner=runner
            )
    notes = []
    with output_folder(
        args,
        inputs=[*args.data, *([args.truth] if args.truth else [])],
        methods=list(methods),
        extra={"sweep": {"grid": grid, "by": args.by}},
    ) as staging:
        write_sweep_csv(staging / "sweep.csv", list(grid), rows)
        if len(grid) == 2:
            try:
                _heatmaps(staging, grid, rows)
            except MissingExtraError as err:
                notes.append(str(err))
    if not args.quiet:
        for note in notes:
            print(f"note: {note}")
        best: dict[tuple[str, str], SweepRow] = {}
        for r in rows:
            key = (r.method, r.scenario)
            if key not in best or r.logloss < best[key].logloss:
                best[key] = r
        for (method, scenario), r in best.items():
            print(f"{method} scenario {scenario}: best log-loss {r.logloss:.4f} at {r.point}")
        print(f"wrote {args.out}")
    return 0
