"""The node's field solver as its own process: ``python -m boir.ros.fieldsolver FOLDER``.

Solving the path-length fields of a large map takes tens of seconds and most of the memory a
node ever uses (:mod:`boir.geometry.fields`). :class:`boir.ros.node.NodeCore` runs it in this child
process so that the node can stop it at any moment by its PID (a prompt, clean shutdown) and
the node process itself only loads the solved fields from the cache folder.

``FOLDER`` holds ``job.pickle`` (the grid, the goals, the costmap name and the metric, written
by the node); the fields go into ``FOLDER`` as :class:`boir.io.fieldcache.FieldCache` files.
The node runs :func:`main` the same way, with its own boir first on the path. Exit status 0
on success; otherwise 1, with the error as one line in ``FOLDER/error.txt``.
"""

from __future__ import annotations

import contextlib
import pickle
import signal
import sys
from collections.abc import Sequence
from pathlib import Path

from boir.geometry.grid import OccupancyGrid
from boir.stream import Observe
from boir.trial import Goal

__all__ = ["JOB_FILE", "build_observer", "main", "solve_into"]

#: The job the node writes into the folder.
JOB_FILE = "job.pickle"
#: The error the solver writes if it fails.
ERROR_FILE = "error.txt"


def build_observer(
    grid: OccupancyGrid, goals: Sequence[Goal], costmap: str, metric: str, cache_dir: str | Path
) -> Observe:
    """The pose observer of a map: fields solved, or loaded from ``cache_dir`` if solved there."""
    from boir.geometry.fields import GoalFields
    from boir.geometry.grid import costmap_named
    from boir.geometry.observe import Observer
    from boir.io.fieldcache import FieldCache

    fields = GoalFields.build(
        grid, goals, costmap_named(costmap), metric=metric, cache=FieldCache(cache_dir)
    )
    return Observer(goals, fields).step


def solve_into(
    grid: OccupancyGrid, goals: Sequence[Goal], costmap: str, metric: str, cache_dir: str | Path
) -> None:
    """Solve every goal's field into the cache folder ``cache_dir``, one goal at a time.

    Only one field is alive at a time, and neither the nearest-cell table nor the lookup stack
    is built: the node builds those when it loads the fields (:func:`build_observer`), after
    this process has ended.
    """
    from boir.geometry.fields import FieldSolver
    from boir.geometry.grid import costmap_named
    from boir.io.fieldcache import FieldCache

    solver = FieldSolver(grid, costmap_named(costmap), metric=metric, cache=FieldCache(cache_dir))
    solver.store_all(goals)


def main(argv: Sequence[str] | None = None) -> int:
    """Solve the job in the folder given as the only argument; the exit status."""
    # The node decides when to stop (Ctrl-C reaches the whole process group): ignore SIGINT,
    # and on Linux die with the node, so an abandoned solve never outlives it.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    with contextlib.suppress(OSError, AttributeError):
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 1:
        sys.stderr.write("usage: python -m boir.ros.fieldsolver FOLDER\n")
        return 2
    folder = Path(args[0])
    try:
        with (folder / JOB_FILE).open("rb") as f:
            grid, goals, costmap, metric = pickle.load(f)  # written by the node, not a user
        solve_into(grid, goals, costmap, metric, folder)
    except Exception as err:  # reported to the node, which logs it and keeps the old map
        (folder / ERROR_FILE).write_text(f"{type(err).__name__}: {err}", encoding="utf-8")
        return 1
    return 0


if __name__ == "__main__":  # pragma: no cover - run by NodeCore in a child process
    sys.exit(main())
