"""CSV files of an evaluation: ``per_trial.csv``, ``table1.csv``, ``table2.csv``,
``effect_sizes.csv``, ``segments.csv``.

The header rows are fixed (they are part of boir's interface; new columns are only ever
appended); numbers are written with Python's shortest round-trip representation, so nothing is
lost. An SD of a single trial is 0.0, never missing; a cell is empty only where a value was not
computed (earliness of scores made without step times, intervals with ``ci_resamples=None``).

Examples
--------
>>> import io
>>> from boir.scoring.metrics import TrialScore
>>> buffer = io.StringIO()
>>> write_per_trial(buffer, [TrialScore("1", 1, "BOIR", 10, 90.0, 0.2)])
>>> print(buffer.getvalue().strip())
scenario,trial,method,n_steps,accuracy,logloss,earliness,switches
1,1,BOIR,10,90.0,0.2,,
"""

from __future__ import annotations

import csv
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TextIO

from boir.scoring.metrics import Segment, TrialScore
from boir.scoring.stats import EffectSize, Table1Row, Table2Row

__all__ = [
    "EFFECT_SIZES_HEADER",
    "PER_TRIAL_HEADER",
    "SEGMENTS_HEADER",
    "TABLE1_HEADER",
    "TABLE2_HEADER",
    "write_effect_sizes",
    "write_evaluation",
    "write_per_trial",
    "write_segments",
    "write_table1",
    "write_table2",
]

PER_TRIAL_HEADER = (
    "scenario",
    "trial",
    "method",
    "n_steps",
    "accuracy",
    "logloss",
    "earliness",
    "switches",
)
TABLE1_HEADER = (
    "scenario",
    "method",
    "n_trials",
    "accuracy_mean",
    "accuracy_sd",
    "logloss_mean",
    "logloss_sd",
    "earliness_mean",
    "earliness_sd",
    "switches_mean",
    "accuracy_ci_low",
    "accuracy_ci_high",
    "logloss_ci_low",
    "logloss_ci_high",
    "earliness_ci_low",
    "earliness_ci_high",
)
TABLE2_HEADER = (
    "scenario",
    "method_a",
    "method_b",
    "metric",
    "test",
    "statistic",
    "p_corrected",
    "p_raw",
    "family_size",
    "better",
    "effect",
    "effect_kind",
)
SEGMENTS_HEADER = (
    "scenario",
    "trial",
    "method",
    "segment",
    "goal",
    "start_step",
    "end_step",
    "duration_s",
    "settle_s",
    "settle_fraction",
    "settled",
)
EFFECT_SIZES_HEADER = ("scenario", "metric", "eta_squared")


def _write(handle: TextIO, header: Sequence[str], rows: Iterable[Sequence[object]]) -> None:
    writer = csv.writer(handle, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow(["" if v is None else repr(v) if isinstance(v, float) else v for v in row])


def _write_records(handle: TextIO, header: Sequence[str], records: Iterable[object]) -> None:
    # The header names the records' attributes, in column order.
    _write(handle, header, ([getattr(r, name) for name in header] for r in records))


def write_per_trial(handle: TextIO, scores: Iterable[TrialScore]) -> None:
    """Write ``per_trial.csv`` rows."""
    _write_records(handle, PER_TRIAL_HEADER, scores)


def write_table1(handle: TextIO, rows: Iterable[Table1Row]) -> None:
    """Write ``table1.csv`` rows."""
    _write_records(handle, TABLE1_HEADER, rows)


def write_table2(handle: TextIO, rows: Iterable[Table2Row]) -> None:
    """Write ``table2.csv`` rows."""
    _write_records(handle, TABLE2_HEADER, rows)


def write_segments(handle: TextIO, rows: Iterable[tuple[str, int, str, str, Segment]]) -> None:
    """Write ``segments.csv`` rows: ``(scenario, trial, method, goal name, segment)``."""
    _write(
        handle,
        SEGMENTS_HEADER,
        (
            (
                scenario,
                trial,
                method,
                s.segment,
                goal,
                s.start_step,
                s.end_step,
                s.duration_s,
                s.settle_s,
                s.settle_fraction,
                "true" if s.settled else "false",
            )
            for scenario, trial, method, goal, s in rows
        ),
    )


def write_effect_sizes(handle: TextIO, rows: Iterable[EffectSize]) -> None:
    """Write ``effect_sizes.csv`` rows."""
    _write_records(handle, EFFECT_SIZES_HEADER, rows)


def write_evaluation(
    folder: Path,
    *,
    scores: Iterable[TrialScore],
    table1: Iterable[Table1Row],
    table2: Iterable[Table2Row] | None = None,
    effect_sizes: Iterable[EffectSize] | None = None,
    segments: Iterable[tuple[str, int, str, str, Segment]] | None = None,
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
    if segments is not None:
        with open_csv("segments.csv") as handle:
            write_segments(handle, segments)
    return written
