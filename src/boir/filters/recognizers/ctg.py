"""CTG and BOIR-CTG (beyond the paper): progress along the cost-to-go."""

from __future__ import annotations

from typing import Any, ClassVar, Generic, TypeVar

import numpy as np

from boir.filters.bayes import (
    run_sticky_filter,
)
from boir.filters.models import (
    boir_log_likelihood,
    boir_log_likelihood_values,
    progress_log_likelihood,
    progress_log_likelihood_values,
    sticky_transition,
)
from boir.filters.params import (
    BOIRCTGParams,
    CTGParams,
    TimeBasedParams,
)
from boir.filters.recognizers.base import _apply_timing, _Recursive
from boir.filters.recognizers.boir import _boir_terms
from boir.trial import FloatArray, Floats, Observations

_P = TypeVar("_P", CTGParams, BOIRCTGParams)


class _Progress(_Recursive, Generic[_P]):
    """A recursive recogniser with CTG's progress term: remembers the last path lengths.

    A subclass names its parameter type (its defaults when none are given) and its method.
    """

    _has_progress = True
    _prev_path: list[float] | None = None
    _params_type: ClassVar[type[Any]]
    _name: ClassVar[str]

    def __init__(self, params: _P | None = None, *, timing: TimeBasedParams | None = None) -> None:
        self.params: _P = self._params_type() if params is None else params
        self.progress_rate_per_m = self.params.progress_rate_per_m
        super().__init__(self.params.switch_probability, None, timing)

    @property
    def name(self) -> str:
        return self._name

    def reset(self, n_goals: int) -> None:
        super().reset(n_goals)
        self._prev_path = None

    def add_goal(self) -> None:
        super().add_goal()
        if self._prev_path is not None:
            self._prev_path.append(np.inf)  # no progress towards the new goal yet

    def remove_goal(self, index: int) -> None:
        super().remove_goal(index)
        if self._prev_path is not None:
            del self._prev_path[index]

    def _log_progress(self, path_m: list[float]) -> list[float] | None:
        out = progress_log_likelihood_values(
            self._prev_path, path_m, rate_per_m=self.progress_rate_per_m
        )
        self._prev_path = list(path_m)
        return out


class CTG(_Progress[CTGParams]):
    """Goal inference from progress along the cost-to-go, run recursively.

    Per step, ``log L_g = β (l_g(t-1) - l_g(t))`` with ``l_g`` the path length to goal g
    (0 at the first step), and BOIR's sticky transition (after Dragan & Srinivasa 2012 and
    Ziebart et al. 2009; see :func:`boir.filters.models.progress_log_likelihood`).

    Parameters
    ----------
    params : CTGParams
        β and Δ (fitted defaults).
    timing : TimeBasedParams, optional
        Time-based transitions instead of Δ per step.

    Examples
    --------
    >>> import numpy as np
    >>> from boir.trial import StepObservation
    >>> ctg = CTG(CTGParams(progress_rate_per_m=1.0, switch_probability=0.0))
    >>> ctg.reset(2)
    >>> def at(a, b):
    ...     return StepObservation(angle_deg=np.zeros(2), path_m=np.array([a, b]),
    ...                            euclid_m=np.array([a, b]))
    >>> ctg.step(at(5.0, 5.0)).tolist()
    [0.5, 0.5]
    >>> ctg.step(at(4.0, 5.0)).round(6).tolist()  # 1 m of progress towards a: e^1 : 1
    [0.731059, 0.268941]
    """

    _params_type = CTGParams
    _name = "CTG"

    def _log_likelihood(self, angle_deg: Floats, path_m: Floats, euclid_m: Floats) -> Floats:
        return [0.0] * len(path_m)


class BOIRCTG(_Progress[BOIRCTGParams]):
    """BOIR's observation model times CTG's progress term, with the sticky transition.

    ``log L_g = -(φ_g/φ_max)/w_φ - (l_g/l_max)/w_l + β (l_g(t-1) - l_g(t))``.

    Parameters
    ----------
    params : BOIRCTGParams
        BOIR's weights and maxima, β and Δ (fitted defaults).
    timing : TimeBasedParams, optional
        Time-based transitions; BOIR's terms are weighted by ``dt / τ``, progress is not.
    """

    _params_type = BOIRCTGParams
    _name = "BOIR-CTG"

    def _log_likelihood(self, angle_deg: Floats, path_m: Floats, euclid_m: Floats) -> Floats:
        return boir_log_likelihood_values(angle_deg, path_m, **_boir_terms(self.params))


def ctg_log_beliefs(
    observations: Observations,
    *,
    params: CTGParams | None = None,
    time_s: FloatArray | None = None,
    timing: TimeBasedParams | None = None,
) -> FloatArray:
    """CTG over a whole trial; log-posterior (T, N).

    Examples
    --------
    >>> import numpy as np
    >>> obs = Observations(angle_deg=np.zeros((2, 2)), path_m=np.array([[5.0, 5.0], [4.0, 5.0]]),
    ...                    euclid_m=np.zeros((2, 2)))
    >>> p = CTGParams(progress_rate_per_m=1.0, switch_probability=0.0)
    >>> np.exp(ctg_log_beliefs(obs, params=p)).round(6).tolist()
    [[0.5, 0.5], [0.731059, 0.268941]]
    """
    p = params or CTGParams()
    state = np.where(np.isinf(observations.path_m), -np.inf, 0.0)
    return _progress_log_beliefs(observations, state, p, time_s, timing)


def _progress_log_beliefs(
    observations: Observations,
    state: FloatArray,
    params: CTGParams | BOIRCTGParams,
    time_s: FloatArray | None,
    timing: TimeBasedParams | None,
) -> FloatArray:
    """The sticky filter on ``state`` (time-weighted) plus CTG's progress term (not weighted)."""
    n_goals = observations.n_goals
    sticky_transition(n_goals, switch_probability=params.switch_probability)
    state, halves = _apply_timing(state, n_goals, timing, time_s)
    progress = progress_log_likelihood(observations.path_m, rate_per_m=params.progress_rate_per_m)
    return run_sticky_filter(
        state + progress,
        params.switch_probability,
        switch_probabilities=halves,
        post_switch_probabilities=halves,
    )


def boir_ctg_log_beliefs(
    observations: Observations,
    *,
    params: BOIRCTGParams | None = None,
    time_s: FloatArray | None = None,
    timing: TimeBasedParams | None = None,
) -> FloatArray:
    """BOIR-CTG over a whole trial; log-posterior (T, N)."""
    p = params or BOIRCTGParams()
    state = boir_log_likelihood(observations.angle_deg, observations.path_m, **_boir_terms(p))
    return _progress_log_beliefs(observations, state, p, time_s, timing)
