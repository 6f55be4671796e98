"""Learn a recogniser's parameters from trials, and validate them on trials the fit has not seen.

Pure: trials in, numbers out; no files, no printing (``boir fit`` and ``boir sweep`` are the
adapters). Every evaluation goes through the batched engine (:mod:`boir.fitting.batch`).

What is fitted
--------------
The objective is the log-loss of :mod:`boir.scoring.metrics`: the mean over steps of
``-log10 P(true goal)``, pooled over every step of the training trials (``weighting="step"``)
or averaged per trial first (``weighting="trial"``, each trial counts equally). It is minimised
by L-BFGS-B (scipy) in log-parameter space from several starts — the method's defaults first,
then points drawn uniformly in the log-box from a seeded generator — so a fit is deterministic.
Gradients are central differences in log space, all ``2d`` points of one gradient evaluated in
one batched call.

The fitted parameters are those the data can identify (:func:`fit_space`). BOIR's likelihood
``-(angle/angle_max)/w_angle - (path/path_max)/w_path`` (Eq. 1) depends on its weights and
maxima only through the two rates ``angle_rate = 1/(angle_max·w_angle)`` (per degree) and
``path_rate = 1/(path_max·w_path)`` (per metre): fitting weights *and* maxima would leave a
ridge of equal optima. So BOIR is fitted in ``angle_rate``, ``path_rate`` and Δ
(``switch_probability``), and reported also in the paper's terms (the weights that give those
rates with the paper's maxima, 180° and 25 m). Δ is bounded above by the memoryless point
``(N-1)/N``, where the sticky transition of Eq. 3 forgets the prior entirely.

Cross-validation folds (:func:`kfold_folds`, :func:`group_folds`) name the trials held out; the
fit runs on the rest and :func:`cross_validate` scores the default and the fitted parameters on
the held-out trials side by side.

Examples
--------
>>> space = fit_space("BOIR", n_goals=3)
>>> [p.name for p in space.parameters]
['angle_rate', 'path_rate', 'switch_probability']
>>> round(space.defaults["angle_rate"], 6), space.defaults["path_rate"]  # 1/(180·0.6), 1/(25·0.4)
(0.009259, 0.1)
>>> space.to_method_params({"angle_rate": 0.01, "path_rate": 0.2, "switch_probability": 0.1})
{'weight_angle': 0.5555555555555556, 'weight_path': 0.2, 'angle_max_deg': 180.0, \
'path_max_m': 25.0, 'switch_probability': 0.1}
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from boir.errors import DataError, ParameterError
from boir.filters.methods import get_method
from boir.fitting.batch import default_settings
from boir.trial import FloatArray, Trial

#: How the objective weighs trials: every step equally, or every trial equally.
WEIGHTINGS = ("step", "trial")

_FD_STEP = 1e-5  # central-difference step in log-parameter space
_BOUND_TOL = 1e-3  # a fitted value this close (in log space) to a bound has hit it


@dataclass(frozen=True)
class FitParameter:
    """One fitted parameter: name, unit, box bounds (positive) and the method's default."""

    name: str
    unit: str
    low: float
    high: float
    default: float
    doc: str = ""


@dataclass(frozen=True)
class FitSpace:
    """The identifiable parameters of one method, and their map to the method's parameters."""

    method: str
    parameters: tuple[FitParameter, ...]
    fixed: Mapping[str, float] = field(default_factory=dict)

    @property
    def names(self) -> tuple[str, ...]:
        """Fitted parameter names, in order."""
        return tuple(p.name for p in self.parameters)

    @property
    def defaults(self) -> dict[str, float]:
        """The method's default parameters in this space."""
        return {p.name: p.default for p in self.parameters}

    @property
    def log_bounds(self) -> list[tuple[float, float]]:
        """L-BFGS-B's bounds in log space."""
        return [(math.log(p.low), math.log(p.high)) for p in self.parameters]

    def to_settings(self, values: Mapping[str, npt.ArrayLike]) -> dict[str, FloatArray]:
        """Settings for :mod:`boir.fitting.batch` (the method's parameter names) from values here.

        Values may be arrays (one per setting); names this space does not know are passed on
        as the method's own parameters (``weight_angle`` ...). A coordinate of the method's fit
        rules (:mod:`boir.filters.fitrules`, BOIR's ``angle_rate``) gives the field it stands
        for, from the other values or their defaults.
        """
        arrays = {k: np.atleast_1d(np.asarray(v, dtype=np.float64)) for k, v in values.items()}
        out: dict[str, FloatArray] = {
            k: np.atleast_1d(np.asarray(v, dtype=np.float64)) for k, v in self.fixed.items()
        }
        rules = get_method(self.method).fit_rules
        known = {c.name for c in rules.coordinates}
        context: dict[str, FloatArray] = {
            p.name: np.array([p.default]) for p in self.parameters if p.name not in known
        }
        context.update(out)
        context.update(arrays)
        for name, arr in arrays.items():
            if name in known:
                coordinate = rules.coordinate(name)
                out[coordinate.replaces] = coordinate.to_field(context)
            else:
                out[name] = arr
        return out

    def to_method_params(self, values: Mapping[str, float]) -> dict[str, float]:
        """The method's parameters (paper's terms) for one point of this space."""
        settings = self.to_settings(values)
        out = default_settings(self.method)
        out.update({k: float(v[0]) for k, v in settings.items()})
        return out


#: Search box of a fittable parameter without a finite range: its default × 10^±3.
_BOX_DECADES = 3.0
#: How close a probability's box comes to 0 and 1.
_PROBABILITY_MARGIN = 1e-6


def _generic_parameters(method: str, n_goals: int) -> list[FitParameter]:
    """The registry's fittable parameters of ``method`` with a positive box for each."""
    defaults = default_settings(method)
    out = []
    for spec in get_method(method).params_type.spec():
        if not spec.fittable:
            continue
        default = defaults[spec.name]
        if spec.name == "switch_probability":
            # Δ above the memoryless point (N-1)/N would move belief away from the current goal.
            low, high = _PROBABILITY_MARGIN, (n_goals - 1) / n_goals
            doc = "Δ of Eq. 3, at most the memoryless point (N-1)/N"
        elif spec.high <= 1.0:
            low = max(spec.low, _PROBABILITY_MARGIN)
            high = min(spec.high, 1.0 - _PROBABILITY_MARGIN)
            doc = spec.doc
        else:
            low = max(default / 10**_BOX_DECADES, spec.low, 1e-12)
            high = min(default * 10**_BOX_DECADES, spec.high)
            doc = spec.doc
        out.append(FitParameter(spec.name, spec.unit, low, high, default, doc))
    return out


def fit_space(method: str, *, n_goals: int) -> FitSpace:
    """The identifiable parameters of ``method`` on trials of at least ``n_goals`` goals.

    The registry says which parameters are fittable, their ranges and the coordinates of the
    method's fit rules (:mod:`boir.filters.fitrules`): BOIR's weights are replaced by the two
    rates its likelihood depends on (the maxima stay at their defaults); AIRM's tB is fitted
    as the fraction tB/λ, so that tB <= λ holds in the whole box; AIRM's window (a count of
    steps or seconds) is not fittable. The names are those of
    :meth:`boir.filters.methods.Method.fitted_names`, in its order (what ``boir methods``
    lists).

    Raises
    ------
    ParameterError
        For a method the registry does not know.
    """
    if n_goals < 2:
        raise DataError(f"trials: expected at least 2 goals, got {n_goals}")
    registered = get_method(method)  # ParameterError for an unknown method
    defaults = registered.defaults()
    rules = registered.fit_rules
    generic = {p.name: p for p in _generic_parameters(method, n_goals)}
    fitted = []
    for field_name, name in registered.fitted_names():
        coordinate = rules.for_field(field_name)
        if coordinate is None:
            fitted.append(generic[field_name])
        else:
            fitted.append(
                FitParameter(
                    name,
                    coordinate.unit,
                    coordinate.low,
                    coordinate.high,
                    coordinate.of_params(defaults),
                    coordinate.doc,
                )
            )
    return FitSpace(method, tuple(fitted), {name: defaults[name] for name in rules.fixed})


def check_fittable(method: str, trials: Sequence[Trial], *, clicks_from_truth: bool) -> None:
    """Refuse a fit that cannot learn anything true.

    Raises
    ------
    ParameterError
        For a click-using method where the clicked goal is the truth label (the authors'
        recordings): the fit would learn to copy the label — λ and tB to their upper bounds,
        the window to the longest segment — so it is refused. Also when such a method meets
        no trial with clicks, or ECF no trial with ``term``.
    """
    registered = get_method(method)
    if registered.needs_clicks:
        if clicks_from_truth:
            raise ParameterError(
                f"{method}: cannot be fitted on these trials: their clicked goal is the truth "
                "label itself (the authors' recordings), so a fit would learn to copy the label "
                "(λ and tB to their upper bounds, the window to the longest segment); fit it on "
                "trials whose clicks are recorded independently (as boir simulate records them)"
            )
        if not any(t.clicks for t in trials):
            raise ParameterError(f"{method}: needs trials with clicks; these have none")
    if registered.needs_term and all(t.observations.term_deg is None for t in trials):
        raise ParameterError(
            f"{method}: needs the recorded term (term_deg); these trials have none"
        )
