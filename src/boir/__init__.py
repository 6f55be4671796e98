"""boir: Bayesian Operator Intent Recognition for teleoperated mobile robots.

Which goal is the operator of a remote robot driving towards? boir implements BOIR
(Panagopoulos et al., IEEE SMC 2021) — a recursive Bayes filter over known goals with an
angle and path-length observation model, a sticky transition and the AIRM action model for
operator clicks — together with the baselines the paper compares against (RBII-1, ECF), the
paper's evaluation, map geometry and a streaming recogniser.

The public API is what this module exports; optional features (plots, bags, ROS) live in
their own modules and extras, so ``import boir`` loads no matplotlib, rosbags or ROS — only
boir's own dependencies (numpy, scipy, scikit-fmm, PyYAML).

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

from boir.bayes import filter_step, log_normalize, predict, run_filter, update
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
from boir.evaluation import Evaluation, MethodConfig, evaluate
from boir.fields import GoalFields, PathField
from boir.grid import ERL_COSTMAP, CostmapParams, OccupancyGrid
from boir.io.erl import PUBLISHED_TRUTH, read_recordings, read_truth_csv
from boir.io.goals import GoalSet, read_goals, write_goals
from boir.io.mapfile import read_map, write_map
from boir.metrics import TrialScore, accuracy, log_loss
from boir.models import (
    airm_action,
    airm_log_prior,
    boir_log_likelihood,
    distance_log_likelihood,
    ecf_geometric_log_confidence,
    ecf_log_confidence,
    sticky_transition,
)
from boir.observe import Observer
from boir.recognizers import (
    BOIR,
    BOIRCTG,
    CTG,
    ECF,
    METHOD_NAMES,
    PAPER_AIRM,
    RBII1,
    RBII1_PAPER_RATE_PER_M,
    AIRMParams,
    BOIRCTGParams,
    BOIRParams,
    CTGParams,
    ECFGeometric,
    Recognizer,
    TimeBasedParams,
    boir_ctg_log_beliefs,
    boir_log_beliefs,
    ctg_log_beliefs,
    ecf_geometric_log_beliefs,
    ecf_log_beliefs,
    make_recognizer,
    rbii1_log_beliefs,
    run,
)
from boir.stats import describe, eta_squared, paired_comparisons
from boir.stream import Belief, StreamingRecognizer
from boir.trial import Click, Goal, GoalEvent, Observations, StepObservation, Trace, Trial

__version__ = "0.1.0"

__all__ = [
    "BOIR",
    "BOIRCTG",
    "CTG",
    "ECF",
    "ERL_COSTMAP",
    "METHOD_NAMES",
    "PAPER_AIRM",
    "PUBLISHED_TRUTH",
    "RBII1",
    "RBII1_PAPER_RATE_PER_M",
    "AIRMParams",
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
    "Evaluation",
    "Goal",
    "GoalError",
    "GoalEvent",
    "GoalFields",
    "GoalSet",
    "MapError",
    "MethodConfig",
    "MissingExtraError",
    "Observations",
    "Observer",
    "OccupancyGrid",
    "OutputError",
    "ParameterError",
    "PathField",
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
    "accuracy",
    "airm_action",
    "airm_log_prior",
    "boir_ctg_log_beliefs",
    "boir_log_beliefs",
    "boir_log_likelihood",
    "ctg_log_beliefs",
    "describe",
    "distance_log_likelihood",
    "ecf_geometric_log_beliefs",
    "ecf_geometric_log_confidence",
    "ecf_log_beliefs",
    "ecf_log_confidence",
    "eta_squared",
    "evaluate",
    "filter_step",
    "log_loss",
    "log_normalize",
    "make_recognizer",
    "paired_comparisons",
    "predict",
    "rbii1_log_beliefs",
    "read_goals",
    "read_map",
    "read_recordings",
    "read_truth_csv",
    "run",
    "run_filter",
    "sticky_transition",
    "update",
    "write_goals",
    "write_map",
]
