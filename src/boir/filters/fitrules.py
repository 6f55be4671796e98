"""How a method's parameters are fitted: which are, and in which coordinates.

A parameter fit (:mod:`boir.fitting`) changes the fields a parameter object declares fittable
(:attr:`boir.filters.params.ParamSpec.fittable`). Some fields are not identifiable as they are:
BOIR's likelihood ``-(angle/angle_max)/w_angle - (path/path_max)/w_path`` (Eq. 1) depends on
its weights and maxima only through the rates ``1/(angle_max·w_angle)`` and
``1/(path_max·w_path)``, and AIRM's tB must stay below λ. A method's :class:`FitRules` then say
which coordinate stands for such a field (:class:`FitCoordinate`: BOIR's ``angle_rate`` for
``weight_angle``) and which fields stay at their defaults while fitting (the maxima). The
registry entry (:class:`boir.filters.methods.Method`) carries them; ``boir methods`` lists
them and ``boir fit`` fits in them, so both speak of the same names.

Examples
--------
>>> from boir.filters.params import BOIRParams
>>> [name for _, name in fitted_names(BOIRParams, BOIR_RULES)]
['angle_rate', 'path_rate', 'switch_probability']
>>> round(BOIR_RULES.coordinate("angle_rate").of_params(BOIRParams().to_dict()), 6)
0.009259
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from boir.errors import ParameterError
from boir.filters.params import MethodParams

__all__ = ["AIRM_RULES", "BOIR_RULES", "FitCoordinate", "FitRules", "fitted_names"]


@dataclass(frozen=True)
class FitCoordinate:
    """A coordinate of the fit space that stands for one field of the parameter object.

    Attributes
    ----------
    name, unit : str
        As the fit reports it (``angle_rate``, ``1/deg``).
    low, high : float
        The search box (positive: the fit works in log space).
    replaces : str
        The field it stands for (``weight_angle``).
    to_field : callable
        ``values -> field``: the field from this coordinate and the other parameters, by name
        (floats or arrays, one per setting).
    of_params : callable
        ``params -> value``: this coordinate at the parameters ``params`` (a plain dict).
    doc : str
        The formula, for people.
    """

    name: str
    unit: str
    low: float
    high: float
    replaces: str
    to_field: Callable[[Mapping[str, Any]], Any]
    of_params: Callable[[Mapping[str, Any]], float]
    doc: str = ""


@dataclass(frozen=True)
class FitRules:
    """A method's fit rules: its coordinates and the fields held at their defaults.

    Attributes
    ----------
    coordinates : tuple of FitCoordinate
        Each stands for one fittable field (the other fittable fields are fitted as they are).
    fixed : tuple of str
        Fields that stay at their defaults and that the coordinates need (BOIR's maxima).
    """

    coordinates: tuple[FitCoordinate, ...] = ()
    fixed: tuple[str, ...] = ()

    def coordinate(self, name: str) -> FitCoordinate:
        """The coordinate called ``name`` (ParameterError if none)."""
        for c in self.coordinates:
            if c.name == name:
                return c
        raise ParameterError(
            f"fit coordinate {name!r}: expected one of "
            f"{', '.join(c.name for c in self.coordinates) or '(none)'}"
        )

    def for_field(self, field: str) -> FitCoordinate | None:
        """The coordinate standing for ``field``, or None (fitted as it is)."""
        return next((c for c in self.coordinates if c.replaces == field), None)

    def check(self, params_type: type[MethodParams], owner: str) -> None:
        """Refuse rules that do not fit ``params_type`` (ParameterError naming the field)."""
        specs = {s.name: s for s in params_type.spec()}
        for c in self.coordinates:
            spec = specs.get(c.replaces)
            if spec is None or not spec.fittable:
                raise ParameterError(
                    f"method {owner}: fit coordinate {c.name} replaces {c.replaces!r}, "
                    "expected a fittable field of its parameters"
                )
            if not 0.0 < c.low < c.high:
                raise ParameterError(
                    f"method {owner}: fit coordinate {c.name}: expected 0 < low < high, "
                    f"got [{c.low}, {c.high}]"
                )
        for name in self.fixed:
            if name not in specs or specs[name].fittable:
                raise ParameterError(
                    f"method {owner}: fixed field {name!r}: expected a field of its parameters "
                    "that is not fittable"
                )


def fitted_names(params_type: type[MethodParams], rules: FitRules) -> tuple[tuple[str, str], ...]:
    """``(field, name in the fit space)`` of every fitted field, in the fit space's order."""
    out = []
    for spec in params_type.spec():
        if spec.fittable:
            coordinate = rules.for_field(spec.name)
            out.append((spec.name, spec.name if coordinate is None else coordinate.name))
    return tuple(out)


def _rate(
    name: str, unit: str, box: tuple[float, float], weight: str, maximum: str
) -> FitCoordinate:
    """BOIR's rate ``1/(maximum·weight)``, standing for ``weight`` (Eq. 1's two terms)."""
    return FitCoordinate(
        name,
        unit,
        *box,
        replaces=weight,
        to_field=lambda v: 1.0 / (v[maximum] * v[name]),
        of_params=lambda p: 1.0 / (p[maximum] * p[weight]),
        doc=f"1/({maximum.rsplit('_', 1)[0]}·w_{weight.removeprefix('weight_')})",
    )


_ANGLE_RATE = _rate("angle_rate", "1/deg", (1e-5, 1.0), "weight_angle", "angle_max_deg")
_PATH_RATE = _rate("path_rate", "1/m", (1e-4, 10.0), "weight_path", "path_max_m")
_THRESHOLD_FRACTION = FitCoordinate(
    "threshold_fraction",
    "1",
    1e-3,
    1.0,
    replaces="threshold_belief",
    to_field=lambda v: v["threshold_fraction"] * v["activated_belief"],
    of_params=lambda p: p["threshold_belief"] / p["activated_belief"],
    doc="tB / λ",
)

#: BOIR: fitted in its two rates (the maxima stay at their defaults) and Δ.
BOIR_RULES = FitRules((_ANGLE_RATE, _PATH_RATE), fixed=("angle_max_deg", "path_max_m"))
#: BOIR-AIRM: BOIR's rules, λ, and tB as the fraction tB/λ (so tB <= λ in the whole box).
AIRM_RULES = FitRules(
    (_ANGLE_RATE, _PATH_RATE, _THRESHOLD_FRACTION), fixed=("angle_max_deg", "path_max_m")
)
