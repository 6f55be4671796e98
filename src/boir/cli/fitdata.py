"""What ``boir fit`` and ``boir sweep`` share: reading DATA, its options and the Dask options."""

from __future__ import annotations

import argparse
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from boir.errors import DataError
from boir.fitting.plan import Runner
from boir.io.erl import read_recordings, read_truth_csv
from boir.io.trials import load_trials
from boir.trial import Trial

__all__ = [
    "LoadedData",
    "add_data_options",
    "add_dist_options",
    "load_data",
    "runner_from_args",
]


@dataclass(frozen=True)
class LoadedData:
    """Trials read from DATA arguments, and what the fit must know about them."""

    trials: list[Trial]
    clicks_from_truth: bool
    authors: bool
    inputs: list[Path] = field(default_factory=list)


def load_data(paths: Sequence[Path], truth: Path | None = None) -> LoadedData:
    """Trials from boir trial folders and/or the authors' ``data_collection`` folders.

    A folder with ``manifest.json`` is a boir trial folder; any other is read as the authors'
    layout (with ``truth``, or the published table). In the authors' recordings the clicked
    goal is the truth label, which :func:`boir.fitting.space.check_fittable` needs to know.

    Raises
    ------
    DataError
        If two folders hold the same scenario name (or a loader fails).
    """
    table = None if truth is None else read_truth_csv(truth)
    trials: list[Trial] = []
    inputs: list[Path] = [] if truth is None else [truth]
    authors = False
    owner: dict[str, Path] = {}
    for path in paths:
        if (path / "manifest.json").is_file():
            found = load_trials(path).trials
        else:
            found = read_recordings(path, truth=table)
            authors = True
        for scenario in dict.fromkeys(t.scenario for t in found):
            if scenario in owner:
                raise DataError(
                    f"{path}: scenario {scenario!r} is also in {owner[scenario]}; scenario "
                    "names must not clash across DATA folders"
                )
            owner[scenario] = path
        trials += found
        inputs += sorted(p for p in path.rglob("*") if p.is_file())
    return LoadedData(trials, clicks_from_truth=authors, authors=authors, inputs=inputs)


def add_data_options(parser: argparse.ArgumentParser, verb: str) -> None:
    """``--truth CSV`` (for :func:`load_data`) and ``--methods METHOD ...`` (BOIR by default),
    the methods to ``verb``."""
    parser.add_argument(
        "--truth", type=Path, metavar="CSV", help="ground truth for the authors' recordings"
    )
    parser.add_argument(
        "--methods", nargs="+", metavar="METHOD", default=["BOIR"], help=f"methods to {verb} (BOIR)"
    )


def add_dist_options(parser: argparse.ArgumentParser) -> None:
    """``--workers N | --scheduler ADDRESS``."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="run on a local Dask cluster of N worker processes (needs boir[dask])",
    )
    group.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on an existing Dask cluster, e.g. tcp://10.0.0.5:8786 (needs boir[dask])",
    )


@contextmanager
def runner_from_args(args: argparse.Namespace) -> Iterator[Runner | None]:
    """The Dask runner the options ask for, or None (the local loop)."""
    if args.workers is None and args.scheduler is None:
        yield None
        return
    from boir.fitting.cluster import dask_runner

    with dask_runner(workers=args.workers, scheduler=args.scheduler) as runner:
        yield runner
