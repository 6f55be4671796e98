"""What ``boir fit`` and ``boir sweep`` share: reading DATA, the Dask options, the files they
write (``params.yaml`` variants, ``boir-run.json``)."""

from __future__ import annotations

import argparse
import hashlib
import json
import platform
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import yaml

from boir import __version__
from boir.errors import DataError, OutputError
from boir.fit import Runner
from boir.io.erl import read_recordings, read_truth_csv
from boir.io.trials import load_trials
from boir.trial import Trial

__all__ = [
    "LoadedData",
    "add_dist_options",
    "load_data",
    "runner_from_args",
    "write_run_record",
    "write_variants_file",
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
    goal is the truth label, which :func:`boir.fit.check_fittable` needs to know.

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
    from boir.dist import dask_runner

    with dask_runner(workers=args.workers, scheduler=args.scheduler) as runner:
        yield runner


def write_variants_file(path: Path, variants: Mapping[str, Mapping[str, Any]]) -> Path:
    """``params.yaml``: named variants (name -> method, params, optional per-scenario params).

    PROVISIONAL: a minimal writer of the variants format of issue 10 (``--params FILE``), to be
    replaced by its ``write_variants`` once that lands.
    """
    document = {
        "variants": [
            {"name": name, **{k: v for k, v in spec.items() if v is not None}}
            for name, spec in variants.items()
        ],
    }
    text = yaml.safe_dump(document, sort_keys=False, allow_unicode=True)
    path.write_text(text, encoding="utf-8")
    return path


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def write_run_record(
    folder: Path,
    *,
    started: float,
    inputs: Sequence[Path],
    methods: Mapping[str, Any],
    seeds: Mapping[str, int],
    written: Sequence[Path],
) -> Path:
    """``boir-run.json``: how the folder was made.

    MINIMAL WRITER, until issue 10's ``io/runrecord.py`` is in main: version, Python and
    dependency versions, command line, start time and duration, method parameters, seeds,
    inputs with sha256, files written.
    """
    deps = {}
    for name in ("numpy", "scipy", "scikit-fmm", "pyyaml", "matplotlib", "dask", "distributed"):
        try:
            deps[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    record = {
        "boir_version": __version__,
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "dependencies": deps,
        "command": sys.argv,
        "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(started)),
        "duration_s": round(time.time() - started, 3),
        "methods": methods,
        "seeds": dict(seeds),
        "inputs": [{"path": str(p), "sha256": _sha256(p)} for p in inputs],
        "files_written": sorted([p.name for p in written] + ["boir-run.json"]),
    }
    path = folder / "boir-run.json"
    try:
        path.write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    except OSError as err:
        raise OutputError(f"{path}: cannot write ({err})") from err
    return path
