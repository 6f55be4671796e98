"""Evaluate recognisers over trials: traces, per-trial scores, Table I, Table II and η².

This is the paper's evaluation as one pure function: trials in, tables out, no files and no
printing (the CLI and the report are adapters on top). Which recognisers run where follows the
paper: BOIR-AIRM only in scenarios whose trials carry clicks (S3, S4 of the recordings), and
RBII-1 with the authors' distance rate for the scenario.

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

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from boir.errors import DataError, ParameterError
from boir.metrics import TrialScore, paper_rounded, score
from boir.recognizers import (
    METHOD_NAMES,
    RBII1_PAPER_RATE_PER_M,
    AIRMParams,
    BOIRCTGParams,
    BOIRParams,
    CTGParams,
    Recognizer,
    TimeBasedParams,
    make_recognizer,
    run,
)
from boir.stats import (
    PAPER_PAIRS,
    EffectSize,
    Table1Row,
    Table2Row,
    describe,
    eta_squared,
    paired_comparisons,
)
from boir.trial import Trace, Trial

__all__ = [
    "DEFAULT_RBII1_RATE_PER_M",
    "Evaluation",
    "MethodConfig",
    "check_methods",
    "evaluate",
    "methods_for_trial",
]

#: RBII-1's rate (1/m) for a scenario the paper does not name.
DEFAULT_RBII1_RATE_PER_M = 5.5


@dataclass(frozen=True)
class MethodConfig:
    """Parameters for the recognisers of an evaluation (paper defaults).

    Attributes
    ----------
    boir : BOIRParams
        BOIR's observation and transition parameters (shared by BOIR and BOIR-AIRM).
    airm : AIRMParams
        The action model of BOIR-AIRM.
    rbii1_rate_per_m : mapping or float
        RBII-1's k per scenario (the paper's by default) or one value for every scenario.
    rbii1_switch_probability : float
        Δ of RBII-1's transition.
    ecf_heading_gain : float
        k of ECF and ECF-geometric.
    ctg, boir_ctg : CTGParams, BOIRCTGParams
        Parameters of CTG and BOIR-CTG (fitted defaults).
    timing : TimeBasedParams or None
        Time-based transitions and evidence for every filtered method (BOIR, BOIR-AIRM,
        RBII-1, CTG, BOIR-CTG); None (the default) keeps Δ per step, as the paper.
    """

    boir: BOIRParams = field(default_factory=BOIRParams)
    airm: AIRMParams = field(default_factory=AIRMParams)
    rbii1_rate_per_m: Mapping[str, float] | float = field(
        default_factory=lambda: dict(RBII1_PAPER_RATE_PER_M)
    )
    rbii1_switch_probability: float = 0.2
    ecf_heading_gain: float = 10.0
    ctg: CTGParams = field(default_factory=CTGParams)
    boir_ctg: BOIRCTGParams = field(default_factory=BOIRCTGParams)
    timing: TimeBasedParams | None = None

    def rbii1_rate(self, scenario: str) -> float:
        """RBII-1's k for ``scenario``."""
        if isinstance(self.rbii1_rate_per_m, Mapping):
            return float(self.rbii1_rate_per_m.get(scenario, DEFAULT_RBII1_RATE_PER_M))
        return float(self.rbii1_rate_per_m)

    def recognizer(self, method: str, scenario: str) -> Recognizer:
        """A fresh recogniser of ``method`` configured for ``scenario``."""
        timing = {} if self.timing is None else {"timing": self.timing}
        if method == "BOIR":
            return make_recognizer(method, params=self.boir, **timing)
        if method == "BOIR-AIRM":
            return make_recognizer(method, params=self.boir, airm=self.airm, **timing)
        if method == "RBII-1":
            return make_recognizer(
                method,
                rate_per_m=self.rbii1_rate(scenario),
                switch_probability=self.rbii1_switch_probability,
                **timing,
            )
        if method == "CTG":
            return make_recognizer(method, params=self.ctg, **timing)
        if method == "BOIR-CTG":
            return make_recognizer(method, params=self.boir_ctg, **timing)
        return make_recognizer(method, heading_gain=self.ecf_heading_gain)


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


def check_methods(methods: Iterable[str]) -> tuple[str, ...]:
    """Validate method names (ParameterError names the unknown one); keep the given order."""
    chosen = tuple(dict.fromkeys(methods))
    for name in chosen:
        if name not in METHOD_NAMES:
            raise ParameterError(
                f"unknown method {name!r}; expected one of {', '.join(METHOD_NAMES)}"
            )
    if not chosen:
        raise ParameterError("methods: expected at least one method")
    return chosen


def methods_for_trial(trial: Trial, methods: Sequence[str]) -> list[str]:
    """The methods that apply to ``trial``: BOIR-AIRM needs clicks, ECF needs ``term``."""
    out = []
    for name in methods:
        if name == "BOIR-AIRM" and not trial.clicks:
            continue
        if name == "ECF" and trial.observations.term_deg is None:
            continue
        out.append(name)
    return out


def evaluate(
    trials: Sequence[Trial],
    methods: Sequence[str] = METHOD_NAMES,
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
    methods : sequence of str
        Registry names; BOIR-AIRM is skipped for trials without clicks.
    config : MethodConfig, optional
        Recogniser parameters (the paper's by default).
    paper_rounding : bool
        Round each trial's accuracy to a whole percent and log-loss to 2 decimals (half up)
        before every aggregate, as the paper did (METHODS.md §3).
    alpha : float
        Significance level of the Shapiro–Wilk normality check.
    progress : callable, optional
        Called with each trial once it is done (for progress bars).
    """
    chosen = check_methods(methods)
    cfg = config or MethodConfig()
    scores: list[TrialScore] = []
    traces: dict[tuple[str, int, str], Trace] = {}
    for trial in trials:
        truth = trial.truth_per_step
        for method in methods_for_trial(trial, chosen):
            trace = run(cfg.recognizer(method, trial.scenario), trial)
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
