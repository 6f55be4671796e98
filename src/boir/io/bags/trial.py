"""From a :class:`BagRecording` to a :class:`~boir.trial.Trial`: sampling, observing, clicks, truth.

This module builds Trials; it knows nothing of recognisers. ``boir recognize`` composes the two
(:mod:`boir.cli.bags`).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence

import numpy as np
import numpy.typing as npt

from boir.errors import BagError, ParameterError, TruthError
from boir.geometry.grid import OccupancyGrid
from boir.geometry.observe import make_observer_factory, nearest_goal
from boir.io.bags.records import BagMap, BagRecording, BagTrial
from boir.ros.limits import MAX_SAMPLED_STEPS, check_click_radius, check_rate
from boir.trial import (
    Click,
    FloatArray,
    Goal,
    GoalEvent,
    IntArray,
    Observations,
    StepObservation,
    Trial,
)

__all__ = ["ObserverFactory", "bag_to_trial", "sample_poses"]

_log = logging.getLogger(__name__)

#: Builds an observer ``(x_m, y_m, yaw_rad) -> StepObservation`` for a map and a goal set.
ObserverFactory = Callable[
    [OccupancyGrid, Sequence[Goal]], Callable[[float, float, float], StepObservation]
]

_NS_PER_S = 1_000_000_000


def sample_poses(
    recording: BagRecording, rate_hz: float | None = None
) -> tuple[IntArray, FloatArray]:
    """Step times (ns) and poses: one step per pose message, or at a fixed rate.

    At a fixed rate, steps fall at ``t0 + k / rate_hz`` from the first pose to the last and each
    takes the latest pose recorded at or before it, as a node on a timer would (the authors'
    node ran at 4 Hz).

    Raises
    ------
    ParameterError
        ``rate_hz`` is not a positive, finite number of at most :data:`MAX_RATE_HZ` Hz, or
        it would make more than :data:`MAX_SAMPLED_STEPS` steps.

    Examples
    --------
    >>> rec = BagRecording("demo", 1, "rosbag1", "/p", np.array([0, 400_000_000, 1_000_000_000]),
    ...                    np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]))
    >>> stamps, poses = sample_poses(rec, rate_hz=4.0)
    >>> stamps.tolist(), poses[:, 0].tolist()
    ([0, 250000000, 500000000, 750000000, 1000000000], [0.0, 0.0, 1.0, 1.0, 2.0])
    """
    stamps, poses = recording.pose_stamps_ns, recording.poses
    if rate_hz is None:
        return stamps.copy(), poses.copy()
    rate = check_rate(rate_hz)
    period_ns = _NS_PER_S / rate
    span_ns = int(stamps[-1]) - int(stamps[0])
    n = math.floor(span_ns / period_ns + 1e-9) + 1
    if n > MAX_SAMPLED_STEPS:
        most = (MAX_SAMPLED_STEPS - 1) * _NS_PER_S / span_ns
        raise ParameterError(
            f"rate_hz (--rate) {rate_hz!r} Hz over the {span_ns / _NS_PER_S:.1f} s of poses "
            f"on {recording.pose_topic} would make {n} steps, more than the limit of "
            f"{MAX_SAMPLED_STEPS} steps; use a rate of at most {most:.4g} Hz, or one step "
            "per pose message (no rate)"
        )
    # (A rate so low that the period overflows to inf gives one step; 0 * inf would be NaN.)
    offsets = np.round(np.arange(n) * period_ns) if n > 1 else np.zeros(1)
    times = int(stamps[0]) + offsets.astype(np.int64)
    index = np.searchsorted(stamps, times, side="right") - 1
    return times, poses[index]


def _truth(
    truth: Sequence[str] | None,
    goals: Sequence[Goal],
    clicks: Sequence[Click],
    last_pose: npt.NDArray[np.float64],
    where: str,
) -> tuple[tuple[int, ...], tuple[int, ...]]:
    names = [g.name for g in goals]
    if not truth:
        # Without a stated truth, the goal the robot ended nearest to is the goal it drove to.
        final = nearest_goal(goals, float(last_pose[0]), float(last_pose[1]), math.inf)
        return (0 if final is None else final,), ()
    try:
        sequence = tuple(names.index(n) for n in truth)
    except ValueError:
        bad = next(n for n in truth if n not in names)
        raise TruthError(
            f"{where}: truth names goal {bad!r}; the goals are {', '.join(names)}"
        ) from None
    # The true goal changes where the operator clicks the next goal of the sequence (as in the
    # recordings, where later clicks coincide with the changes).
    changes: list[int] = []
    k = 1
    for click in clicks:
        if (
            k < len(sequence)
            and click.goal == sequence[k]
            and click.step > 0
            and (not changes or click.step > changes[-1])
        ):
            changes.append(click.step)
            k += 1
    if k < len(sequence):
        raise TruthError(
            f"{where}: truth {'>'.join(truth)} has {len(sequence) - 1} changes but "
            f"only {k - 1} clicks select the next goal in order; the change steps "
            "come from the clicks"
        )
    return sequence, tuple(changes)


def _goal_sets_per_step(
    recording: BagRecording, goals: tuple[Goal, ...], stamps: IntArray
) -> tuple[list[tuple[Goal, ...]], list[tuple[int, tuple[Goal, ...]]]]:
    """The goal set in force at each step, and the changes ``(step, goal set)``.

    A goal set takes effect at the first step at or after its record time, as a click does; of
    several before one step the last holds. Matched by name, as the live node matches them: the
    goals that stay keep their place (with the new coordinates), new ones join last.
    """
    current = goals
    changes: list[tuple[int, tuple[Goal, ...]]] = []
    for message in recording.goal_sets:
        step = int(np.searchsorted(stamps, message.stamp_ns, side="left"))
        if step >= stamps.size:
            _log.warning(
                "%s: goal set at %d ns comes after the last step; ignored",
                message.topic,
                message.stamp_ns,
            )
            continue
        by_name = {g.name: g for g in message.goals}
        kept = tuple(by_name[g.name] for g in current if g.name in by_name)
        current = kept + tuple(g for g in message.goals if g.name not in {k.name for k in kept})
        if changes and changes[-1][0] == step:
            changes[-1] = (step, current)
        else:
            changes.append((step, current))
    per_step: list[tuple[Goal, ...]] = []
    k, current = 0, goals
    for t in range(stamps.size):
        while k < len(changes) and changes[k][0] == t:
            current = changes[k][1]
            k += 1
        per_step.append(current)
    return per_step, changes


def bag_to_trial(
    recording: BagRecording,
    goals: Sequence[Goal],
    *,
    grid: OccupancyGrid | None = None,
    rate_hz: float | None = None,
    click_radius_m: float = 4.0,
    truth: Sequence[str] | None = None,
    scenario: str = "bag",
    trial: int = 1,
    observer_factory: ObserverFactory | None = None,
) -> BagTrial:
    """Make a :class:`~boir.trial.Trial` from a bag's poses, maps and clicks.

    Parameters
    ----------
    recording : BagRecording
        From :func:`read_bag`.
    goals : sequence of Goal
        The goal set at the start, in the map frame. Goal sets recorded on the goals topic
        (``recording.goal_sets``) replace it by name from the first step at or after each
        (:class:`~boir.trial.GoalEvent` ``added`` / ``removed``); steps observe only the goals
        present, and a set that arrives before the first step is the trial's first set.
    grid : OccupancyGrid, optional
        A map to use instead of the bag's maps.
    rate_hz : float, optional
        Sample at a fixed rate (see :func:`sample_poses`; at most :data:`MAX_RATE_HZ` Hz and
        :data:`MAX_SAMPLED_STEPS` steps); one step per pose message if omitted.
    click_radius_m : float
        A click selects the nearest goal within this distance (positive, finite); farther
        clicks are ignored.
    truth : sequence of str, optional
        The true goal names in order. Changes happen at the clicks that select the next goal.
        Default: the goal nearest the last pose, for the whole trial.
    scenario, trial : str, int
        Labels of the trial.
    observer_factory : callable, optional
        ``(grid, goals) -> observe``; default :func:`make_observer_factory` ``()``.

    Returns
    -------
    BagTrial
        The trial (times from its first step, poses kept), the record time of each step and
        the last step's map.

    Raises
    ------
    ParameterError
        ``rate_hz`` or ``click_radius_m`` is not a positive, finite number, or the rate is too
        high (:func:`check_rate`, :data:`MAX_SAMPLED_STEPS`).
    BagError
        No map (neither a grid nor map messages), or no step after the first map.
    """
    goals = tuple(goals)
    click_radius_m = check_click_radius(click_radius_m)
    factory = observer_factory or make_observer_factory()
    stamps, poses = sample_poses(recording, rate_hz)
    maps = [BagMap(0, grid)] if grid is not None else list(recording.maps)
    if not maps:
        raise BagError(f"{recording.source}: no map; give a map file or record a map topic")
    map_stamps = np.asarray([m.stamp_ns for m in maps], dtype=np.int64)
    if grid is None:
        which = np.searchsorted(map_stamps, stamps, side="right") - 1
    else:
        which = np.zeros(stamps.shape[0], dtype=np.int64)
    keep = which >= 0
    if not keep.all():
        _log.warning(
            "%s: %d poses before the first map message dropped",
            recording.source,
            int((~keep).sum()),
        )
    stamps, poses, which = stamps[keep], poses[keep], which[keep]
    if stamps.size == 0:
        raise BagError(
            f"{recording.source}: no pose on {recording.pose_topic} arrives after the first map"
        )
    per_step, changes = _goal_sets_per_step(recording, goals, stamps)
    # Every goal the trial has, in order of first appearance; each as last in the set.
    latest: dict[str, Goal] = {}
    for step_goals in per_step:
        for member in step_goals:
            latest[member.name] = member
    names = tuple(latest)
    column = {n: j for j, n in enumerate(names)}
    observers: dict[
        tuple[bytes, tuple[Goal, ...]], Callable[[float, float, float], StepObservation]
    ]
    observers = {}
    rows: list[StepObservation] = []
    for (x, y, yaw), k, step_goals in zip(poses, which, per_step, strict=True):
        g = maps[int(k)].grid
        key = (g.geometry_key(), step_goals)
        if key not in observers:
            observers[key] = factory(g, step_goals)
        rows.append(observers[key](float(x), float(y), float(yaw)))
    events = _goal_events(changes, per_step[0], column)
    observations = _observations(rows, per_step, column) if events else _dense(rows)
    clicks: list[Click] = []
    for c in recording.clicks:
        step = int(np.searchsorted(stamps, c.stamp_ns, side="left"))
        if step >= stamps.size:
            _log.warning(
                "%s: click at %d ns comes after the last step; ignored", c.topic, c.stamp_ns
            )
            continue
        # The goals present at the click's step, as the stream selects among its goals.
        local = nearest_goal(per_step[step], c.x_m, c.y_m, click_radius_m)
        goal = None if local is None else column[per_step[step][local].name]
        if goal is None:
            _log.warning(
                "%s: click at (%.2f, %.2f) is more than %.1f m from every goal; ignored",
                c.topic,
                c.x_m,
                c.y_m,
                click_radius_m,
            )
            continue
        clicks.append(Click(step=step, goal=goal))
    clicks.sort(key=lambda c: c.step)
    all_goals = tuple(latest.values())
    if truth:
        sequence, change_steps = _truth(truth, all_goals, clicks, poses[-1], recording.source)
    else:
        sequence, change_steps = _default_truth(per_step, changes, poses, column)
    built = Trial(
        scenario=scenario,
        trial=trial,
        goal_names=names,
        time_s=(stamps - stamps[0]).astype(np.float64) / _NS_PER_S,
        observations=observations,
        truth_sequence=sequence,
        change_steps=change_steps,
        clicks=tuple(clicks),
        poses=poses,
        source=recording.source,
        goal_events=events,
    )
    return BagTrial(trial=built, stamps_ns=stamps, grid=maps[int(which[-1])].grid, goals=all_goals)


def _default_truth(
    per_step: Sequence[tuple[Goal, ...]],
    changes: Sequence[tuple[int, tuple[Goal, ...]]],
    poses: FloatArray,
    column: dict[str, int],
) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """Without a stated truth: the goal the robot ended nearest to among the goals present at
    every step; if no goal stays throughout, per stretch of one goal set the goal of that set
    nearest the stretch's last pose (a true goal must be present whenever it holds)."""
    names_per_step = [{g.name for g in step} for step in per_step]
    always = [g for g in per_step[-1] if all(g.name in names for names in names_per_step)]
    if always:
        final = nearest_goal(always, float(poses[-1, 0]), float(poses[-1, 1]), math.inf)
        return (column[always[0 if final is None else final].name],), ()
    starts = [0, *(step for step, _ in changes if step > 0)]
    ends = [*starts[1:], len(per_step)]
    sequence: list[int] = []
    change_steps: list[int] = []
    for start, end in zip(starts, ends, strict=True):
        goals = per_step[start]
        near = nearest_goal(goals, float(poses[end - 1, 0]), float(poses[end - 1, 1]), math.inf)
        goal = column[goals[0 if near is None else near].name]
        if not sequence or goal != sequence[-1]:
            if sequence:
                change_steps.append(start)
            sequence.append(goal)
    return tuple(sequence), tuple(change_steps)


def _dense(rows: Sequence[StepObservation]) -> Observations:
    terms = [r.term_deg for r in rows]
    return Observations(
        angle_deg=np.stack([r.angle_deg for r in rows]),
        path_m=np.stack([r.path_m for r in rows]),
        euclid_m=np.stack([r.euclid_m for r in rows]),
        term_deg=None
        if any(t is None for t in terms)
        else np.stack([t for t in terms if t is not None]),
    )


def _observations(
    rows: Sequence[StepObservation],
    per_step: Sequence[tuple[Goal, ...]],
    column: dict[str, int],
) -> Observations:
    """Observations over every goal the trial has: NaN (and not present) where a goal is absent."""
    shape = (len(rows), len(column))
    present = np.zeros(shape, dtype=bool)
    arrays = {name: np.full(shape, np.nan) for name in ("angle", "path", "euclid", "term")}
    has_term = all(r.term_deg is not None for r in rows)
    for t, (row, step_goals) in enumerate(zip(rows, per_step, strict=True)):
        cols = [column[g.name] for g in step_goals]
        present[t, cols] = True
        arrays["angle"][t, cols] = row.angle_deg
        arrays["path"][t, cols] = row.path_m
        arrays["euclid"][t, cols] = row.euclid_m
        if has_term and row.term_deg is not None:
            arrays["term"][t, cols] = row.term_deg
    return Observations(
        angle_deg=arrays["angle"],
        path_m=arrays["path"],
        euclid_m=arrays["euclid"],
        term_deg=arrays["term"] if has_term else None,
        present=present,
    )


def _goal_events(
    changes: Sequence[tuple[int, tuple[Goal, ...]]],
    first: tuple[Goal, ...],
    column: dict[str, int],
) -> tuple[GoalEvent, ...]:
    """The changes of the goal set after the first step as ``removed`` and ``added`` events."""
    events: list[GoalEvent] = []
    before = {g.name for g in first}
    for step, goal_set in changes:
        if step == 0:
            continue  # a set before the first step is the trial's first set
        now = [g.name for g in goal_set]
        events += [
            GoalEvent(step, "removed", column[n])
            for n in sorted(before - set(now), key=column.__getitem__)
        ]
        events += [GoalEvent(step, "added", column[n]) for n in now if n not in before]
        before = set(now)
    return tuple(events)
