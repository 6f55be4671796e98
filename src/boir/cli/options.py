"""The options the subcommands share, and how their values are parsed: methods, comparisons,
parameter files, figure formats, inputs, output folders, the field cache and its memory guard."""

from __future__ import annotations

import argparse
import inspect
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from boir.cli.commands import COMMANDS
from boir.cli.usage import UsageError, did_you_mean
from boir.errors import ParameterError
from boir.filters.methods import PAPER_METHOD_ORDER, check_methods, method_names
from boir.scoring.evaluation import MethodConfig
from boir.scoring.stats import BOOTSTRAP_RESAMPLES

#: Formats ``--figure-format`` accepts (matplotlib writes each).
FIGURE_FORMATS = ("png", "pdf", "svg")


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
    known = (*method_names(), *variants)
    for name in names:
        if name not in known:
            raise UsageError(
                f"--methods: unknown method {name!r}{did_you_mean(name, known)} (expected "
                f"{', '.join(known)} or all; 'boir methods' lists them)"
            )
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


#: What ``--quiet`` leaves out unless a command says otherwise.
QUIET_HELP = "print nothing but errors and warnings: no progress bar, no tables, no summary"

#: What ``-v/--verbose`` adds, in every command.
VERBOSE_HELP = (
    "say on stderr what is done (the command line, inputs read, files written, the time "
    "taken) and show an error's traceback after its line; -vv adds debugging detail"
)


def add_subcommand(
    sub: Any,
    name: str,
    run: Callable[[argparse.Namespace], int],
    inputs: InputPaths | None = None,
    *,
    quiet: str = QUIET_HELP,
) -> argparse.ArgumentParser:
    """Register subcommand ``name`` on ``sub`` (what ``add_subparsers()`` returned).

    Its line in ``boir --help`` is its summary in :data:`boir.cli.commands.COMMANDS`;
    ``run(args)`` runs it and returns the exit code, and the paragraphs of ``run``'s docstring
    after its first line are the description its own ``--help`` shows, so the command is
    documented in one place. ``inputs`` is its positional argument, if it takes one. Every
    command takes ``--quiet`` (``quiet`` says what it leaves out) and ``-v/--verbose``.
    Returns the subcommand's parser, for its options.
    """
    description = inspect.cleandoc(run.__doc__ or "").partition("\n\n")[2]
    parser: argparse.ArgumentParser = sub.add_parser(
        name, help=COMMANDS[name], description=description or None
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
    parser.add_argument("--quiet", action="store_true", help=quiet)
    parser.add_argument("-v", "--verbose", action="count", default=0, help=VERBOSE_HELP)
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


def read_params_file(path: Path) -> MethodConfig:
    """A parameter file (:mod:`boir.io.paramsfile`: variants and built-ins' parameters).

    Raises DataError for a file that is not YAML, ParameterError (naming the file) for a
    value that is not a valid parameter.
    """
    from boir.io.paramsfile import read_params_file as read

    return read(path)


def add_field_memory_option(parser: argparse.ArgumentParser | argparse._ArgumentGroup) -> None:
    """``--max-field-memory GIB``: the memory limit of a map's path-length fields."""
    from boir.geometry.fields import MAX_FIELD_MEMORY_BYTES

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
