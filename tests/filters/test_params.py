"""Parameter objects: validated when built, plain-dict/YAML round trips, one AIRM default."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from boir.cli.main import main
from boir.errors import ParameterError
from boir.filters.methods import get_method, method_names
from boir.filters.params import (
    DEFAULT_AIRM_WINDOW_S,
    PAPER_AIRM_WINDOW_STEPS,
    AIRMParams,
    BOIRAIRMParams,
    BOIRParams,
    ECFParams,
    MethodParams,
    ParamSpec,
    RBII1Params,
)
from boir.filters.recognizers import PAPER_AIRM
from boir.io.trials import ScenarioInfo, save_trials
from boir.scoring.evaluation import MethodConfig, evaluate
from boir.trial import Goal, Observations, Trial
from tests.builders import toy_observations

FAST = settings(max_examples=60, deadline=None)
TYPES: list[type[MethodParams]] = [BOIRParams, AIRMParams, BOIRAIRMParams, RBII1Params, ECFParams]


def _value(spec: ParamSpec) -> st.SearchStrategy[float | int]:
    if spec.integer:
        return st.integers(max(1, int(spec.low)), 10_000)
    high = spec.high if math.isfinite(spec.high) else 1e6
    return st.floats(
        spec.low,
        high,
        exclude_min=spec.low_open,
        exclude_max=spec.high_open or not math.isfinite(spec.high),
        allow_nan=False,
    )


@st.composite
def params(draw: st.DrawFn, kind: type[MethodParams]) -> MethodParams:
    values: dict[str, object] = {}
    for spec in kind.spec():
        if spec.name in ("window_s", "window_steps"):
            continue
        values[spec.name] = draw(_value(spec))
    if "window_s" in {s.name for s in kind.spec()}:
        unit = draw(st.sampled_from(["window_s", "window_steps"]))
        spec = next(s for s in kind.spec() if s.name == unit)
        values[unit] = draw(_value(spec))
    if "threshold_belief" in values:
        # AIRM's rule across fields: 0 < tB < λ < 1.
        low = draw(st.floats(0.001, 0.99, allow_nan=False))
        values["threshold_belief"] = low
        values["activated_belief"] = draw(st.floats(low, 0.999, exclude_min=True))
    return kind.from_dict(values)


@FAST
@given(st.sampled_from(TYPES).flatmap(params))
def test_dict_and_yaml_round_trips_give_back_an_equal_object(p: MethodParams) -> None:
    data = p.to_dict()
    assert type(p).from_dict(data) == p
    assert type(p).from_dict(yaml.safe_load(yaml.safe_dump(data))) == p
    assert list(data) == [s.name for s in type(p).spec()]


@FAST
@given(params(BOIRAIRMParams))
def test_boir_airm_is_the_join_of_its_parts(p: MethodParams) -> None:
    assert isinstance(p, BOIRAIRMParams)
    assert BOIRAIRMParams.of(p.boir, p.airm) == p


def test_defaults_are_the_papers_and_the_window_is_ten_seconds() -> None:
    assert BOIRParams().to_dict() == {
        "weight_angle": 0.6,
        "weight_path": 0.4,
        "angle_max_deg": 180.0,
        "path_max_m": 25.0,
        "switch_probability": 0.2,
    }
    assert AIRMParams().window_s == DEFAULT_AIRM_WINDOW_S == 10.0
    assert AIRMParams().window_steps is None
    assert BOIRAIRMParams().airm == AIRMParams()
    assert PAPER_AIRM.window_steps == PAPER_AIRM_WINDOW_STEPS == 10
    assert PAPER_AIRM.window_s is None
    assert AIRMParams(window_steps=3).window_s is None
    assert RBII1Params().rate_per_m == 5.5
    assert ECFParams().heading_gain == 10.0
    # Every entry point's default AIRM is this one.
    assert get_method("BOIR-AIRM").params().airm == AIRMParams()  # type: ignore[attr-defined]
    assert MethodConfig().params_for("BOIR-AIRM", "3") == BOIRAIRMParams()
    assert MethodConfig.paper().params_for("BOIR-AIRM", "3").airm == PAPER_AIRM  # type: ignore[attr-defined]


@pytest.mark.parametrize(
    ("kind", "data", "message"),
    [
        (BOIRParams, {"weight_angle": 0.0}, r"BOIR\.weight_angle: expected a number in \(0"),
        (BOIRParams, {"switch_probability": 1.5}, r"BOIR\.switch_probability"),
        (BOIRParams, {"path_max_m": "far"}, r"BOIR\.path_max_m: expected a number.*'far'"),
        (BOIRParams, {"weight_path": math.nan}, r"BOIR\.weight_path"),
        (BOIRParams, {"weight_path": True}, r"BOIR\.weight_path"),
        (BOIRParams, {"speed": 1.0}, r"BOIR: unknown parameter 'speed'"),
        (AIRMParams, {"window_steps": 2.5}, r"AIRM\.window_steps: expected an integer"),
        (AIRMParams, {"window_s": -1.0}, r"AIRM\.window_s"),
        (AIRMParams, {"window_s": 1.0, "window_steps": 1}, "exactly one"),
        (AIRMParams, {"threshold_belief": 0.96}, "threshold_belief <= activated_belief"),
        (BOIRAIRMParams, {"window_s": 1.0, "window_steps": 1}, "exactly one"),
        (RBII1Params, {"rate_per_m": math.inf}, r"RBII-1\.rate_per_m"),
        (ECFParams, {"heading_gain": -2}, r"ECF\.heading_gain"),
    ],
)
def test_bad_values_name_the_method_field_and_range(
    kind: type[MethodParams], data: dict[str, object], message: str
) -> None:
    with pytest.raises(ParameterError, match=message):
        kind.from_dict(data)


def test_from_dict_refuses_what_is_not_a_mapping() -> None:
    with pytest.raises(ParameterError, match="expected a mapping"):
        RBII1Params.from_dict([5.5])  # type: ignore[arg-type]


def test_parameter_objects_are_frozen() -> None:
    p = RBII1Params()
    with pytest.raises(AttributeError):
        p.rate_per_m = 2.0  # type: ignore[misc]


def test_method_config_round_trips_and_validates() -> None:
    cfg = MethodConfig.paper()
    data = cfg.to_dict()
    assert data["scenarios"]["3"] == {"RBII-1": {"rate_per_m": 10.0, "switch_probability": 0.2}}
    assert data["methods"]["BOIR-AIRM"]["window_steps"] == 10
    again = MethodConfig.from_dict(yaml.safe_load(yaml.safe_dump(data)))
    assert again == cfg
    for method in method_names():
        for scenario in ("1", "3", "x"):
            assert again.params_for(method, scenario) == cfg.params_for(method, scenario)
    with pytest.raises(ParameterError, match="unknown key 'method'"):
        MethodConfig.from_dict({"method": {}})
    with pytest.raises(ParameterError, match=r"RBII-1\.rate_per_m"):
        MethodConfig.from_dict({"scenarios": {"3": {"RBII-1": {"rate_per_m": 0}}}})


def _per_trial(path: Path) -> list[dict[str, str]]:
    with path.open(encoding="utf-8") as f:
        return list(csv.DictReader(row for row in f if not row.startswith("#")))


def test_a_parameter_file_asks_for_the_papers_rates(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Trials of a scenario *named* "3" get the paper's RBII-1 rate only through a file.
    goals = (Goal("a", 0.0, 0.0), Goal("b", 5.0, 5.0))
    trials = [
        Trial(
            "3",
            k,
            ("a", "b"),
            np.arange(10, dtype=np.float64),
            Observations(**toy_observations(10, 2, seed=k)),
            truth_sequence=(0,),
        )
        for k in (1, 2, 3)
    ]
    folder = tmp_path / "trials"
    save_trials(folder, trials, {"3": ScenarioInfo(name="3", goals=goals)})
    params = tmp_path / "paper.yaml"
    params.write_text(yaml.safe_dump(MethodConfig.paper().to_dict()), encoding="utf-8")
    base = ["evaluate", str(folder), "--methods", "RBII-1", "--quiet", "--out"]
    assert main([*base, str(tmp_path / "default")]) == 0
    assert main([*base, str(tmp_path / "paper"), "--params", str(params)]) == 0
    default = [float(r["logloss"]) for r in _per_trial(tmp_path / "default" / "per_trial.csv")]
    paper = [float(r["logloss"]) for r in _per_trial(tmp_path / "paper" / "per_trial.csv")]
    assert paper == [
        s.logloss for s in evaluate(trials, ["RBII-1"], config=MethodConfig.paper()).scores
    ]
    assert default == [s.logloss for s in evaluate(trials, ["RBII-1"]).scores]
    assert paper != default

    bad = tmp_path / "bad.yaml"
    bad.write_text("methods:\n  RBII-1: {rate_per_m: -1}\n", encoding="utf-8")
    capsys.readouterr()
    assert main([*base, str(tmp_path / "bad"), "--params", str(bad)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert str(bad) in err[0]
    assert "RBII-1.rate_per_m" in err[0]
