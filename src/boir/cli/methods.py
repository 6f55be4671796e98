"""``boir methods``: the registered recognisers, their data needs and their parameters."""

from __future__ import annotations

import argparse
import math
from typing import Any

from boir.cli.options import add_subcommand
from boir.cli.output import format_table
from boir.filters.methods import Method, methods
from boir.filters.params import MethodParams, ParamSpec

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


def describe_method(method: Method[MethodParams]) -> str:
    """One method as text: its name, what it needs, a table of its parameters, and the names
    a fit gives the fitted ones (those of ``boir fit`` and ``boir sweep --grid``)."""
    needs = [n for n, on in (("clicks", method.needs_clicks), ("term", method.needs_term)) if on]
    head = f"{method.name}" + (f" (needs {', '.join(needs)})" if needs else "")
    fitted = dict(method.fitted_names())
    rows = [
        [
            s.name,
            s.unit,
            "none" if s.default is None else f"{s.default:g}",
            _range(s) + (" or none" if s.optional else ""),
            _fitted_as(method, s.name, fitted),
            s.node_name or "-",
        ]
        for s in method.params_type.spec()
    ]
    table = format_table(
        ["parameter", "unit", "default", "range", "fitted as", "node parameter"], rows
    )
    names = ", ".join(fitted.values()) or "(none)"
    return f"{head}\n{table}\nfitted: {names}"


def _fitted_as(method: Method[MethodParams], field: str, fitted: dict[str, str]) -> str:
    name = fitted.get(field)
    if name is None:
        return "no"
    if name == field:
        return name
    coordinate = method.fit_rules.coordinate(name)
    return f"{name} = {coordinate.doc} ({coordinate.unit})"


def run(args: argparse.Namespace) -> int:
    """Run ``boir methods``.

    List every registered recogniser (the names --methods accepts), the data it needs and its
    parameters: unit, default, allowed range, the name under which boir fit fits it and boir
    sweep --grid sweeps it (no: not fitted), and the node parameter that sets it.
    """
    if args.quiet:
        print("\n".join(m.name for m in methods()))
        return 0
    print("\n\n".join(describe_method(m) for m in methods()))
    return 0
