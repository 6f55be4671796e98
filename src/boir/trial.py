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

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from boir.errors import BoirError, DataError, TruthError, short_repr

__all__ = [
    "MAX_COORDINATE_M",
    "MAX_TIME_S",
    "VECTOR_MIN_GOALS",
    "BoolArray",
    "Click",
    "FloatArray",
    "Floats",
    "Goal",
    "GoalEvent",
    "IntArray",
    "Observations",
    "StepObservation",
    "Trace",
    "Trial",
    "check_choice",
    "check_step_values",
    "finite_real",
    "goal_presence",
    "is_length",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]
Int8Array = npt.NDArray[np.int8]
UInt8Array = npt.NDArray[np.uint8]
#: Per-goal values on the streaming fast path: a list of floats below
#: :data:`VECTOR_MIN_GOALS` goals, a float64 array from there on.
Floats = Sequence[float] | FloatArray

#: From this many goals on, the per-step fast paths (an observation, the observation models'
#: ``*_values`` kernels, the sticky filter step) compute with numpy over the goals; below it a
#: plain-float loop is faster, numpy's per-call cost dominating (benchmarks/bench_geometry.py
#: prints the streaming update at 5 and 100 goals).
VECTOR_MIN_GOALS = 16


#: The largest magnitude of a world coordinate boir accepts, in metres (a million kilometres):
#: far beyond any map, far below where arithmetic on coordinates overflows to infinity.
MAX_COORDINATE_M = 1e9

#: The largest time boir accepts, in seconds (about the year 5138 as a Unix time).
MAX_TIME_S = 1e11


def is_length(value: object) -> bool:
    """Whether ``value`` is a length: a Python int or float (not a bool), finite and ``>= 0``.

    Goal radii are checked with it both when a :class:`Goal` is built and when a goal file is
    read, so the two agree on what they accept.

    Examples
    --------
    >>> is_length(2), is_length(0.0), is_length(-1.0), is_length(True), is_length(math.inf)
    (True, True, False, False, False)
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        return math.isfinite(value) and value >= 0
    except OverflowError:  # an int too large for a float
        return False


def check_choice(
    value: object, choices: tuple[str, ...], name: str, *, error: type[BoirError]
) -> None:
    """Raise ``error`` naming ``name`` unless ``value`` is one of ``choices``.

    Examples
    --------
    >>> check_choice("added", ("added", "removed"), "goal event kind", error=DataError)
    >>> check_choice("gone", ("added", "removed"), "goal event kind", error=DataError)
    Traceback (most recent call last):
    ...
    boir.errors.DataError: goal event kind: expected 'added' or 'removed', got 'gone'
    """
    if value not in choices:
        expected = ", ".join(repr(c) for c in choices[:-1]) + f" or {choices[-1]!r}"
        raise error(f"{name}: expected {expected}, got {short_repr(value)}")


def finite_real(
    value: object, name: str, *, error: type[BoirError], limit: float = math.inf
) -> float:
    """``value`` as a float if it is a real number (not a bool) that is finite and ``|v| <= limit``.

    Accepts Python and numpy ints and floats (and other :class:`numbers.Real`); a huge int,
    a string, NaN, an infinity or a value beyond ``limit`` raises ``error`` naming ``name``.

    Examples
    --------
    >>> finite_real(np.float32(1.5), "x_m", error=DataError)
    1.5
    >>> finite_real(2e9, "x_m", error=DataError, limit=MAX_COORDINATE_M)
    Traceback (most recent call last):
    ...
    boir.errors.DataError: x_m=2000000000.0: expected a finite number of magnitude at most 1e+09
    """
    if type(value) is float and math.isfinite(value) and -limit <= value <= limit:
        return value  # the common case, cheaply
    bounds = "" if math.isinf(limit) else f" of magnitude at most {limit:g}"
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"{name}={short_repr(value)}: expected a finite real number{bounds}")
    try:
        out = float(value)
    except (OverflowError, TypeError, ValueError):
        out = math.nan
    if not math.isfinite(out):
        raise error(f"{name}={short_repr(value)}: expected a finite number{bounds}")
    if not -limit <= out <= limit:
        raise error(f"{name}={short_repr(value)}: expected a finite number{bounds}")
    return out


def _frozen_float(array: npt.ArrayLike, name: str, ndim: int) -> FloatArray:
    try:
        out = np.array(array, dtype=np.float64, copy=True)
    except (TypeError, ValueError) as err:
        raise DataError(f"{name}: expected numbers, got {short_repr(array)}") from err
    if out.ndim != ndim:
        raise DataError(f"{name}: expected a {ndim}-d array, got shape {out.shape}")
    out.setflags(write=False)
    return out


# One wording for every observation error, whether a single step (streaming) or a whole trial
# (batch) is checked: a test holds both paths to the same class and message.
def _nan_message(name: str) -> str:
    return f"observation.{name}: contains NaN"


_NOT_FINITE = "observation: angle_deg and euclid_m must be finite"
_NEGATIVE = "observation: path_m and euclid_m must be >= 0"
_ANGLE_MAX_DEG = 180.0 + 1e-9  # an unsigned bearing; the tolerance absorbs rounding at 180


def _angle_message(low: float, high: float) -> str:
    return (
        f"observation: angle_deg must be an unsigned bearing in 0..180 degrees, got {low}..{high}"
    )


def check_step_values(
    angle_deg: Floats,
    path_m: Floats,
    euclid_m: Floats,
    term_deg: Floats | None = None,
) -> None:
    """Check one step's observation given as plain lists (the streaming fast path).

    The rules and messages of :class:`Observations`: no NaN, angles in [0, 180], finite
    Euclidean distances, path and Euclidean lengths >= 0 (a path may be ``inf``: unreachable).
    Raises DataError. Plain-float comparisons only, so it costs about a microsecond.

    Examples
    --------
    >>> check_step_values([400.0, 5.0], [1.0, 2.0], [1.0, 2.0])
    Traceback (most recent call last):
    ...
    boir.errors.DataError: observation: angle_deg must be an unsigned bearing in 0..180 \
degrees, got 5.0..400.0
    """
    # A sum is NaN when any term is (min and max may skip a NaN), so four sums and five
    # extrema decide the common, valid case; only a failure searches for the culprit. Arrays
    # (many goals, :data:`VECTOR_MIN_GOALS`) are reduced by numpy, not element by element.
    if isinstance(angle_deg, np.ndarray):
        # numpy's min and max propagate NaN, so five extrema (and a sum of the optional
        # term) decide: no sums of the three others
        # (the ufuncs' own reductions: the methods and np.sum add a Python layer each)
        lowest, highest = np.minimum.reduce, np.maximum.reduce
        a_lo, a_hi = float(lowest(angle_deg)), float(highest(angle_deg))
        p_lo = float(lowest(np.asarray(path_m)))
        euclids = np.asarray(euclid_m)
        e_lo, e_hi = float(lowest(euclids)), float(highest(euclids))
        term_sum = 0.0 if term_deg is None else float(np.add.reduce(np.asarray(term_deg)))
        sums = (a_lo, p_lo, e_lo, term_sum)
    else:
        a_lo, a_hi = min(angle_deg), max(angle_deg)
        p_lo = min(path_m)
        e_lo, e_hi = min(euclid_m), max(euclid_m)
        sums = (
            sum(angle_deg),
            sum(path_m),
            sum(euclid_m),
            0.0 if term_deg is None else sum(term_deg),
        )
    if (
        a_lo >= 0.0
        and a_hi <= _ANGLE_MAX_DEG
        and p_lo >= 0.0
        and e_lo >= 0.0
        and e_hi < math.inf
        and sums[0] == sums[0]
        and sums[1] == sums[1]
        and sums[2] == sums[2]
        and sums[3] == sums[3]
    ):
        return
    fields = {"angle_deg": angle_deg, "path_m": path_m, "euclid_m": euclid_m}
    if term_deg is not None:
        fields["term_deg"] = term_deg
    for name, values in fields.items():
        if any(v != v for v in values):
            raise DataError(_nan_message(name))
    if any(math.isinf(v) for v in (*angle_deg, *euclid_m)):
        raise DataError(_NOT_FINITE)
    if p_lo < 0 or e_lo < 0:
        raise DataError(_NEGATIVE)
    if a_lo < 0 or a_hi > _ANGLE_MAX_DEG:
        raise DataError(_angle_message(a_lo, a_hi))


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

    def __repr__(self) -> str:
        # Point goals print as they always have; an area shows its radius.
        area = f", radius_m={self.radius_m!r}" if self.radius_m else ""
        return f"Goal(name={self.name!r}, x={self.x!r}, y={self.y!r}{area})"

    def __post_init__(self) -> None:
        r = self.radius_m
        if not is_length(r):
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
        The authors' ECF heading term ``180 - |rot - angle|`` in degrees (docs/methods.md §1).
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
        shape = self.angle_deg.shape
        if len(shape) != 1 or shape[0] < 1:
            raise DataError(f"observation.angle_deg: expected a 1-d array, got shape {shape}")
        for name in ("path_m", "euclid_m", "term_deg"):
            arr = getattr(self, name)
            if arr is not None and arr.shape != shape:
                raise DataError(
                    f"observation.{name}: shape {arr.shape} differs from angle_deg's {shape}"
                )
        # Validated like Observations, with its messages; plain floats keep this cheap.
        check_step_values(
            self.angle_deg.tolist(),
            self.path_m.tolist(),
            self.euclid_m.tolist(),
            None if self.term_deg is None else self.term_deg.tolist(),
        )

    @property
    def n_goals(self) -> int:
        """Number of goals N."""
        return int(self.angle_deg.shape[0])


@dataclass(frozen=True)
class Observations:
    """Observations of a whole trial: arrays of shape (steps, goals).

    Fields are as in :class:`StepObservation`, stacked over steps. ``term_deg`` is optional
    because only the published recordings and boir's own geometry produce it.

    ``present`` (optional, bool, same shape) marks the goals in the set at each step when the goal
    set changes during a trial (:class:`GoalEvent`): values where it is False are not
    observations and may be NaN; recognisers never see them.
    """

    angle_deg: FloatArray
    path_m: FloatArray
    euclid_m: FloatArray
    term_deg: FloatArray | None = None
    present: npt.NDArray[np.bool_] | None = None

    def __post_init__(self) -> None:
        if self.present is not None:
            self._check_with_absent_goals()
            return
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
                raise DataError(_nan_message(name))
        assert shape is not None
        if shape[1] < 2:
            raise DataError(f"observations: expected at least 2 goals, got {shape[1]}")
        if np.isinf(self.angle_deg).any() or np.isinf(self.euclid_m).any():
            raise DataError(_NOT_FINITE)
        if (self.path_m < 0).any() or (self.euclid_m < 0).any():
            raise DataError(_NEGATIVE)
        if (self.angle_deg < 0).any() or (self.angle_deg > _ANGLE_MAX_DEG).any():
            raise DataError(
                _angle_message(float(self.angle_deg.min()), float(self.angle_deg.max()))
            )

    def _check_with_absent_goals(self) -> None:
        try:
            mask = np.array(self.present, dtype=bool, copy=True)
        except (TypeError, ValueError) as err:
            raise DataError(f"observations.present: expected booleans, got {err}") from err
        shape = np.shape(self.angle_deg)
        if mask.shape != shape or mask.ndim != 2:
            raise DataError(
                f"observations.present: shape {mask.shape} differs from angle_deg's {shape}"
            )
        mask.setflags(write=False)
        object.__setattr__(self, "present", mask)
        names = ["angle_deg", "path_m", "euclid_m"] + (
            [] if self.term_deg is None else ["term_deg"]
        )
        for name in names:
            arr = _frozen_float(getattr(self, name), f"observations.{name}", 2)
            if arr.shape != shape:
                raise DataError(
                    f"observations.{name}: shape {arr.shape} differs from angle_deg's {shape}"
                )
            object.__setattr__(self, name, arr)
            if np.isnan(arr[mask]).any():
                raise DataError(f"observations.{name}: contains NaN for a goal that is present")
        if shape[1] < 2:
            raise DataError(f"observations: expected at least 2 goals, got {shape[1]}")
        angle, path, euclid = self.angle_deg[mask], self.path_m[mask], self.euclid_m[mask]
        if np.isinf(angle).any() or np.isinf(euclid).any():
            raise DataError("observations: angle_deg and euclid_m must be finite")
        if (path < 0).any() or (euclid < 0).any():
            raise DataError("observations: path_m and euclid_m must be >= 0")
        if (angle < 0).any() or (angle > 180.0 + 1e-9).any():
            raise DataError("observations: angle_deg must be an unsigned bearing in 0..180 degrees")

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

    Examples
    --------
    >>> Click(step=3, goal=1)
    Click(step=3, goal=1)
    """

    #: The step at which the click takes effect.
    step: int
    #: 0-based index of the selected goal.
    goal: int


@dataclass(frozen=True)
class GoalEvent:
    """A goal joining or leaving the goal set during a trial.

    Examples
    --------
    >>> GoalEvent(step=5, kind="removed", goal=0)
    GoalEvent(step=5, kind='removed', goal=0)
    >>> GoalEvent(step=5, kind="gone", goal=0)
    Traceback (most recent call last):
    ...
    boir.errors.DataError: goal event kind: expected 'added' or 'removed', got 'gone'
    """

    #: The first step at which the change holds.
    step: int
    #: ``"added"`` or ``"removed"``.
    kind: str
    #: 0-based index of the goal in the trial's ``goal_names`` (every goal the trial ever has).
    goal: int

    def __post_init__(self) -> None:
        check_choice(self.kind, ("added", "removed"), "goal event kind", error=DataError)


def goal_presence(
    n_steps: int, goal_names: Sequence[str], events: Sequence[GoalEvent]
) -> npt.NDArray[np.bool_]:
    """Which goals are in the set at each step, shape (T, N), from the goal events.

    A goal whose first event is ``"added"`` is absent before it; every other goal is present
    from step 0. Raises DataError for an event that adds a present goal or removes an absent one.

    Examples
    --------
    >>> goal_presence(3, "abc", [GoalEvent(1, "added", 2), GoalEvent(2, "removed", 0)]).tolist()
    [[True, True, False], [True, True, True], [False, True, True]]
    """
    n_goals = len(goal_names)
    out = np.ones((n_steps, n_goals), dtype=bool)
    first: dict[int, str] = {}
    for e in events:
        first.setdefault(e.goal, e.kind)
    state = [first.get(k) != "added" for k in range(n_goals)]
    ordered = sorted(events, key=lambda e: e.step)
    i = 0
    for t in range(n_steps):
        while i < len(ordered) and ordered[i].step == t:
            e = ordered[i]
            if state[e.goal] == (e.kind == "added"):
                raise DataError(
                    f"goal {goal_names[e.goal]!r} {e.kind} at step {t}, but it is already "
                    f"{'present' if state[e.goal] else 'absent'}"
                )
            state[e.goal] = e.kind == "added"
            i += 1
        out[t] = state
    return out


@dataclass(frozen=True)
class Trial:
    """One run of an operator towards a sequence of goals.

    :func:`boir.io.trials.load_trials` reads them from a trial folder. Building one checks
    that the arrays agree with ``goal_names`` and ``time_s`` and that the truth is consistent.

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
    goal_events : tuple of GoalEvent
        Goals joining and leaving the set, in step order. A goal whose first event is
        ``"added"`` is absent before it; ``observations.present`` must match. At least two goals
        are present at every step, and the true goal is always present.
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
    goal_events: tuple[GoalEvent, ...] = ()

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
        object.__setattr__(self, "goal_events", tuple(self.goal_events))
        if self.goal_events or self.observations.present is not None:
            self._check_goal_events(where)

    def _check_goal_events(self, where: str) -> None:
        n_steps, n_goals = self.n_steps, self.n_goals
        steps = [e.step for e in self.goal_events]
        if steps != sorted(steps) or any(not 0 <= s < n_steps for s in steps):
            raise DataError(
                f"{where}: goal event steps {steps} must be non-decreasing and within "
                f"0..{n_steps - 1}"
            )
        if any(not 0 <= e.goal < n_goals for e in self.goal_events):
            raise DataError(f"{where}: a goal event names a goal outside 0..{n_goals - 1}")
        present = self.present_per_step  # checks that events alternate
        given = self.observations.present
        if given is not None and not np.array_equal(given, present):
            step = int(np.flatnonzero((given != present).any(axis=1))[0])
            raise DataError(
                f"{where}: observations.present at step {step} does not match the goal events"
            )
        counts = present.sum(axis=1)
        if (counts < 2).any():
            step = int(np.flatnonzero(counts < 2)[0])
            raise DataError(f"{where}: fewer than 2 goals are present at step {step}")
        truth = self.truth_per_step
        absent = ~present[np.arange(n_steps), truth]
        if absent.any():
            step = int(np.flatnonzero(absent)[0])
            raise TruthError(
                f"{where}: the true goal {self.goal_names[truth[step]]!r} is not present at "
                f"step {step}"
            )
        for click in self.clicks:
            if not present[click.step, click.goal]:
                raise DataError(
                    f"{where}: the click at step {click.step} selects goal "
                    f"{self.goal_names[click.goal]!r}, which is not present then"
                )

    @property
    def present_per_step(self) -> npt.NDArray[np.bool_]:
        """Which goals are in the set at each step, shape (T, N) (all True without events)."""
        return goal_presence(self.n_steps, self.goal_names, self.goal_events)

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
    """The beliefs of one recogniser over one trial."""

    #: Registry name of the recogniser (``"BOIR"``, ``"RBII-1"``, ...).
    method: str
    #: Natural log of the posterior over goals at each step, shape (T, N); each row's exp sums
    #: to 1.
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
