"""Read input files safely: regular files only, never more than a size limit.

A path given by a user may name a FIFO, a device such as ``/dev/zero`` (directly or through a
symlink) or a file far larger than any map, goal set or recording; reading one whole would block
or exhaust memory. :func:`read_regular_file` refuses anything that is not a regular file and
anything larger than its limit, before reading it.

Examples
--------
>>> import tempfile, pathlib
>>> from boir.errors import MapError
>>> path = pathlib.Path(tempfile.mkdtemp()) / "a.txt"
>>> _ = path.write_bytes(b"hello")
>>> read_regular_file(path, error=MapError, what="map file")
b'hello'
>>> read_regular_file("/dev/zero", error=MapError, what="map file")
Traceback (most recent call last):
...
boir.errors.MapError: /dev/zero: cannot read map file: not a regular file (a character device)
"""

from __future__ import annotations

import csv
import io
import math
import os
import stat
from collections.abc import Callable, Sequence
from pathlib import Path

from boir.errors import BoirError, short_repr

__all__ = [
    "MAX_INPUT_FILE_BYTES",
    "Columns",
    "parse_finite",
    "read_csv_rows",
    "read_regular_file",
    "read_regular_text",
    "read_typed_csv",
]

#: The largest input file boir reads whole by default (256 MiB): far above any map image,
#: goal set or recording of the paper's experiment, far below what would exhaust memory.
MAX_INPUT_FILE_BYTES = 256 * 1024 * 1024


def _kind(mode: int) -> str:
    for test, name in (
        (stat.S_ISDIR, "a folder"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISFIFO, "a FIFO"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return name
    return "not a plain file"


def read_regular_file(
    path: str | Path,
    *,
    error: type[BoirError],
    what: str,
    max_bytes: int = MAX_INPUT_FILE_BYTES,
) -> bytes:
    """The bytes of ``path`` if it is a regular file of at most ``max_bytes`` bytes.

    Symlinks are followed, but what they point to must be a regular file too. The file is
    opened without blocking (a FIFO would wait for a writer) and checked on the open
    descriptor, so it cannot be swapped between the check and the read.

    Parameters
    ----------
    path : str or Path
    error : type of BoirError
        The class raised (``MapError`` for maps, ``GoalError`` for goal files, ...).
    what : str
        What the file is, for messages (``"map file"``).
    max_bytes : int
        Size limit in bytes (default :data:`MAX_INPUT_FILE_BYTES`).

    Raises
    ------
    BoirError
        Of class ``error``: the file is missing, unreadable, not a regular file or too large,
        naming the path and the limit.
    """
    p = Path(path)
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError as err:
        raise error(f"{p}: file not found (cannot read {what})") from err
    except (OSError, ValueError) as err:  # ValueError: a NUL byte in the path
        reason = err.strerror if isinstance(err, OSError) and err.strerror else str(err)
        raise error(f"{p}: cannot read {what}: {reason}") from err
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise error(f"{p}: cannot read {what}: not a regular file ({_kind(info.st_mode)})")
        if info.st_size > max_bytes:
            raise error(
                f"{p}: {what} is {info.st_size} bytes, more than the limit of {max_bytes} bytes"
            )
        chunks: list[bytes] = []
        size = 0
        while True:  # read to the end, but never past the limit (the file may grow meanwhile)
            chunk = os.read(fd, min(1 << 20, max_bytes + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
            if size > max_bytes:
                raise error(f"{p}: {what} grew beyond the limit of {max_bytes} bytes while read")
        return b"".join(chunks)
    except OSError as err:
        raise error(f"{p}: cannot read {what}: {err.strerror or err}") from err
    finally:
        os.close(fd)


def read_regular_text(
    path: str | Path,
    *,
    error: type[BoirError],
    what: str,
    max_bytes: int = MAX_INPUT_FILE_BYTES,
    encoding: str = "utf-8",
) -> str:
    """:func:`read_regular_file` decoded as text (``error`` if it is not ``encoding``)."""
    raw = read_regular_file(path, error=error, what=what, max_bytes=max_bytes)
    try:
        return raw.decode(encoding)
    except UnicodeDecodeError as err:
        raise error(f"{Path(path)}: {what} is not {encoding.upper()} text") from err


def read_csv_rows(
    path: Path,
    columns: Sequence[str],
    *,
    error: type[BoirError],
    what: str,
    expected: str | None = None,
    encoding: str = "utf-8",
) -> list[dict[str, str]]:
    """The rows of a CSV file with a header row, as dicts; ``error`` if a column is missing.

    ``expected`` is how the message describes the header (default: ``columns`` joined by
    commas). The file is read as :func:`read_regular_text` reads it. A field missing from a
    short row is None.
    """
    content = read_regular_text(path, error=error, what=what, encoding=encoding)
    try:
        with io.StringIO(content, newline="") as handle:
            reader = csv.DictReader(handle)
            missing = [c for c in columns if c not in (reader.fieldnames or [])]
            if missing:
                raise error(
                    f"{path}: missing column {missing[0]!r} (expected "
                    f"{expected or ','.join(columns)})"
                )
            return list(reader)
    except csv.Error as err:
        raise error(f"{path}: cannot read ({err})") from err


#: The columns :func:`read_typed_csv` reads: name and type, in order.
Columns = Sequence[tuple[str, type[str] | type[int] | type[float]]]

#: What each column type of :func:`read_typed_csv` expects, for its messages.
_EXPECTED = {str: "text", int: "an integer", float: "a number"}


def read_typed_csv(
    path: Path,
    columns: Columns,
    *,
    error: type[BoirError],
    what: str,
    encoding: str = "utf-8",
) -> list[dict[str, str | int | float]]:
    """The rows of a CSV file with a header row, each field converted to its column's type.

    ``columns`` are ``(name, str | int | float)`` pairs; other columns are left out, and a
    float column accepts ``inf`` and ``nan`` as Python writes them. The file is read as
    :func:`read_csv_rows` reads it (a regular file within the size limit).

    Raises
    ------
    BoirError
        Of class ``error``: a column is missing, a row is short, or a field is not of its
        column's type, naming the file, line and column.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from boir.errors import DataError
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "t.csv"
    >>> _ = path.write_text("name,n,x\\na,2,inf\\nb,x,1\\n")
    >>> read_typed_csv(path, [("name", str), ("n", int)], error=DataError, what="table")
    Traceback (most recent call last):
    ...
    boir.errors.DataError: ...t.csv, line 3, column n: expected an integer, got 'x'
    """
    names = [name for name, _ in columns]
    rows = read_csv_rows(path, names, error=error, what=what, encoding=encoding)
    out: list[dict[str, str | int | float]] = []
    for line, row in enumerate(rows, start=2):
        typed: dict[str, str | int | float] = {}
        for name, kind in columns:
            text = row.get(name)
            if text is None:
                raise error(f"{path}, line {line}: no field {name!r} (the row is short)")
            try:
                typed[name] = kind(text)
            except ValueError:
                raise error(
                    f"{path}, line {line}, column {name}: expected {_EXPECTED[kind]}, got "
                    f"{short_repr(text)}"
                ) from None
        out.append(typed)
    return out


def parse_finite(
    text: str | None,
    *,
    bad: Callable[[], BoirError],
    not_finite: Callable[[], BoirError],
) -> float:
    """A field of an input file as a finite float: ``bad()`` if it is not a number (or missing),
    ``not_finite()`` if it is NaN or infinite.

    The two callables build the errors, so a reader's messages (naming its file, line and
    field) cost nothing until a value is refused.

    Examples
    --------
    >>> from boir.errors import RecordingError
    >>> def refuse(message):
    ...     return lambda: RecordingError(message)
    >>> parse_finite(" 2.5", bad=refuse("not a number"), not_finite=refuse("not finite"))
    2.5
    >>> parse_finite("nan", bad=refuse("not a number"), not_finite=refuse("not finite"))
    Traceback (most recent call last):
    ...
    boir.errors.RecordingError: not finite
    """
    try:
        value = float(text or "")
    except ValueError as err:
        raise bad() from err
    if not math.isfinite(value):
        raise not_finite()
    return value
