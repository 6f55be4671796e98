"""Route following for the simulated operator: down a goal's path-length field, looking ahead.

The route to a goal is the path traced cell by cell down its path-length field
(:func:`descent_pointers`: the 8-neighbour of steepest descent, never cutting an obstacle's
corner). A driver looks a little ahead: :meth:`RouteFollower.aim` returns the farthest point on
the route, up to ``lookahead_m`` along it, that the robot can reach in a straight line through
free cells (:meth:`RouteFollower.clear`), so corners are rounded inside free space, never cut.

Examples
--------
>>> import numpy as np
>>> from boir.geometry.fields import FieldSolver
>>> from boir.geometry.grid import CostmapParams, OccupancyGrid
>>> from boir.trial import Goal
>>> grid = OccupancyGrid(np.zeros((10, 30), dtype=np.int8), resolution_m=0.1)
>>> solver = FieldSolver(grid, CostmapParams(inscribed_radius=0, inflation_radius=0))
>>> field = solver.solve(Goal("a", 2.75, 0.55))
>>> routes = RouteFollower(solver.traversable, [field], [(2.75, 0.55)], lookahead_m=1.0)
>>> [round(v, 2) for v in routes.aim(0, 0.25, 0.55)]
[1.25, 0.55]
"""

from __future__ import annotations

import hashlib
import math
from array import array
from collections import deque
from collections.abc import Mapping, Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from boir.geometry.fields import PathField
from boir.trial import IntArray

__all__ = [
    "RouteFollower",
    "RouteStore",
    "descent_pointers",
    "pointer_power",
    "roots",
    "routes_key",
]

#: Neighbour offsets (row, column) examined for the descent, orthogonal ones first.
_NEIGHBOURS = ((0, 1), (1, 0), (0, -1), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1))


def _allowed_steps(finite: npt.NDArray[np.bool_]) -> list[tuple[int, int, npt.NDArray[np.bool_]]]:
    """Per neighbour offset, where a step from a cell to that neighbour stays in ``finite``.

    A diagonal step also needs both cells beside it, so a route never cuts an obstacle's corner.
    """
    rows, cols = finite.shape
    pad = np.pad(finite, 1, constant_values=False)
    steps = []
    for dr, dc in _NEIGHBOURS:
        ok = finite & pad[1 + dr : 1 + dr + rows, 1 + dc : 1 + dc + cols]
        if dr and dc:
            ok = ok & pad[1 + dr : 1 + dr + rows, 1 : 1 + cols]
            ok = ok & pad[1 : 1 + rows, 1 + dc : 1 + dc + cols]
        steps.append((dr, dc, ok))
    return steps


def roots(pointer: IntArray) -> IntArray:
    """Where following ``pointer`` from each cell ends (pointer doubling)."""
    root = pointer
    while True:
        nxt = root[root]
        if np.array_equal(nxt, root):
            return root
        root = nxt


def descent_pointers(length: npt.NDArray[np.floating], resolution_m: float) -> IntArray:
    """For each cell, the flat index of the next cell on the route down a path-length field.

    The next cell is the 8-neighbour of steepest descent (a diagonal step only between two
    free cells). The goal's cells point at themselves, and so do blocked cells. The numerical
    field can have a few tiny spurious dips (a cell whose neighbours are all longer, near an
    obstacle's corner); the cells draining into one are re-pointed, breadth first, towards the
    neighbours that do lead to the goal, so that every route ends at the goal.
    """
    rows, cols = length.shape
    values = np.asarray(length, dtype=np.float64)
    finite = np.isfinite(values)
    padded = np.pad(np.where(finite, values, np.inf), 1, constant_values=np.inf)
    index = np.arange(rows * cols, dtype=np.int64).reshape(rows, cols)
    best = np.zeros((rows, cols))
    steps = _allowed_steps(finite)
    safe = np.where(finite, values, 0.0)
    # The steepest neighbour, the first in _NEIGHBOURS of equal slopes; -1: none is lower.
    # (Where a step is not allowed, the slope is not looked at.)
    choice = np.full((rows, cols), -1, dtype=np.int8)
    slope = np.empty((rows, cols))
    for k, (dr, dc, ok) in enumerate(steps):
        neighbour = padded[1 + dr : 1 + dr + rows, 1 + dc : 1 + dc + cols]
        with np.errstate(invalid="ignore"):
            np.subtract(safe, neighbour, out=slope)
            slope /= math.hypot(dr, dc)
            better = ok & (slope > best)
        np.copyto(best, slope, where=better)
        choice[better] = k
    offsets = np.array([dr * cols + dc for dr, dc, _ in steps] + [0], dtype=np.int64)
    flat = (index + offsets[choice]).ravel()  # choice -1 picks the last offset, 0: itself
    flat_values = values.ravel()
    sinks = flat == index.ravel()
    goal_cells = sinks & finite.ravel() & (flat_values <= 1.5 * resolution_m)
    leads_home = goal_cells[roots(flat)]
    stranded = finite.ravel() & ~leads_home
    if not stranded.any():
        return flat
    # Breadth first from the cells that lead home into the stranded ones.
    moves = [(dr, dc, ok.ravel()) for dr, dc, ok in steps]
    queue: deque[int] = deque()
    for cell in np.flatnonzero(stranded).tolist():
        r, c = divmod(cell, cols)
        best_next, best_value = -1, math.inf
        for dr, dc, ok in moves:
            if ok[cell]:
                nxt = (r + dr) * cols + c + dc
                if leads_home[nxt] and flat_values[nxt] < best_value:
                    best_next, best_value = nxt, float(flat_values[nxt])
        if best_next >= 0:
            flat[cell] = best_next
            queue.append(cell)
    for cell in queue:
        leads_home[cell] = True
    while queue:
        cell = queue.popleft()
        r, c = divmod(cell, cols)
        for dr, dc, ok in moves:
            # ok is symmetric: a step is allowed one way iff it is allowed back.
            nxt = (r + dr) * cols + c + dc
            if ok[cell] and not leads_home[nxt]:
                flat[nxt] = cell
                leads_home[nxt] = True
                queue.append(nxt)
    return flat


#: Slack (cells) of the clearance against rounding in the cell walk (which is exact to ~1e-12).
_CLEARANCE_SLACK = 1e-6


def _clearance_sq(free: npt.NDArray[np.bool_]) -> npt.NDArray[np.float64]:
    """Per cell, the squared length (cells²) below which a segment from it touches free cells only.

    A segment of length ``l`` (in cells) from a point of cell A stays within ``l`` of that
    point; every point of A is within √2/2 of A's centre, and every point of a blocked cell B
    within √2/2 of B's centre. So if ``l`` is less than the distance between A's centre and
    the nearest centre of a blocked or off-map cell, less √2, no cell the segment touches
    (corners included) is blocked or off the map, and :meth:`RouteFollower.clear` is True
    without walking it.
    """
    inside = np.pad(free, 1, constant_values=False)  # off the map counts as blocked
    centres = ndimage.distance_transform_edt(inside)[1:-1, 1:-1]
    clearance = np.maximum(centres - math.sqrt(2.0) - _CLEARANCE_SLACK, 0.0)
    return np.asarray(clearance * clearance, dtype=np.float64)


@runtime_checkable
class RouteStore(Protocol):
    """Keeps arrays between runs under a kind and a key (:class:`boir.io.fieldcache.FieldCache`).

    ``load_arrays`` returns what was stored (None if nothing, or nothing readable);
    ``save_arrays`` never raises for a store that cannot be written (a cache is an
    optimisation).
    """

    def load_arrays(self, kind: str, key: str) -> dict[str, npt.NDArray[Any]] | None:
        """The arrays stored as ``kind`` under ``key``, or None."""

    def save_arrays(self, kind: str, key: str, arrays: Mapping[str, npt.NDArray[Any]]) -> None:
        """Store ``arrays`` as ``kind`` under ``key``."""


#: Part of every route table key: changes whenever the tables are computed differently.
_ROUTES_VERSION = "boir-routes-1"


def routes_key(
    free: npt.NDArray[np.bool_], path_fields: Sequence[PathField], resolution_m: float
) -> str:
    """A key naming a map's route tables: a hash of its free cells and its fields' values."""
    digest = hashlib.sha256(_ROUTES_VERSION.encode())
    digest.update(repr((free.shape, float(resolution_m), len(path_fields))).encode())
    digest.update(np.ascontiguousarray(free, dtype=np.bool_).tobytes())
    for f in path_fields:
        length = np.ascontiguousarray(f.length_m)
        digest.update(f"|{length.dtype.str}{length.shape}".encode())
        digest.update(length.tobytes())
    return digest.hexdigest()[:32]


def _route_tables(
    free: npt.NDArray[np.bool_],
    path_fields: Sequence[PathField],
    resolution_m: float,
    store: RouteStore | None,
) -> tuple[npt.NDArray[np.float64], list[npt.NDArray[np.signedinteger[Any]]]]:
    """The clearance (:func:`_clearance_sq`) and each field's :func:`descent_pointers`.

    From ``store`` where it holds them for these very cells and fields, else computed (and
    stored).
    """
    if store is None:
        pointers = [descent_pointers(f.length_m, resolution_m) for f in path_fields]
        return _clearance_sq(free), pointers
    key = routes_key(free, path_fields, resolution_m)
    loaded = _valid_tables(store.load_arrays("routes", key), free, len(path_fields))
    if loaded is not None:
        return loaded
    clearance = _clearance_sq(free)
    index = np.int32 if free.size < 2**31 else np.int64  # half the bytes on disk
    pointers = [descent_pointers(f.length_m, resolution_m).astype(index) for f in path_fields]
    arrays: dict[str, npt.NDArray[Any]] = {"clearance_sq": clearance}
    arrays |= {f"descent_{k}": p for k, p in enumerate(pointers)}
    store.save_arrays("routes", key, arrays)
    return clearance, pointers


def _valid_tables(
    loaded: Mapping[str, npt.NDArray[Any]] | None, free: npt.NDArray[np.bool_], n_fields: int
) -> tuple[npt.NDArray[np.float64], list[npt.NDArray[np.signedinteger[Any]]]] | None:
    """The stored tables if they have the expected names, shapes, types and ranges; else None."""
    if loaded is None:
        return None
    clearance = loaded.get("clearance_sq")
    if clearance is None or clearance.shape != free.shape or clearance.dtype != np.float64:
        return None
    pointers = []
    for k in range(n_fields):
        p = loaded.get(f"descent_{k}")
        if p is None or p.shape != (free.size,) or p.dtype.kind != "i":
            return None
        if p.size and (int(p.min()) < 0 or int(p.max()) >= free.size):
            return None
        pointers.append(p)
    return clearance, pointers


def _halving_powers(pointer: IntArray, ks: Sequence[int]) -> list[IntArray]:
    """``pointer_power(pointer, k)`` for each of ``ks`` (descending, each half the one before,
    rounded down), each from the next smaller one: ``p^2m = p^m[p^m]``, ``p^(2m+1) = p[p^2m]``.
    """
    powers: dict[int, IntArray] = {1: pointer}
    for k in sorted(ks):
        if k not in powers:
            half = powers[k // 2] if k // 2 in powers else pointer_power(pointer, k // 2)
            double = half[half]
            powers[k] = pointer[double] if k % 2 else double
    return [powers[k] for k in ks]


def pointer_power(pointer: IntArray, k: int) -> IntArray:
    """``pointer`` followed ``k`` times, for every cell."""
    result = np.arange(pointer.size, dtype=np.int64)
    base = pointer
    while k:
        if k & 1:
            result = base[result]
        base = base[base]
        k >>= 1
    return result


class RouteFollower:
    """Routes to every goal of one map, and the look-ahead point a driver steers to.

    Parameters
    ----------
    free : ndarray of bool, shape (rows, cols)
        Cells the robot may occupy (the planner's traversable cells).
    path_fields : sequence of PathField
        One per goal, on the same grid.
    sources_m : sequence of (float, float)
        Each goal's position on the map (snapped to a traversable cell).
    lookahead_m : float
        How far along the route the driver looks ahead.
    store : RouteStore, optional
        Where the map's clearance and descent tables are kept between runs, keyed by the
        free cells and the fields' values (:func:`routes_key`); e.g. the field cache.
    """

    def __init__(
        self,
        free: npt.NDArray[np.bool_],
        path_fields: Sequence[PathField],
        sources_m: Sequence[tuple[float, float]],
        lookahead_m: float,
        *,
        store: RouteStore | None = None,
    ) -> None:
        first = path_fields[0]
        self.sources_m = tuple(sources_m)
        self.lookahead_m = lookahead_m
        self._h = first.resolution_m
        self._x0 = first.origin_x_m
        self._y0 = first.origin_y_m
        self._rows, self._cols = free.shape
        self._free_rows: list[list[bool]] = free.tolist()
        clearance, pointers = _route_tables(free, path_fields, self._h, store)
        # Rows of array('d'): fast to index from Python, 8 bytes a cell.
        self._clear_sq = [array("d", row) for row in clearance.tolist()]
        self._lengths = [f.length_m for f in path_fields]
        # Per goal, per look-ahead k (farthest first): the cell k cells down the route.
        k_max = max(1, round(lookahead_m / self._h))
        ks = sorted({max(1, k_max >> i) for i in range(k_max.bit_length())}, reverse=True)
        self._lookahead: list[list[npt.NDArray[np.int32]]] = [
            [p.astype(np.int32, copy=False) for p in _halving_powers(pointer, ks)]
            for pointer in pointers
        ]

    def cell(self, x: float, y: float) -> tuple[int, int]:
        """``(row, col)`` of the cell holding ``(x, y)`` (may be off the grid)."""
        return (math.floor((y - self._y0) / self._h), math.floor((x - self._x0) / self._h))

    def is_free(self, x_m: float, y_m: float) -> bool:
        """Whether the robot may stand at ``(x_m, y_m)`` (a planner-traversable cell)."""
        row, col = self.cell(x_m, y_m)
        return 0 <= row < self._rows and 0 <= col < self._cols and self._free_rows[row][col]

    def clear(self, x0: float, y0: float, x1: float, y1: float) -> bool:
        """Whether the segment from ``(x0, y0)`` to ``(x1, y1)`` crosses free cells only.

        Walks every cell the segment touches (Amanatides & Woo); through a cell corner both
        cells beside it must be free. A segment shorter than its start cell's clearance
        (:func:`_clearance_sq`) touches free cells only, and is not walked.
        """
        inv = 1.0 / self._h
        u0 = (x0 - self._x0) * inv
        v0 = (y0 - self._y0) * inv
        u1 = (x1 - self._x0) * inv
        v1 = (y1 - self._y0) * inv
        col, row = math.floor(u0), math.floor(v0)
        end_col, end_row = math.floor(u1), math.floor(v1)
        rows, cols, free = self._rows, self._cols, self._free_rows
        if not (0 <= row < rows and 0 <= col < cols and free[row][col]):
            return False
        du, dv = u1 - u0, v1 - v0
        if du * du + dv * dv < self._clear_sq[row][col]:
            return True  # shorter than the start cell's clearance: every cell it touches is free
        if not (0 <= end_row < rows and 0 <= end_col < cols and free[end_row][end_col]):
            return False
        step_c = 1 if du > 0 else -1
        step_r = 1 if dv > 0 else -1
        inf = math.inf
        next_c = ((col + 1 - u0) if du > 0 else (u0 - col)) / abs(du) if du else inf
        next_r = ((row + 1 - v0) if dv > 0 else (v0 - row)) / abs(dv) if dv else inf
        delta_c = 1.0 / abs(du) if du else inf
        delta_r = 1.0 / abs(dv) if dv else inf
        for _ in range(abs(end_col - col) + abs(end_row - row)):
            if col == end_col and row == end_row:
                break
            if abs(next_c - next_r) < 1e-12:
                if not (free[row][col + step_c] and free[row + step_r][col]):
                    return False
                col += step_c
                row += step_r
                next_c += delta_c
                next_r += delta_r
            elif next_c < next_r:
                col += step_c
                next_c += delta_c
            else:
                row += step_r
                next_r += delta_r
            if not (0 <= row < rows and 0 <= col < cols and free[row][col]):
                return False
        return True

    def aim(self, goal: int, x: float, y: float) -> tuple[float, float]:
        """The look-ahead point: where the operator steers to follow the route to ``goal``.

        The goal itself when it is within the look-ahead distance and in sight; otherwise the
        farthest of the route's cells ``k`` cells ahead (k = look-ahead, half of it, …, 1)
        that the robot can drive to in a straight line through free space.
        """
        gx, gy = self.sources_m[goal]
        if math.hypot(gx - x, gy - y) <= self.lookahead_m and self.clear(x, y, gx, gy):
            return gx, gy
        row, col = self.cell(x, y)
        if not (0 <= row < self._rows and 0 <= col < self._cols):
            return gx, gy
        cell = row * self._cols + col
        h, cols = self._h, self._cols
        for table in self._lookahead[goal]:
            ahead = int(table[cell])
            if ahead == cell:
                break  # the goal's own cell (or a blocked one): head for the goal
            r, c = divmod(ahead, cols)
            tx = self._x0 + (c + 0.5) * h
            ty = self._y0 + (r + 0.5) * h
            if self.clear(x, y, tx, ty):
                return tx, ty
        return gx, gy

    def direction(self, goal: int, x: float, y: float) -> float:
        """Heading (rad) towards the look-ahead point of the route to ``goal``."""
        tx, ty = self.aim(goal, x, y)
        return math.atan2(ty - y, tx - x)

    def route_length(self, goal: int, x: float, y: float) -> float:
        """Length (m) of the route to ``goal`` from the cell of ``(x, y)``."""
        row, col = self.cell(x, y)
        return float(self._lengths[goal][row, col])

    def distance_to(self, goal: int, x: float, y: float) -> float:
        """Straight-line distance (m) to ``goal``'s (snapped) position."""
        gx, gy = self.sources_m[goal]
        return math.hypot(gx - x, gy - y)
