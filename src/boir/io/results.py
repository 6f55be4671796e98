"""CSV files of an evaluation: ``per_trial.csv``, ``table1.csv``, ``table2.csv``,
``effect_sizes.csv``.

The header rows are fixed (they are part of boir's interface); numbers are written with
Python's shortest round-trip representation, so nothing is lost. Missing values (an SD of a
single trial, say) never appear: every cell holds a number.

Examples
--------
>>> import io
>>> from boir.metrics import TrialScore
>>> buffer = io.StringIO()
>>> write_per_trial(buffer, [TrialScore("1", 1, "BOIR", 10, 90.0, 0.2)])
>>> print(buffer.getvalue().strip())
scenario,trial,method,n_steps,accuracy,logloss
1,1,BOIR,10,90.0,0.2
"""

from __future__ import annotations

import csv
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TextIO

from boir.metrics import TrialScore
from boir.stats import EffectSize, Table1Row, Table2Row

__all__ = [
    "EFFECT_SIZES_HEADER",
    "PER_TRIAL_HEADER",
    "TABLE1_HEADER",
    "TABLE2_HEADER",
    "write_effect_sizes",
    "write_evaluation",
    "write_per_trial",
    "write_table1",
    "write_table2",
]

PER_TRIAL_HEADER = ("scenario", "trial", "method", "n_steps", "accuracy", "logloss")
TABLE1_HEADER = (
    "scenario",
    "method",
    "n_trials",
    "accuracy_mean",
    "accuracy_sd",
    "logloss_mean",
    "logloss_sd",
)
TABLE2_HEADER = ("scenario", "method_a", "method_b", "metric", "test", "statistic", "p_corrected")
EFFECT_SIZES_HEADER = ("scenario", "metric", "eta_squared")


def _write(handle: TextIO, header: Sequence[str], rows: Iterable[Sequence[object]]) -> None:
    writer = csv.writer(handle, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([repr(v) if isinstance(v, float) else v for v in row])


def write_per_trial(handle: TextIO, scores: Iterable[TrialScore]) -> None:
    """Write ``per_trial.csv`` rows."""
    _write(
        handle,
        PER_TRIAL_HEADER,
        ((s.scenario, s.trial, s.method, s.n_steps, s.accuracy, s.logloss) for s in scores),
    )


def write_table1(handle: TextIO, rows: Iterable[Table1Row]) -> None:
    """Write ``table1.csv`` rows."""
    _write(
        handle,
        TABLE1_HEADER,
        (
            (
                r.scenario,
                r.method,
                r.n_trials,
                r.accuracy_mean,
                r.accuracy_sd,
                r.logloss_mean,
                r.logloss_sd,
            )
            for r in rows
        ),
    )


def write_table2(handle: TextIO, rows: Iterable[Table2Row]) -> None:
    """Write ``table2.csv`` rows."""
    _write(
        handle,
        TABLE2_HEADER,
        (
            (r.scenario, r.method_a, r.method_b, r.metric, r.test, r.statistic, r.p_corrected)
            for r in rows
        ),
    )


def write_effect_sizes(handle: TextIO, rows: Iterable[EffectSize]) -> None:
    """Write ``effect_sizes.csv`` rows."""
    _write(handle, EFFECT_SIZES_HEADER, ((r.scenario, r.metric, r.eta_squared) for r in rows))


def write_evaluation(
    folder: Path,
    *,
    scores: Iterable[TrialScore],
    table1: Iterable[Table1Row],
    table2: Iterable[Table2Row] | None = None,
    effect_sizes: Iterable[EffectSize] | None = None,
) -> list[Path]:
    """Write the evaluation's CSV files into ``folder``; returns the paths written."""
    written = []

    def open_csv(name: str) -> TextIO:
        path = folder / name
        written.append(path)
        return path.open("w", newline="", encoding="utf-8")

    with open_csv("per_trial.csv") as handle:
        write_per_trial(handle, scores)
    with open_csv("table1.csv") as handle:
        write_table1(handle, table1)
    if table2 is not None:
        with open_csv("table2.csv") as handle:
            write_table2(handle, table2)
    if effect_sizes is not None:
        with open_csv("effect_sizes.csv") as handle:
            write_effect_sizes(handle, effect_sizes)
    return written
