"""Shared builders of the tests: plain functions (no fixtures), imported by any test module.

The toy method (:func:`toy_method`) is registered exactly as CONTRIBUTING.md's "Adding a
method" says: a parameter class, a class form and a function form, one ``Method`` without a
batched kernel or fit rules.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from boir.filters.bayes import log_normalize_values
from boir.filters.methods import Method
from boir.filters.params import MethodParams, param
from boir.geometry.grid import OccupancyGrid
from boir.trial import Click, FloatArray, Goal, Observations, StepObservation, Trial

# ---- the toy method ----------------------------------------------------------------------------

TOY_NAME = "Nearest"


@dataclass(frozen=True)
class NearestParams(MethodParams):
    """Softmin over straight-line distances."""

    owner: ClassVar[str] = TOY_NAME
    length_scale_m: float = param(2.0, "m", 0.0, math.inf, low_open=True, high_open=True)


def nearest_row(euclid_m: Sequence[float], scale: float) -> list[float]:
    """The toy method's log-belief of one step."""
    return list(log_normalize_values([-d / scale for d in euclid_m]))


class Nearest:
    """P(goal) ∝ exp(-distance / length scale), memoryless: the toy method's class form."""

    def __init__(self, params: NearestParams) -> None:
        self.params = params
        self._log_belief: list[float] = []

    @property
    def name(self) -> str:
        return TOY_NAME

    @property
    def log_belief(self) -> FloatArray:
        return np.array(self._log_belief, dtype=np.float64)

    def reset(self, n_goals: int) -> None:
        self._log_belief = [-math.log(n_goals)] * n_goals

    def step(
        self, observation: StepObservation, *, click: int | None = None, time_s: float | None = None
    ) -> FloatArray:
        self._log_belief = nearest_row(observation.euclid_m.tolist(), self.params.length_scale_m)
        return np.exp(self.log_belief)


def nearest_log_beliefs(trial: Trial, p: NearestParams) -> FloatArray:
    """The toy method's function form."""
    rows = [nearest_row(r, p.length_scale_m) for r in trial.observations.euclid_m.tolist()]
    return np.array(rows, dtype=np.float64)


def toy_method() -> Method[NearestParams]:
    """The toy method's registry entry (register it with ``boir.filters.methods.registered``)."""
    return Method(
        TOY_NAME, NearestParams, make=Nearest, log_beliefs=nearest_log_beliefs, colour="#000000"
    )


# ---- goals, observers, maps, trials ----------------------------------------------------------

#: Two goals 5 m from the origin, along x and along y.
TWO_GOALS = (Goal("a", 5.0, 0.0), Goal("b", 0.0, 5.0))


def straight_line_observer(
    goals: Sequence[Goal], *, with_term: bool = False
) -> Callable[[float, float, float], StepObservation]:
    """Straight-line observations of ``goals`` on an empty plane: heading angles, distances as
    path lengths (and ECF's ``term`` = 180° - angle, ``with_term``)."""

    def observe(x_m: float, y_m: float, yaw_rad: float) -> StepObservation:
        dx = np.array([g.x - x_m for g in goals])
        dy = np.array([g.y - y_m for g in goals])
        bearing = np.degrees(np.arctan2(dy, dx) - yaw_rad)
        angle = np.abs((bearing + 180.0) % 360.0 - 180.0)
        dist = np.hypot(dx, dy)
        term = 180.0 - angle if with_term else None
        return StepObservation(angle_deg=angle, path_m=dist, euclid_m=dist, term_deg=term)

    return observe


def straight_line_factory(
    grid: OccupancyGrid, goals: Sequence[Goal]
) -> Callable[[float, float, float], StepObservation]:
    """A node core's observer factory (``NodeCore(observer_factory=...)``): straight lines,
    whatever the map."""
    return straight_line_observer(goals)


def free_grid(cells: int = 20, resolution_m: float = 0.5) -> OccupancyGrid:
    """An empty square map of ``cells`` × ``cells``."""
    return OccupancyGrid(np.zeros((cells, cells), dtype=np.int8), resolution_m=resolution_m)


def random_observations(n_steps: int, n_goals: int, seed: int) -> Observations:
    """Plausible random observations: angles 0..180, paths >= distances, and ``term``."""
    rng = np.random.default_rng(seed)
    euclid = rng.uniform(0.5, 20.0, (n_steps, n_goals))
    return Observations(
        angle_deg=rng.uniform(0.0, 180.0, (n_steps, n_goals)),
        path_m=euclid * rng.uniform(1.0, 1.5, (n_steps, n_goals)),
        euclid_m=euclid,
        term_deg=rng.uniform(0.0, 180.0, (n_steps, n_goals)),
    )


def heading_trial(
    number: int = 1,
    *,
    scenario: str = "t",
    n_steps: int = 12,
    n_goals: int = 3,
    truth: int = 0,
    clicks: Sequence[Click] = (),
) -> Trial:
    """A trial whose operator heads for goal ``truth``: it is the nearest and best aligned
    goal at most steps (with noise, so that every parameter of a fit matters)."""
    rng = np.random.default_rng(1000 + number)
    angle = rng.uniform(20.0, 170.0, (n_steps, n_goals))
    euclid = rng.uniform(4.0, 15.0, (n_steps, n_goals))
    angle[:, truth] = rng.uniform(0.0, 40.0, n_steps)
    euclid[:, truth] = np.linspace(8.0, 1.0, n_steps)
    obs = Observations(
        angle_deg=angle,
        path_m=euclid * 1.2,
        euclid_m=euclid,
        term_deg=180.0 - angle,
    )
    names = tuple("abcdefgh"[:n_goals])
    time_s = np.arange(n_steps, dtype=np.float64) * 0.5
    return Trial(scenario, number, names, time_s, obs, (truth,), clicks=tuple(clicks))
