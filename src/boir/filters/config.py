"""Which parameters each method runs with: :class:`MethodConfig`, and named :class:`Variant` s.

The configuration of an evaluation, a stream or a node, below every adapter: a parameter file
(:mod:`boir.io.paramsfile`) is a :class:`MethodConfig` in plain form, a node's parameters
build one (:meth:`boir.ros.config.NodeConfig.method_config`), and
:func:`boir.scoring.evaluation.evaluate` runs with one. Every parameter goes through the
registry's one check (:meth:`boir.filters.methods.Method.params`).

Examples
--------
>>> MethodConfig({"RBII-1": {"rate_per_m": 2.0}}).params_for("RBII-1").rate_per_m
2.0
>>> MethodConfig({"BOIR": {"rate_per_m": 2.0}})
Traceback (most recent call last):
...
boir.errors.ParameterError: BOIR: unknown parameter 'rate_per_m'; expected some of \
weight_angle, weight_path, angle_max_deg, path_max_m, switch_probability
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from boir.errors import ParameterError
from boir.filters.methods import (
    RBII1_PAPER_RATE_PER_M,
    Method,
    get_method,
    method_names,
)
from boir.filters.params import (
    PAPER_AIRM_WINDOW_STEPS,
    BOIRAIRMParams,
    MethodParams,
    RBII1Params,
    TimeBasedParams,
)
from boir.filters.recognizers import Recognizer

__all__ = ["MethodConfig", "ParamsLike", "Variant"]

ParamsLike = MethodParams | Mapping[str, object]


def _params_map(data: Mapping[str, ParamsLike], where: str) -> dict[str, MethodParams]:
    if not isinstance(data, Mapping):
        raise ParameterError(f"{where}: expected a mapping of method name to parameters")
    return {str(name): get_method(str(name)).params(value) for name, value in data.items()}


def _plain_params(data: object, where: str) -> dict[str, object]:
    if data is None:
        return {}
    if not isinstance(data, Mapping):
        raise ParameterError(f"{where}: expected a mapping of parameter name to value")
    return {str(k): v for k, v in data.items()}


@dataclass(frozen=True)
class Variant:
    """A named variant of a registered method: its own name, its base, its parameters.

    A variant runs the base method's model with ``params`` (the base's registry defaults for
    fields not given) and, in a scenario named in ``per_scenario``, with those fields changed
    too. It appears in every table, figure and comparison under ``name``, like a built-in
    method. This is the unit of a parameter file (:mod:`boir.io.paramsfile`).

    Attributes
    ----------
    name : str
        New name; must not be a registered method's (set a built-in's parameters with
        :attr:`MethodConfig.params` instead).
    base : str
        The registered method it runs.
    params : mapping
        ``{field: value}`` by the base's parameter names (``boir methods``).
    per_scenario : mapping
        ``{scenario: {field: value}}``, applied over ``params`` in that scenario.

    Examples
    --------
    >>> v = Variant("BOIR-sharp", "BOIR", {"switch_probability": 0.05},
    ...             {"3": {"weight_angle": 1.0}})
    >>> v.params_for("1").switch_probability, v.params_for("3").weight_angle
    (0.05, 1.0)
    >>> v.method().name, v.method().needs_clicks
    ('BOIR-sharp', False)
    >>> Variant("BOIR", "BOIR")
    Traceback (most recent call last):
    ...
    boir.errors.ParameterError: variant 'BOIR': the name of a registered method; choose a new \
name (a built-in's parameters go under 'methods')
    """

    name: str
    base: str
    params: Mapping[str, object] = field(default_factory=dict)
    per_scenario: Mapping[str, Mapping[str, object]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip() or "," in self.name:
            raise ParameterError(
                f"variant name: expected a non-empty string without commas, got {self.name!r}"
            )
        if ":" in self.name or " " in self.name:
            raise ParameterError(
                f"variant {self.name!r}: a name must not contain ':' or spaces "
                "(--compare A:B and --methods use them as separators)"
            )
        if self.name in method_names():
            raise ParameterError(
                f"variant {self.name!r}: the name of a registered method; choose a new name "
                "(a built-in's parameters go under 'methods')"
            )
        where = f"variant {self.name!r}"
        try:
            spec = get_method(self.base)
        except ParameterError as err:
            raise ParameterError(f"{where}: method: {err}") from None
        params = _plain_params(self.params, f"{where}: params")
        if not isinstance(self.per_scenario, Mapping):
            raise ParameterError(f"{where}: scenarios: expected a mapping of scenario to params")
        per = {
            str(s): _plain_params(v, f"{where}: scenarios[{s!r}]")
            for s, v in self.per_scenario.items()
        }
        # Check every combination now, so a bad value names the variant before anything runs.
        try:
            full = spec.params(params).to_dict()
            object.__setattr__(self, "params", full)
            object.__setattr__(
                self,
                "per_scenario",
                {s: spec.params({**full, **v}).to_dict() for s, v in per.items()},
            )
        except ParameterError as err:
            raise ParameterError(f"{where} (based on {self.base}): {err}") from None

    def params_for(self, scenario: str | None = None) -> MethodParams:
        """The parameter object the variant runs with in ``scenario``."""
        spec = get_method(self.base)
        if scenario is not None and scenario in self.per_scenario:
            return spec.params(self.per_scenario[scenario])
        return spec.params(self.params)

    def method(self) -> Method[MethodParams]:
        """The base's registry entry under this variant's name (its label; a grey colour)."""
        base = get_method(self.base)
        return dataclasses.replace(
            base, name=self.name, label=self.name, colour="#7f7f7f", in_paper=False
        )

    def to_dict(self) -> dict[str, Any]:
        """The variant's entry of a parameter file (every field written)."""
        out: dict[str, Any] = {"name": self.name, "method": self.base, "params": dict(self.params)}
        if self.per_scenario:
            out["scenarios"] = {s: dict(v) for s, v in self.per_scenario.items()}
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Variant:
        """Inverse of :meth:`to_dict` (``name`` and ``method`` required)."""
        if not isinstance(data, Mapping):
            raise ParameterError(f"variant: expected a mapping, got {type(data).__name__}")
        label = repr(data.get("name", "?"))
        unknown = [str(k) for k in data if k not in ("name", "method", "params", "scenarios")]
        if unknown:
            raise ParameterError(
                f"variant {label}: unknown key {', '.join(map(repr, unknown))}; expected "
                "name, method, params, scenarios"
            )
        for key in ("name", "method"):
            if key not in data:
                raise ParameterError(f"variant {label}: missing key {key!r}")
        return cls(
            name=data["name"],
            base=data["method"],
            params=data.get("params") or {},
            per_scenario=data.get("scenarios") or {},
        )


@dataclass(frozen=True)
class MethodConfig:
    """Which parameters each method runs with: method name -> parameter object.

    A method not named takes its registry defaults (:mod:`boir.filters.params`); ``per_scenario``
    overrides them in the scenarios it names. Values may be parameter objects or their dict
    form (the form of a parameter file); both are checked when the config is built.

    Attributes
    ----------
    params : mapping
        ``{method name: params}`` for every scenario.
    per_scenario : mapping
        ``{scenario: {method name: params}}``, taking precedence in that scenario.
    variants : mapping or sequence of Variant
        Named variants (:class:`Variant`), ``{name: Variant}``; they run under their own names
        wherever a method name is accepted.
    timing : TimeBasedParams or None
        Time-based transitions and evidence for every filtered method (BOIR, BOIR-AIRM,
        RBII-1, CTG, BOIR-CTG); None (the default) keeps Δ per step, as the paper.

    Examples
    --------
    >>> MethodConfig().params_for("RBII-1", "3").rate_per_m
    5.5
    >>> MethodConfig.paper().params_for("RBII-1", "3").rate_per_m
    10.0
    >>> MethodConfig({"RBII-1": {"rate_per_m": 2.0}}).params_for("RBII-1", "3").rate_per_m
    2.0
    """

    params: Mapping[str, ParamsLike] = field(default_factory=dict)
    per_scenario: Mapping[str, Mapping[str, ParamsLike]] = field(default_factory=dict)
    variants: Mapping[str, Variant] = field(default_factory=dict)
    timing: TimeBasedParams | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "params", _params_map(self.params, "params"))
        given: Iterable[object] = (
            self.variants.values() if isinstance(self.variants, Mapping) else self.variants
        )
        variants: dict[str, Variant] = {}
        for v in given:
            if not isinstance(v, Variant):
                raise ParameterError(f"variants: expected Variant values, got {type(v).__name__}")
            if v.name in variants:
                raise ParameterError(f"variants: two variants named {v.name!r}")
            variants[v.name] = v
        object.__setattr__(self, "variants", variants)
        if not isinstance(self.per_scenario, Mapping):
            raise ParameterError("per_scenario: expected a mapping of scenario to parameters")
        object.__setattr__(
            self,
            "per_scenario",
            {str(s): _params_map(m, f"per_scenario[{s!r}]") for s, m in self.per_scenario.items()},
        )

    @classmethod
    def paper(cls) -> MethodConfig:
        """The authors' evaluation of their recordings: AIRM's window of 10 steps and RBII-1's
        rate per scenario (:data:`boir.filters.methods.RBII1_PAPER_RATE_PER_M`).

        For ``boir reproduce`` and ``boir replay`` on the authors' recordings only: scenario
        names of other trials mean nothing to it.
        """
        return cls(
            params={"BOIR-AIRM": BOIRAIRMParams(window_steps=PAPER_AIRM_WINDOW_STEPS)},
            per_scenario={
                s: {"RBII-1": RBII1Params(rate_per_m=rate)}
                for s, rate in RBII1_PAPER_RATE_PER_M.items()
            },
        )

    def method(self, name: str) -> Method[MethodParams]:
        """The registry entry of method or variant ``name`` (ParameterError if neither)."""
        if name in self.variants:
            return self.variants[name].method()
        try:
            return get_method(name)
        except ParameterError:
            if not self.variants:
                raise
            known = ", ".join([*method_names(), *self.variants])
            raise ParameterError(f"unknown method {name!r}; expected one of {known}") from None

    def method_names(self) -> tuple[str, ...]:
        """Registered methods, then the variants, in order."""
        return (*method_names(), *self.variants)

    def check_methods(self, names: Iterable[str]) -> tuple[str, ...]:
        """Validate method or variant names (ParameterError names the unknown one)."""
        chosen = tuple(dict.fromkeys(names))
        for name in chosen:
            self.method(name)
        if not chosen:
            raise ParameterError("methods: expected at least one method")
        return chosen

    def with_file(self, other: MethodConfig) -> MethodConfig:
        """This config with ``other`` (a parameter file) on top.

        A method ``other`` names takes ``other``'s parameters everywhere (this config's
        per-scenario entries for it are dropped); ``other``'s variants are added.
        """
        named = set(other.params) | {m for by in other.per_scenario.values() for m in by}
        per: dict[str, dict[str, ParamsLike]] = {}
        for source in (self.per_scenario, other.per_scenario):
            for s, by in source.items():
                for m, p in by.items():
                    if source is other.per_scenario or m not in named:
                        per.setdefault(s, {})[m] = p
        clash = sorted(set(self.variants) & set(other.variants))
        variants = {**{k: v for k, v in self.variants.items() if k not in clash}, **other.variants}
        return MethodConfig(
            params={**{m: p for m, p in self.params.items() if m not in named}, **other.params},
            per_scenario=per,
            variants=variants,
            timing=other.timing if other.timing is not None else self.timing,
        )

    def params_for(self, method: str, scenario: str | None = None) -> MethodParams:
        """The parameters ``method`` (or a variant) runs with in ``scenario``."""
        if method in self.variants:
            return self.variants[method].params_for(scenario)
        spec = get_method(method)
        if scenario is not None:
            override = self.per_scenario.get(scenario, {})
            if method in override:
                return override[method]  # type: ignore[return-value]
        value = self.params.get(method)
        return spec.params(value)

    def rbii1_rate(self, scenario: str) -> float:
        """RBII-1's k for ``scenario``."""
        p = self.params_for("RBII-1", scenario)
        assert isinstance(p, RBII1Params)
        return p.rate_per_m

    def recognizer(self, method: str, scenario: str | None = None) -> Recognizer:
        """A fresh recogniser (class form) of ``method`` configured for ``scenario`` (with
        :attr:`timing` for a filtered method)."""
        spec = self.method(method)
        timing = self.timing if spec.filtered else None
        return spec.recognizer(self.params_for(method, scenario), timing=timing)

    def to_dict(self) -> dict[str, Any]:
        """The plain form of a parameter file (:mod:`boir.io.paramsfile`).

        ``{"methods": {...}, "scenarios": {...}}``, ``"variants": [...]`` (each
        :meth:`Variant.to_dict`) when there are variants, and ``"timing": {...}`` when
        time-based transitions are set.
        """
        out: dict[str, Any] = {
            "methods": {m: p.to_dict() for m, p in self.params.items()},  # type: ignore[union-attr]
            "scenarios": {
                s: {m: p.to_dict() for m, p in by.items()}  # type: ignore[union-attr]
                for s, by in self.per_scenario.items()
            },
        }
        if self.variants:
            out["variants"] = [v.to_dict() for v in self.variants.values()]
        if self.timing is not None:
            out["timing"] = self.timing.to_dict()
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> MethodConfig:
        """Inverse of :meth:`to_dict` (every key optional; unknown keys are refused)."""
        if not isinstance(data, Mapping):
            raise ParameterError(f"method config: expected a mapping, got {type(data).__name__}")
        unknown = [str(k) for k in data if k not in ("methods", "scenarios", "variants", "timing")]
        if unknown:
            raise ParameterError(
                f"method config: unknown key {', '.join(map(repr, unknown))}; "
                "expected 'methods', 'scenarios', 'variants' and/or 'timing'"
            )
        timing = data.get("timing")
        listed = data.get("variants") or []
        if (
            isinstance(listed, Mapping)
            or not isinstance(listed, Sequence)
            or isinstance(listed, str)
        ):
            raise ParameterError(
                "variants: expected a list of {name, method, params, scenarios} entries"
            )
        variants: dict[str, Variant] = {}
        for entry in listed:
            v = Variant.from_dict(entry)
            if v.name in variants:
                raise ParameterError(f"variants: two variants named {v.name!r}")
            variants[v.name] = v
        return cls(
            params=data.get("methods") or {},
            per_scenario=data.get("scenarios") or {},
            variants=variants,
            timing=None if timing is None else TimeBasedParams.from_dict(timing),
        )
