"""Occupancy grids, world ↔ cell conversion, costmap inflation and planner cell costs.

Pure numerics: nothing here reads or writes files (``boir.io.mapfile`` does that).

Conventions follow ``nav_msgs/OccupancyGrid``:

- ``occupancy[row, col]`` is an ``int8`` array of shape ``(rows, cols)``; **row 0 is the lowest
  y row** and column 0 the lowest x column (the message's data are row-major from the lower-left
  cell). Values are ``-1`` (unknown) or ``0..100`` (probability of occupancy in percent).
- The map origin ``(origin_x_m, origin_y_m)`` is the world position of the *lower-left corner* of
  cell ``(0, 0)``; cell ``(row, col)`` covers ``[x0 + col·res, x0 + (col+1)·res) ×
  [y0 + row·res, y0 + (row+1)·res)`` and its centre is at ``x0 + (col + ½)·res``,
  ``y0 + (row + ½)·res``. A rotated origin (yaw ≠ 0) is not supported (:class:`MapError`).

The costmap follows ROS ``costmap_2d`` (static layer + inflation layer) and the planner costs
follow ``global_planner`` (``neutral_cost + cost_factor · cost``, capped below ``lethal_cost``),
the setup the paper's authors used to compute path lengths (docs/methods.md §7).

Examples
--------
>>> import numpy as np
>>> grid = OccupancyGrid(np.zeros((4, 6), dtype=np.int8), resolution_m=0.5,
...                      origin_x_m=-1.0, origin_y_m=2.0)
>>> grid.world_to_cell(0.3, 2.9)
(1, 2)
>>> grid.cell_center(1, 2)
(0.25, 2.75)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from boir.errors import MapError, ParameterError, short_repr
from boir.trial import MAX_COORDINATE_M, BoolArray, FloatArray, Int8Array, UInt8Array

__all__ = [
    "COSTMAPS",
    "ERL_COSTMAP",
    "FREE_SPACE",
    "INSCRIBED_INFLATED_OBSTACLE",
    "LETHAL_OBSTACLE",
    "NO_INFORMATION",
    "OCCUPIED_THRESHOLD",
    "CostmapParams",
    "Int8Array",
    "OccupancyGrid",
    "UInt8Array",
    "costmap_named",
    "inflate",
    "planner_costs",
]


#: Occupancy value (percent) from which a cell counts as an obstacle. map_server's trinary
#: output writes 100 for occupied cells; map_saver writes ``>= 65`` as occupied.
OCCUPIED_THRESHOLD = 65

# costmap_2d/cost_values.h
NO_INFORMATION = 255
LETHAL_OBSTACLE = 254
INSCRIBED_INFLATED_OBSTACLE = 253
FREE_SPACE = 0


def _finite_number(
    value: object, name: str, error: type[Exception], limit: float = math.inf
) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise error(f"{name}: expected a number, got {short_repr(value)}")
    try:
        out = float(value)
    except OverflowError:  # an int beyond the float range
        out = math.inf
    if not math.isfinite(out):
        raise error(f"{name}: expected a finite number, got {short_repr(value)}")
    if abs(out) > limit:
        raise error(f"{name}: expected a number of magnitude at most {limit:g}, got {out!r}")
    return out


# A cell index standing for "far off the map" (any point beyond it is off every grid).
_FAR_CELL = float(2**62)


def _floor_cell(offset_cells: float, coordinate: float) -> int:
    if math.isnan(offset_cells):
        raise MapError(f"point coordinate {coordinate!r}: expected a finite number")
    return math.floor(min(max(offset_cells, -_FAR_CELL), _FAR_CELL))


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """An immutable occupancy grid in the ``nav_msgs/OccupancyGrid`` convention.

    Parameters
    ----------
    occupancy : array_like of int, shape (rows, cols)
        ``-1`` unknown or ``0..100``; row 0 is the lowest-y row. Stored as a read-only ``int8``
        copy.
    resolution_m : float
        Cell edge length in metres (> 0).
    origin_x_m, origin_y_m : float
        World position of the lower-left corner of cell ``(0, 0)``, metres.
    origin_yaw_rad : float
        Must be 0 (rotated maps are not supported; :class:`MapError` otherwise).
    source : str
        Where the grid came from, for messages only.

    Examples
    --------
    >>> g = OccupancyGrid([[0, 100], [-1, 0]], resolution_m=1.0)
    >>> g.shape, g.traversable.tolist()
    ((2, 2), [[True, False], [False, True]])
    """

    occupancy: Int8Array
    resolution_m: float
    origin_x_m: float = 0.0
    origin_y_m: float = 0.0
    origin_yaw_rad: float = 0.0
    source: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        where = self.source or "occupancy grid"
        try:
            raw = np.asarray(self.occupancy)
        except (TypeError, ValueError) as err:  # pragma: no cover - numpy rarely fails here
            raise MapError(f"{where}: occupancy is not an array: {err}") from err
        if raw.ndim != 2 or raw.shape[0] < 1 or raw.shape[1] < 1:
            raise MapError(
                f"{where}: occupancy must be a non-empty 2-d array, got shape {raw.shape}"
            )
        if raw.dtype.kind not in "iu":
            if raw.dtype.kind == "f" and np.all(np.isfinite(raw)) and np.all(raw == np.round(raw)):
                raw = raw.astype(np.int64)
            else:
                raise MapError(f"{where}: occupancy must hold integers, got dtype {raw.dtype}")
        if raw.size and (raw.min() < -1 or raw.max() > 100):
            raise MapError(
                f"{where}: occupancy values must be -1 (unknown) or 0..100, got "
                f"{int(raw.min())}..{int(raw.max())}"
            )
        occ = np.array(raw, dtype=np.int8, copy=True)
        occ.setflags(write=False)
        object.__setattr__(self, "occupancy", occ)
        res = _finite_number(self.resolution_m, f"{where}: resolution_m", MapError)
        if res <= 0:
            raise MapError(f"{where}: resolution_m must be > 0, got {res}")
        object.__setattr__(self, "resolution_m", res)
        for name in ("origin_x_m", "origin_y_m", "origin_yaw_rad"):
            limit = MAX_COORDINATE_M if name != "origin_yaw_rad" else 1e6
            object.__setattr__(
                self,
                name,
                _finite_number(getattr(self, name), f"{where}: {name}", MapError, limit),
            )
        if abs(math.remainder(self.origin_yaw_rad, 2 * math.pi)) > 1e-9:
            raise MapError(
                f"{where}: origin yaw {self.origin_yaw_rad} rad is not supported; "
                "only maps with origin yaw 0 can be used"
            )

    def __eq__(self, other: object) -> bool:
        """Equal content and placement (``source`` is ignored)."""
        if not isinstance(other, OccupancyGrid):
            return NotImplemented
        return (
            self.resolution_m == other.resolution_m
            and self.origin_x_m == other.origin_x_m
            and self.origin_y_m == other.origin_y_m
            and self.origin_yaw_rad == other.origin_yaw_rad
            and np.array_equal(self.occupancy, other.occupancy)
        )

    __hash__ = None  # type: ignore[assignment]

    # -- construction ------------------------------------------------------------------------
    @classmethod
    def from_flat(
        cls,
        data: npt.ArrayLike,
        width: int,
        height: int,
        resolution_m: float,
        origin_x_m: float = 0.0,
        origin_y_m: float = 0.0,
        origin_yaw_rad: float = 0.0,
        source: str = "",
    ) -> OccupancyGrid:
        """Build from ``nav_msgs/OccupancyGrid`` data: a flat row-major list from the lower-left.

        Parameters
        ----------
        data : array_like of int, length ``width * height``
            ``msg.data``.
        width, height : int
            ``msg.info.width`` (columns) and ``msg.info.height`` (rows).
        resolution_m, origin_x_m, origin_y_m, origin_yaw_rad : float
            ``msg.info.resolution`` and the origin pose.

        Examples
        --------
        >>> g = OccupancyGrid.from_flat([0, 0, 100, -1, 0, 0], width=3, height=2,
        ...                             resolution_m=0.1)
        >>> g.occupancy.tolist()
        [[0, 0, 100], [-1, 0, 0]]
        """
        where = source or "OccupancyGrid message"
        flat = np.asarray(data)
        if flat.ndim != 1:
            raise MapError(f"{where}: data must be a flat list, got shape {flat.shape}")
        if isinstance(width, bool) or isinstance(height, bool) or width < 1 or height < 1:
            raise MapError(f"{where}: width and height must be positive, got {width}×{height}")
        if flat.size != width * height:
            raise MapError(
                f"{where}: data has {flat.size} values, expected width × height = "
                f"{width} × {height} = {width * height}"
            )
        return cls(
            flat.reshape(int(height), int(width)),
            resolution_m,
            origin_x_m,
            origin_y_m,
            origin_yaw_rad,
            source,
        )

    def to_flat(self) -> list[int]:
        """The occupancy as ``nav_msgs/OccupancyGrid.data`` (row-major from the lower left)."""
        return [int(v) for v in self.occupancy.ravel()]

    # -- geometry ----------------------------------------------------------------------------
    @property
    def rows(self) -> int:
        """Number of cell rows (``msg.info.height``)."""
        return self.shape[0]

    @property
    def cols(self) -> int:
        """Number of cell columns (``msg.info.width``)."""
        return self.shape[1]

    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols)``."""
        rows, cols = self.occupancy.shape
        return (int(rows), int(cols))

    @property
    def extent_m(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` of the map area in metres."""
        return (
            self.origin_x_m,
            self.origin_x_m + self.cols * self.resolution_m,
            self.origin_y_m,
            self.origin_y_m + self.rows * self.resolution_m,
        )

    def world_to_cell(self, x_m: float, y_m: float) -> tuple[int, int]:
        """The ``(row, col)`` of the cell containing world point ``(x_m, y_m)``.

        ``col = floor((x - origin_x) / resolution)``, ``row = floor((y - origin_y) /
        resolution)``, like costmap_2d's ``worldToMap``. The result may lie outside the grid;
        check with :meth:`contains_cell`.

        Examples
        --------
        >>> g = OccupancyGrid([[0, 0, 0]], resolution_m=0.5, origin_x_m=1.0)
        >>> g.world_to_cell(2.2, 0.1), g.world_to_cell(0.9, 0.1)
        ((0, 2), (0, -1))
        """
        return (
            _floor_cell((y_m - self.origin_y_m) / self.resolution_m, y_m),
            _floor_cell((x_m - self.origin_x_m) / self.resolution_m, x_m),
        )

    def world_to_cells(
        self, x_m: npt.ArrayLike, y_m: npt.ArrayLike
    ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        """Vectorised :meth:`world_to_cell`: arrays of rows and columns."""
        xs = np.asarray(x_m, dtype=np.float64)
        ys = np.asarray(y_m, dtype=np.float64)
        with np.errstate(over="ignore", invalid="ignore"):
            fy = (ys - self.origin_y_m) / self.resolution_m
            fx = (xs - self.origin_x_m) / self.resolution_m
        if np.isnan(fy).any() or np.isnan(fx).any():
            raise MapError("world_to_cells: a point is NaN; expected finite coordinates")
        # far-off points (even infinite ones) map to far-off cells, never to an overflow
        rows = np.floor(np.clip(fy, -_FAR_CELL, _FAR_CELL)).astype(np.int64)
        cols = np.floor(np.clip(fx, -_FAR_CELL, _FAR_CELL)).astype(np.int64)
        return rows, cols

    def cell_center(self, row: int, col: int) -> tuple[float, float]:
        """World ``(x, y)`` in metres of the centre of cell ``(row, col)``.

        Examples
        --------
        >>> g = OccupancyGrid([[0, 0]], resolution_m=0.1, origin_x_m=-1.0)
        >>> [round(v, 9) for v in g.cell_center(0, 1)]
        [-0.85, 0.05]
        """
        return (
            self.origin_x_m + (col + 0.5) * self.resolution_m,
            self.origin_y_m + (row + 0.5) * self.resolution_m,
        )

    def contains_cell(self, row: int, col: int) -> bool:
        """Whether ``(row, col)`` is a cell of the grid."""
        return 0 <= row < self.rows and 0 <= col < self.cols

    def contains(self, x_m: float, y_m: float) -> bool:
        """Whether the world point lies on the map."""
        return self.contains_cell(*self.world_to_cell(x_m, y_m))

    # -- masks -------------------------------------------------------------------------------
    def occupied_mask(self, threshold: int = OCCUPIED_THRESHOLD) -> BoolArray:
        """Cells whose occupancy is ``>= threshold`` (obstacles)."""
        return np.asarray(self.occupancy >= threshold)

    def traversable_mask(self, threshold: int = OCCUPIED_THRESHOLD) -> BoolArray:
        """Known cells below ``threshold``; unknown cells are not traversable."""
        occ = self.occupancy
        return np.asarray((occ >= 0) & (occ < threshold))

    @property
    def occupied(self) -> BoolArray:
        """:meth:`occupied_mask` at :data:`OCCUPIED_THRESHOLD`."""
        return self.occupied_mask()

    @property
    def unknown(self) -> BoolArray:
        """Cells of value ``-1``."""
        return np.asarray(self.occupancy < 0)

    @property
    def traversable(self) -> BoolArray:
        """:meth:`traversable_mask` at :data:`OCCUPIED_THRESHOLD` (before inflation)."""
        return self.traversable_mask()

    def geometry_key(self) -> bytes:
        """Bytes identifying the map content and placement (for cache keys)."""
        header = (
            f"{self.rows}x{self.cols}|{self.resolution_m!r}|{self.origin_x_m!r}|"
            f"{self.origin_y_m!r}|"
        ).encode()
        return header + self.occupancy.tobytes()


@dataclass(frozen=True)
class CostmapParams:
    """Costmap and planner settings, named as in ROS ``costmap_2d`` and ``global_planner``.

    Parameters
    ----------
    inscribed_radius : float
        Metres; cells closer than this to an obstacle are ``INSCRIBED_INFLATED_OBSTACLE``
        (253), which the planner treats as lethal. ROS derives it from the footprint; the
        default is costmap_2d's default ``robot_radius`` 0.46 m.
    inflation_radius : float
        Metres; inflation stops beyond it (costmap_2d default 0.55 m).
    cost_scaling_factor : float
        Decay of the inflation cost, 1/m (costmap_2d default 10).
    lethal_cost_threshold : int
        Occupancy value from which a map cell is an obstacle (static layer's
        ``lethal_cost_threshold``; here 65, map_saver's occupied threshold, so that trinary maps
        (100) and scaled maps both work).
    neutral_cost : float
        global_planner ``neutral_cost`` (50): cost of a free cell.
    cost_factor : float
        global_planner ``cost_factor`` (3.0): weight of the costmap cost.
    lethal_cost : int
        global_planner ``lethal_cost`` (253): costmap costs ``>= lethal_cost - 1`` are not
        traversable, planner costs are capped at ``lethal_cost - 1``.
    allow_unknown : bool
        global_planner ``allow_unknown``; boir's default is False (unknown cells blocked).

    Examples
    --------
    >>> ERL_COSTMAP.inflation_radius, ERL_COSTMAP.cost_scaling_factor
    (1.3, 9.0)
    """

    inscribed_radius: float = 0.46
    inflation_radius: float = 0.55
    cost_scaling_factor: float = 10.0
    lethal_cost_threshold: int = OCCUPIED_THRESHOLD
    neutral_cost: float = 50.0
    cost_factor: float = 3.0
    lethal_cost: int = INSCRIBED_INFLATED_OBSTACLE
    allow_unknown: bool = False

    def __post_init__(self) -> None:
        for name in (
            "inscribed_radius",
            "inflation_radius",
            "cost_scaling_factor",
            "neutral_cost",
            "cost_factor",
        ):
            value = _finite_number(getattr(self, name), f"costmap parameter {name}", ParameterError)
            if value < 0:
                raise ParameterError(f"costmap parameter {name}: must be >= 0, got {value}")
            object.__setattr__(self, name, value)
        if self.inflation_radius < self.inscribed_radius:
            raise ParameterError(
                f"costmap parameter inflation_radius ({self.inflation_radius})"
                f" must be >= inscribed_radius ({self.inscribed_radius})"
            )
        for name, lo, hi in (("lethal_cost_threshold", 1, 100), ("lethal_cost", 2, 255)):
            value = getattr(self, name)
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, np.integer))
                or not lo <= value <= hi
            ):
                raise ParameterError(
                    f"costmap parameter {name}: expected an integer in {lo}..{hi}, got {value!r}"
                )
        if not 0 < self.neutral_cost < self.lethal_cost:
            raise ParameterError(
                f"costmap parameter neutral_cost: expected 0 < neutral_cost < "
                f"lethal_cost ({self.lethal_cost}), got {self.neutral_cost}"
            )
        if not isinstance(self.allow_unknown, bool):
            raise ParameterError(
                f"costmap parameter allow_unknown: expected a bool, got {self.allow_unknown!r}"
            )

    def key(self) -> str:
        """A stable text form of the parameters (for cache keys)."""
        return (
            f"ins={self.inscribed_radius!r};inf={self.inflation_radius!r};"
            f"k={self.cost_scaling_factor!r};thr={self.lethal_cost_threshold};"
            f"neu={self.neutral_cost!r};fac={self.cost_factor!r};"
            f"let={self.lethal_cost};unk={self.allow_unknown}"
        )


#: The settings of the paper's experiment (docs/methods.md §7): inscribed radius 0.35 m, inflation
#: radius 1.3 m, cost_scaling_factor 9, neutral_cost 50, cost_factor 3, unknown not allowed.
ERL_COSTMAP = CostmapParams(
    inscribed_radius=0.35,
    inflation_radius=1.3,
    cost_scaling_factor=9.0,
    neutral_cost=50.0,
    cost_factor=3.0,
)

#: Costmap settings by the names the CLI (``--costmap``) and the nodes (``costmap``) take:
#: ``"ros"`` for costmap_2d's defaults, ``"erl"`` for the paper's experiment.
COSTMAPS: dict[str, CostmapParams] = {"erl": ERL_COSTMAP, "ros": CostmapParams()}


def costmap_named(name: str, option: str = "costmap") -> CostmapParams:
    """The costmap settings called ``name`` in :data:`COSTMAPS`.

    Raises
    ------
    ParameterError
        Naming ``option`` and the known names.

    Examples
    --------
    >>> costmap_named("erl") == ERL_COSTMAP
    True
    >>> costmap_named("fast")
    Traceback (most recent call last):
    ...
    boir.errors.ParameterError: costmap 'fast': expected one of erl, ros
    """
    if name not in COSTMAPS:
        raise ParameterError(f"{option} {name!r}: expected one of {', '.join(sorted(COSTMAPS))}")
    return COSTMAPS[name]


def inflate(grid: OccupancyGrid, params: CostmapParams | None = None) -> UInt8Array:
    """Costmap costs like costmap_2d's static + inflation layers.

    Obstacles (occupancy ``>= params.lethal_cost_threshold``) get ``LETHAL_OBSTACLE`` (254);
    cells within ``inscribed_radius`` of an obstacle cell centre get
    ``INSCRIBED_INFLATED_OBSTACLE`` (253); up to ``inflation_radius`` the cost is
    ``int(252 · exp(−cost_scaling_factor · (d − inscribed_radius)))`` (costmap_2d's
    ``InflationLayer::computeCost``), beyond it 0 (costmap_2d stops at
    ``ceil(inflation_radius / resolution)`` cells). Unknown cells keep ``NO_INFORMATION`` (255)
    unless they are within the inscribed radius (the inflation layer with
    ``inflate_unknown: false``). Distances are Euclidean between cell centres
    (``scipy.ndimage.distance_transform_edt``), as costmap_2d's cached distance table.

    Parameters
    ----------
    grid : OccupancyGrid
    params : CostmapParams, optional
        Defaults to ``CostmapParams()``.

    Returns
    -------
    ndarray of uint8, shape (rows, cols)

    Examples
    --------
    >>> g = OccupancyGrid([[0, 0, 0, 0, 100]], resolution_m=0.1)
    >>> inflate(g, CostmapParams(inscribed_radius=0.15, inflation_radius=0.3,
    ...                          cost_scaling_factor=10.0)).tolist()
    [[0, 56, 152, 253, 254]]
    """
    p = params if params is not None else CostmapParams()
    occupied = grid.occupied_mask(p.lethal_cost_threshold)
    costs = np.zeros(grid.shape, dtype=np.uint8)
    costs[grid.unknown] = NO_INFORMATION
    if occupied.any():
        from scipy import ndimage  # here: a grid alone (a figure's map) needs no scipy

        dist_cells = ndimage.distance_transform_edt(~occupied)
        dist_m = dist_cells * grid.resolution_m
        # costmap_2d compares ``distance * resolution <= inscribed_radius`` in metres, but limits
        # the inflation to ``cellDistance(inflation_radius) = ceil(radius / resolution)`` cells.
        cell_inflation_radius = max(0.0, math.ceil(p.inflation_radius / grid.resolution_m))
        inscribed = (dist_m > 0) & (dist_m <= p.inscribed_radius)
        band = (dist_m > p.inscribed_radius) & (dist_cells <= cell_inflation_radius)
        decay = np.exp(-p.cost_scaling_factor * (dist_m[band] - p.inscribed_radius))
        inflated = np.floor((INSCRIBED_INFLATED_OBSTACLE - 1) * decay).astype(np.uint8)
        # An unknown cell keeps NO_INFORMATION below the inscribed cost (inflate_unknown false);
        # a known one takes max(old, new) = new.
        costs[band] = np.where(grid.unknown[band], costs[band], inflated)
        costs[inscribed] = INSCRIBED_INFLATED_OBSTACLE
        costs[occupied] = LETHAL_OBSTACLE
    return costs


def planner_costs(
    costs: UInt8Array, params: CostmapParams | None = None, outline_map: bool = True
) -> FloatArray:
    """Cell costs as global_planner uses them; ``inf`` where the planner may not go.

    A costmap cost ``c < lethal_cost − 1`` (or unknown, 255, with ``allow_unknown``) costs
    ``min(neutral_cost + cost_factor · c, lethal_cost − 1)`` (global_planner's
    ``Expander::getCost``); every other cell is lethal (``inf`` here). With ``outline_map``
    (global_planner's default) the border cells of the map are lethal too.

    Parameters
    ----------
    costs : ndarray of uint8
        Output of :func:`inflate`.
    params : CostmapParams, optional
    outline_map : bool

    Returns
    -------
    ndarray of float64, same shape

    Examples
    --------
    >>> planner_costs(np.array([[0, 10, 100, 251, 252, 253, 255]], dtype=np.uint8),
    ...               outline_map=False).tolist()
    [[50.0, 80.0, 252.0, 252.0, inf, inf, inf]]
    """
    p = params if params is not None else CostmapParams()
    c = np.asarray(costs)
    if c.dtype != np.uint8 or c.ndim != 2:
        raise ParameterError(
            f"planner_costs: expected a 2-d uint8 costmap, got {c.dtype} shape {c.shape}"
        )
    ok = c < p.lethal_cost - 1
    if p.allow_unknown:
        ok |= c == NO_INFORMATION
    out = np.minimum(
        p.neutral_cost + p.cost_factor * c.astype(np.float64), float(p.lethal_cost - 1)
    )
    out[~ok] = np.inf
    if outline_map:
        out[0, :] = out[-1, :] = np.inf
        out[:, 0] = out[:, -1] = np.inf
    return out
