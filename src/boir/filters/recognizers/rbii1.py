"""RBII-1, the paper's baseline: exponential decay of the straight-line distance."""

from __future__ import annotations

from boir.filters.models import (
    distance_log_likelihood,
    distance_log_likelihood_values,
)
from boir.filters.params import RBII1Params, TimeBasedParams
from boir.filters.recognizers.base import _Recursive, _run_timed_filter
from boir.trial import FloatArray, Floats, Observations


class RBII1(_Recursive):
    """Recursive Bayesian intent inference, observation scheme 1 (Jain & Argall).

    The same recursive filter as BOIR with ``L_i = exp(-k d_i)`` on the Euclidean distance.

    Parameters
    ----------
    rate_per_m : float
        k, per metre; the paper's values per scenario are in
        :data:`boir.filters.methods.RBII1_PAPER_RATE_PER_M`.
    switch_probability : float
        Δ of the sticky transition (0.2).
    """

    def __init__(
        self,
        rate_per_m: float = RBII1Params.rate_per_m,
        switch_probability: float = RBII1Params.switch_probability,
        *,
        timing: TimeBasedParams | None = None,
    ) -> None:
        distance_log_likelihood(0.0, rate_per_m=rate_per_m)
        self.rate_per_m = float(rate_per_m)
        super().__init__(switch_probability, None, timing)

    @property
    def name(self) -> str:
        return "RBII-1"

    def _log_likelihood(self, angle_deg: Floats, path_m: Floats, euclid_m: Floats) -> Floats:
        return distance_log_likelihood_values(euclid_m, rate_per_m=self.rate_per_m)


def rbii1_log_beliefs(
    observations: Observations,
    *,
    rate_per_m: float = RBII1Params.rate_per_m,
    switch_probability: float = RBII1Params.switch_probability,
    time_s: FloatArray | None = None,
    timing: TimeBasedParams | None = None,
) -> FloatArray:
    """RBII-1 over a whole trial; log-posterior (T, N)."""
    log_lik = distance_log_likelihood(observations.euclid_m, rate_per_m=rate_per_m)
    return _run_timed_filter(log_lik, observations.n_goals, switch_probability, timing, time_s)
