"""Entry point of the ``boir`` command.

The parser of a command is built only when that command runs (or its ``--help`` is asked for):
``boir --help`` and ``boir --version`` list the commands from :mod:`boir.cli.commands` and
import no subcommand module, so neither numpy nor scipy.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys
import time
import traceback
import warnings
from collections.abc import Callable, Collection, Sequence
from typing import Any

from boir import __version__
from boir.cli.commands import COMMANDS
from boir.cli.usage import USAGE_EXIT_CODE, Parser, UsageError, unknown_options_message
from boir.errors import BoirError

__all__ = ["build_parser", "main"]


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: object = None,
    line: str | None = None,
) -> None:
    """Warnings from the library, as one line on stderr without source locations."""
    logging.getLogger("boir").warning("%s", " ".join(str(message).split()))


def _options_of(module: str, function: str = "add_parser") -> Callable[[Any], None]:
    """The builder of a command whose options ``boir.cli.<module>.<function>`` adds: the module
    is imported only when the command is built."""

    def build(sub: Any) -> None:
        getattr(importlib.import_module(f"boir.cli.{module}"), function)(sub)

    return build


def _completion(sub: Any) -> None:
    from boir.cli.options import add_subcommand

    parser = add_subcommand(sub, "completion", _run_completion)
    parser.add_argument("shell", choices=("bash", "zsh"), help="the shell: bash or zsh")


def _run_completion(args: argparse.Namespace) -> int:
    """Run ``boir completion``.

    Print a completion script for bash or zsh, generated from boir's own argument parser:
    every command, its options, and the values of options with a fixed set (method names
    after --methods). Load it with eval "$(boir completion bash)" in ~/.bashrc, or
    eval "$(boir completion zsh)" in ~/.zshrc (after compinit).
    """
    from boir.cli.completion import completion_script

    sys.stdout.write(completion_script(build_parser(), args.shell))
    return 0


# Each command's options, added by its own module, imported only when the command is built.
_BUILDERS: dict[str, Callable[[Any], None]] = {
    "demo": _options_of("demo"),
    "reproduce": _options_of("reproduce"),
    "replay": _options_of("replay"),
    "simulate": _options_of("simulate"),
    "evaluate": _options_of("evaluate"),
    "fit": _options_of("fit"),
    "sweep": _options_of("sweep"),
    "bag2trial": _options_of("bags", "add_bag2trial_parser"),
    "recognize": _options_of("bags", "add_recognize_parser"),
    "methods": _options_of("methods"),
    "completion": _completion,
}


def build_parser(commands: Collection[str] | None = None) -> argparse.ArgumentParser:
    """The argument parser of ``boir``, with the options of every subcommand.

    With ``commands``, only those subcommands get their options (the others are listed, with
    their summaries, and import nothing): what :func:`main` parses with.
    """
    parser = Parser(
        prog="boir",
        description="Bayesian Operator Intent Recognition: which goal is the operator of a "
        "teleoperated robot driving towards? Exit codes: 0 done, 1 bad input (one line on "
        "stderr), 2 a usage error, 130 interrupted.",
    )
    parser.add_argument("--version", action="version", version=f"boir {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, summary in COMMANDS.items():
        if commands is None or name in commands:
            _BUILDERS[name](sub)
        else:
            sub.add_parser(name, help=summary)
    for name, subparser in sub.choices.items():
        # So that an unknown option is reported by the subcommand it was given to.
        subparser.set_defaults(_subparser=subparser, command=name)
    return parser


def _verbosity(args: argparse.Namespace) -> int:
    return int(getattr(args, "verbose", 0) or 0)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``boir`` with ``argv`` (default: ``sys.argv[1:]``); returns the exit code."""
    started_s = time.time()
    arguments = list(sys.argv[1:] if argv is None else argv)
    command = arguments[0] if arguments and arguments[0] in COMMANDS else None
    parser = build_parser(() if command is None else (command,))
    args, extras = parser.parse_known_args(arguments)
    # For the run record (boir-run.json): when the command started and how it was called.
    args.started_s = started_s
    args.argv = ["boir", *arguments]
    if extras:
        args._subparser.error(unknown_options_message(args._subparser, extras))
    logging.basicConfig(level=logging.WARNING, format="boir: %(levelname)s: %(message)s")
    verbosity = _verbosity(args)
    logger = logging.getLogger("boir")
    level = logger.level
    if verbosity:
        logger.setLevel(logging.INFO if verbosity == 1 else logging.DEBUG)
    # The command line, not the library, decides how warnings look; restored on return, so a
    # program that calls main() keeps its own warning settings (and its log levels).
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            return _run(args, verbosity)
    finally:
        logger.setLevel(level)


#: What a shell reports for a process ended by SIGPIPE (128 + 13).
_BROKEN_PIPE_EXIT_CODE = 141


def _run(args: argparse.Namespace, verbosity: int) -> int:
    log = logging.getLogger("boir.cli")
    log.info("%s", " ".join(args.argv))
    try:
        code: int = args.func(args)
    except BoirError as err:
        message = " ".join(str(err).split())
        usage = isinstance(err, UsageError)
        hint = f" (see 'boir {args.command} --help')" if usage else ""
        print(f"boir {args.command}: error: {message}{hint}", file=sys.stderr)
        if verbosity:
            traceback.print_exc(file=sys.stderr)
        return USAGE_EXIT_CODE if usage else 1
    except KeyboardInterrupt:
        print(f"boir {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader of stdout went away (``boir methods | head``): nothing more to say, and
        # the interpreter's own flush at exit must not fail again on the closed pipe.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return _BROKEN_PIPE_EXIT_CODE
    log.info("boir %s: done in %.1f s", args.command, time.time() - args.started_s)
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
