"""Pieces shared by the subcommands: progress bars, terminal tables, common options."""

from __future__ import annotations

import argparse
import inspect
import sys
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any, TextIO

from tqdm import tqdm

from boir.errors import DataError, ParameterError
from boir.evaluation import Evaluation, MethodConfig, evaluate
from boir.io.results import write_evaluation
from boir.methods import PAPER_METHOD_ORDER, check_methods, method_names
from boir.report.tables import table1_cells, table2_cells
from boir.stats import EffectSize, Table1Row, Table2Row
from boir.trial import Trial

__all__ = [
    "add_evaluation_options",
    "add_subcommand",
    "format_table",
    "format_table1",
    "format_table2",
    "parse_methods",
    "print_summary",
    "print_tables",
    "progress_bar",
    "read_params_file",
    "run_evaluation",
    "write_outputs",
]


def progress_bar(
    total: int, description: str, *, quiet: bool = False, unit: str = "trial"
) -> tqdm[Any]:
    """A progress bar on stderr (none with ``quiet``)."""
    return tqdm(
        total=total,
        desc=description,
        unit=unit,
        file=sys.stderr,
        disable=quiet,
        leave=False,
        dynamic_ncols=True,
    )


#: What ``boir reproduce`` and ``boir replay`` (the authors' recordings) run without
#: ``--methods``: the paper's five, so that they write the paper's tables; ``--methods all``
#: adds CTG and BOIR-CTG. ``boir evaluate`` and ``boir demo`` run every registered method.
DEFAULT_CLI_METHODS: tuple[str, ...] = PAPER_METHOD_ORDER


def parse_methods(
    values: Sequence[str] | None, default: Sequence[str] | None = None
) -> tuple[str, ...]:
    """Method names from ``--methods`` (space- or comma-separated, ``all`` for every registered
    method); ``default`` (every registered method if None) without it."""
    if not values:
        return method_names() if default is None else tuple(default)
    names = [part.strip() for value in values for part in value.split(",") if part.strip()]
    if any(n.lower() == "all" for n in names):
        return method_names()
    return check_methods(names)


def add_subcommand(
    sub: Any, name: str, run: Callable[[argparse.Namespace], int], summary: str
) -> argparse.ArgumentParser:
    """Register subcommand ``name`` on ``sub`` (what ``add_subparsers()`` returned).

    ``summary`` is its line in ``boir --help``; ``run(args)`` runs it and returns the exit code,
    and the paragraphs of ``run``'s docstring after its first line are the description its own
    ``--help`` shows, so the command is documented in one place. Returns the subcommand's
    parser, for its options.
    """
    description = inspect.cleandoc(run.__doc__ or "").partition("\n\n")[2]
    parser: argparse.ArgumentParser = sub.add_parser(
        name, help=summary, description=description or None
    )
    parser.set_defaults(func=run)
    return parser


def add_evaluation_options(parser: argparse.ArgumentParser) -> None:
    """Options every evaluating subcommand shares."""
    parser.add_argument(
        "--out",
        required=True,
        type=Path,
        metavar="OUT_DIR",
        help="folder for the result files (must be new or empty unless --force)",
    )
    parser.add_argument(
        "--force",
        action="store_true",
        help="write into a non-empty OUT_DIR, replacing boir's own files there",
    )
    parser.add_argument(
        "--methods",
        nargs="+",
        metavar="METHOD",
        help=f"methods to run, or 'all' ({' '.join(method_names())}; default all, or the "
        f"paper's {' '.join(DEFAULT_CLI_METHODS)} for reproduce and replay)",
    )
    parser.add_argument(
        "--params",
        type=Path,
        metavar="YAML",
        help="parameters per method, and optionally per scenario, replacing the defaults: "
        "{methods: {NAME: {FIELD: VALUE}}, scenarios: {SCENARIO: {NAME: {...}}}} "
        "(fields and ranges: 'boir methods')",
    )
    parser.add_argument(
        "--paper-rounding",
        action="store_true",
        help="round each trial's accuracy to a whole percent and log-loss to 2 "
        "decimals before every aggregate, as the paper did",
    )
    parser.add_argument(
        "--plots",
        action="store_true",
        help="also write accuracy.png and logloss.png (needs boir[plot])",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar, no tables")


def format_table(header: Sequence[str], rows: Iterable[Sequence[str]]) -> str:
    """Left-aligned text columns, two spaces apart, with a rule under the header."""
    body = [list(header), *[list(r) for r in rows]]
    widths = [max(len(r[i]) for r in body) for i in range(len(header))]
    lines = [
        "  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip()
        for row in body
    ]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def format_table1(rows: Sequence[Table1Row], effects: Sequence[EffectSize]) -> str:
    """Table I as text: mean (SD) per scenario and method, η² per scenario."""
    return "Table I: accuracy (%) and log-loss, mean (SD) over trials\n" + format_table(
        ["scenario", "method", "trials", "accuracy", "log-loss", "η² acc", "η² log-loss"],
        table1_cells(rows, effects),
    )


def format_table2(rows: Sequence[Table2Row]) -> str:
    """Table II as text: the paired comparisons with Bonferroni-corrected p-values."""
    return "Table II: paired comparisons, Bonferroni-corrected\n" + format_table(
        ["scenario", "comparison", "metric", "statistic", "p"], table2_cells(rows)
    )


def print_tables(evaluation: Evaluation, stream: TextIO | None = None) -> None:
    """Print Table I and Table II to ``stream`` (stdout by default)."""
    target = stream or sys.stdout
    print(format_table1(evaluation.table1, evaluation.effect_sizes), file=target)
    if evaluation.table2:
        print(file=target)
        print(format_table2(evaluation.table2), file=target)


def read_params_file(path: Path) -> MethodConfig:
    """A parameter file (YAML, the form of :meth:`MethodConfig.to_dict`) as a MethodConfig.

    Raises DataError for a file that is not YAML, ParameterError (naming the file) for a
    value that is not a valid parameter.
    """
    from boir.io.yamlfile import load_yaml_file

    data = load_yaml_file(path, error=DataError, what="parameter file")
    try:
        return MethodConfig.from_dict(data if data is not None else {})
    except ParameterError as err:
        raise ParameterError(f"{path}: {err}") from err


def run_evaluation(
    trials: Sequence[Trial],
    methods: Sequence[str],
    args: argparse.Namespace,
    config: MethodConfig | None = None,
) -> Evaluation:
    """:func:`boir.evaluation.evaluate` with a progress bar and the shared options.

    ``config`` is the parameters per method (registry defaults; :meth:`MethodConfig.paper` for
    the authors' recordings); a ``--params`` file replaces it.
    """
    if getattr(args, "params", None) is not None:
        config = read_params_file(args.params)
    with progress_bar(len(trials), "evaluating", quiet=args.quiet) as bar:
        return evaluate(
            trials,
            methods,
            config=config,
            paper_rounding=args.paper_rounding,
            progress=lambda _trial: bar.update(1),
        )


def print_summary(args: argparse.Namespace, result: Evaluation, notes: Sequence[str] = ()) -> None:
    """The tables, any notes and where the files went (nothing with ``--quiet``)."""
    if args.quiet:
        return
    print_tables(result)
    for note in notes:
        print(f"\nnote: {note}")
    print(f"\nwrote {args.out}")


def write_outputs(folder: Path, evaluation: Evaluation, *, plots: bool) -> list[Path]:
    """Write the CSV files (and, with ``plots``, the bar charts) into ``folder``."""
    written = write_evaluation(
        folder,
        scores=evaluation.scores,
        table1=evaluation.table1,
        table2=evaluation.table2,
        effect_sizes=evaluation.effect_sizes,
    )
    if plots:
        from boir.report.plots import bar_charts

        written += bar_charts(evaluation.table1, folder)
    return written
