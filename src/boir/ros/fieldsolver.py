"""The node's field solver, run in a helper process (:mod:`boir.helper`).

Solving the path-length fields of a large map takes tens of seconds and most of the memory a
node ever uses (:mod:`boir.geometry.fields`). :class:`boir.ros.node.NodeCore` runs
:func:`solve_into` in a :class:`~boir.helper.HelperProcess`, so that it can stop the solve at
any moment (a prompt, clean shutdown), and the node process itself only loads the solved
fields from the cache folder (:func:`build_observer`). The grid and the goals go to the helper
as the call's arguments; the fields come back as :class:`boir.io.fieldcache.FieldCache` files,
an error as the error raised.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from boir.geometry.grid import OccupancyGrid
from boir.stream import Observe
from boir.trial import Goal

__all__ = ["build_observer", "solve_into"]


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
