"""BOIR (paper Eq. 1-8): angle and path-length evidence, sticky transition, AIRM clicks."""

from __future__ import annotations

from collections.abc import Sequence

from boir.filters.models import (
    boir_log_likelihood,
    boir_log_likelihood_values,
)
from boir.filters.params import (
    AIRMParams,
    BOIRCTGParams,
    BOIRParams,
    TimeBasedParams,
)
from boir.filters.recognizers.base import _Recursive, _run_timed_filter, airm_schedule
from boir.trial import FloatArray, Floats, Observations


class BOIR(_Recursive):
    """Bayesian Operator Intent Recognition: angle and path length, sticky transition, AIRM.

    Parameters
    ----------
    params : BOIRParams
        Observation and transition parameters (paper defaults).
    airm : AIRMParams or None
        The action model; ``None`` for plain BOIR (clicks are then ignored).
    """

    def __init__(
        self,
        params: BOIRParams | None = None,
        airm: AIRMParams | None = None,
        *,
        timing: TimeBasedParams | None = None,
    ) -> None:
        self.params = params or BOIRParams()
        super().__init__(self.params.switch_probability, airm, timing)

    @property
    def name(self) -> str:
        return "BOIR" if self._airm is None else "BOIR-AIRM"

    def _log_likelihood(self, angle_deg: Floats, path_m: Floats, euclid_m: Floats) -> Floats:
        p = self.params  # the fields one by one: no dictionary built at every step
        return boir_log_likelihood_values(
            angle_deg,
            path_m,
            weight_angle=p.weight_angle,
            weight_path=p.weight_path,
            angle_max_deg=p.angle_max_deg,
            path_max_m=p.path_max_m,
        )


def boir_log_beliefs(
    observations: Observations,
    click_goal_per_step: Sequence[int | None] | None = None,
    *,
    params: BOIRParams | None = None,
    airm: AIRMParams | None = None,
    time_s: FloatArray | None = None,
    timing: TimeBasedParams | None = None,
) -> FloatArray:
    """BOIR (or BOIR-AIRM when ``airm`` is given) over a whole trial; log-posterior (T, N).

    With ``timing`` (and ``time_s``), transitions and evidence are time-based.
    """
    p = params or BOIRParams()
    log_lik = boir_log_likelihood(observations.angle_deg, observations.path_m, **_boir_terms(p))
    resets = actions = None
    if airm is not None:
        clicks = click_goal_per_step or [None] * observations.n_steps
        resets, actions = airm_schedule(clicks, observations.n_goals, airm, time_s)
    return _run_timed_filter(
        log_lik, observations.n_goals, p.switch_probability, timing, time_s, resets, actions
    )


def _boir_terms(params: BOIRParams | BOIRCTGParams) -> dict[str, float]:
    """BOIR's observation-model parameters (Eq. 1), as keywords of the likelihood functions."""
    return {
        "weight_angle": params.weight_angle,
        "weight_path": params.weight_path,
        "angle_max_deg": params.angle_max_deg,
        "path_max_m": params.path_max_m,
    }
