"""Table I and Table II as cells of text: the one formatter of the terminal and the report page.

``boir``'s terminal tables (:mod:`boir.cli.output`) and ``index.html`` (:mod:`boir.report.html`)
lay the cells out differently, but every number in them is written here, so the two always
show the same digits. The CSV files keep full precision and do not use this module.

Numbers are rounded half up on their shortest decimal form, as the paper rounded
(docs/methods.md §8): ``0.4635`` shows as ``0.464``, where formatting the binary
value would give ``0.463``.

Examples
--------
>>> from boir.scoring.stats import EffectSize, Table1Row, Table2Row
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

from boir.scoring.metrics import round_half_up
from boir.scoring.stats import EffectSize, Table1Row, Table2Row

__all__ = [
    "format_interval",
    "format_number",
    "format_p",
    "format_statistic",
    "table1_cells",
    "table1_extra_cells",
    "table2_cells",
    "table2_extra_cells",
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
    >>> from boir.scoring.stats import Table2Row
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


def format_interval(low: float | None, high: float | None, digits: int) -> str:
    """A confidence interval as ``[low, high]`` (empty when not computed).

    Examples
    --------
    >>> format_interval(0.12345, 0.2, 3), format_interval(None, None, 2)
    ('[0.123, 0.200]', '')
    """
    if low is None or high is None:
        return ""
    return f"[{format_number(low, digits)}, {format_number(high, digits)}]"


def table1_extra_cells(rows: Sequence[Table1Row]) -> list[list[str]]:
    """Table I's further cells: earliness ``mean (SD)``, switches, and the 95 % intervals.

    Per row: earliness, mean switches, accuracy CI, log-loss CI, earliness CI (empty cells
    where a value was not computed).

    Examples
    --------
    >>> from boir.scoring.stats import Table1Row
    >>> row = Table1Row("1", "BOIR", 9, 80.0, 5.0, 0.2, 0.1, 0.25, 0.1, 1.5,
    ...                 76.0, 83.0, 0.15, 0.26, 0.19, 0.31)
    >>> table1_extra_cells([row])
    [['0.250 (0.100)', '1.50', '[76.00, 83.00]', '[0.150, 0.260]', '[0.190, 0.310]']]
    """
    out = []
    for r in rows:
        early = (
            ""
            if r.earliness_mean is None
            else f"{format_number(r.earliness_mean, 3)} ({format_number(r.earliness_sd or 0.0, 3)})"
        )
        out.append(
            [
                early,
                "" if r.switches_mean is None else format_number(r.switches_mean, 2),
                format_interval(r.accuracy_ci_low, r.accuracy_ci_high, 2),
                format_interval(r.logloss_ci_low, r.logloss_ci_high, 3),
                format_interval(r.earliness_ci_low, r.earliness_ci_high, 3),
            ]
        )
    return out


def table2_extra_cells(rows: Sequence[Table2Row]) -> list[list[str]]:
    """Table II's further cells: raw p, family size, the better method and the effect size.

    Examples
    --------
    >>> from boir.scoring.stats import Table2Row
    >>> table2_extra_cells([Table2Row("1", "BOIR", "ECF", "accuracy", "t", 4.2, 0.003, 20,
    ...                               0.001, 3, "BOIR", 0.94, "cohen_dz")])
    [['.001', '3', 'BOIR', 'd_z = 0.94']]
    """
    kinds = {"cohen_dz": "d_z", "rank_biserial": "r_rb"}
    return [
        [
            "" if r.p_raw is None else format_p(r.p_raw),
            str(r.family_size) if r.family_size else "",
            r.better or "=",
            f"{kinds.get(r.effect_kind, r.effect_kind)} = {r.effect:.2f}" if r.effect_kind else "",
        ]
        for r in rows
    ]
