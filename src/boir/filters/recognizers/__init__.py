"""Intent recognisers: BOIR (with or without AIRM) and the paper's baselines.

Each recogniser comes twice, and the two forms agree (a test runs them side by side):

* a class with one protocol, :class:`Recognizer` — ``reset(n_goals)``, then
  ``step(observation, click=..., time_s=...)`` returning the posterior — for streaming use;
* a function over a whole trial's arrays (``boir_log_beliefs`` ...) returning the
  log-posterior of every step, for batch evaluation.

=================  ==============================================================================
``base``           the :class:`Recognizer` protocol, step checks, the filter's step, :func:`run`
``boir``           BOIR (paper Eq. 1-8): angle and path-length evidence, sticky transition, AIRM
``rbii1``          RBII-1, the paper's baseline: decay of the straight-line distance
``ecf``            ECF and ECF-geometric, the paper's memoryless baselines
``ctg``            CTG and BOIR-CTG (beyond the paper): progress along the cost-to-go
=================  ==============================================================================

What a recogniser may offer beyond :class:`Recognizer` is a protocol of its own, checked with
``isinstance``: :class:`FastStepper` (a step on plain lists, the streaming fast path),
:class:`GoalSetChanger` (goals join and leave), :class:`Timed` (time-based transitions),
:class:`ReportsUpdate` (whether the last step used its observation). Every built-in recogniser
offers the first, second and fourth; the filtered ones the third.

Which recognisers exist, under which names and with which parameters, is the registry's
business (:mod:`boir.filters.methods`); the parameter objects are in :mod:`boir.filters.params`.
Beyond the paper's: ``CTG`` (progress along the cost-to-go) and ``BOIR-CTG`` (BOIR's model times
that progress term).

Every recursive (filtered) recogniser takes ``timing=TimeBasedParams(...)``: a switch rate per
second instead of Δ per step, and evidence weighted by the time each step stands for, so that
beliefs do not depend on how often poses arrive (``docs/methods.md``).

Examples
--------
>>> import numpy as np
>>> from boir.trial import StepObservation
>>> boir = BOIR()
>>> boir.reset(2)
>>> obs = StepObservation(angle_deg=np.array([5.0, 120.0]), path_m=np.array([3.0, 4.0]),
...                       euclid_m=np.array([3.0, 4.0]))
>>> belief = boir.step(obs)
>>> int(np.argmax(belief)), round(float(belief.sum()), 12)
(0, 1.0)
"""

from __future__ import annotations

from boir.filters.params import AIRMParams, BOIRCTGParams, BOIRParams, CTGParams, TimeBasedParams
from boir.filters.recognizers.base import (
    PAPER_AIRM,
    FastStepper,
    GoalSetChanger,
    Recognizer,
    ReportsUpdate,
    Timed,
    airm_schedule,
    min_goals_of,
    run,
)
from boir.filters.recognizers.boir import BOIR, boir_log_beliefs
from boir.filters.recognizers.ctg import BOIRCTG, CTG, boir_ctg_log_beliefs, ctg_log_beliefs
from boir.filters.recognizers.ecf import (
    ECF,
    ECFGeometric,
    ecf_geometric_log_beliefs,
    ecf_log_beliefs,
)
from boir.filters.recognizers.rbii1 import RBII1, rbii1_log_beliefs

__all__ = [
    "BOIR",
    "BOIRCTG",
    "CTG",
    "ECF",
    "PAPER_AIRM",
    "RBII1",
    "AIRMParams",
    "BOIRCTGParams",
    "BOIRParams",
    "CTGParams",
    "ECFGeometric",
    "FastStepper",
    "GoalSetChanger",
    "Recognizer",
    "ReportsUpdate",
    "TimeBasedParams",
    "Timed",
    "airm_schedule",
    "boir_ctg_log_beliefs",
    "boir_log_beliefs",
    "ctg_log_beliefs",
    "ecf_geometric_log_beliefs",
    "ecf_log_beliefs",
    "min_goals_of",
    "rbii1_log_beliefs",
    "run",
]
