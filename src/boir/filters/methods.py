"""The method registry: the one place that knows which recognisers exist.

A :class:`Method` says everything the rest of boir needs about one recogniser: its name (as the
paper's tables spell it), its parameter type (:mod:`boir.filters.params`), its class form (a
:class:`~boir.filters.recognizers.Recognizer` for streaming), its function form (log-beliefs of a
whole trial, for evaluation), which data it needs (clicks, the authors' ``term``), and its colour
and label in reports. ``evaluate``, :class:`~boir.stream.StreamingRecognizer`, the CLI, the report,
the ROS core and the statistics all ask this module; adding a method is one :func:`register`
call plus its model code.

Built in, in the order of the paper's tables: ``BOIR``, ``BOIR-AIRM``, ``RBII-1``, ``ECF``,
``ECF-geometric``; then, beyond the paper, ``CTG`` and ``BOIR-CTG`` (``docs/methods.md``).

Examples
--------
>>> method_names()
('BOIR', 'BOIR-AIRM', 'RBII-1', 'ECF', 'ECF-geometric', 'CTG', 'BOIR-CTG')
>>> get_method("RBII-1").params_type().rate_per_m
5.5
>>> make_recognizer("RBII-1", {"rate_per_m": 10.0}).rate_per_m
10.0
>>> get_method("Kalman")
Traceback (most recent call last):
...
boir.errors.ParameterError: unknown method 'Kalman'; expected one of BOIR, BOIR-AIRM, \
RBII-1, ECF, ECF-geometric, CTG, BOIR-CTG
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Generic, TypeVar

import boir.filters.kernels as kernels
import boir.filters.params as parameters
import boir.filters.recognizers as recognizers
from boir.errors import ParameterError
from boir.filters.fitrules import AIRM_RULES, BOIR_RULES, FitRules, fitted_names
from boir.filters.kernels import BatchKernel
from boir.filters.params import MethodParams, TimeBasedParams
from boir.filters.recognizers import Recognizer, Timed
from boir.trial import FloatArray, Trial

__all__ = [
    "BUILT_IN_METHODS",
    "PAPER_METHOD_ORDER",
    "PAPER_PAIRS",
    "RBII1_PAPER_RATE_PER_M",
    "Method",
    "check_methods",
    "get_method",
    "make_params",
    "make_recognizer",
    "method_colour",
    "method_label",
    "method_names",
    "methods",
    "node_parameter_defaults",
    "register",
    "registered",
    "unregister",
]

#: RBII-1's distance rate k (1/m) per scenario of the authors' recordings, as they ran it.
#: Used only for those recordings (``boir reproduce``, ``boir replay``) or when a parameter
#: file asks for it (:meth:`boir.filters.config.MethodConfig.paper`), never because of a name.
RBII1_PAPER_RATE_PER_M: Mapping[str, float] = {"1": 5.5, "2": 5.5, "3": 10.0, "4": 9.0}

#: The methods of the paper's evaluation (with ECF-geometric, the heading ECF meant), in its
#: tables' order: what the CLI runs without ``--methods``, so that ``boir reproduce`` writes the
#: paper's tables. CTG and BOIR-CTG (beyond the paper) follow them in the registry.
PAPER_METHOD_ORDER: tuple[str, ...] = ("BOIR", "BOIR-AIRM", "RBII-1", "ECF", "ECF-geometric")

#: The paper's Table II pairs ``(method_a, method_b)``, in its order; statistics are of a − b.
PAPER_PAIRS: tuple[tuple[str, str], ...] = (
    ("BOIR", "RBII-1"),
    ("BOIR", "ECF"),
    ("ECF", "RBII-1"),
    ("BOIR-AIRM", "BOIR"),
    ("BOIR-AIRM", "RBII-1"),
    ("BOIR-AIRM", "ECF"),
)

P = TypeVar("P", bound=MethodParams)


@dataclass(frozen=True)
class Method(Generic[P]):
    """One registered recogniser, and everything it can do.

    Attributes
    ----------
    name : str
        Registry name, as tables and the CLI spell it.
    params_type : type of MethodParams
        Its parameter object: ``params_type()`` holds the defaults (the only copy), its
        :meth:`~boir.filters.params.MethodParams.spec` the units, ranges, which fields a fit
        may change and the names a node takes them under (:attr:`node_names`).
    make : callable
        Class form: ``make(params) -> Recognizer`` (a fresh recogniser, for streaming).
    log_beliefs : callable
        Function form: ``log_beliefs(trial, params) -> (T, N)`` log-posterior of every step.
    needs_clicks : bool
        Only meaningful on trials with operator clicks (skipped on others by ``evaluate``).
    needs_term : bool
        Needs the authors' ``term_deg`` observation (skipped on trials without it).
    colour, label : str
        How reports draw and name it.
    in_paper : bool
        One of the methods of the paper's Table I (η² is computed over those).
    filtered : bool
        A recursive filter: takes time-based transitions and evidence
        (:class:`~boir.filters.params.TimeBasedParams`; its class form is then
        :class:`~boir.filters.recognizers.Timed`).
    kernel : BatchKernel or None
        Its batched kernel (:mod:`boir.filters.kernels`), which fits and sweeps run; None:
        they run its function form, setting by setting (slower, the same numbers).
    fit_rules : FitRules
        The coordinates it is fitted in, where they are not its fields
        (:mod:`boir.filters.fitrules`; BOIR's rates).
    """

    name: str
    params_type: type[P]
    make: Callable[[P], Recognizer]
    log_beliefs: Callable[[Trial, P], FloatArray]
    needs_clicks: bool = False
    needs_term: bool = False
    colour: str = "#7f7f7f"
    label: str = ""
    in_paper: bool = False
    filtered: bool = False
    kernel: BatchKernel | None = None
    fit_rules: FitRules = field(default_factory=FitRules)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise ParameterError(f"method name: expected a non-empty string, got {self.name!r}")
        if not (isinstance(self.params_type, type) and issubclass(self.params_type, MethodParams)):
            raise ParameterError(
                f"method {self.name}: params_type must be a subclass of "
                "boir.filters.params.MethodParams"
            )
        if self.kernel is not None and not isinstance(self.kernel, BatchKernel):
            raise ParameterError(
                f"method {self.name}: kernel: expected a boir.filters.kernels.BatchKernel or "
                f"None, got {type(self.kernel).__name__}"
            )
        if not isinstance(self.fit_rules, FitRules):
            raise ParameterError(
                f"method {self.name}: fit_rules: expected a boir.filters.fitrules.FitRules, "
                f"got {type(self.fit_rules).__name__}"
            )
        self.fit_rules.check(self.params_type, self.name)
        if not self.label:
            object.__setattr__(self, "label", self.name)

    def params(self, value: MethodParams | Mapping[str, object] | None = None) -> P:
        """``value`` as this method's parameter object (defaults for None, a dict is parsed).

        The one check of a method's parameters: a field the method does not have, or a value
        out of its range, is a ParameterError naming the method, the field and the range.
        """
        if value is None:
            return self.params_type()
        if isinstance(value, self.params_type):
            return value
        if isinstance(value, Mapping):
            return self.params_type.from_dict(value)
        raise ParameterError(
            f"method {self.name}: expected {self.params_type.__name__} or a mapping, "
            f"got {type(value).__name__}"
        )

    def defaults(self) -> dict[str, float]:
        """The default parameters that are set, as floats (AIRM's unused window left out)."""
        return {k: float(v) for k, v in self.params_type().to_dict().items() if v is not None}

    @property
    def node_names(self) -> dict[str, str]:
        """``{node parameter name: field}`` (:attr:`~boir.filters.params.ParamSpec.node_name`)."""
        return {s.node_name: s.name for s in self.params_type.spec() if s.node_name}

    def fitted_names(self) -> tuple[tuple[str, str], ...]:
        """``(field, name in the fit space)`` of every field a fit changes, in the fit's order:
        what ``boir methods`` lists and ``boir fit`` fits."""
        return fitted_names(self.params_type, self.fit_rules)

    def recognizer(
        self,
        params: MethodParams | Mapping[str, object] | None = None,
        *,
        timing: TimeBasedParams | None = None,
    ) -> Recognizer:
        """A fresh recogniser (class form) with ``params`` (and time-based transitions)."""
        recognizer = self.make(self.params(params))
        if timing is not None:
            if not self.filtered or not isinstance(recognizer, Timed):
                raise ParameterError(
                    f"timing: {self.name} is memoryless (not a filtered method); time-based "
                    "transitions apply to filtered methods only (BOIR, BOIR-AIRM, RBII-1, CTG, "
                    "BOIR-CTG)"
                )
            recognizer.use_timing(timing)
        return recognizer

    def applies_to(self, trial: Trial) -> bool:
        """Whether the trial has the data this method needs."""
        if self.needs_clicks and not trial.clicks:
            return False
        return not (self.needs_term and trial.observations.term_deg is None)


class _Registry:
    """Name -> Method, in registration order."""

    def __init__(self) -> None:
        self._methods: dict[str, Method[MethodParams]] = {}

    def register(self, method: Method[Any], *, replace: bool = False) -> None:
        if not isinstance(method, Method):
            raise ParameterError(f"register: expected a Method, got {type(method).__name__}")
        if method.name in self._methods and not replace:
            raise ParameterError(f"method {method.name!r} is already registered")
        # Held by the base parameter type: a caller of get_method knows the name, not the type.
        self._methods[method.name] = method

    def unregister(self, name: str) -> None:
        self.get(name)
        del self._methods[name]

    def get(self, name: str) -> Method[MethodParams]:
        try:
            return self._methods[name]
        except (KeyError, TypeError):
            # The one place an unknown method name is reported.
            raise ParameterError(
                f"unknown method {name!r}; expected one of {', '.join(self._methods)}"
            ) from None

    def names(self) -> tuple[str, ...]:
        return tuple(self._methods)


_REGISTRY = _Registry()


def register(method: Method[P], *, replace: bool = False) -> Method[P]:
    """Add ``method`` to the registry (ParameterError if its name is taken, unless ``replace``)."""
    _REGISTRY.register(method, replace=replace)
    return method


def unregister(name: str) -> None:
    """Remove a method (ParameterError if unknown)."""
    _REGISTRY.unregister(name)


@contextmanager
def registered(method: Method[P]) -> Iterator[Method[P]]:
    """Register ``method`` for the duration of a ``with`` block (tests, experiments)."""
    register(method)
    try:
        yield method
    finally:
        unregister(method.name)


def get_method(name: str) -> Method[MethodParams]:
    """The registered method called ``name``; ParameterError listing the known names."""
    return _REGISTRY.get(name)


def method_names() -> tuple[str, ...]:
    """Registered names, in registration order (the paper's order for the built-in ones)."""
    return _REGISTRY.names()


def methods() -> tuple[Method[MethodParams], ...]:
    """Registered methods, in registration order."""
    return tuple(_REGISTRY.get(n) for n in _REGISTRY.names())


def method_colour(name: str, default: str | None = None) -> str | None:
    """The report colour of method ``name`` (``default`` for an unregistered name)."""
    try:
        return get_method(name).colour
    except ParameterError:
        return default


def method_label(name: str) -> str:
    """How reports name method ``name`` (the name itself for an unregistered one)."""
    try:
        return get_method(name).label
    except ParameterError:
        return name


def check_methods(names: Iterable[str]) -> tuple[str, ...]:
    """Validate method names (ParameterError names the unknown one); keep the given order."""
    chosen = tuple(dict.fromkeys(names))
    for name in chosen:
        get_method(name)
    if not chosen:
        raise ParameterError("methods: expected at least one method")
    return chosen


def make_params(name: str, params: MethodParams | Mapping[str, object] | None = None) -> Any:
    """The parameter object of method ``name`` (its defaults, or ``params`` checked)."""
    return get_method(name).params(params)


def make_recognizer(
    name: str,
    params: MethodParams | Mapping[str, object] | None = None,
    *,
    timing: TimeBasedParams | None = None,
    **fields: object,
) -> Recognizer:
    """A fresh recogniser of method ``name``.

    ``params`` is the method's parameter object or its dict form; keyword arguments override
    single fields (``make_recognizer("RBII-1", rate_per_m=10.0)``). For BOIR-AIRM,
    ``params=BOIRParams(...)`` and ``airm=AIRMParams(...)`` may also be given separately.
    ``timing`` gives a filtered method time-based transitions and evidence.
    """
    method = get_method(name)
    if (
        isinstance(params, parameters.BOIRParams)
        and method.params_type is parameters.BOIRAIRMParams
    ):
        airm = fields.pop("airm", None)
        params = parameters.BOIRAIRMParams.of(
            params, airm if isinstance(airm, parameters.AIRMParams) else parameters.AIRMParams()
        )
    elif "airm" in fields and method.params_type is parameters.BOIRAIRMParams:
        airm = fields.pop("airm")
        if airm is not None:
            if not isinstance(airm, parameters.AIRMParams):
                raise ParameterError(f"method {name}: airm: expected AIRMParams")
            params = parameters.BOIRAIRMParams.of(parameters.BOIRParams(), airm)
    if fields:
        base = method.params(params).to_dict()
        params = {**base, **fields}
    return method.recognizer(params, timing=timing)


# ---- the built-in methods ------------------------------------------------------------------


def _boir_beliefs(trial: Trial, p: parameters.BOIRParams) -> FloatArray:
    return recognizers.boir_log_beliefs(trial.observations, params=p)


def _boir_airm_beliefs(trial: Trial, p: parameters.BOIRAIRMParams) -> FloatArray:
    return recognizers.boir_log_beliefs(
        trial.observations,
        trial.click_goal_per_step,
        params=p.boir,
        airm=p.airm,
        time_s=trial.time_s,
    )


def _rbii1_beliefs(trial: Trial, p: parameters.RBII1Params) -> FloatArray:
    return recognizers.rbii1_log_beliefs(
        trial.observations, rate_per_m=p.rate_per_m, switch_probability=p.switch_probability
    )


register(
    Method(
        "BOIR",
        parameters.BOIRParams,
        make=lambda p: recognizers.BOIR(p),
        log_beliefs=_boir_beliefs,
        colour="#1f77b4",
        in_paper=True,
        filtered=True,
        kernel=kernels.BOIR_KERNEL,
        fit_rules=BOIR_RULES,
    )
)
register(
    Method(
        "BOIR-AIRM",
        parameters.BOIRAIRMParams,
        make=lambda p: recognizers.BOIR(p.boir, p.airm),
        log_beliefs=_boir_airm_beliefs,
        needs_clicks=True,
        colour="#2ca02c",
        in_paper=True,
        filtered=True,
        kernel=kernels.BOIR_AIRM_KERNEL,
        fit_rules=AIRM_RULES,
    )
)
register(
    Method(
        "RBII-1",
        parameters.RBII1Params,
        make=lambda p: recognizers.RBII1(p.rate_per_m, p.switch_probability),
        log_beliefs=_rbii1_beliefs,
        colour="#d62728",
        in_paper=True,
        filtered=True,
        kernel=kernels.DISTANCE_KERNEL,
    )
)


def _ecf_method(
    name: str,
    recognizer: Callable[[float], Recognizer],
    log_beliefs: Callable[..., FloatArray],
    kernel: BatchKernel,
    *,
    colour: str,
    needs_term: bool = False,
    in_paper: bool = False,
) -> Method[parameters.ECFParams]:
    # ECF and ECF-geometric: one parameter (the heading gain), passed the same way to both forms.
    return Method(
        name,
        parameters.ECFParams,
        make=lambda p: recognizer(p.heading_gain),
        log_beliefs=lambda trial, p: log_beliefs(trial.observations, heading_gain=p.heading_gain),
        needs_term=needs_term,
        colour=colour,
        in_paper=in_paper,
        kernel=kernel,
    )


register(
    _ecf_method(
        "ECF",
        recognizers.ECF,
        recognizers.ecf_log_beliefs,
        kernels.ECF_KERNEL,
        needs_term=True,
        colour="#ff7f0e",
        in_paper=True,
    )
)
register(
    _ecf_method(
        "ECF-geometric",
        recognizers.ECFGeometric,
        recognizers.ecf_geometric_log_beliefs,
        kernels.ECF_GEOMETRIC_KERNEL,
        colour="#9467bd",
    )
)


# ---- beyond the paper ------------------------------------------------------------------------

register(
    Method(
        "CTG",
        parameters.CTGParams,
        make=lambda p: recognizers.CTG(p),
        log_beliefs=lambda trial, p: recognizers.ctg_log_beliefs(trial.observations, params=p),
        colour="#8c564b",
        filtered=True,
        kernel=kernels.CTG_KERNEL,
    )
)
register(
    Method(
        "BOIR-CTG",
        parameters.BOIRCTGParams,
        make=lambda p: recognizers.BOIRCTG(p),
        log_beliefs=lambda trial, p: recognizers.boir_ctg_log_beliefs(trial.observations, params=p),
        colour="#17becf",
        filtered=True,
        kernel=kernels.BOIR_CTG_KERNEL,
    )
)

#: The built-in methods, whose node parameters a node offers (:func:`node_parameter_defaults`).
BUILT_IN_METHODS: tuple[str, ...] = method_names()


def node_parameter_defaults() -> dict[str, float]:
    """Every node parameter of the built-in methods with its default, in declaration order.

    A node parameter (:attr:`boir.filters.params.ParamSpec.node_name`) sets the field of that
    name in every method that declares it; its default is the field's default in the first
    built-in method that has it (BOIR's ``weight_angle`` = 0.6), read from the parameter class.

    Examples
    --------
    >>> node_parameter_defaults()["rbii1_rate_per_m"], node_parameter_defaults()["airm_window_s"]
    (5.5, 10.0)
    """
    out: dict[str, float] = {}
    for name in BUILT_IN_METHODS:
        for spec in get_method(name).params_type.spec():
            if spec.node_name and spec.node_name not in out and spec.default is not None:
                out[spec.node_name] = float(spec.default)
    return out
