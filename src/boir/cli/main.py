"""Entry point of the ``boir`` command."""

from __future__ import annotations

import argparse
import logging
import sys
import time
import warnings
from collections.abc import Sequence
from typing import NoReturn

from boir import __version__
from boir.cli import bags, demo, evaluate, fit, methods, replay, reproduce, simulate, sweep
from boir.errors import BoirError

__all__ = ["build_parser", "main"]

#: Subcommand modules, in the order ``boir --help`` lists them.
_SUBCOMMANDS = [demo, reproduce, replay, simulate, evaluate, fit, sweep, bags, methods]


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


class _Parser(argparse.ArgumentParser):
    """Usage errors, like every other error, as one line on stderr and exit code 1."""

    def error(self, message: str) -> NoReturn:
        self.exit(1, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``boir`` with every subcommand."""
    parser = _Parser(
        prog="boir",
        description="Bayesian Operator Intent Recognition: which goal is the operator of a "
        "teleoperated robot driving towards?",
    )
    parser.add_argument("--version", action="version", version=f"boir {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for module in _SUBCOMMANDS:
        module.add_parser(sub)
    for name, subparser in sub.choices.items():
        # So that an unknown option is reported by the subcommand it was given to.
        subparser.set_defaults(_subparser=subparser, command=name)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``boir`` with ``argv`` (default: ``sys.argv[1:]``); returns the exit code."""
    started_s = time.time()
    parser = build_parser()
    args, extras = parser.parse_known_args(argv)
    # For the run record (boir-run.json): when the command started and how it was called.
    args.started_s = started_s
    args.argv = ["boir", *(sys.argv[1:] if argv is None else argv)]
    if extras:
        args._subparser.error(f"unrecognized arguments: {' '.join(extras)}")
    logging.basicConfig(level=logging.WARNING, format="boir: %(levelname)s: %(message)s")
    # The command line, not the library, decides how warnings look; restored on return, so a
    # program that calls main() keeps its own warning settings.
    with warnings.catch_warnings():
        warnings.showwarning = _show_warning
        try:
            code: int = args.func(args)
        except BoirError as err:
            message = " ".join(str(err).split())
            print(f"boir {args.command}: error: {message}", file=sys.stderr)
            return 1
        except KeyboardInterrupt:
            print(f"boir {args.command}: interrupted", file=sys.stderr)
            return 130
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
