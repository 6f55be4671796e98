"""A simulated operator teleoperating a differential-drive robot towards intended goals.

The operator steers the robot down the path-length field of the current goal (the route the
planner finds optimal, :mod:`boir.fields`), the way people drive with a joypad: a cruise speed
that drifts, heading noise, pauses, turning on the spot when the goal is behind, now and then a
hesitation towards another goal. The intent changes as the arena's :class:`IntentScript` says:
when a goal is reached, or (scenario 1) part of the way to the first goal. With AIRM the operator
clicks the new goal on the map — not always, a little off the goal and a little late — and the
click selects the nearest goal within ``click_radius_m``, as the authors' node did.

Poses are sampled every ``period_s`` (0.6 s, like the recordings) and turned into observations
(angle, path length, distance, ECF's term) by the same geometry boir uses on real data.

Randomness comes only from the :class:`numpy.random.Generator` passed in, so a seed reproduces
the trials bit for bit. The robot never enters a cell the planner considers lethal (an obstacle
or within the inscribed radius of one): a motion that would is not made, and the operator turns.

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
from scipy import ndimage

from boir.errors import GoalError, ParameterError, TrajectoryError
from boir.fields import FieldSolver, GoalFields, PathField
from boir.observe import Observer
from boir.sim.arenas import Arena, check_start
from boir.trial import Click, FloatArray, Observations, Trial

__all__ = ["OperatorParams", "SimulatedEvent", "Simulator", "simulate_trials"]

_RING_DIRECTIONS = 16  # directions examined per cell for the steepest descent
_RING_RADIUS_M = 0.3  # less than the clearance across any wall: the ring never looks through one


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

    def __post_init__(self) -> None:
        positive = (
            "period_s",
            "control_period_s",
            "speed_mps",
            "speed_tau_s",
            "max_turn_rate_radps",
            "heading_gain_per_s",
            "heading_noise_tau_s",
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


def _descent_directions(
    length: npt.NDArray[np.floating], resolution_m: float
) -> tuple[FloatArray, FloatArray]:
    """Unit vectors of steepest descent of a path-length field, per cell.

    Each cell looks at a ring of points ``_RING_RADIUS_M`` away and points at the smallest
    value, which is the optimal route's direction; where two routes tie (behind an obstacle),
    this picks one instead of averaging them into the obstacle, as a central-difference
    gradient would. A light blur smooths the 16-direction quantisation.
    """
    rows, cols = length.shape
    values = np.asarray(length, dtype=np.float64)
    best = np.full((rows, cols), np.inf)
    ux = np.zeros((rows, cols))
    uy = np.zeros((rows, cols))
    radius_cells = _RING_RADIUS_M / resolution_m
    padded_by = math.ceil(radius_cells) + 1
    padded = np.pad(values, padded_by, constant_values=np.inf)
    for k in range(_RING_DIRECTIONS):
        angle = 2.0 * math.pi * k / _RING_DIRECTIONS
        dc = round(radius_cells * math.cos(angle))
        dr = round(radius_cells * math.sin(angle))
        shifted = padded[
            padded_by + dr : padded_by + dr + rows, padded_by + dc : padded_by + dc + cols
        ]
        better = shifted < best
        best = np.where(better, shifted, best)
        norm = math.hypot(dc, dr)
        ux = np.where(better, dc / norm, ux)
        uy = np.where(better, dr / norm, uy)
    downhill = np.isfinite(values) & (best < values)
    ux[~downhill] = 0.0
    uy[~downhill] = 0.0
    sx = ndimage.gaussian_filter(ux, 1.5, mode="nearest")
    sy = ndimage.gaussian_filter(uy, 1.5, mode="nearest")
    norm = np.hypot(sx, sy)
    smooth = norm > 0.5  # where neighbouring directions agree, use the smoothed one
    ux = np.where(smooth, sx / np.where(smooth, norm, 1.0), ux)
    uy = np.where(smooth, sy / np.where(smooth, norm, 1.0), uy)
    return ux, uy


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


class Simulator:
    """Simulates trials in one arena; the path-length fields are solved once, here.

    Parameters
    ----------
    arena : Arena
    params : OperatorParams, optional

    Raises
    ------
    GoalError
        A goal is off the map, in an obstacle, or cannot be reached from the start.
    ParameterError
        The start pose is in an obstacle.
    """

    def __init__(self, arena: Arena, params: OperatorParams | None = None) -> None:
        self.arena = arena
        self.params = params if params is not None else OperatorParams()
        check_start(arena.grid, arena.start, arena.costmap)
        solver = FieldSolver(arena.grid, arena.costmap)
        self.path_fields: tuple[PathField, ...] = tuple(solver.solve(g) for g in arena.goals)
        self.goal_fields = GoalFields(self.path_fields)
        self._observer = Observer(arena.goals, self.goal_fields)
        self.free = solver.traversable
        grid = arena.grid
        self._h = grid.resolution_m
        self._x0 = grid.origin_x_m
        self._y0 = grid.origin_y_m
        self._directions = [_descent_directions(f.length_m, self._h) for f in self.path_fields]
        start_lengths = self.goal_fields.path_m(arena.start.x_m, arena.start.y_m)
        for goal, length in zip(arena.goals, start_lengths, strict=True):
            if not math.isfinite(length):
                raise GoalError(
                    f"scenario {arena.name}: goal {goal.name!r} at ({goal.x:g}, "
                    f"{goal.y:g}) cannot be reached from the start pose "
                    f"({arena.start.x_m:g}, {arena.start.y_m:g})"
                )

    # -- geometry helpers --------------------------------------------------------------------
    def _cell(self, x: float, y: float) -> tuple[int, int]:
        return (math.floor((y - self._y0) / self._h), math.floor((x - self._x0) / self._h))

    def is_free(self, x_m: float, y_m: float) -> bool:
        """Whether the robot may stand at ``(x_m, y_m)`` (a planner-traversable cell)."""
        row, col = self._cell(x_m, y_m)
        rows, cols = self.free.shape
        return 0 <= row < rows and 0 <= col < cols and bool(self.free[row, col])

    def _direction(self, goal: int, x: float, y: float) -> float:
        """Heading (rad) of the optimal route to ``goal`` from ``(x, y)``."""
        gx, gy = self.goal_fields.sources_m[goal]
        if math.hypot(gx - x, gy - y) < 2.0 * _RING_RADIUS_M:
            return math.atan2(gy - y, gx - x)
        row, col = self._cell(x, y)
        ux, uy = self._directions[goal]
        vx, vy = float(ux[row, col]), float(uy[row, col])
        if vx == 0.0 and vy == 0.0:
            return math.atan2(gy - y, gx - x)
        return math.atan2(vy, vx)

    def _distance_to(self, goal: int, x: float, y: float) -> float:
        gx, gy = self.goal_fields.sources_m[goal]
        return math.hypot(gx - x, gy - y)

    # -- the drive ---------------------------------------------------------------------------
    def run(self, rng: np.random.Generator, trial: int = 1) -> Trial:
        """Simulate one trial with randomness from ``rng``; returns it with poses filled."""
        result, _ = self.run_with_events(rng, trial)
        return result

    def run_with_events(
        self, rng: np.random.Generator, trial: int = 1
    ) -> tuple[Trial, list[SimulatedEvent]]:
        """As :meth:`run`, plus the events (changes, clicks with their map points, arrivals)."""
        p = self.params
        arena = self.arena
        n_goals = len(arena.goals)
        order, switch_progress = arena.script.draw(arena.goal_names, rng)
        start = arena.start
        x, y = start.x_m, start.y_m
        for _ in range(20):  # a start nudged into a wall is drawn again
            cx = start.x_m + rng.normal(0.0, p.start_noise_m)
            cy = start.y_m + rng.normal(0.0, p.start_noise_m)
            if self.is_free(cx, cy):
                x, y = cx, cy
                break
        yaw = start.yaw_rad + math.radians(rng.normal(0.0, p.start_noise_deg))
        state = _State(x, y, yaw)
        cruise_mps = max(0.2 * p.speed_mps, p.speed_mps + rng.normal(0.0, p.operator_speed_sd_mps))
        state.pause_until = float(rng.uniform(*p.start_delay_s))

        sample_times: list[float] = []
        poses: list[tuple[float, float, float]] = []
        events: list[SimulatedEvent] = []
        change_steps: list[int] = []
        pending_clicks: list[tuple[float, float, float, int]] = []  # time, x, y, goal selected
        stage = 0
        goal = order[0]
        stage_start_length = self.goal_fields.path_m(x, y)[goal]
        steps_in_stage = 0
        next_sample = 0.0
        uses_clicks = arena.script.clicks

        def plan_click(t_click: float, target: int) -> None:
            if not uses_clicks or rng.uniform() >= p.click_probability:
                return
            tx, ty = arena.goals[target].x, arena.goals[target].y
            px = tx + rng.normal(0.0, p.click_noise_m)
            py = ty + rng.normal(0.0, p.click_noise_m)
            d = [math.hypot(g.x - px, g.y - py) for g in arena.goals]
            nearest = int(np.argmin(d))
            pending_clicks.append(
                (t_click, px, py, nearest if d[nearest] <= p.click_radius_m else -1)
            )

        plan_click(0.0, goal)
        finished = False
        while not finished:
            if state.t > p.max_duration_s:
                raise TrajectoryError(
                    f"scenario {arena.name} trial {trial}: the simulated "
                    f"operator did not reach goal "
                    f"{arena.goals[goal].name!r} within {p.max_duration_s} s"
                )
            # -- a sample is due: record the pose, and the clicks that take effect now.
            if state.t >= next_sample - 1e-9:
                step = len(poses)
                sample_times.append(state.t)
                poses.append((state.x, state.y, _wrap(state.yaw)))
                steps_in_stage += 1
                for click in [c for c in pending_clicks if c[0] <= state.t + 1e-9]:
                    pending_clicks.remove(click)
                    events.append(
                        SimulatedEvent(step, state.t, "click", click[3], click[1], click[2])
                    )
                next_sample = (
                    state.t + p.period_s + rng.uniform(-p.period_jitter_s, p.period_jitter_s)
                )
            # -- intent: reached the goal, or (scenario 1) far enough to change midway.
            if steps_in_stage >= 1:
                dist = self._distance_to(goal, state.x, state.y)
                reached = dist <= p.goal_radius_m
                switch = (
                    stage == 0
                    and switch_progress is not None
                    and len(order) > 1
                    and self.goal_fields.path_m(state.x, state.y)[goal]
                    <= (1.0 - switch_progress) * stage_start_length
                )
                if reached:
                    events.append(
                        SimulatedEvent(len(poses) - 1, state.t, "reached", goal, state.x, state.y)
                    )
                if (reached or switch) and stage + 1 < len(order):
                    stage += 1
                    goal = order[stage]
                    stage_start_length = self.goal_fields.path_m(state.x, state.y)[goal]
                    # The change counts from the next sample on (the step of a change counts
                    # for the new goal).
                    change_steps.append(len(poses))
                    events.append(
                        SimulatedEvent(len(poses), state.t, "change", goal, state.x, state.y)
                    )
                    steps_in_stage = 0
                    state.hesitate_until = 0.0
                    if reached:
                        state.pause_until = state.t + float(rng.uniform(*p.dwell_s))
                    plan_click(state.t + float(rng.uniform(*p.click_delay_s)), goal)
                elif reached:
                    finished = True
                    if sample_times[-1] < state.t:
                        sample_times.append(state.t)
                        poses.append((state.x, state.y, _wrap(state.yaw)))
                    break
            # Integrate exactly up to the next sample time, so samples are not quantised to
            # the control period.
            dt = min(p.control_period_s, max(next_sample - state.t, 1e-6))
            self._control_step(state, goal, n_goals, cruise_mps, dt, rng)

        # A change planned for "the next sample" that never came cannot happen: the trial ends
        # at the final goal, after every change, so every change step is a recorded step.
        time_s = np.asarray(sample_times) - sample_times[0]
        pose_array = np.asarray(poses, dtype=np.float64)
        observations = self.observe(pose_array)
        clicks = tuple(Click(e.step, e.goal) for e in events if e.kind == "click" and e.goal >= 0)
        result = Trial(
            scenario=arena.name,
            trial=trial,
            goal_names=arena.goal_names,
            time_s=time_s,
            observations=observations,
            truth_sequence=order,
            change_steps=tuple(change_steps),
            clicks=clicks,
            poses=pose_array,
            source="simulated",
        )
        return result, events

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
        a_speed = math.exp(-dt / p.speed_tau_s)
        state.speed_dev = (
            a_speed * state.speed_dev + p.speed_noise_mps * math.sqrt(1 - a_speed**2) * rng.normal()
        )
        a_head = math.exp(-dt / p.heading_noise_tau_s)
        state.heading_dev = (
            a_head * state.heading_dev
            + math.radians(p.heading_noise_deg) * math.sqrt(1 - a_head**2) * rng.normal()
        )
        # Every draw below happens at every step, used or not, so the stream of random numbers
        # does not depend on the branch taken (the same seed gives the same trials).
        u_pause, u_hesitate = rng.uniform(), rng.uniform()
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

        v = 0.0
        omega = 0.0
        if moving:
            desired = self._direction(target, state.x, state.y) + state.heading_dev
            error = _wrap(desired - state.yaw)
            if abs(error) > math.radians(p.turn_in_place_deg):
                omega = math.copysign(p.max_turn_rate_radps, error)
            else:
                omega = max(
                    -p.max_turn_rate_radps, min(p.max_turn_rate_radps, p.heading_gain_per_s * error)
                )
                speed = min(1.6 * cruise_mps, max(0.3 * cruise_mps, cruise_mps + state.speed_dev))
                # Slower while the heading is off and when arriving, as drivers do.
                speed *= max(0.2, math.cos(error))
                speed = min(speed, 0.3 + 0.6 * self._distance_to(goal, state.x, state.y))
                v = speed
        # Integrate the unicycle; refuse a translation into a lethal cell (the robot bumps and
        # the operator keeps turning).
        yaw_mid = state.yaw + 0.5 * omega * dt
        nx = state.x + v * dt * math.cos(yaw_mid)
        ny = state.y + v * dt * math.sin(yaw_mid)
        if v > 0.0 and self.is_free(nx, ny):
            state.x, state.y = nx, ny
        elif v > 0.0:
            # Blocked: turn towards the route instead of pushing into the wall.
            route = self._direction(target, state.x, state.y)
            omega = math.copysign(p.max_turn_rate_radps, _wrap(route - state.yaw) or 1.0)
        state.yaw = _wrap(state.yaw + omega * dt)
        state.t += dt

    # -- observations ------------------------------------------------------------------------
    def observe(self, poses: FloatArray) -> Observations:
        """Observations (angle, path length, distance, ECF term) of poses ``(T, 3)``."""
        return self._observer.trajectory(poses)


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
    return [sim.run(child, trial=first_trial + k) for k, child in enumerate(children)]
