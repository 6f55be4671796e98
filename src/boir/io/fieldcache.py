"""A folder of solved path-length fields, so a map's fields are computed once across runs.

:class:`FieldCache` is the on-disk :class:`boir.geometry.fields.FieldStore`: one ``field-<key>.npz``
per goal, where the key (:meth:`boir.geometry.fields.FieldSolver.cache_key`) hashes the map, the
costmap parameters, the metric and the goal. A file that cannot be read, or holds a field of another
shape, is recomputed rather than trusted; one that cannot be written is logged and skipped.

Examples
--------
>>> import tempfile, numpy as np
>>> from boir.geometry.fields import GoalFields
>>> from boir.geometry.grid import CostmapParams, OccupancyGrid
>>> from boir.trial import Goal
>>> cache = FieldCache(tempfile.mkdtemp())
>>> grid = OccupancyGrid(np.zeros((10, 30), dtype=np.int8), resolution_m=0.1)
>>> goals = [Goal("a", 0.25, 0.55), Goal("b", 2.75, 0.55)]
>>> none = CostmapParams(inscribed_radius=0, inflation_radius=0)
>>> _ = GoalFields.build(grid, goals, none, cache=cache)
>>> len(list(cache.folder.glob("field-*.npz")))
2
"""

from __future__ import annotations

import logging
import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from boir.errors import ParameterError

__all__ = ["FieldCache"]

_log = logging.getLogger(__name__)
_KEY = re.compile(r"^[0-9a-f]{1,64}$")
_KIND = re.compile(r"^[a-z]{1,32}$")


class FieldCache:
    """Solved fields kept as ``.npz`` files in ``folder`` (created if missing).

    Parameters
    ----------
    folder : str or Path

    Raises
    ------
    ParameterError
        The folder cannot be created or is not writable — said once, here, rather than once per
        goal later.
    """

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise ParameterError(
                f"cache_dir {self.folder}: cannot create the folder ({err.strerror or err})"
            ) from err
        if not os.access(self.folder, os.W_OK | os.X_OK):
            raise ParameterError(f"cache_dir {self.folder}: the folder is not writable")

    def path(self, key: str) -> Path:
        """The file of ``key`` (hex digits, as
        :meth:`boir.geometry.fields.FieldSolver.cache_key`)."""
        if not _KEY.match(key):
            raise ParameterError(f"field cache key {key!r}: expected hex digits")
        return self.folder / f"field-{key}.npz"

    def load(self, key: str, shape: tuple[int, int]) -> npt.NDArray[np.float32] | None:
        """The field stored under ``key`` if there is one of ``shape``; None otherwise."""
        path = self.path(key)
        if not path.is_file():
            return None
        try:
            with np.load(path, allow_pickle=False) as data:
                loaded = np.asarray(data["length_m"], dtype=np.float32)
        except (OSError, ValueError, KeyError, EOFError) as err:
            _log.warning("field cache %s unreadable (%s); recomputing", path, err)
            return None
        if loaded.shape != tuple(shape):
            _log.warning(
                "field cache %s has shape %s, expected %s; recomputing", path, loaded.shape, shape
            )
            return None
        return loaded

    def load_arrays(self, kind: str, key: str) -> dict[str, npt.NDArray[Any]] | None:
        """The arrays stored as ``kind`` under ``key`` (``<kind>-<key>.npz``), or None.

        Other tables derived from a map and its fields (:class:`boir.sim.routes.RouteStore`);
        a file that cannot be read counts as absent.
        """
        path = self._arrays_path(kind, key)
        if not path.is_file():
            return None
        try:
            with np.load(path, allow_pickle=False) as data:
                return {name: np.asarray(data[name]) for name in data.files}
        except (OSError, ValueError, KeyError, EOFError) as err:
            _log.warning("cache %s unreadable (%s); recomputing", path, err)
            return None

    def save_arrays(self, kind: str, key: str, arrays: Mapping[str, npt.NDArray[Any]]) -> None:
        """Store ``arrays`` as ``kind`` under ``key`` (written beside, then moved into place)."""
        path = self._arrays_path(kind, key)
        tmp = path.with_name(path.stem + f".tmp-{os.getpid()}.npz")
        try:
            np.savez(tmp, **arrays)  # type: ignore[arg-type]
            tmp.replace(path)
        except OSError as err:
            _log.warning("cannot write cache %s: %s", path, err)
            tmp.unlink(missing_ok=True)

    def _arrays_path(self, kind: str, key: str) -> Path:
        if not _KIND.match(kind) or kind == "field":
            raise ParameterError(f"cache kind {kind!r}: expected lower-case letters, not 'field'")
        return self.path(key).with_name(f"{kind}-{key}.npz")

    def save(self, key: str, length_m: npt.NDArray[np.float32]) -> None:
        """Store ``length_m`` under ``key`` (written beside, then moved into place)."""
        path = self.path(key)
        tmp = path.with_name(path.stem + f".tmp-{os.getpid()}.npz")
        try:
            np.savez(tmp, length_m=length_m)
            tmp.replace(path)
        except OSError as err:
            _log.warning("cannot write field cache %s: %s", path, err)
            tmp.unlink(missing_ok=True)
