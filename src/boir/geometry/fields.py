"""Path-length fields: per goal, once, the length of the planner's path from every cell.

The paper's key observation is the length ``l`` of the path the ROS ``global_planner`` plans from
the robot to each goal (docs/methods.md §7). The authors called the planner once per goal per
step. The default ``global_planner`` (``use_dijkstra: true``, ``use_grid_path: false``) computes a
potential — an eikonal solution over the cell costs ``neutral_cost + cost_factor · cost`` — from
the goal, then follows its gradient from the robot. boir solves the same eikonal problem once per
goal with fast marching (scikit-fmm) and keeps, for every cell, the *geometric* length in metres
of the cost-optimal path:

1. ``T = skfmm.travel_time(φ, speed = 1 / cell cost, order=2)`` from a circle of radius two
   cells around the goal, lethal cells masked. The optimal path from a cell runs down ``−∇T``.
   Inside the circle ``L`` is the exact straight-line distance.
2. The length ``L`` along that path satisfies the transport equation ``∇L · ∇T / |∇T| = 1``
   with ``L = 0`` at the goal. It is discretised upwind like the fast-marching update: on each
   axis the neighbour with the smaller ``T``, with the second-order one-sided difference
   ``D f = 1.5 f − 2 f₁ + 0.5 f₂`` where ``T`` keeps decreasing two cells out (as skfmm's
   order 2), else the first-order ``D f = f − f₁``; with ``a = D_x T``, ``b = D_y T``::

       a · D_x L + b · D_y L = h · √(a² + b²)

   Every cell depends only on neighbours with smaller ``T``, so one pass over the cells in
   increasing ``T`` (numpy's argsort) solves it: each cell's row gives its ``L`` from lengths
   already known. The pass is compiled with numba (``_sweep_lengths``, float64 arithmetic,
   lengths stored as float32; docs/performance.md gives the memory per cell). On an open
   map the result equals the Euclidean distance to within 0.3 cell; against the traced
   gradient-descent path it agrees to about 1 % at 0.025 m (tests/geometry/test_fields.py).
3. Lookups interpolate the *excess* ``L − |p − goal|`` bilinearly and add the exact distance of
   the pose, so they are exact at the goal and wherever the path is straight.

Metrics: ``"cost"`` (default, the above), ``"geodesic"`` (unit cost: ``skfmm.distance`` around
lethal cells) and ``"euclidean"`` (straight line, obstacles ignored).

Rules: a goal off the map or in an occupied cell is a :class:`GoalError`; a goal in
the inflated (lethal for the planner) zone is moved to the nearest traversable cell within
``snap_tolerance_m`` (0.5 m) with a warning; unreachable cells have length ``+inf``; a pose in
the inflated zone uses the nearest traversable cell within ``pose_tolerance_m`` (1 m), beyond
that its lengths are ``+inf``.

Examples
--------
>>> import numpy as np
>>> from boir.geometry.grid import OccupancyGrid, CostmapParams
>>> from boir.trial import VECTOR_MIN_GOALS, Goal
>>> grid = OccupancyGrid(np.zeros((20, 40), dtype=np.int8), resolution_m=0.1)
>>> fields = GoalFields.build(grid, [Goal("a", 0.55, 1.05), Goal("b", 3.45, 1.05)],
...                           CostmapParams(inscribed_radius=0.0, inflation_radius=0.0))
>>> [round(v, 2) for v in fields.path_m(2.05, 1.05)]
[1.5, 1.4]
"""

from __future__ import annotations

import functools
import hashlib
import logging
import math
import warnings
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Literal, Protocol, cast

import numpy as np
import numpy.typing as npt
import skfmm
from scipy import ndimage

from boir.errors import GoalError, MapError, ParameterError
from boir.geometry.grid import CostmapParams, OccupancyGrid, inflate, planner_costs
from boir.trial import VECTOR_MIN_GOALS, Goal

__all__ = [
    "MAX_FIELD_MEMORY_BYTES",
    "METRICS",
    "FieldSolver",
    "FieldStore",
    "GoalFields",
    "Metric",
    "PathField",
    "check_field_memory",
    "field_memory_bytes",
    "length_field",
]

log = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]
Float32Array = npt.NDArray[np.float32]
IntArray = npt.NDArray[np.int64]

Metric = Literal["cost", "geodesic", "euclidean"]
METRICS: tuple[str, ...] = ("cost", "geodesic", "euclidean")
_CACHE_VERSION = "boir-field-v2"  # v2: the arrival-order sweep (float64; v1: float32 SuperLU)
_CELL_BLOCK = 1 << 15  # cells per block of the vectorised loops (temporaries in cache)


#: The most memory building one map's path-length fields may take by default (4 GiB). Raise it
#: with ``max_memory_bytes`` (``--max-field-memory GIB`` on the command line) on a machine with
#: more; a map that needs more is refused before anything is allocated.
MAX_FIELD_MEMORY_BYTES = 4 * 1024**3

# Peak memory per map cell, with margin: benchmarks/bench_fields.py measures a process that
# builds the costmap and the nearest-cell table of a 4000² map and solves one field at 0.94 GiB
# RSS (about 58 bytes per cell beyond the interpreter and numba); one solve's own arrays
# peak at about 40 bytes per cell (155 MiB traced at 2000², docs/performance.md), so each
# further solving thread adds that much; each goal keeps two float32 fields.
_BYTES_PER_CELL = 96
_BYTES_PER_CELL_PER_EXTRA_WORKER = 64
_BYTES_PER_CELL_PER_GOAL = 12
_GIB = 1024**3


def field_memory_bytes(shape: tuple[int, int], n_goals: int = 1, workers: int = 1) -> int:
    """Estimated peak memory (bytes) of building the fields of ``n_goals`` goals on a map.

    Examples
    --------
    >>> field_memory_bytes((1000, 1000), n_goals=5) / 1e6
    156.0
    """
    cells = int(shape[0]) * int(shape[1])
    per_cell = (
        _BYTES_PER_CELL
        + _BYTES_PER_CELL_PER_EXTRA_WORKER * (max(1, min(workers, n_goals)) - 1)
        + _BYTES_PER_CELL_PER_GOAL * max(1, n_goals)
    )
    return cells * per_cell


def check_field_memory(
    grid: OccupancyGrid,
    n_goals: int = 1,
    *,
    workers: int = 1,
    max_memory_bytes: int | None = None,
) -> int:
    """The estimate of :func:`field_memory_bytes`, or MapError if it exceeds the limit.

    The message names the map, its size, the estimate, the limit and how to proceed: a coarser
    map, a crop to the area the robot uses, or a higher limit.
    """
    limit = MAX_FIELD_MEMORY_BYTES if max_memory_bytes is None else max_memory_bytes
    if isinstance(limit, bool) or not isinstance(limit, (int, float)) or not limit > 0:
        raise ParameterError(f"max_memory_bytes: expected a number > 0, got {limit!r}")
    need = field_memory_bytes(grid.shape, n_goals, workers)
    if need > limit:
        rows, cols = grid.shape
        raise MapError(
            f"{grid.source or 'map'}: {rows} x {cols} = {rows * cols:,} cells at "
            f"{grid.resolution_m:g} m; its path-length fields for {n_goals} goal(s) need about "
            f"{need / _GIB:.1f} GiB, more than the limit of {limit / _GIB:.1f} GiB; use a "
            "coarser map (cells twice as large need a quarter), crop it to the area the "
            "robot uses, or raise the limit (--max-field-memory GIB)"
        )
    return need


def _check_metric(metric: str) -> Metric:
    if metric not in METRICS:
        raise ParameterError(f"metric: expected one of {', '.join(METRICS)}, got {metric!r}")
    return cast(Metric, metric)


def _sweep_lengths(t: FloatArray, order: npt.NDArray[np.intp], h: float, out: Float32Array) -> None:
    """Solve the upwind transport equation (module notes, 2.) cell by cell in arrival order.

    ``order`` lists the cells (flat indices into ``t``) by increasing ``T``: every cell's upwind
    neighbours have a smaller ``T``, so their lengths are known when it is reached. Cells with
    ``T < 0`` are the start circle's, whose lengths ``out`` already holds. A cell whose length
    is not finite (no downhill neighbour, or downstream of such a cell) gets ``inf``.

    This is the plain-Python form; :func:`_length_sweep` compiles it (numba) for real maps, and
    the tests check that the two agree.
    """
    rows, cols = t.shape
    flat_t = t.ravel()
    flat_out = out.ravel()
    inf = math.inf
    for k in range(order.size):
        i = order[k]
        centre = flat_t[i]
        if centre < 0.0:  # in the start circle: exact straight-line length, already set
            continue
        r = i // cols
        c = i - r * cols
        diag = 0.0  # the coefficient of L at the cell
        upwind = 0.0  # the upwind neighbours' lengths, weighted
        grad_sq = 0.0  # a² + b²
        for axis in range(2):
            if axis == 0:
                step, here, size = 1, c, cols
            else:
                step, here, size = cols, r, rows
            t_minus = flat_t[i - step] if here >= 1 else inf
            t_plus = flat_t[i + step] if here + 1 < size else inf
            if t_minus <= t_plus:
                t1, n1 = t_minus, i - step
                t2 = flat_t[i - 2 * step] if here >= 2 else inf
                n2 = i - 2 * step
            else:
                t1, n1 = t_plus, i + step
                t2 = flat_t[i + 2 * step] if here + 2 < size else inf
                n2 = i + 2 * step
            g1 = centre - t1
            if not g1 > 0.0:  # T does not decrease on this axis: no upwind neighbour
                continue
            g2 = 1.5 * centre - 2.0 * t1 + 0.5 * t2
            if t2 < t1 and g2 > 0.0:  # second order: D f = 1.5 f − 2 f₁ + 0.5 f₂
                diag += 1.5 * g2
                upwind += g2 * (2.0 * float(flat_out[n1]) - 0.5 * float(flat_out[n2]))
                grad_sq += g2 * g2
            else:  # first order: D f = f − f₁
                diag += g1
                upwind += g1 * float(flat_out[n1])
                grad_sq += g1 * g1
        # a · D_x L + b · D_y L = h √(a² + b²), solved for the cell's L
        length = (h * math.sqrt(grad_sq) + upwind) / diag if diag > 0.0 else inf
        flat_out[i] = length if math.isfinite(length) else inf


_Sweep = Callable[[FloatArray, npt.NDArray[np.intp], float, Float32Array], None]


@functools.cache
def _length_sweep() -> _Sweep:
    """:func:`_sweep_lengths` compiled by numba (on first use; cached on disk by numba).

    Imported here, not at the top, so that ``import boir`` and a run that only loads cached
    fields do not pay numba's import (about 0.4 s).
    """
    import numba

    try:
        compiled = numba.njit(cache=True, nogil=True)(_sweep_lengths)
    except RuntimeError as err:  # no writable cache folder anywhere: compile in memory
        log.debug("numba cannot cache the length sweep (%s); compiling in memory", err)
        compiled = numba.njit(nogil=True)(_sweep_lengths)
    return cast(_Sweep, compiled)


def _solve_cost_length(
    speed: FloatArray,
    reach: npt.NDArray[np.bool_],
    xs: FloatArray,
    ys: FloatArray,
    gx: float,
    gy: float,
    h: float,
    radius: float,
    area_radius_m: float = 0.0,
) -> Float32Array:
    """Geometric length of the cost-optimal path on a (cropped) grid; see the module notes.

    ``speed`` is ``1 / cell cost`` on the crop (a new array, consumed: its blocked cells are
    set to 1); ``xs``, ``ys`` are the cell-centre coordinates of the crop; ``reach`` is
    consumed too (it becomes the mask of blocked cells). Only what the next step needs is
    alive at any time (docs/performance.md: bytes per cell). ``area_radius_m`` > 0 measures
    from a disc of that radius instead of the point (goal areas, :func:`_solve_area`; lengths
    inside the disc come out negative and are clipped there).
    """
    phi = np.hypot(xs[None, :] - gx, ys[:, None] - gy)  # distance to the goal, then φ
    if area_radius_m > 0.0:
        phi -= area_radius_m  # the signed distance to the goal's disc
    seed_cells = np.flatnonzero(reach & (phi < radius))
    seed_length = phi.ravel()[seed_cells]  # exact: the straight line (to the disc)
    phi -= radius
    seed_cost = 1.0 / speed.ravel()[seed_cells]
    blocked = np.logical_not(reach, out=reach)
    speed[blocked] = 1.0  # masked for fast marching; any positive speed
    del reach
    try:
        t_ma = skfmm.travel_time(np.ma.MaskedArray(phi, mask=blocked), speed, dx=h, order=2)
    except ValueError:  # no zero contour: the reachable region lies inside the seed circle
        t_ma = None
    del phi, speed  # (the lengths' buffer comes after them: the peak is fast marching's)
    out = np.full(blocked.shape, np.inf, dtype=np.float32)
    out.ravel()[seed_cells] = seed_length
    if t_ma is None:
        return out
    t = np.ascontiguousarray(np.ma.getdata(t_ma), dtype=np.float64)
    t[np.ma.getmaskarray(t_ma)] = np.inf
    del t_ma
    t[blocked] = np.inf
    del blocked
    # Inside the start circle: travel time from the goal minus the circle's (monotone, < 0),
    # which puts the seeds first in arrival order and marks them for the sweep.
    t.ravel()[seed_cells] = (seed_length - radius) * seed_cost
    # Every cell depends only on neighbours of smaller T: one pass in increasing T solves the
    # whole grid (ties carry no weight, so any order among them). Unreachable cells (T = inf)
    # sort last and are left out.
    order = np.argsort(t, axis=None)
    n = int(np.count_nonzero(np.isfinite(t)))
    _length_sweep()(t, order[:n], h, out)
    return out


def length_field(
    cost: npt.ArrayLike,
    goal_x_m: float,
    goal_y_m: float,
    *,
    resolution_m: float,
    origin_x_m: float = 0.0,
    origin_y_m: float = 0.0,
    metric: str = "cost",
) -> FloatArray:
    """Path length in metres from every cell centre to a goal point, over a cost grid.

    Parameters
    ----------
    cost : array_like, shape (rows, cols)
        Positive cell costs (:func:`boir.geometry.grid.planner_costs`); ``inf`` (or ≤ 0 / NaN) where
        the path may not go. Row 0 is the lowest-y row.
    goal_x_m, goal_y_m : float
        The goal, which must lie in a traversable cell.
    resolution_m, origin_x_m, origin_y_m : float
        Grid geometry as in :class:`boir.geometry.grid.OccupancyGrid`.
    metric : {"cost", "geodesic", "euclidean"}
        ``"cost"``: geometric length of the cost-optimal path; ``"geodesic"``: shortest path
        length around blocked cells; ``"euclidean"``: straight-line distance everywhere.

    Returns
    -------
    ndarray of float64, shape (rows, cols)
        ``inf`` on blocked and unreachable cells (except for ``"euclidean"``).

    Examples
    --------
    >>> import numpy as np
    >>> cost = np.ones((5, 30))
    >>> L = length_field(cost, 0.05, 0.25, resolution_m=0.1)
    >>> round(float(L[2, 20]), 3)
    2.0
    >>> cost[:, 10] = np.inf  # a wall
    >>> bool(np.isinf(length_field(cost, 0.05, 0.25, resolution_m=0.1)[2, 20]))
    True
    """
    m = _check_metric(metric)
    c = np.array(cost, dtype=np.float64)
    if c.ndim != 2 or c.size == 0:
        raise MapError(f"cost grid: expected a non-empty 2-d array, got shape {c.shape}")
    h = float(resolution_m)
    rows, cols = c.shape
    xs = origin_x_m + (np.arange(cols) + 0.5) * h
    ys = origin_y_m + (np.arange(rows) + 0.5) * h
    if m == "euclidean":
        return np.asarray(
            np.hypot(xs[None, :] - goal_x_m, ys[:, None] - goal_y_m), dtype=np.float64
        )
    ok = np.isfinite(c) & (c > 0)
    fr = (goal_y_m - origin_y_m) / h
    fc = (goal_x_m - origin_x_m) / h
    if not (0.0 <= fr < rows and 0.0 <= fc < cols):  # as floats: never floor an infinity
        raise GoalError(f"goal ({goal_x_m}, {goal_y_m}) is off the cost grid")
    gr, gc = math.floor(fr), math.floor(fc)
    if not ok[gr, gc]:
        raise GoalError(f"goal ({goal_x_m}, {goal_y_m}) lies in a blocked cell ({gr}, {gc})")
    labels, _ = ndimage.label(ok)
    label = int(labels[gr, gc])
    box = ndimage.find_objects(labels)[label - 1]

    def speed_of(rs: slice, cs: slice) -> FloatArray:
        speed = np.ones(c[rs, cs].shape)
        np.divide(1.0, c[rs, cs], out=speed, where=ok[rs, cs])
        return speed

    return _solve_component(
        speed_of, labels, label, box, goal_x_m, goal_y_m, h, origin_x_m, origin_y_m, m
    ).astype(np.float64)


#: The speed ``1 / cell cost`` of a box ``(rows, cols)`` of a grid, as a new float64 array
#: (the solver consumes it; its value on blocked cells does not matter).
_SpeedOf = Callable[[slice, slice], FloatArray]


def _solve_component(
    speed_of: _SpeedOf,
    labels: npt.NDArray[np.integer],
    label: int,
    box: tuple[slice, slice],
    gx: float,
    gy: float,
    h: float,
    ox: float,
    oy: float,
    metric: Metric,
) -> Float32Array:
    """Solve on the bounding box ``box`` of the goal's 4-connected component + one cell."""
    rows, cols = labels.shape
    r0, r1 = max(box[0].start - 1, 0), min(box[0].stop + 1, rows)
    c0, c1 = max(box[1].start - 1, 0), min(box[1].stop + 1, cols)
    xs = ox + (np.arange(c0, c1) + 0.5) * h
    ys = oy + (np.arange(r0, r1) + 0.5) * h
    radius = 2.0 * h  # start circle: holds the goal's cell; exact Euclidean lengths inside
    if metric == "cost":  # (the solver consumes the reach mask: no second reference here)
        rs, cs = slice(r0, r1), slice(c0, c1)
        sub = _solve_cost_length(
            speed_of(rs, cs), labels[rs, cs] == label, xs, ys, gx, gy, h, radius
        )
    else:
        reach = labels[r0:r1, c0:c1] == label
        dist = np.hypot(xs[None, :] - gx, ys[:, None] - gy)
        sub = np.full(reach.shape, np.inf, dtype=np.float32)
        seeds = reach & (dist < radius)
        sub[seeds] = dist[seeds]
        try:
            d_ma = skfmm.distance(np.ma.MaskedArray(dist - radius, mask=~reach), dx=h)
            d = np.ma.filled(d_ma, np.inf)
            outside = reach & ~seeds & np.isfinite(d)
            sub[outside] = d[outside] + radius
        except ValueError:
            pass
    if sub.shape == (rows, cols):  # the box is the whole map: no second copy
        return sub
    out = np.full((rows, cols), np.inf, dtype=np.float32)
    out[r0:r1, c0:c1] = sub
    return out


def _solve_area(
    speed_of: _SpeedOf,
    labels: npt.NDArray[np.integer],
    boxes: Sequence[tuple[slice, slice]],
    gx: float,
    gy: float,
    radius_m: float,
    h: float,
    ox: float,
    oy: float,
    metric: Metric,
) -> Float32Array:
    """The field of a goal *area*: path length to the disc of ``radius_m`` around (gx, gy).

    Kept apart from the point-goal path (:func:`_solve_component`) on purpose: it calls the same
    solvers with the signed distance to the disc in place of the distance to a point, so every
    free cell within the radius is a source (length 0), in every connected component that
    reaches into the disc.

    Raises
    ------
    GoalError
        No traversable cell centre lies within the disc.
    """
    rows, cols = labels.shape
    reach_cells = math.ceil(radius_m / h) + 1
    gr = math.floor((gy - oy) / h)
    gc = math.floor((gx - ox) / h)
    w0, w1 = max(gr - reach_cells, 0), min(gr + reach_cells + 1, rows)
    v0, v1 = max(gc - reach_cells, 0), min(gc + reach_cells + 1, cols)
    wx = ox + (np.arange(v0, v1) + 0.5) * h
    wy = oy + (np.arange(w0, w1) + 0.5) * h
    in_disc = np.hypot(wx[None, :] - gx, wy[:, None] - gy) <= radius_m
    window = labels[w0:w1, v0:v1]
    ids = np.unique(window[in_disc & (window > 0)])
    if ids.size == 0:
        raise GoalError(
            f"goal area at ({gx}, {gy}) with radius {radius_m} m holds no traversable cell"
        )
    r0 = max(min(boxes[i - 1][0].start for i in ids) - 1, 0)
    r1 = min(max(boxes[i - 1][0].stop for i in ids) + 1, rows)
    c0 = max(min(boxes[i - 1][1].start for i in ids) - 1, 0)
    c1 = min(max(boxes[i - 1][1].stop for i in ids) + 1, cols)
    reach = np.isin(labels[r0:r1, c0:c1], ids)
    xs = ox + (np.arange(c0, c1) + 0.5) * h
    ys = oy + (np.arange(r0, r1) + 0.5) * h
    signed = np.hypot(xs[None, :] - gx, ys[:, None] - gy) - radius_m
    ring = 2.0 * h  # as for point goals: exact Euclidean lengths within two cells
    if metric == "cost":
        sub = _solve_cost_length(
            speed_of(slice(r0, r1), slice(c0, c1)),
            reach,
            xs,
            ys,
            gx,
            gy,
            h,
            ring,
            area_radius_m=radius_m,
        )
    else:
        sub = np.full(reach.shape, np.inf, dtype=np.float32)
        seeds = reach & (signed < ring)
        sub[seeds] = signed[seeds]
        try:
            d = np.ma.filled(
                skfmm.distance(np.ma.MaskedArray(signed - ring, mask=~reach), dx=h), np.inf
            )
            outside = reach & ~seeds & np.isfinite(d)
            sub[outside] = d[outside] + ring
        except ValueError:
            pass
    np.maximum(sub, 0.0, out=sub)  # inside the disc: length 0
    out = np.full((rows, cols), np.inf, dtype=np.float32)
    out[r0:r1, c0:c1] = sub
    return out


@dataclass(frozen=True)
class PathField:
    """The path-length field of one goal.

    Attributes
    ----------
    goal : Goal
        The goal as given.
    source_x_m, source_y_m : float
        Where the field starts: the goal, or the traversable cell centre it was snapped to.
    snap_m : float
        Distance the goal was moved (0 if not snapped).
    metric : str
        ``"cost"``, ``"geodesic"`` or ``"euclidean"``.
    length_m : ndarray of float32, shape (rows, cols)
        Path length from each cell centre, metres; ``inf`` where blocked or unreachable.
    resolution_m, origin_x_m, origin_y_m : float
        Grid geometry.
    nearest_cell : ndarray of int64, shape (rows * cols,), optional
        For each cell the flat index of the traversable cell whose length a pose there uses
        (itself if traversable; the nearest within the pose tolerance; ``-1`` if none).
    """

    goal: Goal
    source_x_m: float
    source_y_m: float
    snap_m: float
    metric: str
    length_m: Float32Array
    resolution_m: float
    origin_x_m: float
    origin_y_m: float
    nearest_cell: IntArray | None = field(default=None, repr=False, compare=False)

    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols)`` of the field."""
        return (int(self.length_m.shape[0]), int(self.length_m.shape[1]))

    def excess_m(self) -> Float32Array:
        """What lookups interpolate: path length minus the straight-line distance to the source.

        Interpolating the excess and adding the exact distance of the pose keeps the lookup
        exact in the open (zero at the goal, the Euclidean distance where the path is straight).
        Blocked cells take the value of their nearest traversable cell (``inf`` if none within
        the pose tolerance).
        """
        rows, cols = self.shape
        xs = self.origin_x_m + (np.arange(cols) + 0.5) * self.resolution_m
        ys = self.origin_y_m + (np.arange(rows) + 0.5) * self.resolution_m
        # in blocks of rows, float64 only in cache-sized temporaries (the difference is taken
        # in float64 and rounded once, as for whole arrays)
        excess: Float32Array = np.empty((rows, cols), dtype=np.float32)
        block = max(1, _CELL_BLOCK // max(cols, 1))
        dx = xs - self.source_x_m
        for r0 in range(0, rows, block):
            r1 = min(r0 + block, rows)
            dist = np.hypot(dx[None, :], ys[r0:r1, None] - self.source_y_m)
            np.subtract(self.length_m[r0:r1], dist, out=excess[r0:r1], casting="same_kind")
        if self.nearest_cell is None or self.metric == "euclidean":
            return excess
        flat = excess.reshape(-1)
        out: Float32Array = np.empty_like(excess)
        flat_out = out.reshape(-1)
        for b0 in range(0, flat.size, _CELL_BLOCK):
            near = self.nearest_cell[b0 : b0 + _CELL_BLOCK]
            values = flat.take(np.maximum(near, 0))
            values[near < 0] = np.inf
            flat_out[b0 : b0 + near.size] = values
        return out

    def path_length_m(self, x_m: npt.ArrayLike, y_m: npt.ArrayLike) -> FloatArray:
        """Path length from world point(s) to the goal, by bilinear interpolation.

        Interpolates :meth:`excess_m` between the four surrounding cell centres and adds the
        pose's distance to the source; corners with infinite length are left out and the
        weights renormalised; all four infinite → ``inf``. A pose in a blocked cell uses the
        nearest traversable cell within the pose tolerance.

        Parameters
        ----------
        x_m, y_m : float or array_like
            World coordinates, metres.

        Returns
        -------
        ndarray of float64
            Same shape as the broadcast inputs (0-d for scalars).

        Examples
        --------
        >>> import numpy as np
        >>> from boir.geometry.grid import OccupancyGrid, CostmapParams
        >>> from boir.trial import Goal
        >>> grid = OccupancyGrid(np.zeros((10, 10), dtype=np.int8), resolution_m=0.1)
        >>> f = FieldSolver(grid, CostmapParams(inscribed_radius=0, inflation_radius=0),
        ...                 metric="geodesic").solve(Goal("g", 0.55, 0.55))
        >>> round(float(f.path_length_m(0.55, 0.25)), 2)
        0.3
        """
        xs, ys = np.broadcast_arrays(
            np.asarray(x_m, dtype=np.float64), np.asarray(y_m, dtype=np.float64)
        )
        if self.metric == "euclidean":
            with np.errstate(over="ignore"):
                straight = np.hypot(xs - self.goal.x, ys - self.goal.y)
            if self.goal.radius_m > 0:  # the distance to the goal's area
                straight = np.maximum(straight - self.goal.radius_m, 0.0)
            return np.asarray(straight)
        excess = self.excess_m()[..., None]
        flat_x, flat_y = xs.ravel(), ys.ravel()
        out = _bilinear(
            excess, self.resolution_m, self.origin_x_m, self.origin_y_m, flat_x, flat_y
        )[:, 0]
        with np.errstate(over="ignore"):
            out += np.hypot(flat_x - self.source_x_m, flat_y - self.source_y_m)
        return out.reshape(xs.shape)


def _bilinear(
    stack: npt.NDArray[np.floating], h: float, ox: float, oy: float, xs: FloatArray, ys: FloatArray
) -> FloatArray:
    """Bilinear lookup in a (rows, cols, N) stack; infinite corners dropped. → (P, N)."""
    rows, cols, n = stack.shape
    with np.errstate(over="ignore", invalid="ignore"):
        u = (xs - ox) / h - 0.5
        v = (ys - oy) / h - 0.5
    # far-off, infinite or NaN points are off the map: clipped to just outside it, so the
    # integer casts below never overflow
    u = np.where(np.isnan(u), -2.0, np.clip(u, -2.0, cols + 1.0))
    v = np.where(np.isnan(v), -2.0, np.clip(v, -2.0, rows + 1.0))
    j0 = np.floor(u)
    i0 = np.floor(v)
    fx = u - j0
    fy = v - i0
    i0 = i0.astype(np.int64)
    j0 = j0.astype(np.int64)
    total = np.zeros((xs.size, n))
    weight = np.zeros((xs.size, n))
    for di, dj, w in (
        (0, 0, (1 - fx) * (1 - fy)),
        (0, 1, fx * (1 - fy)),
        (1, 0, (1 - fx) * fy),
        (1, 1, fx * fy),
    ):
        ii = i0 + di
        jj = j0 + dj
        inside = (ii >= 0) & (ii < rows) & (jj >= 0) & (jj < cols)
        vals = np.full((xs.size, n), np.inf)
        vals[inside] = stack[ii[inside], jj[inside]]
        finite = np.isfinite(vals)
        # a tiny floor keeps finite corners of zero weight usable when all others are inf
        ww = np.where(finite, np.maximum(w, 1e-12)[:, None], 0.0)
        total += np.where(finite, vals, 0.0) * ww
        weight += ww
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(weight > 0, total / np.where(weight > 0, weight, 1.0), np.inf)
    return np.asarray(out, dtype=np.float64)


class FieldStore(Protocol):
    """Keeps solved fields between runs (:class:`boir.io.fieldcache.FieldCache` on disk).

    ``load`` returns the field stored under ``key`` if it has ``shape``, else None (a store
    that cannot read an entry treats it as absent); ``save`` stores one and never raises for
    a store that cannot be written (a cache is an optimisation).
    """

    def load(self, key: str, shape: tuple[int, int]) -> Float32Array | None:
        """The field stored under ``key`` with ``shape``, or None."""

    def save(self, key: str, length_m: Float32Array) -> None:
        """Store ``length_m`` under ``key``."""


class FieldSolver:
    """Builds :class:`PathField` objects for goals on one map with one set of parameters.

    The costmap, the planner costs, the connected components and the nearest-traversable-cell
    table are computed once, here; :meth:`solve` then costs one fast-marching run per goal.

    Parameters
    ----------
    grid : OccupancyGrid
    params : CostmapParams, optional
        Costmap and planner settings; defaults to ``CostmapParams()`` (ROS defaults). Use
        :data:`boir.geometry.grid.ERL_COSTMAP` for the paper's experiment.
    metric : {"cost", "geodesic", "euclidean"}
    snap_tolerance_m : float
        How far a goal in the inflated zone may be moved to a traversable cell (0.5 m).
    pose_tolerance_m : float
        How far a pose in the inflated zone may look for a traversable cell (1 m).
    cache : FieldStore, optional
        Where solved fields are kept between runs, keyed by :meth:`cache_key` (map, parameters
        and goal) — e.g. :class:`boir.io.fieldcache.FieldCache` for a folder; none if omitted.
    max_memory_bytes : int, optional
        Refuse (MapError) a map whose fields would need more memory than this, estimated
        before anything is allocated (:func:`check_field_memory`); default
        :data:`MAX_FIELD_MEMORY_BYTES`.
    """

    def __init__(
        self,
        grid: OccupancyGrid,
        params: CostmapParams | None = None,
        *,
        metric: str = "cost",
        snap_tolerance_m: float = 0.5,
        pose_tolerance_m: float = 1.0,
        cache: FieldStore | None = None,
        max_memory_bytes: int | None = None,
    ) -> None:
        # before anything of the map's size is allocated (a 10⁸-cell map once took 9 GiB)
        check_field_memory(grid, 1, max_memory_bytes=max_memory_bytes)
        self.max_memory_bytes = max_memory_bytes
        self.grid = grid
        self.params = params if params is not None else CostmapParams()
        self.metric: Metric = _check_metric(metric)
        for name, value in (
            ("snap_tolerance_m", snap_tolerance_m),
            ("pose_tolerance_m", pose_tolerance_m),
        ):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ParameterError(f"{name}: expected a finite number >= 0, got {value!r}")
        self.snap_tolerance_m = float(snap_tolerance_m)
        self.pose_tolerance_m = float(pose_tolerance_m)
        self.cache = cache
        self.costmap = inflate(grid, self.params)
        # The planner's cost depends on the costmap value alone (0–255) besides the lethal map
        # border, which ``traversable`` holds: a table of 256 speeds gives each field its speed
        # grid, and no float64 grid of the map's size is kept (8 bytes per cell).
        table = planner_costs(np.arange(256, dtype=np.uint8)[None, :], self.params, False)[0]
        if self.metric == "geodesic":
            table = np.where(np.isfinite(table), 1.0, np.inf)
        self._speed_table = 1.0 / table
        self.traversable = np.isfinite(self.cost)
        self._labels: npt.NDArray[np.integer] | None = None
        self._boxes: list[tuple[slice, slice]] = []
        self._nearest: IntArray | None = None

    @property
    def cost(self) -> FloatArray:
        """The planner's cell costs, ``inf`` where it may not go
        (:func:`boir.geometry.grid.planner_costs`; unit costs for the ``"geodesic"`` metric).

        Computed on each access (8 bytes per cell): the solver itself keeps the uint8
        costmap and a table of the 256 costs.
        """
        cost = planner_costs(self.costmap, self.params)
        if self.metric == "geodesic":
            cost = np.where(np.isfinite(cost), 1.0, np.inf)
        return cost

    def _speed_of(self, rows: slice, cols: slice) -> FloatArray:
        """``1 / cost`` on a box of the map, a new float64 array (0 on lethal costmap cells)."""
        return np.asarray(self._speed_table.take(self.costmap[rows, cols]), dtype=np.float64)

    @property
    def labels(self) -> npt.NDArray[np.integer]:
        """4-connected components of the traversable cells (0 = blocked), in the smallest
        unsigned integer type that holds their number (one byte per cell on most maps)."""
        if self._labels is None:
            labels, count = ndimage.label(self.traversable)
            for small in (np.uint8, np.uint16):
                if count <= np.iinfo(small).max:
                    labels = labels.astype(small)
                    break
            self._boxes = list(ndimage.find_objects(labels))
            self._labels = labels
        return self._labels

    @property
    def nearest_cell(self) -> IntArray:
        """Flat index of the traversable cell a pose in each cell uses, or -1 (see PathField)."""
        if self._nearest is None:
            rows, cols = self.grid.shape
            if not self.traversable.any():
                self._nearest = np.full(rows * cols, -1, dtype=np.int64)
            else:
                # indices only (int32); the distance follows from them in blocks of rows, so
                # no float64 distance grid or int64 temporaries of the map's size are made
                index = ndimage.distance_transform_edt(
                    ~self.traversable, return_distances=False, return_indices=True
                )
                near = np.empty(rows * cols, dtype=np.int64)
                h = self.grid.resolution_m
                block = max(1, _CELL_BLOCK // max(cols, 1))
                col_of = np.arange(cols)
                for r0 in range(0, rows, block):
                    r1 = min(r0 + block, rows)
                    ri, ci = index[0, r0:r1], index[1, r0:r1]
                    here = near[r0 * cols : r1 * cols].reshape(r1 - r0, cols)
                    np.multiply(ri, cols, out=here, dtype=np.int64)
                    here += ci
                    d_row = ri - np.arange(r0, r1)[:, None]
                    d_col = ci - col_of
                    dist = np.sqrt(d_row * d_row + d_col * d_col)
                    here[dist * h > self.pose_tolerance_m] = -1
                del index
                self._nearest = near
        return self._nearest

    def snap_goal(self, goal: Goal) -> tuple[float, float, float]:
        """Where the field of ``goal`` starts: ``(x, y, distance moved)``; a move is warned of.

        Raises
        ------
        GoalError
            The goal is off the map, in an occupied cell, or farther than the snap tolerance
            from every traversable cell.
        """
        return self._snap(goal, warn=True)

    def _snap(self, goal: Goal, *, warn: bool) -> tuple[float, float, float]:
        grid = self.grid
        row, col = grid.world_to_cell(goal.x, goal.y)
        if not grid.contains_cell(row, col):
            x0, x1, y0, y1 = grid.extent_m
            raise GoalError(
                f"goal {goal.name!r} at ({goal.x}, {goal.y}) is off the map "
                f"{grid.source or ''} (x {x0}..{x1}, y {y0}..{y1})"
            )
        if goal.radius_m > 0:
            # An area is never moved: its field starts from its free cells (_solve_area),
            # which solve() checks exist.
            return goal.x, goal.y, 0.0
        if grid.occupancy[row, col] >= self.params.lethal_cost_threshold:
            raise GoalError(
                f"goal {goal.name!r} at ({goal.x}, {goal.y}) lies in an obstacle "
                f"(cell {row}, {col}, occupancy {int(grid.occupancy[row, col])})"
            )
        if self.metric == "euclidean" or self.traversable[row, col]:
            return goal.x, goal.y, 0.0
        h = grid.resolution_m
        reach = math.ceil(self.snap_tolerance_m / h) + 1
        r0, r1 = max(row - reach, 0), min(row + reach + 1, grid.rows)
        c0, c1 = max(col - reach, 0), min(col + reach + 1, grid.cols)
        xs = grid.origin_x_m + (np.arange(c0, c1) + 0.5) * h
        ys = grid.origin_y_m + (np.arange(r0, r1) + 0.5) * h
        d = np.hypot(xs[None, :] - goal.x, ys[:, None] - goal.y)
        d[~self.traversable[r0:r1, c0:c1]] = np.inf
        k = int(np.argmin(d))
        dk = float(d.ravel()[k])
        if not dk <= self.snap_tolerance_m:
            raise GoalError(
                f"goal {goal.name!r} at ({goal.x}, {goal.y}) lies in the inflated "
                f"zone of an obstacle and no traversable cell is within "
                f"{self.snap_tolerance_m} m"
            )
        sr, sc = divmod(k, c1 - c0)
        sx, sy = float(xs[sc]), float(ys[sr])
        if warn:
            warnings.warn(
                f"goal {goal.name!r} at ({goal.x}, {goal.y}) lies in the inflated zone; "
                f"moved {dk:.3f} m to the nearest traversable cell ({sx:.3f}, {sy:.3f})",
                stacklevel=3,
            )
        return sx, sy, dk

    def cache_key(self, goal: Goal) -> str:
        """A key naming ``goal``'s field on this map with these parameters (32 hex digits)."""
        digest = hashlib.sha256()
        digest.update(_CACHE_VERSION.encode())
        digest.update(self.grid.geometry_key())
        digest.update(self.params.key().encode())
        digest.update(f"|{self.metric}|{self.snap_tolerance_m!r}|{goal.x!r}|{goal.y!r}".encode())
        if goal.radius_m > 0:  # point goals keep their keys
            digest.update(f"|area {goal.radius_m!r}".encode())
        return digest.hexdigest()[:32]

    def solve(self, goal: Goal) -> PathField:
        """The :class:`PathField` of one goal (from the cache if one is set and holds it)."""
        return self._solve(goal, warn=True)

    def _solve(self, goal: Goal, *, warn: bool) -> PathField:
        sx, sy, snap, length = self._solve_length(goal, warn=warn)
        nearest = None if self.metric == "euclidean" else self.nearest_cell
        return PathField(
            goal=goal,
            source_x_m=sx,
            source_y_m=sy,
            snap_m=snap,
            metric=self.metric,
            length_m=length,
            resolution_m=self.grid.resolution_m,
            origin_x_m=self.grid.origin_x_m,
            origin_y_m=self.grid.origin_y_m,
            nearest_cell=nearest,
        )

    def store_all(self, goals: Sequence[Goal]) -> None:
        """Solve every goal's field into the cache, one goal at a time, keeping none.

        What a separate solver process does (:mod:`boir.ros.fieldsolver`): no
        :class:`PathField` is made, so neither the nearest-cell table nor more than one
        field is ever in memory. The goals are checked (and snapped) first.

        Raises
        ------
        ParameterError
            The solver has no cache.
        """
        if self.cache is None:
            raise ParameterError("store_all: the FieldSolver has no cache to store fields in")
        self._prepare(goals, 1, nearest=False)
        for goal in goals:
            self._solve_length(goal)

    def _solve_length(
        self, goal: Goal, *, warn: bool = True
    ) -> tuple[float, float, float, Float32Array]:
        sx, sy, snap = self._snap(goal, warn=warn)
        key = self.cache_key(goal) if self.cache is not None else ""
        length = self.cache.load(key, self.grid.shape) if self.cache is not None else None
        if length is None:
            g = self.grid
            if self.metric == "euclidean":
                # One solve from the goal's centre; an area subtracts its radius (clipped at 0).
                euclid = length_field(
                    self.costmap,
                    sx,
                    sy,
                    resolution_m=g.resolution_m,
                    origin_x_m=g.origin_x_m,
                    origin_y_m=g.origin_y_m,
                    metric="euclidean",
                )
                if goal.radius_m > 0:
                    euclid = np.maximum(euclid - goal.radius_m, 0.0)
                full = euclid.astype(np.float32)
            elif goal.radius_m > 0:
                full = _solve_area(
                    self._speed_of,
                    self.labels,
                    self._boxes,
                    sx,
                    sy,
                    goal.radius_m,
                    g.resolution_m,
                    g.origin_x_m,
                    g.origin_y_m,
                    self.metric,
                )
            else:
                row, col = g.world_to_cell(sx, sy)
                label = int(self.labels[row, col])
                full = _solve_component(
                    self._speed_of,
                    self.labels,
                    label,
                    self._boxes[label - 1],
                    sx,
                    sy,
                    g.resolution_m,
                    g.origin_x_m,
                    g.origin_y_m,
                    self.metric,
                )
            length = full.astype(np.float32, copy=False)
            if self.cache is not None:
                self.cache.save(key, length)
        length.setflags(write=False)
        return sx, sy, snap, length

    def solve_all(self, goals: Sequence[Goal], workers: int = 1) -> list[PathField]:
        """:meth:`solve` for every goal, optionally in ``workers`` threads.

        Goals are checked (and snapped, with warnings) first, so a bad goal fails fast.
        """
        self._prepare(goals, workers)
        if workers == 1 or len(goals) < 2:
            return [self.solve(g) for g in goals]
        with ThreadPoolExecutor(max_workers=workers) as pool:  # snapping was warned of above
            return list(pool.map(functools.partial(self._solve, warn=False), goals))

    def iter_solve(self, goals: Sequence[Goal]) -> Iterator[PathField]:
        """:meth:`solve_all` one goal at a time (one field alive if the caller drops each).

        The goals are checked (and snapped) before the first field is solved.
        """
        self._prepare(goals, 1)
        return (self.solve(g) for g in goals)

    def _prepare(self, goals: Sequence[Goal], workers: int, *, nearest: bool = True) -> None:
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ParameterError(f"workers: expected an integer >= 1, got {workers!r}")
        names = [g.name for g in goals]
        if len(set(names)) != len(names):
            raise GoalError(f"goal names are not unique: {names}")
        check_field_memory(
            self.grid, len(goals), workers=workers, max_memory_bytes=self.max_memory_bytes
        )
        for goal in goals:
            self.snap_goal(goal)
        if workers > 1:  # made once here, not raced for by the threads
            _ = self.labels
        if nearest and self.metric != "euclidean":
            _ = self.nearest_cell


class GoalFields:
    """The fields of a whole goal set, with a fast lookup of every goal's path length at a pose.

    The per-goal fields, with the nearest-traversable-cell rule already applied, are stacked into
    one padded ``float32`` array of shape ``(rows + 2, cols + 2, N)``, so a pose costs four
    reads of ``N`` neighbouring values and plain float arithmetic (a few µs for 5 goals).

    Parameters
    ----------
    fields : sequence of PathField
        One per goal, same grid and metric, N ≥ 1.

    Examples
    --------
    An empty 3 m × 1 m map, no inflation, goals at either end:

    >>> import numpy as np
    >>> from boir.geometry.grid import OccupancyGrid, CostmapParams
    >>> from boir.trial import Goal
    >>> free = OccupancyGrid(np.zeros((10, 30), dtype=np.int8), resolution_m=0.1)
    >>> no_inflation = CostmapParams(inscribed_radius=0, inflation_radius=0)
    >>> ends = [Goal("a", 0.25, 0.55), Goal("b", 2.75, 0.55)]
    >>> gf = GoalFields.build(free, ends, no_inflation, metric="geodesic")
    >>> [round(v, 2) for v in gf.path_m(1.25, 0.55)]
    [1.0, 1.5]
    """

    def __init__(self, fields: Sequence[PathField]) -> None:
        if not fields:
            raise ParameterError("GoalFields: need at least one field")
        self._stack_fields(iter(fields), len(fields))

    def _stack_fields(self, fields: Iterator[PathField], n_goals: int) -> None:
        # Takes one field at a time, so a caller that solves them lazily (build) holds the
        # stack and one field, not every field as well (the node's peak memory).
        first = next(fields)
        grid_key = (
            first.shape,
            first.metric,
            first.resolution_m,
            first.origin_x_m,
            first.origin_y_m,
        )
        self.metric = first.metric
        self.resolution_m = first.resolution_m
        self.origin_x_m = first.origin_x_m
        self.origin_y_m = first.origin_y_m
        self.rows, self.cols = first.shape
        self.n_goals = n_goals
        goals, sources, snaps = [], [], []
        stack = np.zeros((0, 0, n_goals), dtype=np.float32)
        if self.metric != "euclidean":
            stack = np.full((self.rows + 2, self.cols + 2, n_goals), np.inf, dtype=np.float32)

        def add(f: PathField, k: int) -> None:
            key = (f.shape, f.metric, f.resolution_m, f.origin_x_m, f.origin_y_m)
            if key != grid_key:
                raise ParameterError("GoalFields: fields differ in grid or metric")
            goals.append(f.goal)
            sources.append((f.source_x_m, f.source_y_m))
            snaps.append(f.snap_m)
            if self.metric != "euclidean":
                stack[1:-1, 1:-1, k] = f.excess_m()

        # No enumerate or itertools.chain here: both would keep the previous field alive
        # while the next one is solved (a reused result tuple; the chained arguments).
        add(first, 0)
        del first
        k = 1
        for f in fields:
            add(f, k)
            k += 1
            del f
        self.goals: tuple[Goal, ...] = tuple(goals)
        self.sources_m: tuple[tuple[float, float], ...] = tuple(sources)
        self.snaps_m: tuple[float, ...] = tuple(snaps)
        stack.setflags(write=False)
        self.stack: Float32Array = stack
        self._src = [(float(x), float(y)) for x, y in self.sources_m]
        # Goal areas' radii, for the straight-line metric only (fields hold them otherwise);
        # empty when every goal is a point.
        radii = [g.radius_m for g in self.goals]
        self._radii = radii if any(r > 0 for r in radii) else []
        self._src_x = np.asarray([x for x, _ in self._src], dtype=np.float64)
        self._src_y = np.asarray([y for _, y in self._src], dtype=np.float64)
        self.vectorised = self.n_goals >= VECTOR_MIN_GOALS
        self._inv_h = 1.0 / self.resolution_m
        self._flat = self.stack.reshape(-1).data  # Python floats on indexing
        self._row_stride = (self.cols + 2) * self.n_goals

    @classmethod
    def build(
        cls,
        grid: OccupancyGrid,
        goals: Sequence[Goal],
        params: CostmapParams | None = None,
        *,
        metric: str = "cost",
        snap_tolerance_m: float = 0.5,
        pose_tolerance_m: float = 1.0,
        cache: FieldStore | None = None,
        workers: int = 1,
        max_memory_bytes: int | None = None,
    ) -> GoalFields:
        """Solve the field of every goal (see :class:`FieldSolver` for the parameters).

        ``workers > 1`` solves goals in that many threads (numpy and scipy release the GIL for
        much of the work; about 1.5× faster with 2).
        """
        solver = FieldSolver(
            grid,
            params,
            metric=metric,
            snap_tolerance_m=snap_tolerance_m,
            pose_tolerance_m=pose_tolerance_m,
            cache=cache,
            max_memory_bytes=max_memory_bytes,
        )
        if workers == 1 or len(goals) < 2:
            if not goals:
                raise ParameterError("GoalFields: need at least one field")
            fields = cls.__new__(cls)
            fields._stack_fields(solver.iter_solve(goals), len(goals))
            return fields
        return cls(solver.solve_all(goals, workers=workers))

    def path_m(self, x_m: float, y_m: float) -> list[float]:
        """Path length to every goal from one pose, metres (``inf`` where unreachable).

        Plain-Python bilinear interpolation over the stacked fields (a few µs for 5 goals), with
        numpy over the goals from :data:`boir.trial.VECTOR_MIN_GOALS` goals on; see
        :meth:`PathField.path_length_m` for the rules.
        """
        hypot = math.hypot
        if self.metric == "euclidean":
            if self._radii:
                return [
                    max(hypot(gx - x_m, gy - y_m) - r, 0.0)
                    for (gx, gy), r in zip(self._src, self._radii, strict=True)
                ]
            return [hypot(gx - x_m, gy - y_m) for gx, gy in self._src]
        if self.vectorised:
            out_array: list[float] = self.path_m_array(x_m, y_m).tolist()
            return out_array
        return self._path_m_plus(x_m, y_m, [hypot(sx - x_m, sy - y_m) for sx, sy in self._src])

    def _path_m_plus(self, x_m: float, y_m: float, source_m: list[float]) -> list[float]:
        """:meth:`path_m` (not the straight-line metric) from the straight-line distances
        ``source_m`` of the pose to every goal's source (:attr:`sources_m`), which the caller
        may have already (:class:`boir.geometry.observe.Observer` has): the interpolated excess over
        them, plus them."""
        # _cell_weights, inlined: this runs at every streaming update, for every pose
        u = (x_m - self.origin_x_m) * self._inv_h - 0.5
        v = (y_m - self.origin_y_m) * self._inv_h - 0.5
        if not (-1.0 <= v < self.rows and -1.0 <= u < self.cols):
            return [math.inf] * self.n_goals
        j0 = math.floor(u)
        i0 = math.floor(v)
        fx = u - j0
        fy = v - i0
        gx = 1.0 - fx
        gy = 1.0 - fy
        w00 = gx * gy
        w01 = fx * gy
        w10 = gx * fy
        w11 = fx * fy
        flat = self._flat
        n = self.n_goals
        b00 = ((i0 + 1) * (self.cols + 2) + (j0 + 1)) * n
        b10 = b00 + self._row_stride
        out = []
        inf = math.inf
        k = 0
        for dist in source_m:
            a = flat[b00 + k]
            b = flat[b00 + n + k]
            c = flat[b10 + k]
            d = flat[b10 + n + k]
            k += 1
            if a + b + c + d < inf:
                out.append(w00 * a + w01 * b + w10 * c + w11 * d + dist)
                continue
            total = 0.0
            weight = 0.0
            for val, w in ((a, w00), (b, w01), (c, w10), (d, w11)):
                if val < inf:
                    w = w if w > 1e-12 else 1e-12
                    total += w * val
                    weight += w
            out.append(total / weight + dist if weight > 0 else inf)
        return out

    def path_m_array(self, x_m: float, y_m: float) -> FloatArray:
        """:meth:`path_m` as a float64 array, computed with numpy over the goals.

        The form for many goals (:class:`boir.geometry.observe.Observer` uses it from
        :data:`boir.trial.VECTOR_MIN_GOALS` goals on); the same values as :meth:`path_m`.
        """
        if self.metric == "euclidean":
            out: FloatArray = np.hypot(self._src_x - x_m, self._src_y - y_m)
            return out
        return self._path_m_array_plus(x_m, y_m, None)

    def _path_m_array_plus(self, x_m: float, y_m: float, source_m: FloatArray | None) -> FloatArray:
        """:meth:`path_m_array` (not the straight-line metric) from the straight-line distances
        ``source_m`` to the goals' sources if the caller has them (see :meth:`_path_m_plus`)."""
        cell = self._cell_weights(x_m, y_m)
        if cell is None:
            return np.full(self.n_goals, np.inf)
        i0, j0, weights = cell
        corners = self.stack[i0 + 1 : i0 + 3, j0 + 1 : j0 + 3].reshape(4, -1)
        # w00·a + w01·b + w10·c + w11·d, in float64 (np.dot converts the weights and corners)
        total: FloatArray = np.dot(weights, corners)
        if not math.isfinite(np.add.reduce(total)):  # some corners unreachable: renormalise
            w = np.array(weights)
            missing = ~np.isfinite(total)
            vals = corners[:, missing].astype(np.float64)
            floors = np.maximum(w[:, None], 1e-12)
            finite = np.isfinite(vals)
            weight = np.where(finite, floors, 0.0).sum(axis=0)
            part = np.where(finite, vals, 0.0) * floors
            with np.errstate(invalid="ignore", divide="ignore"):
                total[missing] = np.where(weight > 0, part.sum(axis=0) / weight, np.inf)
        if source_m is None:
            source_m = np.hypot(self._src_x - x_m, self._src_y - y_m)
        total += source_m
        return total

    def _cell_weights(
        self, x_m: float, y_m: float
    ) -> tuple[int, int, tuple[float, float, float, float]] | None:
        """The cell ``(i0, j0)`` below and left of a pose and the bilinear weights of its four
        corners ``(w00, w01, w10, w11)``; ``None`` off the map."""
        u = (x_m - self.origin_x_m) * self._inv_h - 0.5
        v = (y_m - self.origin_y_m) * self._inv_h - 0.5
        # compared as floats first: a far-off (or infinite, or NaN) point is off the map,
        # never an OverflowError from floor
        if not (-1.0 <= v < self.rows and -1.0 <= u < self.cols):
            return None
        j0 = math.floor(u)
        i0 = math.floor(v)
        fx = u - j0
        fy = v - i0
        gx = 1.0 - fx
        gy = 1.0 - fy
        return i0, j0, (gx * gy, fx * gy, gx * fy, fx * fy)

    def path_m_many(self, x_m: npt.ArrayLike, y_m: npt.ArrayLike) -> FloatArray:
        """Vectorised :meth:`path_m`: shape (P, N) for P poses."""
        xs = np.asarray(x_m, dtype=np.float64).ravel()
        ys = np.asarray(y_m, dtype=np.float64).ravel()
        sx = np.asarray([p[0] for p in self._src])[None, :]
        sy = np.asarray([p[1] for p in self._src])[None, :]
        with np.errstate(over="ignore"):  # a far-off pose is infinitely far: no warning
            dist = np.asarray(np.hypot(sx - xs[:, None], sy - ys[:, None]), dtype=np.float64)
        if self.metric == "euclidean":
            if self._radii:
                out: FloatArray = np.maximum(dist - np.asarray(self._radii)[None, :], 0.0)
                return out
            return dist
        h = self.resolution_m
        excess = _bilinear(self.stack, h, self.origin_x_m - h, self.origin_y_m - h, xs, ys)
        return excess + dist
