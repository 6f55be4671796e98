"""The run record ``boir-run.json``: what a boir run wrote into its output folder.

Every command that writes an output folder leaves ``boir-run.json`` in it. The record lists the
files the run wrote (paths relative to the folder, ``/``-separated), so a later run with
``--force`` replaces only files that boir itself wrote and refuses to touch anything else.

Examples
--------
>>> import tempfile, pathlib
>>> out = pathlib.Path(tempfile.mkdtemp())
>>> files_written(out) is None
True
>>> _ = write_run_record(out, {"files": ["table1.csv", "plots/a.png"]})
>>> sorted(files_written(out))
['boir-run.json', 'plots/a.png', 'table1.csv']
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import sys
import time
from collections.abc import Iterable, Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

from boir.errors import OutputError

__all__ = [
    "DEPENDENCIES",
    "MAX_RUN_RECORD_BYTES",
    "RUN_RECORD_NAME",
    "describe_inputs",
    "describe_run",
    "environment",
    "files_written",
    "list_files",
    "read_run_record",
    "sha256_of",
    "write_run_record",
]

#: The name of the run record in every output folder.
RUN_RECORD_NAME = "boir-run.json"

#: A run record larger than this is not boir's (boir's own are a few kilobytes).
MAX_RUN_RECORD_BYTES = 16 * 1024 * 1024


def list_files(folder: Path) -> list[str]:
    """Relative ``/``-separated paths of the regular files under ``folder``, sorted."""
    return sorted(
        p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file() or p.is_symlink()
    )


def read_run_record(out_dir: Path) -> dict[str, Any] | None:
    """The run record in ``out_dir`` as a dict, or None when there is none or it is unreadable.

    A record that is not boir's (not a regular file, too large, not a JSON object) counts as
    no record: then no file in the folder is taken for boir's own.
    """
    path = Path(out_dir) / RUN_RECORD_NAME
    try:
        if path.is_symlink() or not path.is_file():
            return None
        if path.stat().st_size > MAX_RUN_RECORD_BYTES:
            return None
        value = json.loads(path.read_text("utf-8"))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError):
        return None
    return value if isinstance(value, dict) else None


def files_written(out_dir: Path) -> frozenset[str] | None:
    """Relative paths a previous boir run recorded writing into ``out_dir``.

    None when there is no (readable) record. The record itself is always among the paths.
    """
    record = read_run_record(out_dir)
    if record is None:
        return None
    files = record.get("files")
    if not isinstance(files, list):
        return frozenset({RUN_RECORD_NAME})
    names = {f for f in files if isinstance(f, str) and f and not f.startswith("/")}
    return frozenset(names | {RUN_RECORD_NAME})


def write_run_record(
    out_dir: Path, record: Mapping[str, Any], *, files: Iterable[str] | None = None
) -> Path:
    """Write ``record`` as ``out_dir/boir-run.json``; ``files`` (if given) sets its ``"files"``.

    The list of files is stored sorted and always contains the record itself. Other keys of
    ``record`` (versions, command line, parameters, ...) are written as given.
    """
    data = dict(record)
    if files is not None:
        data["files"] = list(files)
    names = {str(f) for f in data.get("files", [])} | {RUN_RECORD_NAME}
    data["files"] = sorted(names)
    path = Path(out_dir) / RUN_RECORD_NAME
    tmp = path.with_name(f".{RUN_RECORD_NAME}.{os.getpid()}.tmp")
    try:
        tmp.write_text(json.dumps(data, indent=2, sort_keys=True, default=str) + "\n", "utf-8")
        os.replace(tmp, path)
    except OSError as err:
        raise OutputError(f"{path}: cannot write the run record ({err})") from err
    return path


#: Distributions whose versions a run record lists (those installed).
DEPENDENCIES = (
    "numpy",
    "scipy",
    "scikit-fmm",
    "numba",
    "PyYAML",
    "tqdm",
    "matplotlib",
    "rosbags",
    "hypothesis",
)


def sha256_of(path: Path) -> str:
    """The SHA-256 of a file's bytes, as hex (read in 1 MiB blocks)."""
    digest = hashlib.sha256()
    try:
        with Path(path).open("rb") as handle:
            for block in iter(lambda: handle.read(1 << 20), b""):
                digest.update(block)
    except OSError as err:
        raise OutputError(f"{path}: cannot read an input file for the run record ({err})") from err
    return digest.hexdigest()


def describe_inputs(paths: Iterable[Path]) -> list[dict[str, Any]]:
    """``[{path, bytes, sha256}]`` for each input file; a folder stands for every file in it.

    Paths are as given (a folder's files joined to it), sorted within a folder; hidden files
    and boir's staging folders are left out.
    """
    out: list[dict[str, Any]] = []
    for given in paths:
        path = Path(given)
        if path.is_dir():
            files = sorted(
                f
                for f in path.rglob("*")
                if f.is_file()
                and not any(part.startswith(".") for part in f.relative_to(path).parts)
            )
        elif path.is_file():
            files = [path]
        else:
            continue
        for f in files:
            out.append({"path": str(f), "bytes": f.stat().st_size, "sha256": sha256_of(f)})
    return out


def environment() -> dict[str, Any]:
    """boir's version, Python's and the installed dependencies' versions, the platform."""
    versions: dict[str, str] = {}
    for name in DEPENDENCIES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    try:
        boir_version = metadata.version("boir")
    except metadata.PackageNotFoundError:  # pragma: no cover - run from a source tree
        boir_version = "unknown"
    return {
        "boir": boir_version,
        "python": sys.version.split()[0],
        "implementation": platform.python_implementation(),
        "platform": platform.platform(),
        "dependencies": versions,
    }


def describe_run(
    *,
    command: Sequence[str],
    started_s: float,
    methods: Mapping[str, Any] | None = None,
    config: Mapping[str, Any] | None = None,
    seeds: Mapping[str, Any] | None = None,
    inputs: Iterable[Path] = (),
    extra: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The content of a run record besides its files: how a result was made.

    Parameters
    ----------
    command : sequence of str
        The command line (``sys.argv``).
    started_s : float
        When the command started (seconds since the epoch); the duration runs to now.
    methods : mapping, optional
        ``name -> {method, params, scenarios}``: every method's full parameters.
    config : mapping, optional
        The parameter file form (:meth:`boir.scoring.evaluation.MethodConfig.to_dict`) that rebuilds
        the run's parameters.
    seeds : mapping, optional
        Every seed the run used.
    inputs : iterable of Path
        Input files and folders (each file with its sha256).
    extra : mapping, optional
        Anything else the command records (options, the simulator's parameters).
    """
    now = time.time()
    return {
        "format": 1,
        "command": [str(a) for a in command],
        "cwd": os.getcwd(),
        "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(started_s)),
        "started_s": started_s,
        "duration_s": round(max(0.0, now - started_s), 6),
        **environment(),
        "methods": dict(methods or {}),
        "config": dict(config or {}),
        "seeds": dict(seeds or {}),
        "inputs": describe_inputs(inputs),
        **dict(extra or {}),
    }
