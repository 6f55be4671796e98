"""Evaluate recognisers over trials: traces, per-trial scores, Table I, Table II and η².

This is the paper's evaluation as one pure function: trials in, tables out, no files and no
printing (the CLI and the report are adapters on top). Which recognisers run where follows the
paper: BOIR-AIRM only in scenarios whose trials carry clicks (S3, S4 of the recordings), and
each method with the parameters of a :class:`MethodConfig` (registry defaults, or the
authors' settings for their recordings with :meth:`MethodConfig.paper`).

Examples
--------
>>> import numpy as np
>>> from boir.trial import Observations, Trial
>>> obs = Observations(angle_deg=np.array([[5.0, 90.0]] * 3), path_m=np.array([[2.0, 6.0]] * 3),
...                    euclid_m=np.array([[2.0, 5.0]] * 3), term_deg=np.array([[170.0, 90.0]] * 3))
>>> trial = Trial("1", 1, ("a", "b"), np.arange(3.0), obs, truth_sequence=(0,))
>>> result = evaluate([trial], methods=("BOIR", "ECF"))
>>> [(s.method, s.accuracy) for s in result.scores]
[('BOIR', 100.0), ('ECF', 100.0)]
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from boir.errors import DataError, ParameterError
from boir.filters.methods import (
    PAPER_PAIRS,
    RBII1_PAPER_RATE_PER_M,
    Method,
    check_methods,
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
from boir.filters.recognizers import Recognizer, run
from boir.scoring.metrics import SegmentRow, TrialScore, paper_rounded, score, settle_segments
from boir.scoring.stats import (
    BOOTSTRAP_RESAMPLES,
    EffectSize,
    Table1Row,
    Table2Row,
    describe,
    eta_squared,
    paired_comparisons,
)
from boir.trial import Trace, Trial

__all__ = [
    "Evaluation",
    "MethodConfig",
    "SegmentRow",
    "TrialResults",
    "Variant",
    "check_methods",
    "evaluate",
    "evaluate_trials",
    "methods_for_trial",
    "summarize",
]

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

    def method(self) -> Method:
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

    def method(self, name: str) -> Method:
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


@dataclass(frozen=True)
class Evaluation:
    """Everything an evaluation computed.

    Attributes
    ----------
    scores : list of TrialScore
        Per trial and method, rounded if the evaluation used paper rounding.
    table1, table2, effect_sizes : lists of rows
        Table I, Table II and η² of the paper, from ``scores``.
    traces : dict
        ``(scenario, trial, method) -> Trace``, the beliefs behind the scores.
    segments : list of SegmentRow
        How each method settled in each segment of each trial (``segments.csv``).
    config : MethodConfig
        The parameters every method ran with.
    """

    scores: list[TrialScore]
    table1: list[Table1Row]
    table2: list[Table2Row]
    effect_sizes: list[EffectSize]
    traces: dict[tuple[str, int, str], Trace]
    segments: list[SegmentRow] = field(default_factory=list)
    config: MethodConfig = field(default_factory=MethodConfig)


def methods_for_trial(
    trial: Trial,
    methods: Sequence[str],
    config: MethodConfig | None = None,
    *,
    scenario_has_clicks: bool | None = None,
) -> list[str]:
    """The methods that apply to ``trial``: BOIR-AIRM needs clicks, ECF needs ``term``.

    With ``scenario_has_clicks`` (whether any trial of the trial's scenario has clicks), a
    click-using method runs on every trial of a scenario with clicks, a trial without clicks
    included (its beliefs are then BOIR's), so its scores pair with the others' by trial.
    """
    cfg = config or MethodConfig()
    out = []
    for name in methods:
        method = cfg.method(name)
        if method.needs_clicks and scenario_has_clicks is not None:
            has_term = not method.needs_term or trial.observations.term_deg is not None
            if scenario_has_clicks and has_term:
                out.append(name)
        elif method.applies_to(trial):
            out.append(name)
    return out


@dataclass(frozen=True)
class TrialResults:
    """What an evaluation computes trial by trial, before its tables (:func:`evaluate_trials`).

    Results of disjoint sets of scenarios concatenate (:meth:`join`); :func:`summarize` makes
    the tables, so that evaluating scenario by scenario and summarizing once gives what
    :func:`evaluate` gives for all the trials at once.

    Attributes
    ----------
    scores, traces, segments
        As :class:`Evaluation`'s, in the trials' order.
    methods : tuple of str
        The methods run (checked names).
    scenarios : tuple of str
        The trials' scenarios, in order of first appearance.
    with_clicks : frozenset of str
        The scenarios in which some trial has clicks (BOIR-AIRM runs there).
    config : MethodConfig
    """

    scores: list[TrialScore]
    traces: dict[tuple[str, int, str], Trace]
    segments: list[SegmentRow]
    methods: tuple[str, ...]
    scenarios: tuple[str, ...]
    with_clicks: frozenset[str]
    config: MethodConfig = field(default_factory=MethodConfig)

    @staticmethod
    def join(parts: Sequence[TrialResults]) -> TrialResults:
        """The results of ``parts`` (of distinct scenarios, the same methods) as one."""
        if not parts:
            raise ParameterError("TrialResults.join: expected at least one part")
        first = parts[0]
        seen: set[str] = set()
        for part in parts:
            if part.methods != first.methods or part.config != first.config:
                raise ParameterError(
                    "TrialResults.join: every part must come from the same methods and config"
                )
            if seen & set(part.scenarios):
                raise ParameterError(
                    f"TrialResults.join: scenario(s) {sorted(seen & set(part.scenarios))} in "
                    "two parts"
                )
            seen |= set(part.scenarios)
        return TrialResults(
            scores=[s for part in parts for s in part.scores],
            traces={k: v for part in parts for k, v in part.traces.items()},
            segments=[s for part in parts for s in part.segments],
            methods=first.methods,
            scenarios=tuple(s for part in parts for s in part.scenarios),
            with_clicks=frozenset().union(*(part.with_clicks for part in parts)),
            config=first.config,
        )


def _check_compare(
    cfg: MethodConfig, chosen: Sequence[str], compare: Sequence[tuple[str, str]] | None
) -> None:
    for a, b in compare or ():
        cfg.check_methods([a, b])
        for name in (a, b):
            if name not in chosen:
                raise ParameterError(
                    f"--compare {a}:{b}: {name!r} is not among the methods run "
                    f"({', '.join(chosen)})"
                )


def evaluate_trials(
    trials: Sequence[Trial],
    methods: Sequence[str] | None = None,
    *,
    config: MethodConfig | None = None,
    paper_rounding: bool = False,
    progress: Callable[[Trial], object] | None = None,
) -> TrialResults:
    """Run ``methods`` over ``trials``: their traces, scores and segments, no tables yet.

    The parameters are :func:`evaluate`'s; a scenario's trials must all be in ``trials``
    (whether BOIR-AIRM runs in a scenario depends on all of them). :func:`summarize` makes
    the tables.
    """
    cfg = config or MethodConfig()
    chosen = cfg.check_methods(cfg.method_names() if methods is None else methods)
    with_clicks = {t.scenario for t in trials if t.clicks}
    scores: list[TrialScore] = []
    traces: dict[tuple[str, int, str], Trace] = {}
    segments: list[SegmentRow] = []
    for trial in trials:
        truth = trial.truth_per_step
        applicable = methods_for_trial(
            trial, chosen, cfg, scenario_has_clicks=trial.scenario in with_clicks
        )
        for method in applicable:
            if trial.goal_events or (cfg.timing is not None and cfg.method(method).filtered):
                # A goal set that changes, or time-based transitions: the class form, which
                # follows both step by step.
                trace = run(cfg.recognizer(method, trial.scenario), trial)
                trace = Trace(method=method, log_belief=trace.log_belief)
            else:
                # The function form: the whole trial's arrays at once (same values as the
                # class form's step loop, which a test checks).
                log_belief = cfg.method(method).log_beliefs(
                    trial, cfg.params_for(method, trial.scenario)
                )
                trace = Trace(method=method, log_belief=log_belief)
            traces[(trial.scenario, trial.trial, method)] = trace
            zero = np.flatnonzero(np.isneginf(trace.log_belief[np.arange(trial.n_steps), truth]))
            if zero.size:
                # Log-loss would be infinite, and every aggregate with it: say where and why.
                step = int(zero[0])
                raise DataError(
                    f"scenario {trial.scenario} trial {trial.trial}, method {method}: the true "
                    f"goal {trial.goal_names[truth[step]]!r} has probability 0 at step {step} "
                    f"(path length {trial.observations.path_m[step, truth[step]]} m: unreachable "
                    "from that pose?); log-loss would be infinite"
                )
            s = score(trace, truth, trial.scenario, trial.trial, trial.time_s)
            scores.append(paper_rounded(s) if paper_rounding else s)
            segments += [
                SegmentRow(trial.scenario, trial.trial, method, trial.goal_names[seg.goal], seg)
                for seg in settle_segments(trace.estimate, truth, trial.time_s)
            ]
        if progress is not None:
            progress(trial)
    return TrialResults(
        scores=scores,
        traces=traces,
        segments=segments,
        methods=tuple(chosen),
        scenarios=tuple(dict.fromkeys(t.scenario for t in trials)),
        with_clicks=frozenset(with_clicks),
        config=cfg,
    )


def summarize(
    results: TrialResults,
    *,
    alpha: float = 0.05,
    compare: Sequence[tuple[str, str]] | None = None,
    ci_resamples: int | None = BOOTSTRAP_RESAMPLES,
    seed: int = 0,
) -> Evaluation:
    """The :class:`Evaluation` of ``results``: Table I, Table II and η² of their scores.

    The parameters are :func:`evaluate`'s.
    """
    _check_compare(results.config, results.methods, compare)
    scores = results.scores
    if compare is None:
        # Bonferroni's family is the paper's set of comparisons in the scenario (3, or 6 where
        # BOIR-AIRM applies), whichever methods were asked for, so p-values do not depend on it.
        family: dict[str, int] | None = {
            scenario: sum(
                1
                for pair in PAPER_PAIRS
                if scenario in results.with_clicks or "BOIR-AIRM" not in pair
            )
            for scenario in results.scenarios
        }
        pairs: Sequence[tuple[str, str]] = PAPER_PAIRS
    else:
        family, pairs = None, compare
    return Evaluation(
        scores=scores,
        table1=describe(scores, ci_resamples=ci_resamples, seed=seed),
        table2=paired_comparisons(scores, alpha=alpha, comparisons=family, pairs=pairs),
        effect_sizes=eta_squared(scores),
        traces=results.traces,
        segments=results.segments,
        config=results.config,
    )


def evaluate(
    trials: Sequence[Trial],
    methods: Sequence[str] | None = None,
    *,
    config: MethodConfig | None = None,
    paper_rounding: bool = False,
    alpha: float = 0.05,
    progress: Callable[[Trial], object] | None = None,
    compare: Sequence[tuple[str, str]] | None = None,
    ci_resamples: int | None = BOOTSTRAP_RESAMPLES,
    seed: int = 0,
) -> Evaluation:
    """Run ``methods`` over ``trials`` and compute the paper's tables.

    :func:`evaluate_trials` then :func:`summarize`, which a caller may also call scenario by
    scenario and once.

    Parameters
    ----------
    trials : sequence of Trial
    methods : sequence of str, optional
        Registry or variant names (default every registered method, then ``config``'s
        variants); a method is skipped on trials without the data it needs (ECF without
        ``term``); a click-using method (BOIR-AIRM) runs on every trial of a scenario in which
        any trial has clicks, and on none of the others.
    config : MethodConfig, optional
        Parameters per method and named variants (the registry defaults otherwise;
        :meth:`MethodConfig.paper` for the authors' recordings).
    paper_rounding : bool
        Round each trial's accuracy to a whole percent and log-loss to 2 decimals (half up)
        before every aggregate, as the paper did (docs/methods.md §8).
    alpha : float
        Significance level of the Shapiro–Wilk normality check.
    progress : callable, optional
        Called with each trial once it is done (for progress bars).
    compare : sequence of (str, str), optional
        The pairs of Table II; Bonferroni's family is the number of them compared in a
        scenario. Default: the paper's pairs, with the paper's family (3, or 6 where
        BOIR-AIRM applies), whichever methods were run.
    ci_resamples : int or None
        Bootstrap resamples of Table I's intervals (None: none).
    seed : int
        Seed of the bootstrap.
    """
    cfg = config or MethodConfig()
    chosen = cfg.check_methods(cfg.method_names() if methods is None else methods)
    _check_compare(cfg, chosen, compare)  # before any work
    results = evaluate_trials(
        trials, chosen, config=cfg, paper_rounding=paper_rounding, progress=progress
    )
    return summarize(results, alpha=alpha, compare=compare, ci_resamples=ci_resamples, seed=seed)
