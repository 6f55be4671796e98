"""From a robot pose to what every recogniser sees: the one place that computes observations.

For a pose ``(x, y, yaw)`` in the map frame (metres, radians, yaw counter-clockwise from the map's
x axis) and each goal ``i`` (docs/methods.md §1):

- ``angle_deg`` = |bearing of the goal in the robot frame| in degrees, 0..180 (the recordings'
  ``angle``: ``|atan2(y, x)|`` of the goal expressed in ``base_link``);
- ``path_m`` = planner path length from the pose to the goal (:mod:`boir.geometry.fields`; ``inf``
  if unreachable); the Euclidean distance if no fields are given;
- ``euclid_m`` = straight-line distance (the recordings' ``dis``);
- ``term_deg`` = ``180 − |rot − angle_deg|`` with ``rot = −yaw`` in degrees wrapped to
  (−180, 180] (the authors' ECF heading term).

A goal with an area (``Goal.radius_m = R > 0``, a disc) is seen as the disc: ``euclid_m`` is the
distance to the disc, ``max(d − R, 0)``; ``angle_deg`` is 0 when the heading points into the
disc, else the angle to the nearer tangent direction, ``angle to the centre − asin(R / d)``;
``path_m`` is the field's length to the disc (:mod:`boir.geometry.fields` starts it from every free
cell of the disc); a pose inside the disc sees length 0 and angle 0 (:func:`area_view`).

Examples
--------
>>> import math
>>> from boir.trial import Goal
>>> obs = Observer([Goal("a", 1.0, 1.0), Goal("b", -2.0, 0.0)])
>>> step = obs.step(0.0, 0.0, math.pi / 2)
>>> step.angle_deg.round(6).tolist(), step.euclid_m.round(4).tolist()
([45.0, 90.0], [1.4142, 2.0])
>>> step.term_deg.round(6).tolist()  # rot = -90: 180 - |-90 - 45|, 180 - |-90 - 90|
[45.0, 0.0]
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
import numpy.typing as npt

from boir.errors import ParameterError, TrajectoryError
from boir.geometry.fields import GoalFields
from boir.geometry.grid import OccupancyGrid, costmap_named
from boir.trial import VECTOR_MIN_GOALS, FloatArray, Floats, Goal, Observations, StepObservation

__all__ = [
    "Observer",
    "area_view",
    "make_observer_factory",
    "nearest_goal",
    "observe_pose",
    "observe_trajectory",
    "wrap_deg",
]

_DEG = 180.0 / math.pi


def wrap_deg(angle_deg: float) -> float:
    """Wrap an angle in degrees to (−180, 180].

    Examples
    --------
    >>> wrap_deg(190.0), wrap_deg(-180.0), wrap_deg(180.0)
    (-170.0, 180.0, 180.0)
    """
    return 180.0 - (180.0 - angle_deg) % 360.0


def area_view(
    angle_deg: float, distance_m: float, path_m: float, radius_m: float
) -> tuple[float, float, float]:
    """How a pose sees a goal area: ``(angle_deg, euclid_m, path_m)`` for the disc of
    ``radius_m`` around the goal, from the angle and distance to its centre and the field's
    path length.

    Examples
    --------
    >>> area_view(30.0, 2.0, 2.5, 1.0)  # the disc spans ±30° from 2 m: heading on its edge
    (0.0, 1.0, 2.5)
    >>> [round(v, 6) for v in area_view(90.0, 2.0, 2.5, 1.0)]  # 90° − asin(1/2)
    [60.0, 1.0, 2.5]
    >>> area_view(120.0, 0.5, 0.1, 1.0)  # inside
    (0.0, 0.0, 0.0)
    """
    if distance_m <= radius_m:
        return 0.0, 0.0, 0.0
    half_width = math.degrees(math.asin(radius_m / distance_m))
    angle = angle_deg - half_width
    return (angle if angle > 0.0 else 0.0), distance_m - radius_m, max(path_m, 0.0)


def nearest_goal(goals: Sequence[Goal], x_m: float, y_m: float, radius_m: float) -> int | None:
    """Index of the goal nearest ``(x_m, y_m)`` if it is within ``radius_m``, else None.

    This is how a click on the map selects a goal, everywhere in boir (the stream, bags, the
    nodes and the simulator), as the authors' node did. Ties go to the lower index.

    Examples
    --------
    >>> goals = [Goal("a", 0.0, 0.0), Goal("b", 10.0, 0.0)]
    >>> nearest_goal(goals, 7.0, 0.0, 4.0), nearest_goal(goals, 5.0, 0.0, 4.0)
    (1, None)
    """
    if not goals:
        return None
    distances = [math.hypot(g.x - x_m, g.y - y_m) for g in goals]
    nearest = min(range(len(distances)), key=distances.__getitem__)
    return nearest if distances[nearest] <= radius_m else None


class Observer:
    """Computes :class:`~boir.trial.StepObservation` values for one goal set.

    Parameters
    ----------
    goals : sequence of Goal, optional
        The goals, as given (angles and distances use these coordinates, not snapped ones).
        Defaults to ``fields.goals``.
    fields : GoalFields, optional
        Path-length fields of the same goals, in the same order. Without them ``path_m`` is the
        Euclidean distance.
    """

    def __init__(
        self, goals: Sequence[Goal] | None = None, fields: GoalFields | None = None
    ) -> None:
        if goals is None:
            if fields is None:
                raise ParameterError("Observer: give goals, fields or both")
            goals = fields.goals
        self.goals: tuple[Goal, ...] = tuple(goals)
        if len(self.goals) < 1:
            raise ParameterError("Observer: need at least one goal")
        if fields is not None and tuple(g.name for g in fields.goals) != tuple(
            g.name for g in self.goals
        ):
            raise ParameterError(
                "Observer: the fields are for goals "
                f"{[g.name for g in fields.goals]}, not "
                f"{[g.name for g in self.goals]}"
            )
        self.fields = fields
        self.n_goals = len(self.goals)
        self._gx = [g.x for g in self.goals]
        self._gy = [g.y for g in self.goals]
        self._gxy = list(zip(self._gx, self._gy, strict=True))
        # Goals with an area, handled after the point-goal loop (point goals pay nothing).
        self._areas = [(k, g.radius_m) for k, g in enumerate(self.goals) if g.radius_m > 0]
        self._straight_paths = fields is None or fields.metric == "euclidean"
        self._gx_array = np.asarray(self._gx, dtype=np.float64)
        self._gy_array = np.asarray(self._gy, dtype=np.float64)
        self.vectorised = self.n_goals >= VECTOR_MIN_GOALS
        # The fields add the straight-line distance from the pose to each goal's source, which
        # is the goal itself unless it was moved off the inflated zone: those distances are
        # ``euclid_m`` here, computed once; only moved goals' are computed again (index, x, y).
        # For these fields only (fields assigned later take the fields' own path_m).
        self._shared: GoalFields | None = None if self._straight_paths else fields
        self._moved: list[tuple[int, float, float]] = []
        if fields is not None and not self._straight_paths:
            self._moved = [
                (k, float(sx), float(sy))
                for k, ((gx, gy), (sx, sy)) in enumerate(
                    zip(self._gxy, fields.sources_m, strict=True)
                )
                if (gx, gy) != (sx, sy)
            ]
        self._moved_index = np.array([k for k, _, _ in self._moved], dtype=np.intp)
        self._moved_x = np.array([x for _, x, _ in self._moved], dtype=np.float64)
        self._moved_y = np.array([y for _, _, y in self._moved], dtype=np.float64)

    def values(
        self, x_m: float, y_m: float, yaw_rad: float
    ) -> tuple[Floats, Floats, Floats, Floats]:
        """``(angle_deg, path_m, euclid_m, term_deg)``: the fast path.

        Below :data:`boir.trial.VECTOR_MIN_GOALS` goals, Python lists from a plain-float loop;
        from there on float64 arrays computed with numpy over the goals (the same formulas),
        which the recognisers' ``step_values`` kernels take as they are.

        Raises
        ------
        TrajectoryError
            A coordinate is NaN or infinite.
        """
        if not (math.isfinite(x_m) and math.isfinite(y_m) and math.isfinite(yaw_rad)):
            raise TrajectoryError(f"pose ({x_m}, {y_m}, {yaw_rad}): coordinates must be finite")
        yaw_deg = yaw_rad * _DEG
        rot = 180.0 - (180.0 + yaw_deg) % 360.0  # wrap_deg(-yaw_deg)
        if self.vectorised:
            return self._values_array(x_m, y_m, yaw_deg, rot)
        angles = []
        dists = []
        terms = []
        atan2 = math.atan2
        hypot = math.hypot
        for gx, gy in self._gxy:
            dx = gx - x_m
            dy = gy - y_m
            a = abs((atan2(dy, dx) * _DEG - yaw_deg + 180.0) % 360.0 - 180.0)
            angles.append(a)
            dists.append(hypot(dx, dy))
            terms.append(180.0 - abs(rot - a))
        fields = self.fields
        if fields is None:
            path = dists
        elif fields is self._shared:
            source = dists
            if self._moved:
                source = dists.copy()
                for k, sx, sy in self._moved:
                    source[k] = hypot(sx - x_m, sy - y_m)
            path = fields._path_m_plus(x_m, y_m, source)
        else:
            path = fields.path_m(x_m, y_m)
        if self._areas:
            path = list(path)
            for k, radius in self._areas:
                angles[k], dists[k], path[k] = area_view(angles[k], dists[k], path[k], radius)
                if self._straight_paths:
                    path[k] = dists[k]
                terms[k] = 180.0 - abs(rot - angles[k])
        return angles, path, dists, terms

    def _values_array(
        self, x_m: float, y_m: float, yaw_deg: float, rot: float
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """:meth:`values` with numpy over the goals (many goals)."""
        dx = self._gx_array - x_m
        dy = self._gy_array - y_m
        angle = np.arctan2(dy, dx)
        angle *= _DEG
        angle += 180.0 - yaw_deg
        np.remainder(angle, 360.0, out=angle)
        angle -= 180.0
        np.abs(angle, out=angle)
        euclid = np.hypot(dx, dy)
        term = 180.0 - np.abs(rot - angle)
        fields = self.fields
        if fields is None:
            path = euclid
        elif fields is self._shared:
            source = euclid
            if self._moved:
                source = euclid.copy()
                source[self._moved_index] = np.hypot(self._moved_x - x_m, self._moved_y - y_m)
            path = fields._path_m_array_plus(x_m, y_m, source)
        else:
            path = fields.path_m_array(x_m, y_m)
        if self._areas:
            path = np.array(path, dtype=np.float64)
            for k, radius in self._areas:
                a, e, p = area_view(float(angle[k]), float(euclid[k]), float(path[k]), radius)
                angle[k], euclid[k] = a, e
                path[k] = e if self._straight_paths else p
                term[k] = 180.0 - abs(rot - a)
        return angle, path, euclid, term

    def step(self, x_m: float, y_m: float, yaw_rad: float) -> StepObservation:
        """The observation at one pose (see the module notes)."""
        angles, path, dists, terms = self.values(x_m, y_m, yaw_rad)
        return StepObservation(
            angle_deg=np.array(angles),
            path_m=np.array(path),
            euclid_m=np.array(dists),
            term_deg=np.array(terms),
        )

    def trajectory(self, poses: npt.ArrayLike) -> Observations:
        """Observations of a whole trajectory, vectorised.

        Parameters
        ----------
        poses : array_like, shape (T, 3)
            Rows ``x_m, y_m, yaw_rad``.

        Raises
        ------
        TrajectoryError
            Wrong shape, or a NaN / infinite value (naming the first bad step).
        """
        try:
            arr = np.asarray(poses, dtype=np.float64)
        except (TypeError, ValueError) as err:
            raise TrajectoryError(f"poses: expected numbers, got {err}") from err
        if arr.ndim != 2 or arr.shape[1] != 3 or arr.shape[0] < 1:
            raise TrajectoryError(f"poses: expected shape (T, 3) with T >= 1, got {arr.shape}")
        bad = ~np.isfinite(arr).all(axis=1)
        if bad.any():
            step = int(np.flatnonzero(bad)[0])
            raise TrajectoryError(
                f"poses: step {step} has a non-finite coordinate {arr[step].tolist()}"
            )
        if self.n_goals < 2:
            raise ParameterError("Observer.trajectory: Observations need at least 2 goals")
        x, y, yaw = arr[:, 0:1], arr[:, 1:2], arr[:, 2:3]
        gx = np.asarray(self._gx)[None, :]
        gy = np.asarray(self._gy)[None, :]
        dx = gx - x
        dy = gy - y
        yaw_deg = np.degrees(yaw)
        angle = np.abs((np.degrees(np.arctan2(dy, dx)) - yaw_deg + 180.0) % 360.0 - 180.0)
        euclid = np.hypot(dx, dy)
        rot = 180.0 - (180.0 + yaw_deg) % 360.0
        term = 180.0 - np.abs(rot - angle)
        path: FloatArray = (
            euclid if self.fields is None else self.fields.path_m_many(arr[:, 0], arr[:, 1])
        )
        if self._areas:
            path = np.array(path, dtype=np.float64)
            for k, radius in self._areas:
                d = euclid[:, k]
                inside = d <= radius
                half = np.degrees(np.arcsin(np.minimum(radius / np.maximum(d, 1e-300), 1.0)))
                angle[:, k] = np.where(inside, 0.0, np.maximum(angle[:, k] - half, 0.0))
                euclid[:, k] = np.maximum(d - radius, 0.0)
                path[:, k] = (
                    euclid[:, k]
                    if self._straight_paths
                    else np.where(inside, 0.0, np.maximum(path[:, k], 0.0))
                )
                term[:, k] = 180.0 - np.abs(rot[:, 0] - angle[:, k])
        return Observations(angle_deg=angle, path_m=path, euclid_m=euclid, term_deg=term)


def observe_pose(
    x_m: float, y_m: float, yaw_rad: float, goals: Sequence[Goal], fields: GoalFields | None = None
) -> StepObservation:
    """One-off :meth:`Observer.step` (build an :class:`Observer` for repeated use).

    Examples
    --------
    >>> from boir.trial import Goal
    >>> observe_pose(0.0, 0.0, 0.0, [Goal("a", 0.0, 2.0), Goal("b", 3.0, 0.0)]).angle_deg.tolist()
    [90.0, 0.0]
    """
    return Observer(goals, fields).step(x_m, y_m, yaw_rad)


def observe_trajectory(
    poses: npt.ArrayLike, goals: Sequence[Goal], fields: GoalFields | None = None
) -> Observations:
    """One-off :meth:`Observer.trajectory`."""
    return Observer(goals, fields).trajectory(poses)


def make_observer_factory(
    costmap: str = "ros", metric: str = "cost", max_memory_bytes: int | None = None
) -> Callable[[OccupancyGrid, Sequence[Goal]], Callable[[float, float, float], StepObservation]]:
    """``(grid, goals) -> observe``: the observer boir uses on real maps (bags and nodes).

    ``observe(x_m, y_m, yaw_rad)`` gives the :class:`~boir.trial.StepObservation` of a pose,
    with path lengths from the path-length fields of every goal on ``grid``.

    Parameters
    ----------
    costmap : {"ros", "erl"}
        ``costmap_2d`` defaults, or the paper's experiment (:data:`boir.geometry.grid.COSTMAPS`).
    metric : str
        Path metric (``"cost"``, ``"geodesic"``, ``"euclidean"``; see :mod:`boir.geometry.fields`).
    max_memory_bytes : int, optional
        Memory limit of the path-length fields (:func:`boir.geometry.fields.check_field_memory`).
    """
    params = costmap_named(costmap)

    def factory(
        grid: OccupancyGrid, goals: Sequence[Goal]
    ) -> Callable[[float, float, float], StepObservation]:
        fields = GoalFields.build(
            grid, goals, params, metric=metric, max_memory_bytes=max_memory_bytes
        )
        return Observer(goals, fields).step

    return factory
