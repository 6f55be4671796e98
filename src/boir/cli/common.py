"""Pieces shared by the subcommands: progress bars, terminal tables, common options."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any, TextIO

from tqdm import tqdm

from boir.evaluation import Evaluation, check_methods, evaluate
from boir.io.results import write_evaluation
from boir.metrics import round_half_up
from boir.recognizers import METHOD_NAMES
from boir.stats import EffectSize, Table1Row, Table2Row
from boir.trial import Trial

__all__ = [
    "add_evaluation_options",
    "format_table",
    "format_table1",
    "format_table2",
    "parse_methods",
    "print_summary",
    "print_tables",
    "progress_bar",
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


#: What the evaluating subcommands run without ``--methods``: the paper's five, so that
#: ``boir reproduce`` writes the paper's tables; ``--methods all`` adds CTG and BOIR-CTG.
DEFAULT_CLI_METHODS: tuple[str, ...] = ("BOIR", "BOIR-AIRM", "RBII-1", "ECF", "ECF-geometric")


def parse_methods(values: Sequence[str] | None) -> tuple[str, ...]:
    """Method names from ``--methods`` (space- or comma-separated); the paper's five by default,
    every registered method for ``all``."""
    if not values:
        return DEFAULT_CLI_METHODS
    names = [part.strip() for value in values for part in value.split(",") if part.strip()]
    if any(n.lower() == "all" for n in names):
        return METHOD_NAMES
    return check_methods(names)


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
        help=f"methods to run, or 'all' ({' '.join(METHOD_NAMES)}; default the paper's: "
        f"{' '.join(DEFAULT_CLI_METHODS)})",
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


def _num(value: float, digits: int) -> str:
    # Half up on the shortest decimal form, as the paper rounded (0.4635 shows as 0.464, where
    # formatting the binary value would give 0.463).
    return "inf" if math.isinf(value) else f"{round_half_up(value, digits):.{digits}f}"


def format_table1(rows: Sequence[Table1Row], effects: Sequence[EffectSize]) -> str:
    """Table I as text: mean (SD) per scenario and method, η² per scenario."""
    eta = {(e.scenario, e.metric): e.eta_squared for e in effects}
    out = []
    for row in rows:
        acc_eta = eta.get((row.scenario, "accuracy"))
        ll_eta = eta.get((row.scenario, "logloss"))
        out.append(
            [
                row.scenario,
                row.method,
                str(row.n_trials),
                f"{_num(row.accuracy_mean, 2)} ({_num(row.accuracy_sd, 2)})",
                f"{_num(row.logloss_mean, 3)} ({_num(row.logloss_sd, 3)})",
                "" if acc_eta is None else f"{acc_eta:.3f}",
                "" if ll_eta is None else f"{ll_eta:.3f}",
            ]
        )
    # η² belongs to the scenario: show it once, on its first row.
    seen: set[str] = set()
    for line in out:
        if line[0] in seen:
            line[5] = line[6] = ""
        seen.add(line[0])
    return "Table I: accuracy (%) and log-loss, mean (SD) over trials\n" + format_table(
        ["scenario", "method", "trials", "accuracy", "log-loss", "η² acc", "η² log-loss"], out
    )


def _p(value: float) -> str:
    if value < 0.001:
        return "< .001"
    return f"{value:.3f}".lstrip("0") if value < 1 else "1"


def format_table2(rows: Sequence[Table2Row]) -> str:
    """Table II as text: the paired comparisons with Bonferroni-corrected p-values."""
    out = []
    for row in rows:
        stat = (
            f"t({row.n_pairs - 1}) = {row.statistic:.2f}"
            if row.test == "t"
            else f"Z = {row.statistic:.2f}"
        )
        out.append(
            [
                row.scenario,
                f"{row.method_a} vs {row.method_b}",
                row.metric,
                stat,
                _p(row.p_corrected),
            ]
        )
    return "Table II: paired comparisons, Bonferroni-corrected\n" + format_table(
        ["scenario", "comparison", "metric", "statistic", "p"], out
    )


def print_tables(evaluation: Evaluation, stream: TextIO | None = None) -> None:
    """Print Table I and Table II to ``stream`` (stdout by default)."""
    target = stream or sys.stdout
    print(format_table1(evaluation.table1, evaluation.effect_sizes), file=target)
    if evaluation.table2:
        print(file=target)
        print(format_table2(evaluation.table2), file=target)


def run_evaluation(
    trials: Sequence[Trial], methods: Sequence[str], args: argparse.Namespace
) -> Evaluation:
    """:func:`boir.evaluation.evaluate` with a progress bar and the shared options."""
    with progress_bar(len(trials), "evaluating", quiet=args.quiet) as bar:
        return evaluate(
            trials,
            methods,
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
