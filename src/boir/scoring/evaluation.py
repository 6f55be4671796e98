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

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from boir.errors import DataError, ParameterError
from boir.filters.config import MethodConfig, Variant
from boir.filters.methods import PAPER_PAIRS, check_methods
from boir.filters.recognizers import run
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
