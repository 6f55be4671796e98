"""Errors raised by boir.

Every error boir raises on bad input is a subclass of :class:`BoirError`, so a caller can catch
one class; the command line turns any of them into one line on stderr and exit code 1 (2 for
a usage error). Messages
name the file, field or value at fault and say what was expected. Errors of other libraries are
translated where boir calls them (``raise ... from err``), so the original stays in
``__cause__``.

The tree::

    BoirError
    ├── ParameterError      a parameter, option or method name is out of range or unknown
    │   ├── UsageError      a command line that names an unknown command, option or method
    │   │                   (boir.cli.usage; exit code 2)
    │   └── UnknownParameterError  a node parameter boir does not have (boir.ros.config)
    ├── DataError           input data that cannot be used
    │   ├── RecordingError  the published recordings (authors' data_collection layout)
    │   ├── TruthError      ground-truth sequences that do not fit a trial
    │   ├── TrialFileError  boir's own trial files
    │   ├── MapError        occupancy maps (map_server YAML + PGM, OccupancyGrid arrays)
    │   ├── GoalError       goal sets: files, goals off the map or in obstacles
    │   ├── TrajectoryError pose tables and pose streams (NaN poses, time going backwards)
    │   └── BagError        ROS bags: missing topics, unknown message types, frames
    ├── OutputError         an output location that would overwrite what the user has
    ├── MissingExtraError   an optional feature whose extra is not installed
    └── HelperGoneError     a helper process stopped before its work was done (boir.helper)

UsageError, UnknownParameterError and HelperGoneError live in the modules that raise them; the
rest are defined here.

``ParameterError`` also derives from :class:`ValueError`, and ``DataError`` from
:class:`ValueError`, so code written against the standard exceptions keeps working.

Examples
--------
>>> from boir.errors import BoirError, ParameterError
>>> issubclass(ParameterError, BoirError)
True
"""

from __future__ import annotations

import reprlib

__all__ = [
    "BagError",
    "BoirError",
    "DataError",
    "GoalError",
    "MapError",
    "MissingExtraError",
    "OutputError",
    "ParameterError",
    "RecordingError",
    "TrajectoryError",
    "TrialFileError",
    "TruthError",
    "short_repr",
]

#: The most characters of a user's value an error message quotes (:func:`short_repr`).
SHORT_REPR_LIMIT = 60

# Bounded at every level, so that quoting a value costs little however large it is (a YAML
# alias bomb expands to billions of nodes when printed in full).
_REPR = reprlib.Repr()
_REPR.maxlevel = 3
_REPR.maxtuple = _REPR.maxlist = _REPR.maxarray = _REPR.maxdict = 4
_REPR.maxset = _REPR.maxfrozenset = _REPR.maxdeque = 4
_REPR.maxstring = _REPR.maxlong = _REPR.maxother = SHORT_REPR_LIMIT


def short_repr(value: object, limit: int = SHORT_REPR_LIMIT) -> str:
    """A ``repr`` of ``value`` for error messages: at most ``limit`` characters, cheap to build.

    Containers show their first few items (``...`` for the rest), long strings and numbers are
    cut in the middle, and the result is cut to ``limit`` characters with a trailing ``...``.

    Examples
    --------
    >>> short_repr("abc")
    "'abc'"
    >>> short_repr(list(range(100)))
    '[0, 1, 2, 3, ...]'
    >>> len(short_repr("x" * 1000, limit=20))
    20
    """
    try:
        text = _REPR.repr(value)
    except Exception:  # e.g. an int too long to print; any user repr may raise
        text = f"<{type(value).__name__}>"
    if len(text) > limit:
        text = text[: max(limit - 3, 0)] + "..."
    return text


class BoirError(Exception):
    """Base class of every error boir raises on purpose."""


class ParameterError(BoirError, ValueError):
    """A parameter, option or method name is out of range or unknown."""


class DataError(BoirError, ValueError):
    """Input data that cannot be used as given."""


class RecordingError(DataError):
    """A file or value of the published recordings (authors' layout) is missing or malformed."""


class TruthError(DataError):
    """A ground-truth sequence does not fit its trial (unknown goal, too few goals, ...)."""


class TrialFileError(DataError):
    """One of boir's own trial files is missing, malformed or of an unknown version."""


class MapError(DataError):
    """An occupancy map cannot be read or is inconsistent."""


class GoalError(DataError):
    """A goal set is malformed, or a goal lies off the map or in an obstacle."""


class TrajectoryError(DataError):
    """A pose table or pose stream is malformed (non-finite pose, time going backwards, ...)."""


class BagError(DataError):
    """A ROS bag lacks a topic, holds an unknown message type, or is in the wrong frame."""


class OutputError(BoirError):
    """An output location exists and would be overwritten (pass ``force`` to allow it)."""


class MissingExtraError(BoirError, ImportError):
    """An optional feature was used without its extra installed (``pip install boir[...]``)."""
