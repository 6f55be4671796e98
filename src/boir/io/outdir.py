"""Output folders that never lose what the user had.

Results are written into a staging folder and moved in only when the whole run succeeded, so a
failed run leaves the target as it was. A target that exists and is not empty is refused unless
``force`` is given; even then only files that a previous boir run recorded writing (its run
record, :mod:`boir.io.runrecord`) are replaced: any other file in the way is an error naming
it, and nothing is written. Every run leaves its own record, listing the files it wrote.

The staging folder's name carries the host and process id of the run
(``.boir-staging-<target>.<host>.<pid>.<random>``), so the staging folder of a run that was
killed is recognised as stale, ignored and removed by the next run into the same target.

Examples
--------
>>> import tempfile, pathlib
>>> root = pathlib.Path(tempfile.mkdtemp())
>>> with OutputFolder(root / "out") as staging:
...     _ = (staging / "table1.csv").write_text("scenario\\n")
>>> sorted(p.name for p in (root / "out").iterdir())
['boir-run.json', 'table1.csv']
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import shutil
import socket
import tempfile
from pathlib import Path
from types import TracebackType
from typing import Any

from boir.errors import OutputError
from boir.io.runrecord import (
    RUN_RECORD_NAME,
    files_written,
    list_files,
    write_run_record,
)

__all__ = ["STAGING_PREFIX", "OutputFolder", "check_output_folder", "remove_stale_staging"]

#: Every staging folder's name starts with this.
STAGING_PREFIX = ".boir-staging-"

# Host names may hold dots; a staging name ends in .<pid>.<random> after the host.
_STAGING_NAME = re.compile(
    r"^\.boir-staging-(?P<target>.*)\.(?P<host>[^./]+)\.(?P<pid>\d+)\.[^.]+$"
)


def _host() -> str:
    """This host's name, made safe for a file name (no dots, no slashes)."""
    name = re.sub(r"[^A-Za-z0-9_-]", "-", socket.gethostname())[:64]
    return name or "host"


def _pid_alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    except OSError:
        return False
    return True


def _is_staging(path: Path) -> bool:
    return path.name.startswith(STAGING_PREFIX)


def _staging_is_stale(path: Path) -> bool:
    """Whether ``path`` is a staging folder of a run that is no longer alive on this host.

    Staging folders of other hosts (a shared file system) are left alone; folders of the older
    naming scheme, without a process id, belong to no live run of this version and are stale.
    """
    match = _STAGING_NAME.match(path.name)
    if match is None:
        return True
    if match["host"] != _host():
        return False
    return not _pid_alive(int(match["pid"]))


def remove_stale_staging(target: Path) -> list[Path]:
    """Remove the staging folders of dead runs inside ``target`` and beside it; return them.

    Only folders named like boir's staging folders for ``target`` are considered (inside the
    target: any of boir's staging folders), and only those whose run is no longer alive.
    """
    target = Path(target)
    candidates: list[Path] = []
    places = [(target, "")]
    with contextlib.suppress(OSError):
        places.append((target.resolve().parent, f"{STAGING_PREFIX}{target.name}."))
    for where, prefix in places:
        try:
            if not where.is_dir():
                continue
            for item in where.iterdir():
                if (
                    _is_staging(item)
                    and item.name.startswith(prefix)
                    and item.is_dir()
                    and not item.is_symlink()
                    and _staging_is_stale(item)
                ):
                    candidates.append(item)
        except OSError:
            continue
    for item in candidates:
        shutil.rmtree(item, ignore_errors=True)
    return candidates


def check_output_folder(target: Path, *, force: bool = False, staging: Path | None = None) -> None:
    """Raise OutputError if ``target`` is a file, or a non-empty folder without ``force``.

    boir's own staging folders inside the target (``staging``, this run's, and those of other
    or dead runs) do not count as content.
    """
    if target.exists() and not target.is_dir():
        raise OutputError(f"{target}: exists and is not a folder")
    if (
        target.is_dir()
        and not force
        and any(p != staging and not _is_staging(p) for p in target.iterdir())
    ):
        raise OutputError(
            f"{target}: folder exists and is not empty; pass --force to write "
            "into it (only files a previous boir run wrote are replaced)"
        )


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


class OutputFolder:
    """Context manager: yields a staging folder; on success moves its content into ``target``.

    The staging folder lies on the target's own file system — inside the target when it exists
    (it may be a mount point), beside it otherwise — so the final moves are renames. Before
    anything is moved, every destination is checked, so a clash leaves the target as it was.

    ``record`` is the run record written as ``boir-run.json`` with the results: commands may
    add keys to it (versions, command line, parameters) while the folder is open; its
    ``"files"`` list is filled in here. A record a command wrote into the staging folder itself
    is kept and completed the same way.
    """

    def __init__(self, target: Path | str, *, force: bool = False) -> None:
        self.target = Path(target)
        self.force = force
        self.record: dict[str, Any] = {}
        remove_stale_staging(self.target)
        check_output_folder(self.target, force=force)
        self._staging: Path | None = None

    def __enter__(self) -> Path:
        existing = self.target.is_dir()
        where = self.target if existing else self.target.resolve().parent
        if existing and not os.access(self.target, os.W_OK | os.X_OK):
            raise OutputError(f"{self.target}: the output folder is not writable")
        try:
            where.mkdir(parents=True, exist_ok=True)
            self._staging = Path(
                tempfile.mkdtemp(
                    prefix=f"{STAGING_PREFIX}{self.target.name}.{_host()}.{os.getpid()}.",
                    dir=where,
                )
            )
            # mkdtemp makes a private folder; the results get the usual permissions.
            self._staging.chmod(0o777 & ~_umask())
        except OSError as err:
            raise OutputError(f"{self.target}: cannot create the output folder ({err})") from err
        return self._staging

    def _check_destinations(self, staging: Path) -> None:
        own = files_written(self.target) or frozenset()
        for item in sorted(staging.rglob("*")):
            rel = item.relative_to(staging)
            dest = self.target / rel
            if not (dest.exists() or dest.is_symlink()):
                continue
            if dest.is_dir() != item.is_dir() or dest.is_symlink():
                raise OutputError(
                    f"{dest}: exists and is not a {'folder' if item.is_dir() else 'file'}; "
                    "nothing was written"
                )
            if not item.is_dir() and rel.as_posix() not in own:
                raise OutputError(
                    f"{dest}: exists and was not written by boir; move it away or choose "
                    "another --out; nothing was written"
                )

    def _write_record(self, staging: Path) -> None:
        """Complete the run record in ``staging``: the files of this run and of earlier ones."""
        written = [f for f in list_files(staging) if f != RUN_RECORD_NAME]
        record: dict[str, Any] = {}
        in_staging = staging / RUN_RECORD_NAME
        if in_staging.is_file():
            try:
                loaded = json.loads(in_staging.read_text("utf-8"))
            except (OSError, ValueError) as err:
                raise OutputError(f"{in_staging}: the run record is not JSON ({err})") from err
            if isinstance(loaded, dict):
                record.update(loaded)
        record.update(self.record)
        # files earlier boir runs wrote that are still there stay boir's own
        earlier = files_written(self.target) if self.target.is_dir() else None
        kept = sorted(
            f
            for f in (earlier or ())
            if f != RUN_RECORD_NAME and (self.target / f).is_file() and f not in written
        )
        if kept:
            record["files_of_earlier_runs"] = kept
        write_run_record(staging, record, files=[*written, *kept])

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        staging = self._staging
        assert staging is not None
        try:
            if exc_type is None:
                check_output_folder(self.target, force=self.force, staging=staging)
                self._write_record(staging)
                if not self.target.exists():
                    staging.rename(self.target)  # a new folder: one atomic rename
                    return
                self._check_destinations(staging)
                items = sorted(staging.rglob("*"))
                # the record first: it names the files of this run and of earlier ones, so a
                # run killed while moving leaves a record that still covers every file of boir
                items.sort(key=lambda p: p.relative_to(staging).as_posix() != RUN_RECORD_NAME)
                for item in items:
                    dest = self.target / item.relative_to(staging)
                    if item.is_dir():
                        dest.mkdir(parents=True, exist_ok=True)
                    else:
                        os.replace(item, dest)
        except OSError as err:
            raise OutputError(f"{self.target}: cannot move results in ({err})") from err
        finally:
            shutil.rmtree(staging, ignore_errors=True)
