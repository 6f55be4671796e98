"""``boir methods``: the registered recognisers, their data needs and their parameters."""

from __future__ import annotations

import argparse
import math
from typing import Any

from boir.cli.options import add_subcommand
from boir.cli.output import format_table
from boir.filters.methods import Method, methods
from boir.filters.params import ParamSpec

__all__ = ["add_parser", "describe_method", "run"]


def add_parser(sub: Any) -> None:
    """Register the subcommand."""
    add_subcommand(sub, "methods", run, quiet="only the methods' names, one a line")


def _range(spec: ParamSpec) -> str:
    def end(value: float) -> str:
        return ("inf" if value > 0 else "-inf") if math.isinf(value) else f"{value:g}"

    lo = "(" if spec.low_open else "["
    hi = ")" if spec.high_open else "]"
    return f"{lo}{end(spec.low)}, {end(spec.high)}{hi}"


def describe_method(method: Method) -> str:
    """One method as text: its name, what it needs, and a table of its parameters."""
    needs = [n for n, on in (("clicks", method.needs_clicks), ("term", method.needs_term)) if on]
    head = f"{method.name}" + (f" (needs {', '.join(needs)})" if needs else "")
    rows = [
        [
            s.name,
            s.unit,
            "none" if s.default is None else f"{s.default:g}",
            _range(s) + (" or none" if s.optional else ""),
            "yes" if s.fittable else "no",
        ]
        for s in method.params_type.spec()
    ]
    table = format_table(["parameter", "unit", "default", "range", "fittable"], rows)
    return f"{head}\n{table}"


def run(args: argparse.Namespace) -> int:
    """Run ``boir methods``.

    List every registered recogniser (the names --methods accepts), the data it needs and its
    parameters: unit, default, allowed range and whether a fit may change it.
    """
    if args.quiet:
        print("\n".join(m.name for m in methods()))
        return 0
    print("\n\n".join(describe_method(m) for m in methods()))
    return 0
