"""boir: Bayesian Operator Intent Recognition for teleoperated mobile robots.

Which goal is the operator of a remote robot driving towards? boir implements BOIR
(Panagopoulos et al., IEEE SMC 2021) — a recursive Bayes filter over known goals with an
angle and path-length observation model, a sticky transition and the AIRM action model for
operator clicks — together with the baselines the paper compares against (RBII-1, ECF), the
paper's evaluation, map geometry and a streaming recogniser.

Which entry point for what:

* one step at a time, observations in hand: ``make_recognizer(name, params)`` then
  ``.step(StepObservation(...))``;
* a whole trial's arrays: the function forms (``boir_log_beliefs`` ...) or
  ``get_method(name).log_beliefs(trial, params)``;
* a live pose stream on a map: :class:`StreamingRecognizer` (``.from_map``);
* an evaluation (Table I, II, η²): :func:`evaluate` on trials from :func:`load_trials`,
  :func:`read_recordings` or :func:`simulate_trials`, with a :class:`MethodConfig`.

Methods and their parameters are the registry's (:mod:`boir.filters.methods`,
:mod:`boir.filters.params`). Optional features (plots, bags, ROS) live in their own modules and
extras, so ``import boir`` loads no matplotlib, rosbags or ROS — only boir's own dependencies
(numpy, scipy, scikit-fmm, PyYAML).

Examples
--------
>>> import numpy as np
>>> import boir
>>> rec = boir.make_recognizer("BOIR")
>>> rec.reset(2)
>>> obs = boir.StepObservation(angle_deg=np.array([5.0, 150.0]), path_m=np.array([4.0, 9.0]),
...                            euclid_m=np.array([4.0, 8.0]))
>>> rec.step(obs).round(3).tolist()
[0.863, 0.137]
"""

from __future__ import annotations

import importlib
import importlib.util
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from boir.errors import (
        BagError,
        BoirError,
        DataError,
        GoalError,
        MapError,
        MissingExtraError,
        OutputError,
        ParameterError,
        RecordingError,
        TrajectoryError,
        TrialFileError,
        TruthError,
    )
    from boir.filters.config import MethodConfig
    from boir.filters.methods import Method, get_method, make_recognizer, method_names, register
    from boir.filters.params import (
        DEFAULT_AIRM_WINDOW_S,
        AIRMParams,
        BOIRAIRMParams,
        BOIRCTGParams,
        BOIRParams,
        CTGParams,
        ECFParams,
        MethodParams,
        RBII1Params,
        TimeBasedParams,
    )
    from boir.filters.recognizers import (
        BOIR,
        BOIRCTG,
        CTG,
        ECF,
        RBII1,
        ECFGeometric,
        Recognizer,
        boir_ctg_log_beliefs,
        boir_log_beliefs,
        ctg_log_beliefs,
        ecf_geometric_log_beliefs,
        ecf_log_beliefs,
        rbii1_log_beliefs,
        run,
    )
    from boir.geometry.fields import GoalFields
    from boir.geometry.grid import ERL_COSTMAP, CostmapParams, OccupancyGrid
    from boir.geometry.observe import Observer
    from boir.io.erl import read_recordings
    from boir.io.goals import GoalSet, read_goals, write_goals
    from boir.io.mapfile import read_map, write_map
    from boir.io.trials import load_trials, save_trials
    from boir.scoring.evaluation import Evaluation, evaluate
    from boir.scoring.metrics import TrialScore
    from boir.sim import simulate_trials
    from boir.stream import Belief, StreamingRecognizer
    from boir.trial import Click, Goal, GoalEvent, Observations, StepObservation, Trace, Trial

__version__ = "0.1.0"

__all__ = [
    "BOIR",
    "BOIRCTG",
    "CTG",
    "DEFAULT_AIRM_WINDOW_S",
    "ECF",
    "ERL_COSTMAP",
    "RBII1",
    "AIRMParams",
    "BOIRAIRMParams",
    "BOIRCTGParams",
    "BOIRParams",
    "BagError",
    "Belief",
    "BoirError",
    "CTGParams",
    "Click",
    "CostmapParams",
    "DataError",
    "ECFGeometric",
    "ECFParams",
    "Evaluation",
    "Goal",
    "GoalError",
    "GoalEvent",
    "GoalFields",
    "GoalSet",
    "MapError",
    "Method",
    "MethodConfig",
    "MethodParams",
    "MissingExtraError",
    "Observations",
    "Observer",
    "OccupancyGrid",
    "OutputError",
    "ParameterError",
    "RBII1Params",
    "Recognizer",
    "RecordingError",
    "StepObservation",
    "StreamingRecognizer",
    "TimeBasedParams",
    "Trace",
    "TrajectoryError",
    "Trial",
    "TrialFileError",
    "TrialScore",
    "TruthError",
    "__version__",
    "boir_ctg_log_beliefs",
    "boir_log_beliefs",
    "ctg_log_beliefs",
    "ecf_geometric_log_beliefs",
    "ecf_log_beliefs",
    "evaluate",
    "get_method",
    "load_trials",
    "make_recognizer",
    "method_names",
    "rbii1_log_beliefs",
    "read_goals",
    "read_map",
    "read_recordings",
    "register",
    "run",
    "save_trials",
    "simulate_trials",
    "write_goals",
    "write_map",
]

# Where each public name lives. The modules are imported on first use (PEP 562), so that
# `import boir` costs next to nothing (numpy and scipy come with what needs them) and a
# process that draws figures only (boir.report.pool) does not load the field solver.
_HOMES: dict[str, str] = {
    "BagError": "boir.errors",
    "BoirError": "boir.errors",
    "DataError": "boir.errors",
    "GoalError": "boir.errors",
    "MapError": "boir.errors",
    "MissingExtraError": "boir.errors",
    "OutputError": "boir.errors",
    "ParameterError": "boir.errors",
    "RecordingError": "boir.errors",
    "TrajectoryError": "boir.errors",
    "TrialFileError": "boir.errors",
    "TruthError": "boir.errors",
    "Evaluation": "boir.scoring.evaluation",
    "MethodConfig": "boir.filters.config",
    "evaluate": "boir.scoring.evaluation",
    "GoalFields": "boir.geometry.fields",
    "ERL_COSTMAP": "boir.geometry.grid",
    "CostmapParams": "boir.geometry.grid",
    "OccupancyGrid": "boir.geometry.grid",
    "read_recordings": "boir.io.erl",
    "GoalSet": "boir.io.goals",
    "read_goals": "boir.io.goals",
    "write_goals": "boir.io.goals",
    "read_map": "boir.io.mapfile",
    "write_map": "boir.io.mapfile",
    "load_trials": "boir.io.trials",
    "save_trials": "boir.io.trials",
    "Method": "boir.filters.methods",
    "get_method": "boir.filters.methods",
    "make_recognizer": "boir.filters.methods",
    "method_names": "boir.filters.methods",
    "register": "boir.filters.methods",
    "TrialScore": "boir.scoring.metrics",
    "Observer": "boir.geometry.observe",
    "DEFAULT_AIRM_WINDOW_S": "boir.filters.params",
    "AIRMParams": "boir.filters.params",
    "BOIRAIRMParams": "boir.filters.params",
    "BOIRCTGParams": "boir.filters.params",
    "BOIRParams": "boir.filters.params",
    "CTGParams": "boir.filters.params",
    "ECFParams": "boir.filters.params",
    "MethodParams": "boir.filters.params",
    "RBII1Params": "boir.filters.params",
    "TimeBasedParams": "boir.filters.params",
    "BOIR": "boir.filters.recognizers",
    "BOIRCTG": "boir.filters.recognizers",
    "CTG": "boir.filters.recognizers",
    "ECF": "boir.filters.recognizers",
    "RBII1": "boir.filters.recognizers",
    "ECFGeometric": "boir.filters.recognizers",
    "Recognizer": "boir.filters.recognizers",
    "boir_ctg_log_beliefs": "boir.filters.recognizers",
    "boir_log_beliefs": "boir.filters.recognizers",
    "ctg_log_beliefs": "boir.filters.recognizers",
    "ecf_geometric_log_beliefs": "boir.filters.recognizers",
    "ecf_log_beliefs": "boir.filters.recognizers",
    "rbii1_log_beliefs": "boir.filters.recognizers",
    "run": "boir.filters.recognizers",
    "simulate_trials": "boir.sim",
    "Belief": "boir.stream",
    "StreamingRecognizer": "boir.stream",
    "Click": "boir.trial",
    "Goal": "boir.trial",
    "GoalEvent": "boir.trial",
    "Observations": "boir.trial",
    "StepObservation": "boir.trial",
    "Trace": "boir.trial",
    "Trial": "boir.trial",
}


def __getattr__(name: str) -> Any:
    """A public name (imported from its module on first use), or a submodule."""
    home = _HOMES.get(name)
    if home is not None:
        value = getattr(importlib.import_module(home), name)
        globals()[name] = value  # found here from now on
        return value
    if not name.startswith("_") and importlib.util.find_spec(f"boir.{name}") is not None:
        return importlib.import_module(f"boir.{name}")
    raise AttributeError(f"module 'boir' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
