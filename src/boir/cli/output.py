"""What the subcommands show and write: progress bars, terminal tables, summaries, output
folders."""

from __future__ import annotations

import argparse
import logging
import sys
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TextIO

from tqdm import tqdm

from boir.io.results import write_evaluation
from boir.report.tables import table1_cells, table2_cells
from boir.scoring.evaluation import Evaluation, MethodConfig
from boir.scoring.stats import EffectSize, Table1Row, Table2Row

_log = logging.getLogger(__name__)


def progress_bar(
    total: int, description: str, *, quiet: bool = False, unit: str = "trial"
) -> tqdm[Any]:
    """A progress bar on stderr (none with ``quiet``)."""
    return tqdm(
        total=total,
        desc=description,
        unit=unit,
        file=sys.stderr,
        disable=quiet,
        leave=False,
        dynamic_ncols=True,
    )


#: What the CLI runs without ``--methods``: the paper's five, so that ``boir reproduce`` writes
#: the paper's tables (and ``evaluate``, ``demo``, ``fit`` behave as before); ``--methods all``
def format_table(header: Sequence[str], rows: Iterable[Sequence[str]]) -> str:
    """Left-aligned text columns, two spaces apart, with a rule under the header."""
    body = [list(header), *[list(r) for r in rows]]
    widths = [max(len(r[i]) for r in body) for i in range(len(header))]
    lines = [
        "  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip()
        for row in body
    ]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def format_table1(rows: Sequence[Table1Row], effects: Sequence[EffectSize]) -> str:
    """Table I as text: mean (SD) per scenario and method, η² per scenario, earliness."""
    header = ["scenario", "method", "trials", "accuracy", "log-loss", "η² acc", "η² log-loss"]
    cells = table1_cells(rows, effects)
    if any(r.earliness_mean is not None for r in rows):
        header.append("earliness")
        cells = [
            [*c, "" if r.earliness_mean is None else f"{r.earliness_mean:.3f}"]
            for c, r in zip(cells, rows, strict=True)
        ]
    return "Table I: accuracy (%), log-loss and earliness, mean (SD) over trials\n" + (
        format_table(header, cells)
    )


def format_table2(rows: Sequence[Table2Row]) -> str:
    """Table II as text: the paired comparisons with Bonferroni-corrected p-values."""
    cells = [
        [*c, r.better or "=", str(r.family_size)]
        for c, r in zip(table2_cells(rows), rows, strict=True)
    ]
    return "Table II: paired comparisons, Bonferroni-corrected\n" + format_table(
        ["scenario", "comparison", "metric", "statistic", "p", "better", "family"], cells
    )


def print_tables(evaluation: Evaluation, stream: TextIO | None = None) -> None:
    """Print Table I and Table II to ``stream`` (stdout by default)."""
    target = stream or sys.stdout
    print(format_table1(evaluation.table1, evaluation.effect_sizes), file=target)
    if evaluation.table2:
        print(file=target)
        print(format_table2(evaluation.table2), file=target)


def print_summary(args: argparse.Namespace, result: Evaluation, notes: Sequence[str] = ()) -> None:
    """The tables, any notes and where the files went (nothing with ``--quiet``)."""
    if args.quiet:
        return
    print_tables(result)
    for note in notes:
        print(f"\nnote: {note}")
    print(f"\nwrote {args.out}")


def write_outputs(
    folder: Path,
    evaluation: Evaluation,
    *,
    plots: bool,
    formats: Sequence[str] = ("png",),
    error_bars: str = "ci",
) -> list[Path]:
    """Write the CSV files (and, with ``plots``, the bar charts) into ``folder``."""
    written = write_evaluation(
        folder,
        scores=evaluation.scores,
        table1=evaluation.table1,
        table2=evaluation.table2,
        effect_sizes=evaluation.effect_sizes,
        segments=[(r.scenario, r.trial, r.method, r.goal, r.segment) for r in evaluation.segments],
    )
    if plots:
        from boir.report.plots import metric_charts

        written += metric_charts(evaluation.table1, folder, formats=formats, error_bars=error_bars)
    return written


@contextmanager
def output_folder(
    args: argparse.Namespace,
    *,
    inputs: Sequence[Path] = (),
    config: MethodConfig | None = None,
    methods: Sequence[str] = (),
    seeds: Mapping[str, object] | None = None,
    extra: Mapping[str, object] | None = None,
) -> Iterator[Path]:
    """:class:`~boir.io.outdir.OutputFolder` for ``args.out`` that leaves ``boir-run.json``.

    The record (:func:`boir.io.runrecord.describe_run`) holds the versions, the command line,
    start time and duration, every method's full parameters (``config``), ``seeds``, each of
    ``inputs`` with its sha256 (a folder: every file in it) and the files written.
    """
    from boir.io.outdir import OutputFolder
    from boir.io.runrecord import describe_run

    started = getattr(args, "started_s", None) or time.time()
    folder = OutputFolder(args.out, force=args.force)
    with folder as staging:
        yield staging
        written = sorted(p for p in staging.rglob("*") if p.is_file())
        for path in written:
            _log.debug("wrote %s (%d bytes)", path.relative_to(staging), path.stat().st_size)
        cfg = config or MethodConfig()
        params: dict[str, object] = {}
        for name in methods:
            method = cfg.method(name)
            base = cfg.variants[name].base if name in cfg.variants else name
            scenarios = sorted(
                {s for s in cfg.per_scenario if name in cfg.per_scenario[s]}
                | (set(cfg.variants[name].per_scenario) if name in cfg.variants else set())
            )
            params[name] = {
                "method": base,
                "needs_clicks": method.needs_clicks,
                "params": cfg.params_for(name).to_dict(),
                "scenarios": {s: cfg.params_for(name, s).to_dict() for s in scenarios},
            }
        folder.record.update(
            describe_run(
                command=getattr(args, "argv", None) or sys.argv,
                started_s=started,
                methods=params,
                config=cfg.to_dict(),
                seeds=dict(seeds or {}),
                inputs=inputs,
                extra=dict(extra or {}),
            )
        )
    _log.info("wrote %s: %d files and the run record", args.out, len(written))
