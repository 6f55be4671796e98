"""Plain data: goals, per-step observations, trials and belief traces.

Everything here is immutable and validated when built, so code further up can trust its shape.
Goal indices are 0-based in memory (``0 .. N-1``); files written for people use 1-based goal
numbers, as the recordings do, and say so in their headers.

Examples
--------
>>> import numpy as np
>>> obs = Observations(
...     angle_deg=np.array([[10.0, 90.0]]),
...     path_m=np.array([[2.0, 5.0]]),
...     euclid_m=np.array([[2.0, 4.0]]),
... )
>>> trial = Trial(scenario="1", trial=1, goal_names=("a", "b"), time_s=np.array([0.0]),
...               observations=obs, truth_sequence=(0,))
>>> trial.truth_per_step.tolist()
[0]
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from boir.errors import DataError, TruthError

__all__ = [
    "Click",
    "FloatArray",
    "Goal",
    "IntArray",
    "Observations",
    "StepObservation",
    "Trace",
    "Trial",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


def _frozen_float(array: npt.ArrayLike, name: str, ndim: int) -> FloatArray:
    try:
        out = np.array(array, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as err:
        raise DataError(f"{name}: expected numbers, got {array!r}") from err
    if out.ndim != ndim:
        raise DataError(f"{name}: expected a {ndim}-d array, got shape {out.shape}")
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class Goal:
    """A named navigational goal (point of interest) in the map frame.

    Parameters
    ----------
    name : str
        Label shown to people (``"a"``, ``"victim 2"``).
    x, y : float
        Position in metres in the map frame.
    radius_m : float
        The goal's area: a disc of this radius around ``(x, y)``, metres; 0 (the default) for a
        point goal. A pose inside the area sees path length 0 and angle 0 (``docs/methods.md``).
    """

    name: str
    x: float
    y: float
    radius_m: float = 0.0

    def __post_init__(self) -> None:
        r = self.radius_m
        if (
            isinstance(r, bool)
            or not isinstance(r, (int, float))
            or not (np.isfinite(r) and r >= 0)
        ):
            raise DataError(
                f"goal {self.name!r} field radius_m: expected a finite number >= 0, got {r!r}"
            )
        if not isinstance(self.name, str) or not self.name:
            raise DataError(f"goal name: expected a non-empty string, got {self.name!r}")
        for axis in ("x", "y"):
            value = getattr(self, axis)
            if not isinstance(value, (int, float)) or not np.isfinite(value):
                raise DataError(
                    f"goal {self.name!r} field {axis}: expected a finite number, got {value!r}"
                )


@dataclass(frozen=True)
class StepObservation:
    """What a recogniser sees at one step, one value per goal.

    Attributes
    ----------
    angle_deg : ndarray, shape (N,)
        Unsigned bearing of each goal relative to the robot heading, degrees in [0, 180].
    path_m : ndarray, shape (N,)
        Planner path length to each goal, metres (``inf`` for an unreachable goal).
    euclid_m : ndarray, shape (N,)
        Straight-line distance to each goal, metres.
    term_deg : ndarray, shape (N,), optional
        The authors' ECF heading term ``180 - |rot - angle|`` in degrees (METHODS.md §1).
    """

    angle_deg: FloatArray
    path_m: FloatArray
    euclid_m: FloatArray
    term_deg: FloatArray | None = None

    def __post_init__(self) -> None:
        # Accept lists and other sequences; an ndarray of float64 passes through untouched.
        for name in ("angle_deg", "path_m", "euclid_m", "term_deg"):
            value = getattr(self, name)
            if value is None or (isinstance(value, np.ndarray) and value.dtype == np.float64):
                continue
            try:
                object.__setattr__(self, name, np.asarray(value, dtype=np.float64))
            except (TypeError, ValueError) as err:
                raise DataError(f"observation.{name}: expected numbers, got {value!r}") from err

    @property
    def n_goals(self) -> int:
        """Number of goals N."""
        return int(self.angle_deg.shape[0])


@dataclass(frozen=True)
class Observations:
    """Observations of a whole trial: arrays of shape (steps, goals).

    Fields are as in :class:`StepObservation`, stacked over steps. ``term_deg`` is optional
    because only the published recordings and boir's own geometry produce it.
    """

    angle_deg: FloatArray
    path_m: FloatArray
    euclid_m: FloatArray
    term_deg: FloatArray | None = None

    def __post_init__(self) -> None:
        names = ["angle_deg", "path_m", "euclid_m"] + (
            [] if self.term_deg is None else ["term_deg"]
        )
        shape: tuple[int, ...] | None = None
        for name in names:
            arr = _frozen_float(getattr(self, name), f"observations.{name}", 2)
            object.__setattr__(self, name, arr)
            if shape is None:
                shape = arr.shape
            elif arr.shape != shape:
                raise DataError(
                    f"observations.{name}: shape {arr.shape} differs from angle_deg's {shape}"
                )
            if np.isnan(arr).any():
                raise DataError(f"observations.{name}: contains NaN")
        assert shape is not None
        if shape[1] < 2:
            raise DataError(f"observations: expected at least 2 goals, got {shape[1]}")
        if np.isinf(self.angle_deg).any() or np.isinf(self.euclid_m).any():
            raise DataError("observations: angle_deg and euclid_m must be finite")
        if (self.path_m < 0).any() or (self.euclid_m < 0).any():
            raise DataError("observations: path_m and euclid_m must be >= 0")
        if (self.angle_deg < 0).any() or (self.angle_deg > 180.0 + 1e-9).any():
            raise DataError(
                "observations: angle_deg must be an unsigned bearing in 0..180 degrees, got "
                f"{float(self.angle_deg.min())}..{float(self.angle_deg.max())}"
            )

    @property
    def n_steps(self) -> int:
        """Number of steps T."""
        return int(self.angle_deg.shape[0])

    @property
    def n_goals(self) -> int:
        """Number of goals N."""
        return int(self.angle_deg.shape[1])

    def at(self, step: int) -> StepObservation:
        """The observation of one step."""
        return StepObservation(
            angle_deg=self.angle_deg[step],
            path_m=self.path_m[step],
            euclid_m=self.euclid_m[step],
            term_deg=None if self.term_deg is None else self.term_deg[step],
        )


@dataclass(frozen=True)
class Click:
    """An explicit statement of intent by the operator (a point-and-click, AIRM's input).

    Attributes
    ----------
    step : int
        The step at which the click takes effect.
    goal : int
        0-based index of the selected goal.
    """

    step: int
    goal: int


@dataclass(frozen=True)
class Trial:
    """One run of an operator towards a sequence of goals.

    Parameters
    ----------
    scenario : str
        Scenario identifier (``"1"`` .. ``"4"`` for the paper's).
    trial : int
        Trial number within the scenario (1-based, as in the recordings).
    goal_names : tuple of str
        Goal names in index order.
    time_s : ndarray, shape (T,)
        Time of each step in seconds since the first step; non-decreasing.
    observations : Observations
        Per-step, per-goal observations.
    truth_sequence : tuple of int
        The true goals in order (0-based), one more than there are changes; goal ``k`` holds
        from ``change_steps[k-1]`` on.
    change_steps : tuple of int
        Steps at which the true goal changes; the change step counts for the new goal.
    clicks : tuple of Click
        Operator clicks, in step order.
    poses : ndarray, shape (T, 3), optional
        Robot pose ``x, y`` (m, map frame) and ``yaw`` (rad) per step, where known.
    source : str
        Where the trial came from (a path, ``"simulated"``); for messages only.
    """

    scenario: str
    trial: int
    goal_names: tuple[str, ...]
    time_s: FloatArray
    observations: Observations
    truth_sequence: tuple[int, ...]
    change_steps: tuple[int, ...] = ()
    clicks: tuple[Click, ...] = ()
    poses: FloatArray | None = None
    source: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        where = f"{self.source or 'trial'} (scenario {self.scenario}, trial {self.trial})"
        if (
            not isinstance(self.scenario, str)
            or not self.scenario.strip()
            or any(c in self.scenario for c in "/\\")
            or not self.scenario.isprintable()
        ):
            # Scenario names end up in file names (maps/scenario{S}.yaml) and CSV cells.
            raise DataError(
                f"{where}: scenario name {self.scenario!r}: expected a non-empty printable name "
                "without '/' or '\\'"
            )
        n_steps, n_goals = self.observations.n_steps, self.observations.n_goals
        object.__setattr__(self, "goal_names", tuple(self.goal_names))
        object.__setattr__(self, "truth_sequence", tuple(int(g) for g in self.truth_sequence))
        object.__setattr__(self, "change_steps", tuple(int(s) for s in self.change_steps))
        object.__setattr__(self, "clicks", tuple(self.clicks))
        if len(self.goal_names) != n_goals:
            raise DataError(f"{where}: {len(self.goal_names)} goal names for {n_goals} goals")
        if len(set(self.goal_names)) != n_goals:
            raise DataError(f"{where}: goal names are not unique: {self.goal_names}")
        time_s = _frozen_float(self.time_s, f"{where}: time_s", 1)
        if time_s.shape[0] != n_steps:
            raise DataError(f"{where}: {time_s.shape[0]} times for {n_steps} steps")
        if not np.isfinite(time_s).all() or (np.diff(time_s) < 0).any():
            raise DataError(f"{where}: time_s must be finite and non-decreasing")
        object.__setattr__(self, "time_s", time_s)
        if n_steps < 1:
            raise DataError(f"{where}: a trial needs at least one step")
        if list(self.change_steps) != sorted(set(self.change_steps)) or any(
            not 0 <= s < n_steps for s in self.change_steps
        ):
            raise DataError(
                f"{where}: change steps {self.change_steps} must be increasing "
                f"and within 0..{n_steps - 1}"
            )
        if not self.truth_sequence:
            raise TruthError(f"{where}: the truth sequence is empty")
        bad = [g for g in self.truth_sequence if not 0 <= g < n_goals]
        if bad:
            raise TruthError(
                f"{where}: truth names goal index {bad[0]}, but the trial has "
                f"goals 0..{n_goals - 1}"
            )
        if len(self.truth_sequence) != len(self.change_steps) + 1:
            raise TruthError(
                f"{where}: {len(self.truth_sequence)} truth goals for "
                f"{len(self.change_steps)} changes; expected "
                f"{len(self.change_steps) + 1}"
            )
        steps = [c.step for c in self.clicks]
        if steps != sorted(steps) or any(not 0 <= s < n_steps for s in steps):
            raise DataError(
                f"{where}: click steps {steps} must be non-decreasing and within 0..{n_steps - 1}"
            )
        if any(not 0 <= c.goal < n_goals for c in self.clicks):
            raise DataError(f"{where}: a click selects a goal outside 0..{n_goals - 1}")
        if self.poses is not None:
            poses = _frozen_float(self.poses, f"{where}: poses", 2)
            if poses.shape != (n_steps, 3):
                raise DataError(f"{where}: poses have shape {poses.shape}, expected ({n_steps}, 3)")
            if not np.isfinite(poses).all():
                raise DataError(f"{where}: poses must be finite")
            object.__setattr__(self, "poses", poses)

    @property
    def n_steps(self) -> int:
        """Number of steps T."""
        return self.observations.n_steps

    @property
    def n_goals(self) -> int:
        """Number of goals N."""
        return self.observations.n_goals

    @property
    def truth_per_step(self) -> IntArray:
        """The true goal index at every step, shape (T,)."""
        segment = np.searchsorted(
            np.asarray(self.change_steps, dtype=np.int64), np.arange(self.n_steps), side="right"
        )
        out: IntArray = np.asarray(self.truth_sequence, dtype=np.int64)[segment]
        return out

    @property
    def click_goal_per_step(self) -> list[int | None]:
        """The goal clicked at each step (the latest click of a step wins), else None."""
        out: list[int | None] = [None] * self.n_steps
        for click in self.clicks:
            out[click.step] = click.goal
        return out


@dataclass(frozen=True)
class Trace:
    """The beliefs of one recogniser over one trial.

    Attributes
    ----------
    method : str
        Registry name of the recogniser (``"BOIR"``, ``"RBII-1"``, ...).
    log_belief : ndarray, shape (T, N)
        Natural log of the posterior over goals at each step; each row's exp sums to 1.
    """

    method: str
    log_belief: FloatArray

    def __post_init__(self) -> None:
        arr = _frozen_float(self.log_belief, f"trace {self.method}: log_belief", 2)
        object.__setattr__(self, "log_belief", arr)

    @property
    def belief(self) -> FloatArray:
        """Posterior probabilities, shape (T, N)."""
        return np.exp(self.log_belief)

    @property
    def estimate(self) -> IntArray:
        """The most probable goal per step (Eq. 2; the first index on ties)."""
        out: IntArray = np.argmax(self.log_belief, axis=1).astype(np.int64)
        return out
