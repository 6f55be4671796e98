"""Usage errors: a command line boir cannot parse exits 2, with a "did you mean" for near misses.

A usage error is a mistake in the command line itself: an unknown command, option or method
name, a missing argument, a value argparse cannot convert. It ends the command with one line on
stderr and exit code 2 (argparse's convention), naming the closest known word where one is
close. Bad *input* — a file, or an option's value boir checks itself — is a
:class:`~boir.errors.BoirError` and exit code 1.

Examples
--------
>>> did_you_mean("--method", ["--methods", "--out", "--force"])
"; did you mean '--methods'?"
>>> did_you_mean("boir", ["BOIR", "RBII-1"])
"; did you mean 'BOIR'?"
>>> did_you_mean("--zzz", ["--methods"])
''
"""

from __future__ import annotations

import argparse
import difflib
from collections.abc import Iterable
from typing import Any, NoReturn

from boir.errors import ParameterError

__all__ = [
    "RENAMED_OPTIONS",
    "USAGE_EXIT_CODE",
    "Parser",
    "UsageError",
    "did_you_mean",
    "option_strings",
    "unknown_options_message",
]

#: The exit code of a usage error (argparse's).
USAGE_EXIT_CODE = 2


class UsageError(ParameterError):
    """A command line that names an unknown command, option or method (exit code 2)."""


#: Options a command took under another name: (command, old) -> the name it takes now.
RENAMED_OPTIONS: dict[tuple[str, str], str] = {
    ("recognize", "--method"): "--methods",
    ("replay", "--workers"): "--threads",
}


def did_you_mean(word: str, known: Iterable[str]) -> str:
    """``"; did you mean 'X'?"`` for the known word closest to ``word`` (case aside), else ""."""
    by_fold = {k.casefold(): k for k in known}
    close = difflib.get_close_matches(word.casefold(), list(by_fold), n=1, cutoff=0.6)
    return f"; did you mean {by_fold[close[0]]!r}?" if close else ""


def option_strings(parser: argparse.ArgumentParser) -> list[str]:
    """Every option string ``parser`` takes (``--out``, ``-v`` ...)."""
    return [o for action in parser._actions for o in action.option_strings]


def unknown_options_message(parser: argparse.ArgumentParser, extras: Iterable[str]) -> str:
    """The message for arguments ``parser`` did not recognise, with the closest option of one
    that looks like an option."""
    extras = list(extras)
    command = parser.prog.rpartition(" ")[2]
    hints = []
    for word in (w.partition("=")[0] for w in extras if w.startswith("-")):
        renamed = RENAMED_OPTIONS.get((command, word))
        hint = f"; {word} is now {renamed}" if renamed else ""
        hints.append(hint or did_you_mean(word, option_strings(parser)))
    return f"unrecognized arguments: {' '.join(extras)}{next((h for h in hints if h), '')}"


class Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line on stderr and exit code 2.

    Options must be spelled out (no abbreviations: ``--method`` is not ``--methods``), and an
    invalid choice — a command, or an option's value — names the closest valid one.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def parse_known_args(  # type: ignore[override]
        self, args: list[str] | None = None, namespace: argparse.Namespace | None = None
    ) -> tuple[argparse.Namespace, list[str]]:
        # Kept for error(): argparse reports a missing required argument before the words it
        # did not recognise, and a misspelt option is often why the argument looks missing.
        self._words = list(args) if args is not None else []
        return super().parse_known_args(args, namespace)

    def error(self, message: str) -> NoReturn:
        """Print ``message`` as one line with where to look for help, and exit 2."""
        if message.startswith("the following arguments are required"):
            known = option_strings(self)
            unknown = [
                w.partition("=")[0]
                for w in getattr(self, "_words", [])
                if w.startswith("-") and w.partition("=")[0] not in known
            ]
            for word in unknown:
                hint = did_you_mean(word, known)
                if hint:
                    message += f"; unrecognized {word}{hint}"
                    break
        self.exit(USAGE_EXIT_CODE, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")

    def _check_value(self, action: argparse.Action, value: Any) -> None:
        choices = action.choices
        if choices is not None and value not in choices:
            hint = did_you_mean(str(value), [str(c) for c in choices])
            listed = ", ".join(map(repr, choices))
            raise argparse.ArgumentError(
                action, f"invalid choice: {value!r}{hint} (choose from {listed})"
            )
