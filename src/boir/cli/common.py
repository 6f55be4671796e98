"""Pieces shared by the subcommands: progress bars, terminal tables, common options."""

from __future__ import annotations

import argparse
import inspect
import os
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from tqdm import tqdm

from boir.errors import ParameterError
from boir.evaluation import Evaluation, MethodConfig, evaluate
from boir.io.results import write_evaluation
from boir.methods import PAPER_METHOD_ORDER, check_methods, method_names
from boir.report.tables import table1_cells, table2_cells
from boir.stats import BOOTSTRAP_RESAMPLES, EffectSize, Table1Row, Table2Row
from boir.trial import Trial

#: Formats ``--figure-format`` accepts (matplotlib writes each).
FIGURE_FORMATS = ("png", "pdf", "svg")

__all__ = [
    "FIGURE_FORMATS",
    "EvaluationRequest",
    "InputPaths",
    "add_evaluation_options",
    "add_figure_format_option",
    "add_output_options",
    "add_subcommand",
    "default_cache_dir",
    "evaluation_record",
    "evaluation_request",
    "finish_evaluation",
    "format_table",
    "format_table1",
    "format_table2",
    "load_config",
    "output_folder",
    "parse_compare",
    "parse_figure_formats",
    "parse_methods",
    "print_summary",
    "print_tables",
    "progress_bar",
    "read_params_file",
    "run_evaluation",
    "usable_cache_dir",
    "write_outputs",
]


def default_cache_dir() -> Path:
    """The user's field cache folder: ``$BOIR_CACHE_DIR``, else ``$XDG_CACHE_HOME/boir/fields``,
    else ``~/.cache/boir/fields``."""
    explicit = os.environ.get("BOIR_CACHE_DIR")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "boir" / "fields"


def usable_cache_dir(path: Path) -> Path | None:
    """``path`` if it can be created and written, else None (the run then solves its fields)."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    return path if os.access(path, os.W_OK | os.X_OK) else None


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


#: What the CLI runs without ``--methods``: the paper's five, so that ``boir reproduce`` writes
#: the paper's tables (and ``evaluate``, ``demo``, ``fit`` behave as before); ``--methods all``
#: adds CTG, BOIR-CTG and any method registered later.
DEFAULT_CLI_METHODS: tuple[str, ...] = PAPER_METHOD_ORDER


def parse_methods(
    values: Sequence[str] | None,
    config: MethodConfig | None = None,
    default: Sequence[str] | None = None,
) -> tuple[str, ...]:
    """Method names from ``--methods`` (space- or comma-separated; ``all`` for every
    registered method); without it ``default`` (:data:`DEFAULT_CLI_METHODS` if None).

    With ``config``, its variants (``--params``) are names too, and run by default.
    """
    variants = () if config is None else tuple(config.variants)
    if not values:
        return (*(DEFAULT_CLI_METHODS if default is None else default), *variants)
    names = [part.strip() for value in values for part in value.split(",") if part.strip()]
    if any(n.lower() == "all" for n in names):
        return (*method_names(), *variants)
    return check_methods(names) if config is None else config.check_methods(names)


def parse_compare(
    values: Sequence[str] | None, methods: Sequence[str]
) -> list[tuple[str, str]] | None:
    """The pairs of ``--compare A:B ...`` (None without the option); both must be run."""
    if not values:
        return None
    pairs = []
    for value in (part for v in values for part in v.split(",") if part.strip()):
        a, sep, b = value.strip().partition(":")
        if not sep or not a or not b or a == b:
            raise ParameterError(
                f"--compare {value!r}: expected METHOD_A:METHOD_B with two different methods"
            )
        for name in (a, b):
            if name not in methods:
                raise ParameterError(
                    f"--compare {value}: {name!r} is not among the methods run "
                    f"({', '.join(methods)})"
                )
        pairs.append((a, b))
    return list(dict.fromkeys(pairs))


def load_config(args: argparse.Namespace, base: MethodConfig | None = None) -> MethodConfig:
    """The parameters a command runs with: ``base`` with the ``--params`` file on top."""
    config = base or MethodConfig()
    if getattr(args, "params", None) is not None:
        config = config.with_file(read_params_file(args.params))
    return config


def parse_figure_formats(value: str | None) -> tuple[str, ...]:
    """``--figure-format png,pdf,svg`` as a tuple (default ``("png",)``)."""
    if not value:
        return ("png",)
    formats = tuple(dict.fromkeys(f.strip().lower().lstrip(".") for f in value.split(",")))
    bad = [f for f in formats if f not in FIGURE_FORMATS]
    if bad or not formats:
        raise ParameterError(
            f"--figure-format {value!r}: expected a comma-separated list of "
            f"{', '.join(FIGURE_FORMATS)}"
        )
    return formats


def add_figure_format_option(parser: argparse.ArgumentParser) -> None:
    """``--figure-format`` (every command that draws)."""
    parser.add_argument(
        "--figure-format",
        default="png",
        metavar="FORMATS",
        help="formats of every figure, comma-separated: png, pdf, svg (default png)",
    )


@dataclass(frozen=True)
class InputPaths:
    """A command's positional argument: the files or folders it reads.

    ``args.<dest>`` is a Path, or with ``many`` a list of one or more; ``metavar`` names them
    in the usage line and ``help`` says what they are.
    """

    dest: str
    metavar: str
    help: str
    many: bool = False


def add_subcommand(
    sub: Any,
    name: str,
    run: Callable[[argparse.Namespace], int],
    summary: str,
    inputs: InputPaths | None = None,
) -> argparse.ArgumentParser:
    """Register subcommand ``name`` on ``sub`` (what ``add_subparsers()`` returned).

    ``summary`` is its line in ``boir --help``; ``run(args)`` runs it and returns the exit code,
    and the paragraphs of ``run``'s docstring after its first line are the description its own
    ``--help`` shows, so the command is documented in one place. ``inputs`` is its positional
    argument, if it takes one. Returns the subcommand's parser, for its options.
    """
    description = inspect.cleandoc(run.__doc__ or "").partition("\n\n")[2]
    parser: argparse.ArgumentParser = sub.add_parser(
        name, help=summary, description=description or None
    )
    parser.set_defaults(func=run)
    if inputs is not None:
        parser.add_argument(
            inputs.dest,
            type=Path,
            nargs="+" if inputs.many else None,
            metavar=inputs.metavar,
            help=inputs.help,
        )
    return parser


def add_output_options(
    parser: argparse.ArgumentParser,
    what: str,
    *,
    metavar: str = "OUT_DIR",
    default: Path | None = None,
) -> None:
    """Add ``--out`` and ``--force``: the output folder ``what``, and leave to write into it.

    The folder must be new or empty unless ``--force``, which lets boir replace the files an
    earlier boir run wrote there; ``--out`` is required unless a ``default`` is given.
    """
    shown = "" if default is None else f"default ./{default.as_posix()}; "
    parser.add_argument(
        "--out",
        required=default is None,
        type=Path,
        default=default,
        metavar=metavar,
        help=f"{what} ({shown}must be new or empty unless --force)",
    )
    parser.add_argument(
        "--force",
        action="store_true",
        help=f"write into a non-empty {metavar}, replacing boir's own files there",
    )


def add_evaluation_options(parser: argparse.ArgumentParser) -> None:
    """Options every evaluating subcommand shares."""
    add_output_options(parser, "folder for the result files")
    parser.add_argument(
        "--methods",
        nargs="+",
        metavar="METHOD",
        help=f"methods to run, or 'all' ({' '.join(method_names())}; default the paper's "
        f"{' '.join(DEFAULT_CLI_METHODS)})",
    )
    parser.add_argument(
        "--params",
        type=Path,
        metavar="YAML",
        help="a parameter file: named variants {variants: [{name: N, method: BASE, params: "
        "{FIELD: VALUE}, scenarios: {SCENARIO: {...}}}]}, which --methods and --compare then "
        "accept, and/or built-ins' parameters {methods: {NAME: {...}}, scenarios: {SCENARIO: "
        "{NAME: {...}}}} (fields and ranges: 'boir methods')",
    )
    parser.add_argument(
        "--compare",
        nargs="+",
        metavar="A:B",
        help="the pairs of Table II (default: the paper's pairs for reproduce and replay, "
        "every pair of the methods run for evaluate); Bonferroni's family is the number of "
        "pairs compared per scenario and metric",
    )
    parser.add_argument(
        "--bootstrap-resamples",
        type=int,
        default=BOOTSTRAP_RESAMPLES,
        metavar="N",
        help=f"resamples of Table I's 95%% BCa bootstrap intervals (default "
        f"{BOOTSTRAP_RESAMPLES}; 0: none)",
    )
    parser.add_argument(
        "--seed",
        type=int,
        default=0,
        metavar="S",
        help="seed of the bootstrap resampling (default 0)",
    )
    parser.add_argument(
        "--error-bars",
        choices=("ci", "sd"),
        default="ci",
        help="what the bar charts' error bars show: the 95%% interval (default) or the SD",
    )
    add_figure_format_option(parser)
    parser.add_argument(
        "--paper-rounding",
        action="store_true",
        help="round each trial's accuracy to a whole percent and log-loss to 2 "
        "decimals before every aggregate, as the paper did",
    )
    parser.add_argument(
        "--plots",
        action="store_true",
        help="also write the bar charts accuracy, logloss and earliness (needs boir[plot])",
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
    """Table I as text: mean (SD) per scenario and method, η² per scenario, earliness."""
    header = ["scenario", "method", "trials", "accuracy", "log-loss", "η² acc", "η² log-loss"]
    cells = table1_cells(rows, effects)
    if any(r.earliness_mean is not None for r in rows):
        header.append("earliness")
        cells = [
            [*c, "" if r.earliness_mean is None else f"{r.earliness_mean:.3f}"]
            for c, r in zip(cells, rows, strict=True)
        ]
    return "Table I: accuracy (%), log-loss and earliness, mean (SD) over trials\n" + (
        format_table(header, cells)
    )


def format_table2(rows: Sequence[Table2Row]) -> str:
    """Table II as text: the paired comparisons with Bonferroni-corrected p-values."""
    cells = [
        [*c, r.better or "=", str(r.family_size)]
        for c, r in zip(table2_cells(rows), rows, strict=True)
    ]
    return "Table II: paired comparisons, Bonferroni-corrected\n" + format_table(
        ["scenario", "comparison", "metric", "statistic", "p", "better", "family"], cells
    )


def print_tables(evaluation: Evaluation, stream: TextIO | None = None) -> None:
    """Print Table I and Table II to ``stream`` (stdout by default)."""
    target = stream or sys.stdout
    print(format_table1(evaluation.table1, evaluation.effect_sizes), file=target)
    if evaluation.table2:
        print(file=target)
        print(format_table2(evaluation.table2), file=target)


def read_params_file(path: Path) -> MethodConfig:
    """A parameter file (:mod:`boir.io.paramsfile`: variants and built-ins' parameters).

    Raises DataError for a file that is not YAML, ParameterError (naming the file) for a
    value that is not a valid parameter.
    """
    from boir.io.paramsfile import read_params_file as read

    return read(path)


def run_evaluation(
    trials: Sequence[Trial],
    methods: Sequence[str],
    args: argparse.Namespace,
    config: MethodConfig | None = None,
    compare: Sequence[tuple[str, str]] | None = None,
) -> Evaluation:
    """:func:`boir.evaluation.evaluate` with a progress bar and the shared options.

    ``config`` is the parameters per method, as :func:`load_config` made it (``--params``
    applied); ``compare`` the pairs of Table II (None: the paper's, with its family).
    """
    resamples = getattr(args, "bootstrap_resamples", BOOTSTRAP_RESAMPLES)
    if resamples < 0:
        raise ParameterError(f"--bootstrap-resamples: expected >= 0, got {resamples}")
    with progress_bar(len(trials), "evaluating", quiet=args.quiet) as bar:
        return evaluate(
            trials,
            methods,
            config=config,
            paper_rounding=args.paper_rounding,
            progress=lambda _trial: bar.update(1),
            compare=compare,
            ci_resamples=resamples or None,
            seed=getattr(args, "seed", 0),
        )


def print_summary(args: argparse.Namespace, result: Evaluation, notes: Sequence[str] = ()) -> None:
    """The tables, any notes and where the files went (nothing with ``--quiet``)."""
    if args.quiet:
        return
    print_tables(result)
    for note in notes:
        print(f"\nnote: {note}")
    print(f"\nwrote {args.out}")


def write_outputs(
    folder: Path,
    evaluation: Evaluation,
    *,
    plots: bool,
    formats: Sequence[str] = ("png",),
    error_bars: str = "ci",
) -> list[Path]:
    """Write the CSV files (and, with ``plots``, the bar charts) into ``folder``."""
    written = write_evaluation(
        folder,
        scores=evaluation.scores,
        table1=evaluation.table1,
        table2=evaluation.table2,
        effect_sizes=evaluation.effect_sizes,
        segments=[(r.scenario, r.trial, r.method, r.goal, r.segment) for r in evaluation.segments],
    )
    if plots:
        from boir.report.plots import metric_charts

        written += metric_charts(evaluation.table1, folder, formats=formats, error_bars=error_bars)
    return written


@contextmanager
def output_folder(
    args: argparse.Namespace,
    *,
    inputs: Sequence[Path] = (),
    config: MethodConfig | None = None,
    methods: Sequence[str] = (),
    seeds: Mapping[str, object] | None = None,
    extra: Mapping[str, object] | None = None,
) -> Iterator[Path]:
    """:class:`~boir.io.outdir.OutputFolder` for ``args.out`` that leaves ``boir-run.json``.

    The record (:func:`boir.io.runrecord.describe_run`) holds the versions, the command line,
    start time and duration, every method's full parameters (``config``), ``seeds``, each of
    ``inputs`` with its sha256 (a folder: every file in it) and the files written.
    """
    from boir.io.outdir import OutputFolder
    from boir.io.runrecord import describe_run

    started = getattr(args, "started_s", None) or time.time()
    folder = OutputFolder(args.out, force=args.force)
    with folder as staging:
        yield staging
        cfg = config or MethodConfig()
        params: dict[str, object] = {}
        for name in methods:
            method = cfg.method(name)
            base = cfg.variants[name].base if name in cfg.variants else name
            scenarios = sorted(
                {s for s in cfg.per_scenario if name in cfg.per_scenario[s]}
                | (set(cfg.variants[name].per_scenario) if name in cfg.variants else set())
            )
            params[name] = {
                "method": base,
                "needs_clicks": method.needs_clicks,
                "params": cfg.params_for(name).to_dict(),
                "scenarios": {s: cfg.params_for(name, s).to_dict() for s in scenarios},
            }
        folder.record.update(
            describe_run(
                command=getattr(args, "argv", None) or sys.argv,
                started_s=started,
                methods=params,
                config=cfg.to_dict(),
                seeds=dict(seeds or {}),
                inputs=inputs,
                extra=dict(extra or {}),
            )
        )


@dataclass(frozen=True)
class EvaluationRequest:
    """What the shared evaluation options (:func:`add_evaluation_options`) ask for."""

    config: MethodConfig  #: parameters per method, ``--params`` applied
    methods: tuple[str, ...]  #: the methods to run, in order
    compare: list[tuple[str, str]] | None  #: Table II's pairs; None: the paper's
    formats: tuple[str, ...]  #: the figure formats of ``--figure-format``


def evaluation_request(
    args: argparse.Namespace, base: MethodConfig | None = None
) -> EvaluationRequest:
    """Read ``--params``, ``--methods``, ``--compare`` and ``--figure-format`` (on ``base``)."""
    config = load_config(args, base)
    methods = parse_methods(args.methods, config)
    return EvaluationRequest(
        config=config,
        methods=methods,
        compare=parse_compare(args.compare, methods),
        formats=parse_figure_formats(args.figure_format),
    )


def finish_evaluation(
    args: argparse.Namespace,
    request: EvaluationRequest,
    trials: Sequence[Trial],
    *,
    inputs: Sequence[Path],
    extra: Mapping[str, object] | None = None,
    also_write: Callable[[Path, Evaluation, list[Path]], list[str]] | None = None,
) -> int:
    """Evaluate ``trials``, write the result files and ``boir-run.json``, print the summary.

    ``extra`` adds to the record's evaluation options; ``also_write(staging, result,
    written)``, called after the CSV files are written, writes more files and returns notes for
    the summary. Returns the exit code, 0.
    """
    result = run_evaluation(trials, request.methods, args, request.config, request.compare)
    notes: list[str] = []
    with output_folder(
        args,
        inputs=inputs,
        config=request.config,
        methods=request.methods,
        seeds={"bootstrap": args.seed},
        extra={**evaluation_record(args, request.methods), **(extra or {})},
    ) as staging:
        written = write_outputs(
            staging,
            result,
            plots=args.plots and not getattr(args, "report", False),
            formats=request.formats,
            error_bars=args.error_bars,
        )
        if also_write is not None:
            notes = also_write(staging, result, written)
    print_summary(args, result, notes)
    return 0


def evaluation_record(args: argparse.Namespace, methods: Sequence[str]) -> dict[str, object]:
    """What ``boir-run.json`` says about an evaluation besides the parameters."""
    return {
        "methods_run": list(methods),
        "compare": getattr(args, "compare", None),
        "paper_rounding": bool(getattr(args, "paper_rounding", False)),
        "bootstrap": {
            "resamples": getattr(args, "bootstrap_resamples", BOOTSTRAP_RESAMPLES),
            "confidence": 0.95,
            "method": "BCa",
        },
    }


def add_field_memory_option(parser: argparse.ArgumentParser | argparse._ArgumentGroup) -> None:
    """``--max-field-memory GIB``: the memory limit of a map's path-length fields."""
    from boir.fields import MAX_FIELD_MEMORY_BYTES

    parser.add_argument(
        "--max-field-memory",
        type=float,
        default=None,
        metavar="GIB",
        help=(
            "refuse a map whose path-length fields would need more memory than this, in GiB "
            f"(default {MAX_FIELD_MEMORY_BYTES / 1024**3:g}); estimated before anything is "
            "allocated"
        ),
    )


def field_memory_limit(args: argparse.Namespace) -> int | None:
    """``--max-field-memory`` in bytes (None: the default), or ParameterError."""
    value = getattr(args, "max_field_memory", None)
    if value is None:
        return None
    if not (value > 0 and value < 1e9):  # also refuses NaN
        raise ParameterError(f"--max-field-memory: expected a size in GiB > 0, got {value}")
    return int(value * 1024**3)
