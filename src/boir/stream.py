"""The streaming recogniser: poses and clicks in, a belief over named goals out.

On a robot nobody hands boir angles and path lengths: it gets a pose stream, a map, a goal set
and operator clicks. :class:`StreamingRecognizer` joins an *observer* (anything that turns a
pose into a :class:`~boir.trial.StepObservation`; normally :class:`boir.geometry.observe.Observer`
built on the map's path-length fields) with any recogniser of :mod:`boir.filters.recognizers`.

* ``update(x_m, y_m, yaw_rad, t_s)`` observes the pose and advances the filter one step;
* ``click(target)`` records an explicit statement of intent — a goal name, or a map point
  that selects the nearest goal within ``click_radius_m`` (4 m, as the authors' node) — which
  takes effect at the next update whatever its stamp (AIRM's window starts there);
* any registered method (:mod:`boir.filters.methods`) with its parameter object
  (:mod:`boir.filters.params`); AIRM's window counts seconds by default (10 s, as the paper states,
  and as in ``evaluate``);
* ``add_goal(goal, t_s)`` and ``remove_goal(name, t_s)`` change the goal set while the operator
  drives: a new goal enters with probability 1/N_new (the others scaled by (N_new − 1)/N_new), a
  removed goal's mass is renormalised over the rest. A new goal's path-length field is solved
  once; on a large map in the background, while updates go on over the other goals, and the
  goal joins at the first update after its field is ready (``Belief.pending_goals`` names the
  goals waiting).

Time must not go backwards: by default that raises :class:`~boir.errors.TrajectoryError`;
with ``on_time_jump="reset"`` (what a ROS node wants when a bag loops or a simulation resets)
the belief is reset and a warning is logged.

Examples
--------
>>> import numpy as np
>>> from boir.trial import Goal, StepObservation
>>> goals = (Goal("a", 5.0, 0.0), Goal("b", 0.0, 5.0))
>>> def straight_line(x_m: float, y_m: float, yaw_rad: float) -> StepObservation:
...     dx = np.array([g.x - x_m for g in goals]); dy = np.array([g.y - y_m for g in goals])
...     bearing = np.degrees(np.arctan2(dy, dx) - yaw_rad)
...     angle = np.abs((bearing + 180.0) % 360.0 - 180.0)
...     dist = np.hypot(dx, dy)
...     return StepObservation(angle_deg=angle, path_m=dist, euclid_m=dist)
>>> stream = StreamingRecognizer(straight_line, goals, method="BOIR")
>>> belief = stream.update(0.0, 0.0, 0.0, 0.0)
>>> stream.most_probable
'a'
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from boir.errors import GoalError, ParameterError, TrajectoryError, short_repr
from boir.filters.methods import get_method, make_recognizer
from boir.filters.params import BOIRParams, MethodParams, TimeBasedParams
from boir.filters.recognizers import (
    FastStepper,
    GoalSetChanger,
    Recognizer,
    ReportsUpdate,
    min_goals_of,
)
from boir.geometry.fields import FieldSolver, FieldStore, GoalFields, PathField
from boir.geometry.grid import CostmapParams, OccupancyGrid
from boir.geometry.observe import Observer, nearest_goal
from boir.trial import (
    MAX_COORDINATE_M,
    MAX_TIME_S,
    FloatArray,
    Floats,
    Goal,
    StepObservation,
    check_step_values,
    finite_real,
)

__all__ = ["Belief", "Observe", "ObserveValues", "StreamingRecognizer"]

_log = logging.getLogger(__name__)

# A yaw beyond this many radians is no heading but a broken value (cos/sin lose all precision).
_MAX_YAW_RAD = 1e6

#: A pose observer: ``(x_m, y_m, yaw_rad) -> StepObservation``.
Observe = Callable[[float, float, float], StepObservation]
#: The same as plain values: ``(x_m, y_m, yaw_rad) -> (angle_deg, path_m, euclid_m, term_deg)``,
#: each a list of floats (or a float64 array, for many goals; see :data:`boir.trial.Floats`).
ObserveValues = Callable[[float, float, float], tuple[Floats, Floats, Floats, Floats]]


@dataclass(frozen=True)
class Belief:
    """A belief over named goals at one instant.

    Attributes
    ----------
    t_s : float
        Time of the update, seconds.
    goal_names : tuple of str
    probabilities : ndarray, shape (N,)
        Sums to 1.
    updated : bool
        False when the step could not use its observation (every goal unreachable) and the
        belief was carried over unchanged.
    pending_goals : tuple of str
        Goals added but not yet in the belief: their path-length fields are being solved.
    """

    t_s: float
    goal_names: tuple[str, ...]
    probabilities: FloatArray

    updated: bool = True
    pending_goals: tuple[str, ...] = ()

    @property
    def most_probable(self) -> str:
        """Name of the most probable goal (the first on ties, Eq. 2)."""
        return self.goal_names[int(np.argmax(self.probabilities))]

    def as_dict(self) -> dict[str, float]:
        """``{goal name: probability}``."""
        return {n: float(p) for n, p in zip(self.goal_names, self.probabilities, strict=True)}


#: The constructor's keywords for single parameters: node names of the methods' fields
#: (:attr:`boir.filters.methods.Method.node_names`), and AIRM's window in steps.
_KEYWORDS = (
    "airm_window_s",
    "airm_window_steps",
    "activated_belief",
    "threshold_belief",
    "rbii1_rate_per_m",
    "ecf_heading_gain",
)


def _build_recognizer(
    method: str | Recognizer,
    params: MethodParams | Mapping[str, object] | None,
    boir: BOIRParams | None,
    timing: TimeBasedParams | None,
    keywords: Mapping[str, float | None],
) -> Recognizer:
    """The recogniser the constructor's arguments describe.

    ``params`` with single fields overridden by ``keywords`` (by their node names,
    ``airm_window_s``, ``rbii1_rate_per_m`` ...). A keyword the method does not take, or a value
    out of range, is refused with the registry's ParameterError, as
    :func:`boir.filters.methods.make_recognizer` refuses it.
    """
    given = {k: v for k, v in keywords.items() if v is not None}
    if not isinstance(method, str):
        extra = [k for k, v in {"params": params, "boir": boir, **given}.items() if v is not None]
        if extra:
            raise ParameterError(
                f"{extra[0]}: only for a method given by name (a ready recogniser has its "
                "parameters)"
            )
        if timing is not None:
            raise ParameterError(
                "timing: only for a method given by name (call use_timing on a recogniser)"
            )
        return method
    spec = get_method(method)
    fields = {s.name for s in spec.params_type.spec()}
    names = {k: v for k, v in spec.node_names.items() if k in _KEYWORDS}
    if "window_steps" in fields:
        names["airm_window_steps"] = "window_steps"
    unknown = [k for k in given if k not in names]
    if unknown:
        expected = (
            f"expected some of {', '.join(names)}"
            if names
            else f"{spec.name} takes its parameters through params= only"
        )
        raise ParameterError(
            f"{spec.name}: unknown parameter {', '.join(map(repr, unknown))}; {expected}"
        )
    values: dict[str, object] = {} if boir is None else dict(boir.to_dict())
    values.update({names[k]: v for k, v in given.items()})
    base = spec.params(params).to_dict()
    if "window_s" in values or "window_steps" in values:
        # A window given in one unit replaces the default in the other.
        base["window_s"] = base["window_steps"] = None
    return make_recognizer(method, {**base, **values}, timing=timing)


class StreamingRecognizer:
    """Intent recognition from a live pose stream.

    Parameters
    ----------
    observe : callable
        ``(x_m, y_m, yaw_rad) -> StepObservation`` for the goals, in their order.
    goals : sequence of Goal
        The goal set, N >= 2, unique names.
    method : str or Recognizer
        A registry name (:func:`boir.filters.methods.method_names`; default ``"BOIR-AIRM"``) or a
        ready recogniser.
    params : parameter object or mapping, optional
        The method's parameters (:mod:`boir.filters.params`; its registry defaults otherwise). The
        keyword arguments below override single fields of it.
    boir : BOIRParams, optional
        Parameters for BOIR / BOIR-AIRM built by name.
    airm_window_s, airm_window_steps : float or int, optional
        AIRM's window T, in seconds (default 10 s, as everywhere) or in steps (give at most
        one).
    activated_belief, threshold_belief : float, optional
        AIRM's λ and tB.
    click_radius_m : float
        A clicked map point selects the nearest goal within this distance (4 m).
    on_time_jump : {"raise", "reset"}
        What a time earlier than the last update does.
    rbii1_rate_per_m, ecf_heading_gain : float
        Parameters of the baselines built by name.
    observe_values : callable, optional
        The same observation as plain lists ``(angle_deg, path_m, euclid_m, term_deg)``
        (:meth:`boir.geometry.observe.Observer.values`): the fast path, used when the recogniser has
        ``step_values`` (every built-in one does).
    timing : TimeBasedParams, optional
        Time-based transitions and evidence for a filtered method built by name.
    """

    def __init__(
        self,
        observe: Observe,
        goals: Sequence[Goal],
        *,
        method: str | Recognizer = "BOIR-AIRM",
        params: MethodParams | Mapping[str, object] | None = None,
        boir: BOIRParams | None = None,
        airm_window_s: float | None = None,
        airm_window_steps: int | None = None,
        activated_belief: float | None = None,
        threshold_belief: float | None = None,
        click_radius_m: float = 4.0,
        on_time_jump: Literal["raise", "reset"] = "raise",
        rbii1_rate_per_m: float | None = None,
        ecf_heading_gain: float | None = None,
        observe_values: ObserveValues | None = None,
        timing: TimeBasedParams | None = None,
    ) -> None:
        self.goals = tuple(goals)
        if len(self.goals) < 2:
            raise GoalError(f"goals: expected at least 2 goals, got {len(self.goals)}")
        names = [g.name for g in self.goals]
        if len(set(names)) != len(names):
            raise GoalError(f"goals: names must be unique, got {names}")
        if not (math.isfinite(click_radius_m) and click_radius_m > 0):
            raise ParameterError(
                f"click_radius_m: expected a positive distance, got {click_radius_m!r}"
            )
        if on_time_jump not in ("raise", "reset"):
            raise ParameterError(f"on_time_jump: expected 'raise' or 'reset', got {on_time_jump!r}")
        self._observe = observe
        # The fast path: an observer that hands out plain lists (boir.geometry.observe.Observer
        # does).
        self._values = observe_values
        self.click_radius_m = float(click_radius_m)
        self.on_time_jump = on_time_jump
        keywords = {
            "airm_window_s": airm_window_s,
            "airm_window_steps": airm_window_steps,
            "activated_belief": activated_belief,
            "threshold_belief": threshold_belief,
            "rbii1_rate_per_m": rbii1_rate_per_m,
            "ecf_heading_gain": ecf_heading_gain,
        }
        self.recognizer = _build_recognizer(method, params, boir, timing, keywords)
        recognizer = self.recognizer
        self._fast_step: Callable[..., Floats] | None = (
            recognizer.step_values if isinstance(recognizer, FastStepper) else None
        )
        self._reports: ReportsUpdate | None = (
            recognizer if isinstance(recognizer, ReportsUpdate) else None
        )
        self._names = tuple(g.name for g in self.goals)
        # What changing the goal set needs: the Observer behind ``observe`` (if it is one) and,
        # for maps, the solver and the fields per goal name (set by from_map).
        owner = getattr(observe, "__self__", None)
        self._observer: Observer | None = owner if isinstance(owner, Observer) else None
        self._solver: FieldSolver | None = None
        self._path_fields: dict[str, PathField] = {}
        self._executor: ThreadPoolExecutor | None = None
        self._pending: list[tuple[Goal, Future[PathField]]] = []
        #: Maps with more cells than this solve an added goal's field in the background.
        self.background_cells = 250_000
        self.reset()

    @classmethod
    def from_map(
        cls,
        grid: OccupancyGrid,
        goals: Sequence[Goal],
        *,
        costmap: CostmapParams | None = None,
        metric: str = "cost",
        cache: FieldStore | None = None,
        max_field_memory_bytes: int | None = None,
        **options: Any,
    ) -> StreamingRecognizer:
        """Build from an occupancy map: solve one path-length field per goal, once.

        Parameters
        ----------
        grid : OccupancyGrid
            The map (see :func:`boir.io.mapfile.read_map` for map_server files).
        goals : sequence of Goal
            In the map frame; a goal inside the inflated zone is snapped to the nearest
            traversable cell (with a warning), one in an obstacle is a GoalError.
        costmap : CostmapParams, optional
            Inflation and planner costs, with ROS's names (ROS's defaults otherwise).
        metric : {"cost", "geodesic", "euclidean"}
            Which path length the fields hold (the planner's cost-aware length by default).
        cache : FieldStore, optional
            Keep solved fields between runs, keyed by map, goal and parameters
            (:class:`boir.io.fieldcache.FieldCache` for a folder).
        max_field_memory_bytes : int, optional
            Refuse a map whose fields would need more memory than this (MapError), estimated
            before anything is allocated (:func:`boir.geometry.fields.check_field_memory`).
        **options
            Passed to the constructor (``method``, ``airm_window_s``, ``click_radius_m`` ...).
        """
        if len(goals) < 2:
            raise GoalError(f"goals: expected at least 2 goals, got {len(goals)}")
        if not isinstance(grid, OccupancyGrid):
            raise ParameterError(f"grid: expected an OccupancyGrid, got {type(grid).__name__}")
        # The method and its parameters are checked before any field is solved.
        options["method"] = _build_recognizer(
            options.get("method", "BOIR-AIRM"),
            options.pop("params", None),
            options.pop("boir", None),
            options.pop("timing", None),
            {k: options.pop(k) for k in _KEYWORDS if k in options},
        )
        solver = FieldSolver(
            grid, costmap, metric=metric, cache=cache, max_memory_bytes=max_field_memory_bytes
        )
        path_fields = solver.solve_all(goals)
        observer = Observer(goals, GoalFields(path_fields))
        stream = cls(observer.step, goals, observe_values=observer.values, **options)
        stream._solver = solver
        stream._path_fields = {f.goal.name: f for f in path_fields}
        return stream

    @property
    def goal_names(self) -> tuple[str, ...]:
        """Goal names, in index order."""
        return self._names

    @property
    def method(self) -> str:
        """The recogniser's registry name."""
        return self.recognizer.name

    def reset(self) -> None:
        """Back to the uniform prior; forget clicks and the clock."""
        self.recognizer.reset(len(self.goals))
        self._pending_click: int | None = None
        self._last_t: float | None = None
        self._last_values: tuple[Floats, ...] | None = None
        self._last_observation: StepObservation | None = None
        self._belief = Belief(
            t_s=math.nan,
            goal_names=self.goal_names,
            probabilities=np.exp(self.recognizer.log_belief),
            pending_goals=self.pending_goals,
        )

    @property
    def last_observation(self) -> StepObservation | None:
        """What the latest update observed (None before the first)."""
        if self._last_observation is None and self._last_values is not None:
            angle, path, euclid, term = self._last_values
            self._last_observation = StepObservation(
                angle_deg=np.array(angle),
                path_m=np.array(path),
                euclid_m=np.array(euclid),
                term_deg=np.array(term),
            )
        return self._last_observation

    @property
    def belief(self) -> Belief:
        """The latest belief (uniform before the first update)."""
        return self._belief

    @property
    def most_probable(self) -> str:
        """Name of the currently most probable goal."""
        return self._belief.most_probable

    def _check_time(self, t_s: float) -> float:
        t = finite_real(t_s, "time t_s", error=TrajectoryError, limit=MAX_TIME_S)
        if self._last_t is not None and t < self._last_t:
            if self.on_time_jump == "raise":
                raise TrajectoryError(
                    f"time t_s={t} is earlier than the last update "
                    f"({self._last_t}); time must not go backwards"
                )
            _log.warning("time went back from %.3f s to %.3f s: belief reset", self._last_t, t)
            self.reset()
        return t

    def update(self, x_m: float, y_m: float, yaw_rad: float, t_s: float) -> Belief:
        """Observe the pose at time ``t_s`` and return the posterior over the goals."""
        # Every argument a finite real number of sane magnitude: huge ints, numpy
        # scalars near the float limit and strings are refused here, not deep in the geometry.
        # The common case (Python floats in range, time not going back) is decided by one
        # expression; the bounds are finite, so they also refuse NaN and the infinities.
        # Anything else takes finite_real's full checks and messages.
        last = self._last_t
        if (
            type(x_m) is float
            and type(y_m) is float
            and type(yaw_rad) is float
            and type(t_s) is float
            and -MAX_COORDINATE_M <= x_m <= MAX_COORDINATE_M
            and -MAX_COORDINATE_M <= y_m <= MAX_COORDINATE_M
            and -_MAX_YAW_RAD <= yaw_rad <= _MAX_YAW_RAD
            and -MAX_TIME_S <= t_s <= MAX_TIME_S
            and (last is None or t_s >= last)
        ):
            t = t_s
        else:
            x_m = finite_real(x_m, "pose x_m", error=TrajectoryError, limit=MAX_COORDINATE_M)
            y_m = finite_real(y_m, "pose y_m", error=TrajectoryError, limit=MAX_COORDINATE_M)
            yaw_rad = finite_real(
                yaw_rad, "pose yaw_rad", error=TrajectoryError, limit=_MAX_YAW_RAD
            )
            t = self._check_time(t_s)
        pending: tuple[str, ...] = ()
        if self._pending:  # goals whose fields were solving; none in the usual case
            self._include_ready()
            pending = self.pending_goals
        click = self._pending_click
        self._pending_click = None
        fast = self._fast_step
        observe_values = self._values
        if fast is not None and observe_values is not None:
            # Plain lists from the observer straight into the filter kernel: no arrays in
            # between (this keeps an update in the tens of microseconds).
            values = observe_values(x_m, y_m, yaw_rad)
            check_step_values(*values)  # StepObservation's rules and messages, on plain floats
            # one ufunc call on the kernel's list (or array), converted to float64 on the way
            probabilities = np.exp(fast(*values, click=click, time_s=t), dtype=np.float64)
            self._last_values = values
            self._last_observation = None
        else:
            observation = self._observe(x_m, y_m, yaw_rad)
            probabilities = self.recognizer.step(observation, click=click, time_s=t)
            self._last_values = None
            self._last_observation = observation
        reports = self._reports
        updated = reports is None or bool(reports.last_step_updated)
        if not updated:
            _log.warning(
                "t=%.3f s: every goal is unreachable from (%.2f, %.2f); belief kept", t, x_m, y_m
            )
        self._last_t = t
        # positional: t_s, goal_names, probabilities, updated, pending_goals
        belief = self._belief = Belief(t, self._names, probabilities, updated, pending)
        return belief

    def select_goal(self, target: str | tuple[float, float]) -> int | None:
        """The goal index a click on ``target`` selects, or None if no goal is near enough."""
        if isinstance(target, str):
            try:
                return self.goal_names.index(target)
            except ValueError:
                raise GoalError(
                    f"click on goal {short_repr(target)}: no such goal; expected one of "
                    f"{', '.join(self.goal_names)}"
                ) from None
        try:
            length = len(target)
        except TypeError:
            length = -1
        if length != 2:
            raise GoalError(
                f"click target {short_repr(target)}: expected a goal name or a map point (x_m, y_m)"
            )
        x = finite_real(target[0], "click point x_m", error=TrajectoryError, limit=MAX_COORDINATE_M)
        y = finite_real(target[1], "click point y_m", error=TrajectoryError, limit=MAX_COORDINATE_M)
        return nearest_goal(self.goals, x, y, self.click_radius_m)

    def click(self, target: str | tuple[float, float], t_s: float | None = None) -> str | None:
        """Record an operator click; it takes effect at the next :meth:`update`.

        ``target`` is a goal name or a map point ``(x_m, y_m)``. A point farther than
        ``click_radius_m`` from every goal selects nothing: it is logged and ignored, and
        None is returned. Otherwise returns the selected goal's name.

        ``t_s``, if given, must be finite, but it does not order the click against the poses:
        the click applies at the next update whatever its stamp. On a robot the click's stamp
        comes from another clock (RViz's "now") than the poses' (AMCL's laser scans), often a
        little ahead of them; ordering by it would lose the click.
        """
        if t_s is not None:
            finite_real(t_s, "click time t_s", error=TrajectoryError, limit=MAX_TIME_S)
        goal = self.select_goal(target)
        if goal is None:
            _log.warning(
                "click at %s is more than %.1f m from every goal: ignored",
                target,
                self.click_radius_m,
            )
            return None
        self._pending_click = goal
        return self.goal_names[goal]

    # -- goal sets that change -----------------------------------------------------------------

    @property
    def pending_goals(self) -> tuple[str, ...]:
        """Goals added whose fields are still being solved (not yet in the belief)."""
        return tuple(g.name for g, _ in getattr(self, "_pending", ()))

    def _min_goals(self) -> int:
        return min_goals_of(self.recognizer)

    def _check_new_goal(self, goal: Goal) -> None:
        if not isinstance(goal, Goal):
            raise GoalError(f"add_goal: expected a Goal, got {type(goal).__name__}")
        if goal.name in self.goal_names or goal.name in self.pending_goals:
            raise GoalError(f"add_goal: a goal named {goal.name!r} is already in the set")
        if not isinstance(self.recognizer, GoalSetChanger):
            raise GoalError(f"add_goal: recogniser {self.method} cannot change its goal set")

    def add_goal(
        self,
        goal: Goal,
        t_s: float,
        *,
        observe: Observe | None = None,
        observe_values: ObserveValues | None = None,
        background: bool | None = None,
    ) -> Belief:
        """A goal joins the set at time ``t_s``; returns the belief with it (or with it pending).

        The new goal enters with probability ``1/N_new`` and the others are scaled by
        ``(N_new - 1)/N_new``. On a stream built by :meth:`from_map` its field is solved once;
        in the background when the map has more than :attr:`background_cells` cells (or when
        ``background=True``): updates then go on over the other goals and the goal joins at the
        first update after its field is ready, with ``1/N_new`` at that moment.

        Parameters
        ----------
        goal : Goal
            A name not in the set.
        t_s : float
            Time of the change, seconds (must not go back).
        observe, observe_values : callable, optional
            For a stream with its own observer callable (not an :class:`Observer`): the
            observer of the new goal set, the new goal last.
        background : bool, optional
            Solve the field in a background thread (default: by map size).
        """
        self._check_new_goal(goal)
        t = self._check_time(t_s)
        if observe is not None:
            self._include(goal, None, observe, observe_values, t)
        elif self._observer is None:
            raise GoalError(
                f"add_goal {goal.name!r}: this stream's observer is a custom callable; pass "
                "observe= (and observe_values=) for the new goal set"
            )
        elif self._observer.fields is None or self._solver is None:
            if self._observer.fields is not None:
                raise GoalError(
                    f"add_goal {goal.name!r}: the stream's fields were built outside from_map; "
                    "pass observe= for the new goal set"
                )
            self._include(goal, None, None, None, t)
        else:
            solver = self._solver
            solver.snap_goal(goal)  # a goal off the map or in an obstacle fails here, now
            if background is None:
                background = solver.grid.rows * solver.grid.cols > self.background_cells
            if background:
                if self._executor is None:
                    self._executor = ThreadPoolExecutor(max_workers=1)
                self._pending.append((goal, self._executor.submit(solver.solve, goal)))
                self._belief = self._changed_belief(t)
            else:
                self._include(goal, solver.solve(goal), None, None, t)
        self._last_t = t
        return self._belief

    def wait_for_goals(self, timeout_s: float | None = None) -> None:
        """Block until every pending goal's field is solved; they join at the next update."""
        for _, future in list(self._pending):
            future.exception(timeout=timeout_s)

    def _include_ready(self) -> None:
        for goal, future in list(self._pending):
            if not future.done():
                continue
            self._pending.remove((goal, future))
            error = future.exception()
            if error is not None:
                _log.error(
                    "goal %r: its field could not be solved (%s); not added", goal.name, error
                )
                continue
            self._include(goal, future.result(), None, None, self._belief.t_s)

    def _include(
        self,
        goal: Goal,
        field: PathField | None,
        observe: Observe | None,
        observe_values: ObserveValues | None,
        t: float,
    ) -> None:
        goals = (*self.goals, goal)
        if observe is None:
            assert self._observer is not None
            fields = None
            if field is not None:
                self._path_fields[goal.name] = field
                fields = GoalFields([self._path_fields[g.name] for g in goals])
            observer = Observer(goals, fields)
            self._observer = observer
            observe, observe_values = observer.step, observer.values
        else:
            self._observer = None
        recognizer = self.recognizer
        assert isinstance(recognizer, GoalSetChanger)  # checked in _check_new_goal
        recognizer.add_goal()
        self._set_goals(goals, observe, observe_values)
        self._belief = self._changed_belief(t)

    def remove_goal(
        self,
        name: str,
        t_s: float,
        *,
        observe: Observe | None = None,
        observe_values: ObserveValues | None = None,
    ) -> Belief:
        """Goal ``name`` leaves the set at ``t_s``; its mass is renormalised over the rest.

        A goal still pending is simply dropped. At least two goals must remain (the built-in
        recognisers need two). A stream with a custom observer callable passes the observer of
        the remaining goals as ``observe`` (and ``observe_values``).
        """
        t = self._check_time(t_s)
        for goal, future in list(self._pending):
            if goal.name == name:
                future.cancel()
                self._pending.remove((goal, future))
                self._belief = self._changed_belief(t)
                self._last_t = t
                return self._belief
        if name not in self.goal_names:
            raise GoalError(
                f"remove_goal: no goal named {name!r}; goals are {', '.join(self.goal_names)}"
            )
        if len(self.goals) - 1 < self._min_goals():
            raise GoalError(
                f"remove_goal {name!r}: {self.method} needs at least {self._min_goals()} goals; "
                f"{len(self.goals)} are in the set"
            )
        recognizer = self.recognizer
        if not isinstance(recognizer, GoalSetChanger):
            raise GoalError(f"remove_goal: recogniser {self.method} cannot change its goal set")
        index = self.goal_names.index(name)
        goals = tuple(g for g in self.goals if g.name != name)
        if observe is None:
            if self._observer is None:
                raise GoalError(
                    f"remove_goal {name!r}: this stream's observer is a custom callable; pass "
                    "observe= (and observe_values=) for the remaining goals"
                )
            fields = None
            if self._observer.fields is not None:
                if not all(g.name in self._path_fields for g in goals):
                    raise GoalError(
                        f"remove_goal {name!r}: the stream's fields were built outside "
                        "from_map; pass observe= for the remaining goals"
                    )
                self._path_fields.pop(name, None)
                fields = GoalFields([self._path_fields[g.name] for g in goals])
            observer = Observer(goals, fields)
            self._observer = observer
            observe, observe_values = observer.step, observer.values
        recognizer.remove_goal(index)
        if self._pending_click is not None:
            if self._pending_click == index:
                self._pending_click = None
            elif self._pending_click > index:
                self._pending_click -= 1
        self._set_goals(goals, observe, observe_values)
        self._belief = self._changed_belief(t)
        self._last_t = t
        return self._belief

    def _set_goals(
        self, goals: tuple[Goal, ...], observe: Observe, observe_values: ObserveValues | None
    ) -> None:
        self.goals = goals
        self._names = tuple(g.name for g in goals)
        self._observe = observe
        self._values = observe_values
        self._last_values = None
        self._last_observation = None

    def _changed_belief(self, t: float) -> Belief:
        return Belief(
            t_s=t,
            goal_names=self.goal_names,
            probabilities=np.exp(self.recognizer.log_belief),
            updated=False,
            pending_goals=self.pending_goals,
        )

    def close(self) -> None:
        """Stop the background solver thread, if one was started (pending goals are dropped)."""
        if self._executor is not None:
            for _, future in self._pending:
                future.cancel()
            self._pending.clear()
            self._executor.shutdown(wait=True)
            self._executor = None
