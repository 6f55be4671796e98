"""Goals that appear and disappear during a simulated trial (``--goal-events``).

A goal event is ``add:NAME@SECONDS`` (the goal appears: it is absent before) or
``remove:NAME@SECONDS`` (it disappears), seconds since the start of the trial. The goals are the
scenario's; a goal whose first event is ``add`` is absent at the start.

The simulated operator reacts: when a goal appears it turns to it with probability
``OperatorParams.turn_to_new_goal_probability`` (the true goal changes at that step), and
visits the rest of its plan afterwards; when its current goal disappears it heads for the next
goal of its plan, or the nearest goal left (along the route) if the plan is done. A goal that
disappears is dropped from the plan.

Examples
--------
>>> parse_goal_events("add:d@20,remove:b@35")
(GoalEventSpec(kind='add', goal='d', t_s=20.0), GoalEventSpec(kind='remove', goal='b', t_s=35.0))
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from boir.errors import GoalError, ParameterError
from boir.trial import GoalEvent, check_choice

__all__ = ["GoalEventPlan", "GoalEventSpec", "parse_goal_events"]


@dataclass(frozen=True)
class GoalEventSpec:
    """One scheduled change of the goal set: ``kind`` ("add" or "remove"), goal name, time."""

    kind: str
    goal: str
    t_s: float

    def __post_init__(self) -> None:
        check_choice(self.kind, ("add", "remove"), "goal event kind", error=ParameterError)
        if not isinstance(self.goal, str) or not self.goal:
            raise ParameterError(f"goal event: expected a goal name, got {self.goal!r}")
        if not (math.isfinite(self.t_s) and self.t_s >= 0):
            raise ParameterError(
                f"goal event {self.kind}:{self.goal}: expected a time >= 0 s, got {self.t_s!r}"
            )


def parse_goal_events(text: str) -> tuple[GoalEventSpec, ...]:
    """Parse ``"add:d@20,remove:b@35"`` (comma-separated ``add|remove:NAME@SECONDS``).

    Raises
    ------
    ParameterError
        An item that does not have that form, naming it.
    """
    out = []
    for item in (part.strip() for part in str(text).split(",")):
        if not item:
            continue
        kind, sep, rest = item.partition(":")
        name, at, time_text = rest.rpartition("@")
        try:
            t_s = float(time_text)
        except ValueError:
            t_s = math.nan
        if not sep or not at or kind.strip() not in ("add", "remove") or not name.strip():
            raise ParameterError(
                f"--goal-events item {item!r}: expected add:NAME@SECONDS or remove:NAME@SECONDS"
            )
        if not (math.isfinite(t_s) and t_s >= 0):
            raise ParameterError(
                f"--goal-events item {item!r}: expected a time in seconds >= 0, got {time_text!r}"
            )
        out.append(GoalEventSpec(kind.strip(), name.strip(), t_s))
    if not out:
        raise ParameterError(f"--goal-events {text!r}: no events given")
    return tuple(sorted(out, key=lambda e: e.t_s))


class GoalEventPlan:
    """The goal events of one simulated trial, applied as the simulated time passes.

    Parameters
    ----------
    goal_names : sequence of str
        The scenario's goals, in index order.
    events : sequence of GoalEventSpec
    turn_probability : float
        Probability that the operator turns to a goal that has just appeared.

    Raises
    ------
    GoalError
        An event names an unknown goal, adds a present goal or removes an absent one, or leaves
        fewer than two goals.
    """

    def __init__(
        self, goal_names: Sequence[str], events: Sequence[GoalEventSpec], turn_probability: float
    ) -> None:
        names = list(goal_names)
        self.events = sorted(events, key=lambda e: e.t_s)
        first: dict[str, str] = {}
        for e in self.events:
            if e.goal not in names:
                raise GoalError(
                    f"goal event {e.kind}:{e.goal}@{e.t_s:g}: no goal named {e.goal!r}; "
                    f"the goals are {', '.join(names)}"
                )
            first.setdefault(e.goal, e.kind)
        self.index = {name: k for k, name in enumerate(names)}
        self.present = [first.get(name) != "add" for name in names]
        self.initially_present = tuple(self.present)
        state = list(self.present)
        for e in self.events:
            k = self.index[e.goal]
            if state[k] == (e.kind == "add"):
                raise GoalError(
                    f"goal event {e.kind}:{e.goal}@{e.t_s:g}: the goal is already "
                    f"{'present' if state[k] else 'absent'}"
                )
            state[k] = e.kind == "add"
            if sum(state) < 2:
                raise GoalError(f"goal event {e.kind}:{e.goal}@{e.t_s:g} leaves fewer than 2 goals")
        if sum(self.present) < 2:
            raise GoalError("goal events: fewer than 2 goals are present at the start")
        self.turn_probability = float(turn_probability)
        self._next = 0
        self.recorded: list[GoalEvent] = []
        self._deferred: int | None = None  # the current goal, removed at the next change

    def initial_order(self, order: Sequence[int]) -> list[int]:
        """The operator's plan without the goals absent at the start."""
        plan = [g for g in order if self.present[g]]
        if not plan:
            raise GoalError("goal events: every goal of the operator's plan is absent at the start")
        return plan

    def apply_due(
        self,
        t_s: float,
        next_step: int,
        order: list[int],
        stage: int,
        lengths_m: Sequence[float],
        rng: np.random.Generator,
    ) -> bool:
        """Apply the events due by ``t_s``; edits ``order`` (the plan) in place. Returns whether
        the operator changes goal now (to ``order[stage + 1]``)."""
        change = False
        while self._next < len(self.events) and self.events[self._next].t_s <= t_s + 1e-9:
            e = self.events[self._next]
            self._next += 1
            k = self.index[e.goal]
            current = order[stage]
            if e.kind == "add":
                self.present[k] = True
                self.recorded.append(GoalEvent(next_step, "added", k))
                # One draw per added goal (the trial's random stream otherwise stays the same).
                if rng.uniform() < self.turn_probability and k != current:
                    order.insert(stage + 1, k)
                    change = True
                continue
            self.present[k] = False
            later = [g for g in order[stage + 1 :] if g != k]
            del order[stage + 1 :]
            order.extend(later)
            if k != current:
                self.recorded.append(GoalEvent(next_step, "removed", k))
                continue
            # The current goal disappears: it leaves the set at the step the operator changes.
            self._deferred = k
            if not later:
                others = [g for g in range(len(self.present)) if self.present[g]]
                order.append(min(others, key=lambda g: lengths_m[g]))
            change = True
        return change

    def on_change(self, step: int) -> None:
        """The operator changed goal at ``step``: a removal of the old goal happens there."""
        if self._deferred is not None:
            self.recorded.append(GoalEvent(step, "removed", self._deferred))
            self._deferred = None

    def events_within(self, n_steps: int) -> tuple[GoalEvent, ...]:
        """The recorded events that fall within a trial of ``n_steps`` steps, in step order."""
        kept = [e for e in self.recorded if e.step < n_steps]
        # A goal absent at the start and not added before the trial ended is absent throughout:
        # in the trial's terms, removed at step 0.
        added = {e.goal for e in kept if e.kind == "added"}
        never = [
            GoalEvent(0, "removed", k)
            for k, present in enumerate(self.initially_present)
            if not present and k not in added
        ]
        later = [e for e in kept if not (e.kind == "removed" and e.goal in {n.goal for n in never})]
        return tuple(sorted(never + later, key=lambda e: e.step))
