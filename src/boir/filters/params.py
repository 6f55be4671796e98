"""Parameter objects: one frozen, validated value per method, with a plain-dict form.

Every method of the registry (:mod:`boir.filters.methods`) takes exactly one parameter object. Each
is a frozen dataclass validated when built, whose fields are described by a :class:`ParamSpec`
(name, unit, default, allowed range, whether fitting may change it). :meth:`MethodParams.to_dict`
and :meth:`MethodParams.from_dict` convert to and from the plain mapping a YAML or JSON parameter
file holds; a round trip gives back an equal object.

AIRM's window T always carries its unit: ``window_s`` (seconds) or ``window_steps`` (steps).
The one default, used by every entry point, is :data:`DEFAULT_AIRM_WINDOW_S` = 10 s, as the
paper's text states; the paper's own evaluation counted 10 *steps*
(:data:`PAPER_AIRM_WINDOW_STEPS`), which ``boir reproduce`` keeps for the authors' recordings.

Examples
--------
>>> p = RBII1Params(rate_per_m=10.0)
>>> p.to_dict()
{'rate_per_m': 10.0, 'switch_probability': 0.2}
>>> RBII1Params.from_dict({"rate_per_m": 10.0}) == p
True
>>> BOIRAIRMParams().window_s
10.0
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar, TypeVar

from boir.errors import ParameterError

__all__ = [
    "DEFAULT_AIRM_WINDOW_S",
    "PAPER_AIRM_WINDOW_STEPS",
    "AIRMParams",
    "BOIRAIRMParams",
    "BOIRCTGParams",
    "BOIRParams",
    "CTGParams",
    "ECFParams",
    "MethodParams",
    "ParamSpec",
    "RBII1Params",
    "TimeBasedParams",
    "param",
]

#: AIRM's window T in seconds used by every entry point unless told otherwise (paper, III-C).
DEFAULT_AIRM_WINDOW_S = 10.0
#: AIRM's window T in steps, as the paper's evaluation of the authors' recordings counted it.
PAPER_AIRM_WINDOW_STEPS = 10

_P = TypeVar("_P", bound="MethodParams")


@dataclass(frozen=True)
class ParamSpec:
    """What one parameter is.

    Attributes
    ----------
    name : str
        Field name (and key in the dict form).
    unit : str
        ``"1"`` for a dimensionless number, else ``"deg"``, ``"m"``, ``"1/m"``, ``"s"``,
        ``"steps"``.
    default : float, int or None
    low, high : float
        Allowed closed range (``low_open``/``high_open`` make an end open).
    fittable : bool
        Whether a parameter fit may change it (normalisation constants are not fitted).
    optional : bool
        ``None`` is allowed (AIRM's window has two fields, one of which is None).
    integer : bool
        Only whole numbers.
    doc : str
        One line for people.
    node_name : str or None
        The name a node (:class:`boir.ros.config.NodeConfig`) and the keyword arguments of
        :class:`boir.stream.StreamingRecognizer` take it under (``rbii1_rate_per_m``); one node
        parameter sets the field of every method that declares that name. None: set only
        through the parameter object, a parameter file or ``params_file``.
    """

    name: str
    unit: str
    default: float | int | None
    low: float
    high: float
    fittable: bool
    low_open: bool = False
    high_open: bool = False
    optional: bool = False
    integer: bool = False
    doc: str = ""
    node_name: str | None = None

    @property
    def expected(self) -> str:
        """What a value must be, for messages: ``a number in (0.0, inf)``."""
        lo = "(" if self.low_open else "["
        hi = ")" if self.high_open else "]"
        return f"{'an integer' if self.integer else 'a number'} in {lo}{self.low}, {self.high}{hi}"

    def check(self, value: object, owner: str) -> float | int | None:
        """``value`` as this parameter's type, or a ParameterError naming it and the range."""
        if value is None and self.optional:
            return None
        what = self.expected
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            try:
                number = float(value)  # type: ignore[arg-type]
            except (TypeError, ValueError):
                number = math.nan
            if isinstance(value, (bool, str)) or number != number:
                raise ParameterError(f"{owner}.{self.name}: expected {what}, got {value!r}")
        else:
            number = float(value)
        inside = (number > self.low if self.low_open else number >= self.low) and (
            number < self.high if self.high_open else number <= self.high
        )
        if not inside or number != number or (self.integer and number != int(number)):
            raise ParameterError(f"{owner}.{self.name}: expected {what}, got {value!r}")
        return int(number) if self.integer else number


def param(
    default: float | int | None,
    unit: str,
    low: float,
    high: float,
    *,
    fittable: bool | None = None,
    doc: str = "",
    shown_default: float | None = None,
    node_name: str | None = None,
    **flags: bool,
) -> Any:
    """Declare one field of a :class:`MethodParams` dataclass with its :class:`ParamSpec`.

    ``flags`` are ``low_open``, ``high_open``, ``optional`` and ``integer``;
    ``shown_default`` is the default a spec reports when the field's own is ``None`` but
    another rule fills it in (AIRM's ``window_s``); ``node_name`` is
    :attr:`ParamSpec.node_name`. A field is fittable unless ``fittable=False`` or it is
    optional or an integer (a fit moves continuous values in log space; those it cannot).

    Raises
    ------
    ParameterError
        For ``fittable=True`` on an optional or integer field.
    """
    discrete = bool(flags.get("optional") or flags.get("integer"))
    if fittable and discrete:
        raise ParameterError(
            "param: fittable=True: expected a continuous field (an optional or integer one "
            "cannot be fitted)"
        )
    spec: dict[str, Any] = {
        "unit": unit,
        "low": low,
        "high": high,
        "fittable": (not discrete) if fittable is None else fittable,
        "doc": doc,
        "node_name": node_name,
        **flags,
    }
    if shown_default is not None:
        spec["default"] = shown_default
    return field(default=default, metadata={"boir": spec})


def _positive(default: float, unit: str, **kwargs: Any) -> Any:
    """:func:`param` for a value in ``(0, inf)`` (weights, rates, normalisation maxima)."""
    return param(default, unit, 0.0, math.inf, low_open=True, high_open=True, **kwargs)


class MethodParams:
    """Base of every parameter object: its :meth:`spec`, validation and dict form.

    A subclass is a frozen dataclass whose fields are declared with ranges; building one checks
    every field (ParameterError naming it) and then :meth:`_check` for rules across fields.
    """

    #: Name used in error messages (the method or component the parameters belong to).
    owner: ClassVar[str] = "params"

    @classmethod
    def spec(cls) -> tuple[ParamSpec, ...]:
        """The parameters, in declaration order."""
        out = []
        for f in dataclasses.fields(cls):  # type: ignore[arg-type]
            meta = f.metadata.get("boir")
            if meta is not None:
                out.append(ParamSpec(**{"name": f.name, "default": f.default, **meta}))
        return tuple(out)

    def __post_init__(self) -> None:
        for s in self.spec():
            object.__setattr__(self, s.name, s.check(getattr(self, s.name), self.owner))
        self._check()

    def _check(self) -> None:
        """Rules across fields (none by default)."""

    def to_dict(self) -> dict[str, float | int | None]:
        """The plain mapping of a parameter file: ``{field: value}``, every field."""
        return {s.name: getattr(self, s.name) for s in self.spec()}

    @classmethod
    def from_dict(cls: type[_P], data: Mapping[str, object]) -> _P:
        """Build from a mapping (missing keys take their default; unknown keys are refused)."""
        if not isinstance(data, Mapping):
            raise ParameterError(
                f"{cls.owner}: expected a mapping of parameters, got {type(data).__name__}"
            )
        cls.check_names(data)
        return cls(**{str(k): v for k, v in data.items()})

    @classmethod
    def check_names(cls, names: Iterable[object], *, also: Sequence[str] = ()) -> None:
        """Refuse names that are not fields (nor in ``also``): the one message every entry
        point gives for a parameter the method does not have."""
        known = [*(s.name for s in cls.spec()), *also]
        unknown = [str(k) for k in names if k not in known]
        if unknown:
            raise ParameterError(
                f"{cls.owner}: unknown parameter {', '.join(map(repr, unknown))}; "
                f"expected some of {', '.join(known)}"
            )


# The fields of BOIR and of AIRM are declared once, here; BOIRParams, AIRMParams and the
# flat BOIRAIRMParams are built on them (without BOIR-AIRM's object being a BOIRParams).


def _switch(default: float) -> Any:
    """Δ of the sticky transition (Eq. 3), the node's ``switch_probability``."""
    return param(default, "1", 0.0, 1.0, node_name="switch_probability")


@dataclass(frozen=True)
class _BOIRFields(MethodParams):
    weight_angle: float = _positive(0.6, "1", node_name="weight_angle")
    weight_path: float = _positive(0.4, "1", node_name="weight_path")
    angle_max_deg: float = _positive(180.0, "deg", fittable=False)
    path_max_m: float = _positive(25.0, "m", fittable=False, node_name="path_max_m")
    switch_probability: float = _switch(0.2)


@dataclass(frozen=True)
class _AIRMFields(MethodParams):
    activated_belief: float = param(
        0.95, "1", 0.0, 1.0, low_open=True, high_open=True, node_name="activated_belief"
    )
    threshold_belief: float = param(
        0.35, "1", 0.0, 1.0, low_open=True, high_open=True, node_name="threshold_belief"
    )
    window_steps: int | None = param(
        None, "steps", 1, math.inf, optional=True, integer=True, high_open=True
    )
    window_s: float | None = param(
        None,
        "s",
        0.0,
        math.inf,
        optional=True,
        low_open=True,
        high_open=True,
        shown_default=DEFAULT_AIRM_WINDOW_S,
        node_name="airm_window_s",
    )


@dataclass(frozen=True)
class BOIRParams(_BOIRFields):
    """Parameters of BOIR's observation and transition models (paper, section IV-C).

    Attributes
    ----------
    weight_angle, weight_path : float
        Scaling parameters w_phi and w_l of the exponential decays (0.6, 0.4).
    angle_max_deg, path_max_m : float
        Normalisation maxima: 180 degrees and 25 metres.
    switch_probability : float
        Δ of Eq. 3: the probability that the operator changes goal between two steps (0.2).
    """

    owner: ClassVar[str] = "BOIR"


@dataclass(frozen=True)
class AIRMParams(_AIRMFields):
    """Parameters of the action model AIRM (Eq. 4, 5).

    Attributes
    ----------
    activated_belief : float
        λ: the probability given to the clicked goal when the click arrives (0.95).
    threshold_belief : float
        tB: the value λ decays to, linearly, by the end of the window (0.35).
    window_s : float or None
        T in seconds (default 10 s, :data:`DEFAULT_AIRM_WINDOW_S`).
    window_steps : int or None
        T counted in steps, as the paper's evaluation did (10). At most one of ``window_s`` and
        ``window_steps`` is given; with neither, the window is the default 10 s.
    """

    owner: ClassVar[str] = "AIRM"

    def __post_init__(self) -> None:
        if self.window_steps is not None and self.window_s is not None:
            raise ParameterError(
                "AIRM window: set exactly one of window_steps and window_s, "
                f"got window_steps={self.window_steps!r}, "
                f"window_s={self.window_s!r}"
            )
        if self.window_steps is None and self.window_s is None:
            object.__setattr__(self, "window_s", DEFAULT_AIRM_WINDOW_S)
        super().__post_init__()

    def _check(self) -> None:
        if self.threshold_belief > self.activated_belief:
            # λ decays linearly *down* to tB over the window (Eq. 5).
            raise ParameterError(
                f"AIRM: expected threshold_belief <= activated_belief, got "
                f"{self.threshold_belief!r} > {self.activated_belief!r}"
            )

    @property
    def window(self) -> float:
        """T in its own unit (steps or seconds)."""
        return float(self.window_steps if self.window_steps is not None else self.window_s or 0)

    @property
    def in_seconds(self) -> bool:
        """Whether the window counts seconds (else steps)."""
        return self.window_s is not None


@dataclass(frozen=True)
class BOIRAIRMParams(_AIRMFields, _BOIRFields):
    """BOIR-AIRM: BOIR's parameters and AIRM's, in one flat object (see both classes).

    :attr:`boir` and :attr:`airm` give the two parts.
    """

    owner: ClassVar[str] = "BOIR-AIRM"

    def __post_init__(self) -> None:
        # The same window rule as AIRMParams, with the same messages.
        airm = AIRMParams(
            activated_belief=self.activated_belief,
            threshold_belief=self.threshold_belief,
            window_steps=self.window_steps,
            window_s=self.window_s,
        )
        object.__setattr__(self, "window_s", airm.window_s)
        super().__post_init__()

    @classmethod
    def of(cls, boir: BOIRParams, airm: AIRMParams) -> BOIRAIRMParams:
        """Join a BOIR and an AIRM parameter object."""
        return cls(**boir.to_dict(), **airm.to_dict())  # type: ignore[arg-type]

    @property
    def boir(self) -> BOIRParams:
        """The BOIR part."""
        return BOIRParams.from_dict({s.name: getattr(self, s.name) for s in BOIRParams.spec()})

    @property
    def airm(self) -> AIRMParams:
        """The AIRM part."""
        return AIRMParams.from_dict({s.name: getattr(self, s.name) for s in AIRMParams.spec()})


@dataclass(frozen=True)
class RBII1Params(MethodParams):
    """RBII-1: ``L_i = exp(-k d_i)`` on the Euclidean distance, and the sticky transition.

    Attributes
    ----------
    rate_per_m : float
        k, per metre (5.5; the paper's values per scenario of the authors' recordings are in
        :data:`boir.filters.methods.RBII1_PAPER_RATE_PER_M`).
    switch_probability : float
        Δ of the sticky transition (0.2).
    """

    owner: ClassVar[str] = "RBII-1"

    rate_per_m: float = _positive(5.5, "1/m", node_name="rbii1_rate_per_m")
    switch_probability: float = _switch(0.2)


@dataclass(frozen=True)
class ECFParams(MethodParams):
    """ECF and ECF-geometric: the heading gain k (10)."""

    owner: ClassVar[str] = "ECF"

    heading_gain: float = _positive(10.0, "1", node_name="ecf_heading_gain")


@dataclass(frozen=True)
class CTGParams(MethodParams):
    """CTG: goal inference from progress along the cost-to-go, with the sticky transition.

    Defaults fitted on trials 01–10 of the authors' recordings.

    Attributes
    ----------
    progress_rate_per_m : float
        β, per metre of progress along the path length to a goal (3.87).
    switch_probability : float
        Δ of the sticky transition (0.25).
    """

    owner: ClassVar[str] = "CTG"

    progress_rate_per_m: float = _positive(3.87, "1/m", doc="β, per metre of progress")
    switch_probability: float = _switch(0.25)


@dataclass(frozen=True)
class BOIRCTGParams(MethodParams):
    """BOIR-CTG: BOIR's observation model times CTG's progress term, sticky transition.

    Defaults fitted on trials 01–10 of the authors' recordings.

    Attributes
    ----------
    weight_angle, weight_path : float
        BOIR's w_phi and w_l (0.668, 0.640).
    angle_max_deg, path_max_m : float
        BOIR's normalisation maxima (180 degrees, 25 m).
    progress_rate_per_m : float
        β, per metre (2.76).
    switch_probability : float
        Δ of the sticky transition (0.374).
    """

    owner: ClassVar[str] = "BOIR-CTG"

    weight_angle: float = _positive(0.668, "1", node_name="weight_angle")
    weight_path: float = _positive(0.640, "1", node_name="weight_path")
    angle_max_deg: float = _positive(180.0, "deg", fittable=False)
    path_max_m: float = _positive(25.0, "m", fittable=False, node_name="path_max_m")
    progress_rate_per_m: float = _positive(2.76, "1/m", doc="β, per metre of progress")
    switch_probability: float = _switch(0.374)

    @property
    def boir(self) -> BOIRParams:
        """BOIR's part of the parameters."""
        return BOIRParams.from_dict({s.name: getattr(self, s.name) for s in BOIRParams.spec()})


@dataclass(frozen=True)
class TimeBasedParams(MethodParams):
    """Time-based transitions and evidence, an option of every filtered recogniser.

    With ``dt_i`` the time since the previous step (0 at the first): the switch probability of
    step i is ``Δ_i = (1 - 1/N)(1 - exp(-h dt_i))`` instead of a constant Δ, and the state
    log-likelihood (BOIR's angle and path terms, RBII-1's distance term) is weighted by
    ``dt_i / τ``. Progress terms (CTG) are differences of the path length, already counted
    once per metre however often poses arrive, and are not weighted. AIRM keeps its own clock.
    See ``docs/methods.md`` for the order of the computation.

    Attributes
    ----------
    switch_rate_per_s : float
        h, goal switches per second (>= 0; 0 means the operator never changes goal). 1.
    evidence_time_s : float
        τ, the time one observation stands for, seconds (> 0). 0.25.
    """

    owner: ClassVar[str] = "timing"

    switch_rate_per_s: float = param(
        1.0, "1/s", 0.0, math.inf, high_open=True, doc="h, goal switches per second"
    )
    evidence_time_s: float = param(
        0.25,
        "s",
        0.0,
        math.inf,
        low_open=True,
        high_open=True,
        doc="τ, the time one observation stands for",
    )
