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

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from boir.errors import DataError, ParameterError
from boir.methods import (
    PAPER_PAIRS,
    RBII1_PAPER_RATE_PER_M,
    check_methods,
    get_method,
    method_names,
)
from boir.metrics import TrialScore, paper_rounded, score
from boir.params import (
    PAPER_AIRM_WINDOW_STEPS,
    BOIRAIRMParams,
    MethodParams,
    RBII1Params,
    TimeBasedParams,
)
from boir.recognizers import Recognizer, run
from boir.stats import (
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
    "check_methods",
    "evaluate",
    "methods_for_trial",
]

ParamsLike = MethodParams | Mapping[str, object]


def _params_map(data: Mapping[str, ParamsLike], where: str) -> dict[str, MethodParams]:
    if not isinstance(data, Mapping):
        raise ParameterError(f"{where}: expected a mapping of method name to parameters")
    return {str(name): get_method(str(name)).params(value) for name, value in data.items()}


@dataclass(frozen=True)
class MethodConfig:
    """Which parameters each method runs with: method name -> parameter object.

    A method not named takes its registry defaults (:mod:`boir.params`); ``per_scenario``
    overrides them in the scenarios it names. Values may be parameter objects or their dict
    form (the form of a parameter file); both are checked when the config is built.

    Attributes
    ----------
    params : mapping
        ``{method name: params}`` for every scenario.
    per_scenario : mapping
        ``{scenario: {method name: params}}``, taking precedence in that scenario.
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
    timing: TimeBasedParams | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "params", _params_map(self.params, "params"))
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
        rate per scenario (:data:`boir.methods.RBII1_PAPER_RATE_PER_M`).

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

    def params_for(self, method: str, scenario: str | None = None) -> MethodParams:
        """The parameters ``method`` runs with in ``scenario``."""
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
        spec = get_method(method)
        timing = self.timing if spec.filtered else None
        return spec.recognizer(self.params_for(method, scenario), timing=timing)

    def to_dict(self) -> dict[str, Any]:
        """The plain form of a parameter file: ``{"methods": {...}, "scenarios": {...}}``, and
        ``"timing": {...}`` when time-based transitions are set."""
        out: dict[str, Any] = {
            "methods": {m: p.to_dict() for m, p in self.params.items()},  # type: ignore[union-attr]
            "scenarios": {
                s: {m: p.to_dict() for m, p in by.items()}  # type: ignore[union-attr]
                for s, by in self.per_scenario.items()
            },
        }
        if self.timing is not None:
            out["timing"] = self.timing.to_dict()
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> MethodConfig:
        """Inverse of :meth:`to_dict` (every key optional; unknown keys are refused)."""
        if not isinstance(data, Mapping):
            raise ParameterError(f"method config: expected a mapping, got {type(data).__name__}")
        unknown = [str(k) for k in data if k not in ("methods", "scenarios", "timing")]
        if unknown:
            raise ParameterError(
                f"method config: unknown key {', '.join(map(repr, unknown))}; "
                "expected 'methods', 'scenarios' and/or 'timing'"
            )
        timing = data.get("timing")
        return cls(
            params=data.get("methods") or {},
            per_scenario=data.get("scenarios") or {},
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
    """

    scores: list[TrialScore]
    table1: list[Table1Row]
    table2: list[Table2Row]
    effect_sizes: list[EffectSize]
    traces: dict[tuple[str, int, str], Trace]


def methods_for_trial(trial: Trial, methods: Sequence[str]) -> list[str]:
    """The methods that apply to ``trial``: BOIR-AIRM needs clicks, ECF needs ``term``."""
    return [name for name in methods if get_method(name).applies_to(trial)]


def evaluate(
    trials: Sequence[Trial],
    methods: Sequence[str] | None = None,
    *,
    config: MethodConfig | None = None,
    paper_rounding: bool = False,
    alpha: float = 0.05,
    progress: Callable[[Trial], object] | None = None,
) -> Evaluation:
    """Run ``methods`` over ``trials`` and compute the paper's tables.

    Parameters
    ----------
    trials : sequence of Trial
    methods : sequence of str, optional
        Registry names (default every registered method); a method is skipped on trials
        without the data it needs (BOIR-AIRM without clicks, ECF without ``term``).
    config : MethodConfig, optional
        Parameters per method (the registry defaults otherwise; :meth:`MethodConfig.paper`
        for the authors' recordings).
    paper_rounding : bool
        Round each trial's accuracy to a whole percent and log-loss to 2 decimals (half up)
        before every aggregate, as the paper did (docs/methods.md §8).
    alpha : float
        Significance level of the Shapiro–Wilk normality check.
    progress : callable, optional
        Called with each trial once it is done (for progress bars).
    """
    chosen = check_methods(method_names() if methods is None else methods)
    cfg = config or MethodConfig()
    scores: list[TrialScore] = []
    traces: dict[tuple[str, int, str], Trace] = {}
    for trial in trials:
        truth = trial.truth_per_step
        for method in methods_for_trial(trial, chosen):
            if trial.goal_events or (cfg.timing is not None and get_method(method).filtered):
                # A goal set that changes, or time-based transitions: the class form, which
                # follows both step by step.
                trace = run(cfg.recognizer(method, trial.scenario), trial)
                trace = Trace(method=method, log_belief=trace.log_belief)
            else:
                # The function form: the whole trial's arrays at once (same values as the
                # class form's step loop, which a test checks).
                log_belief = get_method(method).log_beliefs(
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
            s = score(trace, truth, trial.scenario, trial.trial)
            scores.append(paper_rounded(s) if paper_rounding else s)
        if progress is not None:
            progress(trial)
    # Bonferroni's family is the paper's set of comparisons in the scenario (3, or 6 where
    # BOIR-AIRM applies), whichever methods were asked for, so p-values do not depend on it.
    with_clicks = {t.scenario for t in trials if t.clicks}
    family = {
        t.scenario: sum(
            1 for pair in PAPER_PAIRS if t.scenario in with_clicks or "BOIR-AIRM" not in pair
        )
        for t in trials
    }
    return Evaluation(
        scores=scores,
        table1=describe(scores),
        table2=paired_comparisons(scores, alpha=alpha, comparisons=family),
        effect_sizes=eta_squared(scores),
        traces=traces,
    )
