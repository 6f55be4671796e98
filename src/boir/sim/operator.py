"""A simulated operator teleoperating a differential-drive robot towards intended goals.

The operator follows the route the planner finds optimal (:mod:`boir.geometry.fields`): the path
traced cell by cell down the current goal's path-length field. Like a driver looking a little ahead,
the operator steers towards a look-ahead point on that path — the farthest one, up to
``lookahead_m`` along it, that the robot can drive to in a straight line without touching a
cell the planner considers lethal — so corners are rounded inside free space, never cut. The
way people drive with a joypad is on top: a cruise speed that drifts, heading noise, pauses,
turning on the spot when the route is behind, now and then a hesitation towards another goal.
A bump (a motion into a lethal cell is not made) makes the operator turn on the spot towards the
look-ahead point and drive carefully for a moment; a robot that makes no progress along the
route for ``stuck_s`` does the same. The intent changes as the arena's :class:`IntentScript` says:
when a goal is reached, or (scenario 1) part of the way to the first goal. With AIRM the operator
clicks the new goal on the map — not always, a little off the goal and a little late — and the
click selects the nearest goal within ``click_radius_m``, as the authors' node did.

Poses are sampled every ``period_s`` (0.6 s, like the recordings) and turned into observations
(angle, path length, distance, ECF's term) by the same geometry boir uses on real data.

Randomness comes only from the :class:`numpy.random.Generator` passed in, so a seed reproduces
the trials bit for bit. The robot never enters a cell the planner considers lethal (an obstacle
or within the inscribed radius of one), not even between two samples: every motion is checked
cell by cell along its segment, and one that would is not made.

Examples
--------
>>> import numpy as np
>>> from boir.sim.arenas import builtin_arena
>>> sim = Simulator(builtin_arena("1"))
>>> trial = sim.run(np.random.default_rng(7), trial=1)
>>> trial.truth_sequence, len(trial.change_steps), trial.poses.shape[1]
((1, 0), 1, 3)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from boir.errors import GoalError, ParameterError, TrajectoryError
from boir.geometry.fields import FieldSolver, FieldStore, GoalFields, PathField, check_field_memory
from boir.geometry.observe import Observer, nearest_goal
from boir.sim.arenas import Arena, check_start
from boir.sim.goal_events import GoalEventPlan, GoalEventSpec
from boir.sim.routes import RouteFollower, RouteStore
from boir.trial import Click, FloatArray, GoalEvent, Observations, Trial, goal_presence

__all__ = ["OperatorParams", "SimulatedEvent", "Simulator", "simulate_trials"]

_PROGRESS_M = 0.1  # getting this much closer along the route counts as progress
_CAREFUL_TURN_DEG = 20.0  # while driving carefully, larger heading errors are turned on the spot
_CAREFUL_SPEED = 0.6  # speed factor while driving carefully


@dataclass(frozen=True)
class OperatorParams:
    """How the simulated operator drives and clicks. Every field carries its unit in its name.

    Attributes
    ----------
    period_s : float
        Sampling period of the recorded steps (0.6 s, like the recordings).
    period_jitter_s : float
        Each sample comes up to this much earlier or later (uniform), as ROS timing does.
    control_period_s : float
        How often the operator moves the joystick; also the integration step.
    speed_mps : float
        Mean cruise speed over operators (the recordings: about 0.5 m/s).
    operator_speed_sd_mps : float
        Standard deviation of one operator's cruise speed around ``speed_mps`` (drawn per trial).
    speed_noise_mps : float
        Standard deviation of the slow speed fluctuation within a trial.
    speed_tau_s : float
        Correlation time of the speed fluctuation.
    max_turn_rate_radps : float
        Largest turn rate of the robot.
    heading_gain_per_s : float
        Turn rate per radian of heading error (a proportional steering operator).
    heading_noise_deg : float
        Standard deviation of the operator's slowly varying heading error.
    heading_noise_tau_s : float
        Correlation time of that heading error.
    turn_in_place_deg : float
        Heading errors larger than this make the operator stop and turn on the spot.
    lookahead_m : float
        How far along the route the operator looks: the steering aims at the farthest point of
        the route within about this distance that can be reached in a straight line through
        free space.
    careful_s : float
        After a bump or when stuck, the operator drives carefully this long: no heading noise,
        slower, heading errors above 20° turned on the spot.
    stuck_s : float
        Driving this long (pauses and hesitations aside) without getting 0.1 m closer to the
        goal along the route counts as stuck: the operator turns on the spot towards the
        route and drives carefully.
    pause_rate_per_s : float
        Rate of spontaneous pauses (looking at the camera picture).
    pause_s : (float, float)
        Range of pause durations (uniform).
    hesitation_rate_per_s : float
        Rate of hesitations: heading for a goal that is not the intended one for a moment.
    hesitation_s : (float, float)
        Range of hesitation durations (uniform).
    goal_radius_m : float
        A goal is reached within this distance.
    dwell_s : (float, float)
        Range of the stop at a reached goal before driving on (inspecting it).
    start_delay_s : (float, float)
        Range of the time before the robot starts moving.
    start_noise_m, start_noise_deg : float
        Standard deviation of the start position and heading around the arena's start pose.
    click_probability : float
        Probability that the operator clicks (AIRM) at the start and at each intent change, in
        arenas whose script uses clicks.
    click_delay_s : (float, float)
        Range of the click's delay after an intent change (uniform); the start click is at 0.
    click_noise_m : float
        Standard deviation of the clicked point around the goal, per axis.
    click_radius_m : float
        A click selects the nearest goal within this distance (4 m, as the authors' node), or
        nothing.
    max_duration_s : float
        A trial that has not reached its last goal by then raises TrajectoryError.
    turn_to_new_goal_probability : float
        With goal events (:mod:`boir.sim.goal_events`): the probability that the operator turns
        to a goal that has just appeared (0.8).

    Examples
    --------
    >>> OperatorParams().period_s
    0.6
    >>> OperatorParams(speed_mps=-1.0)
    Traceback (most recent call last):
    ...
    boir.errors.ParameterError: operator parameter speed_mps: expected a number > 0, got -1.0
    """

    period_s: float = 0.6
    period_jitter_s: float = 0.04
    control_period_s: float = 0.1
    speed_mps: float = 0.5
    operator_speed_sd_mps: float = 0.05
    speed_noise_mps: float = 0.08
    speed_tau_s: float = 3.0
    max_turn_rate_radps: float = 0.9
    heading_gain_per_s: float = 1.6
    heading_noise_deg: float = 10.0
    heading_noise_tau_s: float = 2.0
    turn_in_place_deg: float = 55.0
    lookahead_m: float = 1.0
    careful_s: float = 2.0
    stuck_s: float = 5.0
    pause_rate_per_s: float = 0.02
    pause_s: tuple[float, float] = (0.6, 2.0)
    hesitation_rate_per_s: float = 0.01
    hesitation_s: tuple[float, float] = (1.0, 2.5)
    goal_radius_m: float = 0.6
    dwell_s: tuple[float, float] = (0.3, 1.2)
    start_delay_s: tuple[float, float] = (0.3, 1.2)
    start_noise_m: float = 0.1
    start_noise_deg: float = 3.0
    click_probability: float = 0.9
    click_delay_s: tuple[float, float] = (0.0, 1.2)
    click_noise_m: float = 0.4
    click_radius_m: float = 4.0
    max_duration_s: float = 900.0
    turn_to_new_goal_probability: float = 0.8

    def __post_init__(self) -> None:
        positive = (
            "period_s",
            "control_period_s",
            "speed_mps",
            "speed_tau_s",
            "max_turn_rate_radps",
            "heading_gain_per_s",
            "heading_noise_tau_s",
            "lookahead_m",
            "stuck_s",
            "goal_radius_m",
            "click_radius_m",
            "max_duration_s",
        )
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, tuple):
                if (
                    len(value) != 2
                    or not all(_is_number(v) for v in value)
                    or not 0 <= value[0] <= value[1]
                ):
                    raise ParameterError(
                        f"operator parameter {f.name}: expected a range "
                        f"(lo, hi) with 0 <= lo <= hi, got {value!r}"
                    )
                continue
            if not _is_number(value):
                raise ParameterError(
                    f"operator parameter {f.name}: expected a finite number, got {value!r}"
                )
            if f.name in positive and value <= 0:
                raise ParameterError(
                    f"operator parameter {f.name}: expected a number > 0, got {value!r}"
                )
            if value < 0:
                raise ParameterError(
                    f"operator parameter {f.name}: expected a number >= 0, got {value!r}"
                )
        if self.turn_to_new_goal_probability > 1:
            raise ParameterError(
                f"operator parameter turn_to_new_goal_probability: expected 0..1, got "
                f"{self.turn_to_new_goal_probability!r}"
            )
        if self.click_probability > 1:
            raise ParameterError(
                f"operator parameter click_probability: expected 0..1, got "
                f"{self.click_probability!r}"
            )
        if self.period_jitter_s >= self.period_s / 2:
            raise ParameterError(
                f"operator parameter period_jitter_s: must be below half the "
                f"period ({self.period_s / 2} s), got {self.period_jitter_s}"
            )
        if not 0 < self.turn_in_place_deg <= 180:
            raise ParameterError(
                f"operator parameter turn_in_place_deg: expected 0 < value "
                f"<= 180, got {self.turn_in_place_deg!r}"
            )


def _is_number(value: object) -> bool:
    return not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)


class SimulatedEvent(NamedTuple):
    """Something that happened during a simulated trial (for reports and trial files).

    ``kind`` is ``"change"`` (intent changes to ``goal``), ``"click"`` (the operator clicked
    at ``(x_m, y_m)``; ``goal`` is the goal the click selected, -1 for none) or ``"reached"``.
    """

    step: int
    t_s: float
    kind: str
    goal: int
    x_m: float
    y_m: float


class _State:
    """Mutable state of one simulated drive (kept together so helper methods stay small)."""

    def __init__(self, x: float, y: float, yaw: float) -> None:
        self.x = x
        self.y = y
        self.yaw = yaw
        self.t = 0.0
        self.speed_dev = 0.0
        self.heading_dev = 0.0
        self.pause_until = 0.0
        self.hesitate_until = 0.0
        self.hesitate_goal = -1
        self.careful_until = 0.0  # driving carefully (after a bump or when stuck) until then
        self.best_length_m = math.inf  # shortest route length to the goal so far in this stage
        self.progress_t = 0.0  # when the route length last dropped by _PROGRESS_M


class Simulator:
    """Simulates trials in one arena; the path-length fields are solved once, here.

    Parameters
    ----------
    arena : Arena
    params : OperatorParams, optional
    max_field_memory_bytes : int, optional
        Memory limit of the path-length fields (:func:`boir.geometry.fields.check_field_memory`).
    cache : FieldStore, optional
        Where solved fields are kept between runs (e.g. :class:`boir.io.fieldcache.FieldCache`
        for a folder): a second simulator of the same arena loads the fields instead of
        solving them.

    Raises
    ------
    GoalError
        A goal is off the map, in an obstacle, or cannot be reached from the start.
    MapError
        The map's path-length fields would need more memory than the limit.
    ParameterError
        The start pose is in an obstacle.
    """

    def __init__(
        self,
        arena: Arena,
        params: OperatorParams | None = None,
        *,
        max_field_memory_bytes: int | None = None,
        cache: FieldStore | None = None,
    ) -> None:
        self.arena = arena
        self.params = params if params is not None else OperatorParams()
        # the memory estimate first: check_start already inflates the whole map
        check_field_memory(arena.grid, len(arena.goals), max_memory_bytes=max_field_memory_bytes)
        check_start(arena.grid, arena.start, arena.costmap)
        solver = FieldSolver(
            arena.grid, arena.costmap, max_memory_bytes=max_field_memory_bytes, cache=cache
        )
        self.path_fields: tuple[PathField, ...] = tuple(solver.solve(g) for g in arena.goals)
        self.goal_fields = GoalFields(self.path_fields)
        self._observer = Observer(arena.goals, self.goal_fields)
        self.free = solver.traversable
        self.routes = RouteFollower(
            self.free,
            self.path_fields,
            self.goal_fields.sources_m,
            self.params.lookahead_m,
            store=cache if isinstance(cache, RouteStore) else None,  # the tables beside the fields
        )
        start_lengths = self.goal_fields.path_m(arena.start.x_m, arena.start.y_m)
        for goal, length in zip(arena.goals, start_lengths, strict=True):
            if not math.isfinite(length):
                raise GoalError(
                    f"scenario {arena.name}: goal {goal.name!r} at ({goal.x:g}, "
                    f"{goal.y:g}) cannot be reached from the start pose "
                    f"({arena.start.x_m:g}, {arena.start.y_m:g})"
                )

    def is_free(self, x_m: float, y_m: float) -> bool:
        """Whether the robot may stand at ``(x_m, y_m)`` (a planner-traversable cell)."""
        return self.routes.is_free(x_m, y_m)

    # -- the drive ---------------------------------------------------------------------------
    def run(
        self,
        rng: np.random.Generator,
        trial: int = 1,
        goal_events: Sequence[GoalEventSpec] = (),
    ) -> Trial:
        """Simulate one trial with randomness from ``rng``; returns it with poses filled.

        ``goal_events`` make goals appear and disappear (:mod:`boir.sim.goal_events`); by
        default the arena's own (``Arena.goal_events``).
        """
        result, _ = self.run_with_events(rng, trial, goal_events)
        return result

    def run_with_events(
        self,
        rng: np.random.Generator,
        trial: int = 1,
        goal_events: Sequence[GoalEventSpec] = (),
    ) -> tuple[Trial, list[SimulatedEvent]]:
        """As :meth:`run`, plus the events (changes, clicks with their map points, arrivals)."""
        p = self.params
        drive = _Drive(self, rng, trial, goal_events)
        while True:
            drive.check_duration()
            if drive.state.t >= drive.next_sample - 1e-9:
                drive.sample()
            drive.apply_goal_events()
            if drive.steps_in_stage >= 1 and drive.update_intent():
                break
            # Integrate exactly up to the next sample time, so samples are not quantised to
            # the control period.
            dt = min(p.control_period_s, max(drive.next_sample - drive.state.t, 1e-6))
            self._control_step(drive.state, drive.goal, drive.n_goals, drive.cruise_mps, dt, rng)
        return drive.result(), drive.events

    def _control_step(
        self,
        state: _State,
        goal: int,
        n_goals: int,
        cruise_mps: float,
        dt: float,
        rng: np.random.Generator,
    ) -> None:
        """``dt`` seconds of driving: the operator's joystick command, then the robot moves."""
        p = self.params
        # Slowly varying operator errors (Ornstein-Uhlenbeck, exact discretisation).
        # (standard_normal() and random() are the numbers normal() and uniform() give, at a
        # fraction of the cost of a call.)
        a_speed = math.exp(-dt / p.speed_tau_s)
        state.speed_dev = (
            a_speed * state.speed_dev
            + p.speed_noise_mps * math.sqrt(1 - a_speed**2) * rng.standard_normal()
        )
        a_head = math.exp(-dt / p.heading_noise_tau_s)
        state.heading_dev = (
            a_head * state.heading_dev
            + math.radians(p.heading_noise_deg) * math.sqrt(1 - a_head**2) * rng.standard_normal()
        )
        # Every draw below happens at every step, used or not, so the stream of random numbers
        # does not depend on the branch taken (the same seed gives the same trials).
        u_pause, u_hesitate = rng.random(), rng.random()
        pause_len = rng.uniform(*p.pause_s)
        hesitate_len = rng.uniform(*p.hesitation_s)
        hesitate_pick = int(rng.integers(0, max(n_goals - 1, 1)))

        moving = state.t >= state.pause_until
        if moving and u_pause < p.pause_rate_per_s * dt:
            state.pause_until = state.t + pause_len
            moving = False
        if (
            moving
            and state.t >= state.hesitate_until
            and n_goals > 1
            and u_hesitate < p.hesitation_rate_per_s * dt
        ):
            state.hesitate_until = state.t + hesitate_len
            state.hesitate_goal = hesitate_pick if hesitate_pick < goal else hesitate_pick + 1
        target = state.hesitate_goal if state.t < state.hesitate_until else goal

        # Stuck: driving towards the goal without getting closer along the route. Pauses and
        # hesitations do not count.
        if moving and target == goal:
            length = self.routes.route_length(goal, state.x, state.y)
            if length <= state.best_length_m - _PROGRESS_M:
                state.best_length_m = length
                state.progress_t = state.t
            elif state.t - state.progress_t > p.stuck_s:
                state.best_length_m = length
                state.progress_t = state.t
                state.careful_until = state.t + p.careful_s
        else:
            state.progress_t = state.t
        careful = state.t < state.careful_until

        v = 0.0
        omega = 0.0
        route = 0.0
        if moving:
            route = self.routes.direction(target, state.x, state.y)
            desired = route if careful else route + state.heading_dev
            error = _wrap(desired - state.yaw)
            turn_on_spot = math.radians(_CAREFUL_TURN_DEG if careful else p.turn_in_place_deg)
            if abs(error) > turn_on_spot:
                omega = math.copysign(p.max_turn_rate_radps, error)
            else:
                omega = max(
                    -p.max_turn_rate_radps, min(p.max_turn_rate_radps, p.heading_gain_per_s * error)
                )
                speed = min(1.6 * cruise_mps, max(0.3 * cruise_mps, cruise_mps + state.speed_dev))
                # Slower while the heading is off, when driving carefully and when arriving, as
                # drivers do.
                speed *= max(0.2, math.cos(error))
                if careful:
                    speed *= _CAREFUL_SPEED
                speed = min(speed, 0.3 + 0.6 * self.routes.distance_to(goal, state.x, state.y))
                v = speed
        # Integrate the unicycle; a translation that would touch a lethal cell anywhere along
        # its segment is not made: the robot bumps, and the operator turns on the spot to face
        # the look-ahead point (in sight by construction) and drives on carefully.
        yaw_mid = state.yaw + 0.5 * omega * dt
        nx = state.x + v * dt * math.cos(yaw_mid)
        ny = state.y + v * dt * math.sin(yaw_mid)
        if v > 0.0 and self.routes.clear(state.x, state.y, nx, ny):
            state.x, state.y = nx, ny
        elif v > 0.0:
            turn = _wrap(route - state.yaw)
            omega = max(-p.max_turn_rate_radps, min(p.max_turn_rate_radps, turn / dt))
            state.careful_until = max(state.careful_until, state.t + p.careful_s)
        state.yaw = _wrap(state.yaw + omega * dt)
        state.t += dt

    # -- observations ------------------------------------------------------------------------
    def observe(self, poses: FloatArray) -> Observations:
        """Observations (angle, path length, distance, ECF term) of poses ``(T, 3)``."""
        return self._observer.trajectory(poses)


class _Drive:
    """One simulated trial in progress: start, samples, clicks, intent changes and the result.

    The random numbers are drawn in a fixed order (start, then per loop sample jitter, intent,
    control), so a seed gives the same trial bit for bit.
    """

    def __init__(
        self,
        sim: Simulator,
        rng: np.random.Generator,
        trial: int,
        goal_events: Sequence[GoalEventSpec] = (),
    ) -> None:
        self.sim = sim
        self.rng = rng
        self.trial = trial
        self.p = p = sim.params
        arena = self.arena = sim.arena
        self.n_goals = len(arena.goals)
        drawn, self.switch_progress = arena.script.draw(arena.goal_names, rng)
        scheduled = tuple(goal_events) or arena.goal_events
        self.plan = (
            GoalEventPlan(arena.goal_names, scheduled, p.turn_to_new_goal_probability)
            if scheduled
            else None
        )
        self.order = list(drawn) if self.plan is None else self.plan.initial_order(drawn)
        self.forced = False  # a goal event makes the operator change goal
        start = arena.start
        x, y = start.x_m, start.y_m
        for _ in range(20):  # a start nudged into a wall is drawn again
            cx = start.x_m + rng.normal(0.0, p.start_noise_m)
            cy = start.y_m + rng.normal(0.0, p.start_noise_m)
            if sim.routes.is_free(cx, cy):
                x, y = cx, cy
                break
        yaw = start.yaw_rad + math.radians(rng.normal(0.0, p.start_noise_deg))
        self.state = _State(x, y, yaw)
        self.cruise_mps = max(
            0.2 * p.speed_mps, p.speed_mps + rng.normal(0.0, p.operator_speed_sd_mps)
        )
        self.state.pause_until = float(rng.uniform(*p.start_delay_s))
        self.sample_times: list[float] = []
        self.poses: list[tuple[float, float, float]] = []
        self.events: list[SimulatedEvent] = []
        self.change_steps: list[int] = []
        self.pending_clicks: list[tuple[float, float, float, int]] = []  # t, x, y, goal selected
        self.stage = 0
        self.goal = self.order[0]
        self.stage_start_length = sim.goal_fields.path_m(x, y)[self.goal]
        self.steps_in_stage = 0
        self.next_sample = 0.0
        self.plan_click(0.0, self.goal)

    def plan_click(self, t_click: float, target: int) -> None:
        """With AIRM, maybe click near ``target`` at ``t_click`` (selecting the nearest goal)."""
        p, rng, goals = self.p, self.rng, self.arena.goals
        if not self.arena.script.clicks or rng.uniform() >= p.click_probability:
            return
        px = goals[target].x + rng.normal(0.0, p.click_noise_m)
        py = goals[target].y + rng.normal(0.0, p.click_noise_m)
        selected = nearest_goal(goals, px, py, p.click_radius_m)
        self.pending_clicks.append((t_click, px, py, -1 if selected is None else selected))

    def check_duration(self) -> None:
        """Raise if the operator has driven longer than ``max_duration_s``."""
        if self.state.t > self.p.max_duration_s:
            raise TrajectoryError(
                f"scenario {self.arena.name} trial {self.trial}: the simulated "
                f"operator did not reach goal "
                f"{self.arena.goals[self.goal].name!r} within {self.p.max_duration_s} s"
            )

    def _record_pose(self) -> None:
        state = self.state
        self.sample_times.append(state.t)
        self.poses.append((state.x, state.y, _wrap(state.yaw)))

    def sample(self) -> None:
        """Record the pose, and the clicks that take effect now; schedule the next sample."""
        state, p = self.state, self.p
        step = len(self.poses)
        self._record_pose()
        self.steps_in_stage += 1
        for click in [c for c in self.pending_clicks if c[0] <= state.t + 1e-9]:
            self.pending_clicks.remove(click)
            self.events.append(SimulatedEvent(step, state.t, "click", click[3], click[1], click[2]))
        self.next_sample = (
            state.t + p.period_s + self.rng.uniform(-p.period_jitter_s, p.period_jitter_s)
        )

    def apply_goal_events(self) -> None:
        """Goals appearing and disappearing by now (:mod:`boir.sim.goal_events`)."""
        if self.plan is None:
            return
        state = self.state
        lengths = self.sim.goal_fields.path_m(state.x, state.y)
        changed = self.plan.apply_due(
            state.t, len(self.poses), self.order, self.stage, lengths, self.rng
        )
        self.forced = changed or self.forced

    def update_intent(self) -> bool:
        """Change intent when the goal is reached (or, scenario 1, midway); True when done."""
        state, p, sim = self.state, self.p, self.sim
        reached = sim.routes.distance_to(self.goal, state.x, state.y) <= p.goal_radius_m
        switch = (
            self.stage == 0
            and self.switch_progress is not None
            and len(self.order) > 1
            and sim.goal_fields.path_m(state.x, state.y)[self.goal]
            <= (1.0 - self.switch_progress) * self.stage_start_length
        ) or self.forced
        if reached:
            self.events.append(
                SimulatedEvent(len(self.poses) - 1, state.t, "reached", self.goal, state.x, state.y)
            )
        if (reached or switch) and self.stage + 1 < len(self.order):
            self.stage += 1
            self.goal = self.order[self.stage]
            self.stage_start_length = sim.goal_fields.path_m(state.x, state.y)[self.goal]
            # The change counts from the next sample on (the step of a change counts for the
            # new goal).
            self.change_steps.append(len(self.poses))
            self.forced = False
            if self.plan is not None:
                self.plan.on_change(len(self.poses))
            self.events.append(
                SimulatedEvent(len(self.poses), state.t, "change", self.goal, state.x, state.y)
            )
            self.steps_in_stage = 0
            state.hesitate_until = 0.0
            state.best_length_m = math.inf
            state.progress_t = state.t
            if reached:
                state.pause_until = state.t + float(self.rng.uniform(*p.dwell_s))
            self.plan_click(state.t + float(self.rng.uniform(*p.click_delay_s)), self.goal)
            return False
        if reached:
            if self.sample_times[-1] < state.t:
                self._record_pose()
            return True
        return False

    def result(self) -> Trial:
        """The finished trial, with its observations."""
        # A change planned for "the next sample" that never came cannot happen: the trial ends
        # at the final goal, after every change, so every change step is a recorded step.
        arena = self.arena
        time_s = np.asarray(self.sample_times) - self.sample_times[0]
        pose_array = np.asarray(self.poses, dtype=np.float64)
        clicks = tuple(
            Click(e.step, e.goal) for e in self.events if e.kind == "click" and e.goal >= 0
        )
        observations = self.sim.observe(pose_array)
        goal_changes: tuple[GoalEvent, ...] = ()
        if self.plan is not None:
            goal_changes = self.plan.events_within(len(self.poses))
            present = goal_presence(len(self.poses), arena.goal_names, goal_changes)
            observations = _only_present(observations, present)
            clicks = tuple(c for c in clicks if present[c.step, c.goal])
        return Trial(
            scenario=arena.name,
            trial=self.trial,
            goal_names=arena.goal_names,
            time_s=time_s,
            observations=observations,
            truth_sequence=tuple(self.order),
            change_steps=tuple(self.change_steps),
            clicks=clicks,
            poses=pose_array,
            source="simulated",
            goal_events=goal_changes,
        )


def _only_present(obs: Observations, present: npt.NDArray[np.bool_]) -> Observations:
    """``obs`` with the values of absent goals blanked (NaN) and the presence mask set."""
    blank = np.where(present, 0.0, np.nan)
    return Observations(
        angle_deg=obs.angle_deg + blank,
        path_m=obs.path_m + blank,
        euclid_m=obs.euclid_m + blank,
        term_deg=None if obs.term_deg is None else obs.term_deg + blank,
        present=present,
    )


def _wrap(angle_rad: float) -> float:
    """Angle wrapped to (-π, π]."""
    wrapped = math.remainder(angle_rad, 2.0 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped


def simulate_trials(
    arena: Arena,
    n_trials: int,
    rng: np.random.Generator,
    params: OperatorParams | None = None,
    *,
    first_trial: int = 1,
    simulator: Simulator | None = None,
    goal_events: Sequence[GoalEventSpec] = (),
) -> list[Trial]:
    """Simulate ``n_trials`` trials of ``arena``; trial ``k`` uses the ``k``-th child of ``rng``.

    Children are spawned from ``rng`` (:meth:`numpy.random.Generator.spawn`), so the first
    trials are the same whether 5 or 50 are asked for.

    Parameters
    ----------
    arena : Arena
    n_trials : int
        Number of trials (>= 1).
    rng : numpy.random.Generator
        The only source of randomness.
    params : OperatorParams, optional
    first_trial : int
        Number of the first trial.
    simulator : Simulator, optional
        Reuse one (its fields are solved already); must belong to ``arena``.
    goal_events : sequence of GoalEventSpec
        Goals appearing and disappearing in every trial (:mod:`boir.sim.goal_events`).

    Examples
    --------
    >>> import numpy as np
    >>> from boir.sim.arenas import builtin_arena
    >>> a = simulate_trials(builtin_arena("2"), 2, np.random.default_rng(3))
    >>> b = simulate_trials(builtin_arena("2"), 1, np.random.default_rng(3))
    >>> bool(np.array_equal(a[0].poses, b[0].poses))
    True
    """
    if isinstance(n_trials, bool) or not isinstance(n_trials, int) or n_trials < 1:
        raise ParameterError(f"number of trials: expected an integer >= 1, got {n_trials!r}")
    sim = simulator if simulator is not None else Simulator(arena, params)
    children: Sequence[np.random.Generator] = rng.spawn(n_trials)
    return [
        sim.run(child, trial=first_trial + k, goal_events=goal_events)
        for k, child in enumerate(children)
    ]
