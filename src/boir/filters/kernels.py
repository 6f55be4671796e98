"""Batched kernels: each method family's log-likelihood of one step over many settings × trials.

The function forms of :mod:`boir.filters.recognizers` run one parameter setting over one trial.
A fit or a sweep (:mod:`boir.fitting.batch`, the engine) needs the same numbers for hundreds of
settings over every trial at once; what differs between methods is only the log-likelihood of
a step, which each family states here, with its models' arithmetic literally (so that the
engine agrees with the function forms to 1e-12). A :class:`~boir.filters.methods.Method` carries
its :class:`BatchKernel`; a method registered without one is run by the engine over its function
form, setting by setting.

Arrays are goal-major: observations ``(T, N, 1, B)`` (steps, goals, -, trials), parameters a
float (shared by every setting) or ``(1, S, 1)``, the output ``(N, S, B)``.

Examples
--------
>>> import numpy as np
>>> angle = np.array([[[[5.0]], [[90.0]]]])  # one step, two goals, one trial
>>> path = np.array([[[[2.0]], [[6.0]]]])
>>> inputs = KernelInputs(angle, path, path, None, {"angle_max_deg": 180.0, "path_max_m": 25.0,
...                       "weight_angle": 0.6, "weight_path": 0.4}, n_settings=1)
>>> BOIR_KERNEL.likelihood(inputs, 0).ravel().round(4).tolist()
[-0.2463, -1.4333]
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from boir.trial import FloatArray

__all__ = [
    "BOIR_AIRM_KERNEL",
    "BOIR_CTG_KERNEL",
    "BOIR_KERNEL",
    "CTG_KERNEL",
    "DISTANCE_KERNEL",
    "ECF_GEOMETRIC_KERNEL",
    "ECF_KERNEL",
    "BatchKernel",
    "KernelInputs",
    "LikelihoodKernel",
]


class KernelInputs:
    """What a likelihood kernel reads: the observations, the parameters, the output buffers.

    Parameters
    ----------
    angle_deg, path_m, euclid_m : ndarray, shape (T, N, 1, B)
    term_deg : ndarray, shape (T, N, 1, B), or None
    params : mapping
        Parameter name -> a float (every setting the same) or an array of shape (1, S, 1).
    n_settings : int
        S, the settings of one run.
    """

    def __init__(
        self,
        angle_deg: FloatArray,
        path_m: FloatArray,
        euclid_m: FloatArray,
        term_deg: FloatArray | None,
        params: Mapping[str, FloatArray | float],
        *,
        n_settings: int,
    ) -> None:
        self.angle, self.path, self.euclid = angle_deg, path_m, euclid_m
        self.term: FloatArray = np.zeros(0) if term_deg is None else term_deg
        self.params = params
        shape = (angle_deg.shape[1], n_settings, angle_deg.shape[3])
        #: The kernel's output, (N, S, B), reused every step.
        self.out = np.empty(shape)
        #: A second buffer of the same shape.
        self.scratch = np.empty(shape)

    def __getitem__(self, name: str) -> FloatArray | float:
        """Parameter ``name`` (0.0 if the setting has none)."""
        return self.params.get(name, 0.0)


#: ``likelihood(inputs, t)``: step t's log-likelihood (or log-confidence) into ``inputs.out``.
LikelihoodKernel = Callable[[KernelInputs, int], FloatArray]


@dataclass(frozen=True)
class BatchKernel:
    """How the batched engine runs a method.

    Attributes
    ----------
    likelihood : callable
        Step t's log-likelihood, ``(N, S, B)`` (:data:`LikelihoodKernel`).
    recursive : bool
        A recursive filter with the sticky transition (its setting has ``switch_probability``);
        False for a memoryless method (each step's values normalised over the goals).
    airm : bool
        AIRM's click resets and action term (its setting has ``activated_belief``,
        ``threshold_belief`` and ``window_s`` or ``window_steps``).
    """

    likelihood: LikelihoodKernel
    recursive: bool = True
    airm: bool = False


def _boir_term(x: KernelInputs, t: int) -> FloatArray:
    # The expression of models._boir_term, literally (Eq. 1, first term):
    # -(angle / a_max) / w_a - (path / p_max) / w_p.
    out = x.out
    np.divide(-(x.angle[t] / x["angle_max_deg"]), x["weight_angle"], out=out)
    np.divide(x.path[t] / x["path_max_m"], x["weight_path"], out=x.scratch)
    np.subtract(out, x.scratch, out=out)
    return out


def _progress(x: KernelInputs, t: int) -> FloatArray:
    # models._progress_term over the batch: l(t-1) - l(t); 0 at the first step and from
    # an unreachable goal, -inf to an unreachable one.
    cur = x.path[t]
    if t == 0:
        out: FloatArray = np.where(np.isinf(cur), -np.inf, 0.0)
        return out
    prev = x.path[t - 1]
    with np.errstate(invalid="ignore"):
        step = np.where(np.isinf(prev), 0.0, prev - cur)
    result: FloatArray = np.where(np.isinf(cur), -np.inf, step)
    return result


def _ctg_term(x: KernelInputs, t: int) -> FloatArray:
    # CTG: β (l(t-1) - l(t)) (models, recognizers.CTG).
    x.out.fill(0.0)
    np.add(x.out, x["progress_rate_per_m"] * _progress(x, t), out=x.out)
    return x.out


def _boir_ctg_term(x: KernelInputs, t: int) -> FloatArray:
    # BOIR's term plus CTG's progress term (recognizers.BOIRCTG).
    out = _boir_term(x, t)
    np.add(out, x["progress_rate_per_m"] * _progress(x, t), out=out)
    return out


def _distance_term(x: KernelInputs, t: int) -> FloatArray:
    # RBII-1: -k d (models.rbii1_log_likelihood).
    np.multiply(-x["rate_per_m"], x.euclid[t], out=x.out)
    return x.out


def _ecf_term(x: KernelInputs, t: int) -> FloatArray:
    # ECF with the recorded term: -d + k·term/180 - k (models.ecf_log_confidence).
    out, gain = x.out, x["heading_gain"]
    np.multiply(gain, x.term[t], out=out)
    np.divide(out, 180.0, out=out)
    np.add(-x.euclid[t], out, out=out)
    np.subtract(out, gain, out=out)
    return out


def _ecf_geometric_term(x: KernelInputs, t: int) -> FloatArray:
    # ECF-geometric: -d - k·angle/180.
    out = x.out
    np.multiply(x["heading_gain"], x.angle[t], out=out)
    np.divide(out, 180.0, out=out)
    np.subtract(-x.euclid[t], out, out=out)
    return out


#: BOIR (Eq. 1) with the sticky transition.
BOIR_KERNEL = BatchKernel(_boir_term)
#: BOIR-AIRM: BOIR's likelihood with AIRM's action model.
BOIR_AIRM_KERNEL = BatchKernel(_boir_term, airm=True)
#: RBII-1: the distance likelihood with the sticky transition.
DISTANCE_KERNEL = BatchKernel(_distance_term)
#: ECF (memoryless, the recorded term).
ECF_KERNEL = BatchKernel(_ecf_term, recursive=False)
#: ECF-geometric (memoryless, the heading angle).
ECF_GEOMETRIC_KERNEL = BatchKernel(_ecf_geometric_term, recursive=False)
#: CTG: progress along the cost-to-go.
CTG_KERNEL = BatchKernel(_ctg_term)
#: BOIR-CTG: BOIR's term plus CTG's progress term.
BOIR_CTG_KERNEL = BatchKernel(_boir_ctg_term)
