"""Output folders that never lose what the user had.

Results are written into a staging folder beside the target and moved in only when the whole
run succeeded, so a failed run leaves the target as it was. A target that exists and is not
empty is refused unless ``force`` is given; even then only the files the run writes are
replaced, and nothing else in the folder is touched.

Examples
--------
>>> import tempfile, pathlib
>>> root = pathlib.Path(tempfile.mkdtemp())
>>> with OutputFolder(root / "out") as staging:
...     _ = (staging / "table1.csv").write_text("scenario\\n")
>>> sorted(p.name for p in (root / "out").iterdir())
['table1.csv']
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path
from types import TracebackType

from boir.errors import OutputError

__all__ = ["OutputFolder", "check_output_folder"]


def check_output_folder(target: Path, *, force: bool = False, staging: Path | None = None) -> None:
    """Raise OutputError if ``target`` is a file, or a non-empty folder without ``force``.

    ``staging``, boir's own staging folder inside the target, does not count as content.
    """
    if target.exists() and not target.is_dir():
        raise OutputError(f"{target}: exists and is not a folder")
    if target.is_dir() and not force and any(p != staging for p in target.iterdir()):
        raise OutputError(
            f"{target}: folder exists and is not empty; pass --force to write "
            "into it (only boir's own output files are replaced)"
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
    """

    def __init__(self, target: Path | str, *, force: bool = False) -> None:
        self.target = Path(target)
        self.force = force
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
                tempfile.mkdtemp(prefix=f".boir-staging-{self.target.name}.", dir=where)
            )
            # mkdtemp makes a private folder; the results get the usual permissions.
            self._staging.chmod(0o777 & ~_umask())
        except OSError as err:
            raise OutputError(f"{self.target}: cannot create the output folder ({err})") from err
        return self._staging

    def _check_destinations(self, staging: Path) -> None:
        for item in staging.rglob("*"):
            dest = self.target / item.relative_to(staging)
            if dest.exists() and (dest.is_dir() != item.is_dir() or dest.is_symlink()):
                raise OutputError(
                    f"{dest}: exists and is not a {'folder' if item.is_dir() else 'file'}; "
                    "nothing was written"
                )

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
                if not self.target.exists():
                    staging.rename(self.target)  # a new folder: one atomic rename
                    return
                self._check_destinations(staging)
                for item in sorted(staging.rglob("*")):
                    dest = self.target / item.relative_to(staging)
                    if item.is_dir():
                        dest.mkdir(parents=True, exist_ok=True)
                    else:
                        os.replace(item, dest)
        except OSError as err:
            raise OutputError(f"{self.target}: cannot move results in ({err})") from err
        finally:
            shutil.rmtree(staging, ignore_errors=True)
