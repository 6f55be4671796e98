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

import shutil
import tempfile
from pathlib import Path
from types import TracebackType

from boir.errors import OutputError

__all__ = ["OutputFolder", "check_output_folder"]


def check_output_folder(target: Path, *, force: bool = False) -> None:
    """Raise OutputError if ``target`` is a file, or a non-empty folder without ``force``."""
    if target.exists() and not target.is_dir():
        raise OutputError(f"{target}: exists and is not a folder")
    if target.is_dir() and any(target.iterdir()) and not force:
        raise OutputError(
            f"{target}: folder exists and is not empty; pass --force to write "
            "into it (only boir's own output files are replaced)"
        )


class OutputFolder:
    """Context manager: yields a staging folder; on success moves its content into ``target``."""

    def __init__(self, target: Path | str, *, force: bool = False) -> None:
        self.target = Path(target)
        self.force = force
        check_output_folder(self.target, force=force)
        self._staging: Path | None = None

    def __enter__(self) -> Path:
        parent = self.target.resolve().parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
            self._staging = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.", dir=parent))
        except OSError as err:
            raise OutputError(f"{self.target}: cannot create the output folder ({err})") from err
        return self._staging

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
                check_output_folder(self.target, force=self.force)  # it may have changed
                self.target.mkdir(parents=True, exist_ok=True)
                for item in sorted(staging.rglob("*")):
                    dest = self.target / item.relative_to(staging)
                    if item.is_dir():
                        dest.mkdir(parents=True, exist_ok=True)
                    else:
                        item.replace(dest)
        except OSError as err:
            raise OutputError(f"{self.target}: cannot move results in ({err})") from err
        finally:
            shutil.rmtree(staging, ignore_errors=True)
