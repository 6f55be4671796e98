"""Table I and Table II as cells of text: the one formatter of the terminal and the report page.

``boir``'s terminal tables (:mod:`boir.cli.common`) and ``index.html`` (:mod:`boir.report.html`)
lay the cells out differently, but every number in them is written here, so the two always
show the same digits. The CSV files keep full precision and do not use this module.

Numbers are rounded half up on their shortest decimal form, as the paper rounded
(docs/methods.md §8): ``0.4635`` shows as ``0.464``, where formatting the binary
value would give ``0.463``.

Examples
--------
>>> from boir.stats import EffectSize, Table1Row, Table2Row
>>> table1_cells([Table1Row("2", "ECF", 20, 54.005, 5.42, 0.4635, 0.1236)],
...              [EffectSize("2", "accuracy", 0.9683)])
[['2', 'ECF', '20', '54.01 (5.42)', '0.464 (0.124)', '0.968', '']]
>>> table2_cells([Table2Row("1", "BOIR", "ECF", "accuracy", "t", 4.213, 0.0008, 20)])
[['1', 'BOIR vs ECF', 'accuracy', 't(19) = 4.21', '< .001']]
>>> format_p(0.0123), format_p(1.0)
('.012', '1')
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from boir.metrics import round_half_up
from boir.stats import EffectSize, Table1Row, Table2Row

__all__ = [
    "format_number",
    "format_p",
    "format_statistic",
    "table1_cells",
    "table2_cells",
]


def format_number(value: float, digits: int) -> str:
    """``value`` with ``digits`` decimals, rounded half up; ``inf`` and ``nan`` spelled out.

    Examples
    --------
    >>> format_number(0.4635, 3), format_number(float("inf"), 2)
    ('0.464', 'inf')
    """
    if math.isinf(value) or math.isnan(value):
        return str(value)
    return f"{round_half_up(value, digits):.{digits}f}"


def format_p(value: float) -> str:
    """A p-value as psychology papers print it: ``< .001``, ``.012`` (no leading zero), ``1``.

    Examples
    --------
    >>> format_p(0.0004), format_p(0.5), format_p(1.0)
    ('< .001', '.500', '1')
    """
    if value < 0.001:
        return "< .001"
    return f"{value:.3f}".lstrip("0") if value < 1 else "1"


def format_statistic(row: Table2Row) -> str:
    """The test statistic of a Table II row: ``t(df) = …`` (paired t) or ``Z = …`` (Wilcoxon).

    Examples
    --------
    >>> from boir.stats import Table2Row
    >>> format_statistic(Table2Row("1", "BOIR", "ECF", "logloss", "wilcoxon", -3.9, 4e-4, 20))
    'Z = -3.90'
    """
    if row.test == "t":
        return f"t({row.n_pairs - 1}) = {row.statistic:.2f}"
    return f"Z = {row.statistic:.2f}"


def table1_cells(rows: Sequence[Table1Row], effects: Sequence[EffectSize]) -> list[list[str]]:
    """Table I's cells: scenario, method, trials, accuracy and log-loss ``mean (SD)``, and η².

    η² belongs to the scenario, so it is shown once, on the scenario's first row; the other
    rows have empty η² cells.
    """
    eta = {(e.scenario, e.metric): e.eta_squared for e in effects}
    out = []
    seen: set[str] = set()
    for row in rows:
        first = row.scenario not in seen
        seen.add(row.scenario)
        acc_eta = eta.get((row.scenario, "accuracy")) if first else None
        ll_eta = eta.get((row.scenario, "logloss")) if first else None
        out.append(
            [
                row.scenario,
                row.method,
                str(row.n_trials),
                f"{format_number(row.accuracy_mean, 2)} ({format_number(row.accuracy_sd, 2)})",
                f"{format_number(row.logloss_mean, 3)} ({format_number(row.logloss_sd, 3)})",
                "" if acc_eta is None else f"{acc_eta:.3f}",
                "" if ll_eta is None else f"{ll_eta:.3f}",
            ]
        )
    return out


def table2_cells(rows: Sequence[Table2Row]) -> list[list[str]]:
    """Table II's cells: scenario, ``A vs B``, metric, statistic and Bonferroni-corrected p."""
    return [
        [
            row.scenario,
            f"{row.method_a} vs {row.method_b}",
            row.metric,
            format_statistic(row),
            format_p(row.p_corrected),
        ]
        for row in rows
    ]
