"""ECF and ECF-geometric, the paper's memoryless baselines (heading and the authors' term)."""

from __future__ import annotations

from collections.abc import Callable
from typing import ClassVar

from boir.errors import DataError
from boir.filters.bayes import (
    log_normalize_values,
    log_uniform,
)
from boir.filters.models import (
    ecf_geometric_log_confidence,
    ecf_geometric_log_confidence_values,
    ecf_log_confidence,
    ecf_log_confidence_values,
    sticky_transition,
)
from boir.filters.params import ECFParams
from boir.filters.recognizers.base import _has_nan, _ListStepper, _normalize_rows, _per_goal
from boir.trial import FloatArray, Floats, Observations


class _Memoryless(_ListStepper):
    """Shared state of ECF-style recognisers: a confidence normalised over goals each step.

    A subclass names its confidence on plain floats, :attr:`_confidence`: a function of the
    straight-line distances and a heading, the authors' term where :attr:`_need_term` is set,
    else the angle.
    """

    _confidence: ClassVar[Callable[..., Floats]]

    def __init__(self, heading_gain: float = ECFParams.heading_gain) -> None:
        ecf_log_confidence(0.0, 0.0, heading_gain=heading_gain)
        self.heading_gain = float(heading_gain)
        self._n = 0
        self._log_belief = []
        self.last_step_updated = True

    def reset(self, n_goals: int) -> None:
        sticky_transition(n_goals)  # validates n_goals (an integer >= 2)
        self._n = int(n_goals)
        self._log_belief = log_uniform(self._n).tolist()

    def _log_values(
        self, angle_deg: Floats, path_m: Floats, euclid_m: Floats, term_deg: Floats | None
    ) -> Floats:
        heading_deg = angle_deg
        if self._need_term:
            if term_deg is None:
                raise DataError("observation.term_deg: required by this recogniser but missing")
            heading_deg = term_deg
        confidence = _per_goal(
            self._confidence(euclid_m, heading_deg, heading_gain=self.heading_gain), self._n
        )
        if _has_nan(confidence):
            for name, values in (
                ("euclid_m", euclid_m),
                ("angle_deg", angle_deg),
                ("term_deg", term_deg if term_deg is not None else []),
            ):
                if _has_nan(values):
                    raise DataError(f"observation.{name}: contains NaN")
        return confidence

    def _next_log_belief(self, values: Floats, log_action: Floats | None) -> Floats:
        return log_normalize_values(values)


class ECF(_Memoryless):
    """Exponential confidence function (after Carlson & Demiris), as the authors computed it.

    ``P_i ∝ exp(-d_i) · exp(k·term_i/180 - k)`` with the authors' ``term`` (docs/methods.md §4.4);
    memoryless, normalised over goals at each step.
    """

    _need_term = True
    _confidence = staticmethod(ecf_log_confidence_values)

    @property
    def name(self) -> str:
        return "ECF"


class ECFGeometric(_Memoryless):
    """ECF with the heading factor taken from the angle: ``exp(-d_i)·exp(-k·angle_i/180)``."""

    _confidence = staticmethod(ecf_geometric_log_confidence_values)

    @property
    def name(self) -> str:
        return "ECF-geometric"


def ecf_log_beliefs(
    observations: Observations, *, heading_gain: float = ECFParams.heading_gain
) -> FloatArray:
    """ECF as published over a whole trial (needs ``term_deg``); log-belief (T, N)."""
    if observations.term_deg is None:
        raise DataError("observations.term_deg: required by ECF but missing")
    return _normalize_rows(
        ecf_log_confidence(observations.euclid_m, observations.term_deg, heading_gain=heading_gain)
    )


def ecf_geometric_log_beliefs(
    observations: Observations, *, heading_gain: float = ECFParams.heading_gain
) -> FloatArray:
    """ECF-geometric over a whole trial; log-belief (T, N)."""
    return _normalize_rows(
        ecf_geometric_log_confidence(
            observations.euclid_m, observations.angle_deg, heading_gain=heading_gain
        )
    )
