"""The method registry: built-in entries, unknown names, and a toy method seen everywhere."""

from __future__ import annotations

import csv
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from boir.cli.main import build_parser, main
from boir.errors import ParameterError
from boir.filters.methods import (
    Method,
    check_methods,
    get_method,
    make_recognizer,
    method_colour,
    method_names,
    register,
    registered,
)
from boir.filters.params import BOIRAIRMParams, MethodParams, RBII1Params
from boir.filters.recognizers import BOIR, RBII1, run
from boir.io.trials import ScenarioInfo, save_trials
from boir.scoring.evaluation import MethodConfig, evaluate, methods_for_trial
from boir.stream import StreamingRecognizer
from boir.trial import Click, Goal, Observations, StepObservation, Trial
from tests.builders import (
    NEAREST,
    Nearest,
    NearestParams,
    nearest_log_beliefs,
    nearest_row,
    toy_observations,
)

BUILT_IN = ("BOIR", "BOIR-AIRM", "RBII-1", "ECF", "ECF-geometric")


def test_built_in_methods_in_the_papers_order() -> None:
    assert method_names()[: len(BUILT_IN)] == BUILT_IN
    assert get_method("BOIR-AIRM").needs_clicks
    assert not get_method("BOIR").needs_clicks
    assert get_method("ECF").needs_term
    assert not get_method("ECF-geometric").needs_term
    assert [get_method(n).in_paper for n in BUILT_IN] == [True, True, True, True, False]
    assert len({method_colour(n) for n in BUILT_IN}) == len(BUILT_IN)


def test_unknown_name_is_one_parameter_error_listing_the_known_ones() -> None:
    expected = "unknown method 'Kalman'; expected one of " + ", ".join(method_names())
    for call in (
        lambda: get_method("Kalman"),
        lambda: make_recognizer("Kalman"),
        lambda: check_methods(["BOIR", "Kalman"]),
        lambda: MethodConfig({"Kalman": {}}),
        lambda: StreamingRecognizer(lambda x, y, yaw: None, GOALS, method="Kalman"),  # type: ignore[arg-type, return-value]
    ):
        with pytest.raises(ParameterError) as info:
            call()
        assert str(info.value) == expected


def test_make_recognizer_takes_the_parameter_object_its_dict_or_fields() -> None:
    rec = make_recognizer("RBII-1", RBII1Params(rate_per_m=3.0))
    assert isinstance(rec, RBII1)
    assert rec.rate_per_m == 3.0
    assert make_recognizer("RBII-1", {"rate_per_m": 4.0}).rate_per_m == 4.0  # type: ignore[attr-defined]
    assert make_recognizer("RBII-1", rate_per_m=5.0).rate_per_m == 5.0  # type: ignore[attr-defined]
    with pytest.raises(ParameterError, match="RBII-1: unknown parameter 'speed'"):
        make_recognizer("RBII-1", speed=3)
    airm = make_recognizer("BOIR-AIRM", BOIRAIRMParams(window_steps=4))
    assert isinstance(airm, BOIR)
    assert airm.name == "BOIR-AIRM"


def test_function_form_equals_class_form_for_every_built_in_method() -> None:
    trial = _trial(clicks=(Click(2, 1), Click(9, 0)))
    for name in BUILT_IN:
        method = get_method(name)
        for params in (method.params(), _not_default(name)):
            np.testing.assert_allclose(
                method.log_beliefs(trial, params),
                run(method.recognizer(params), trial).log_belief,
                rtol=1e-12,
                atol=1e-12,
            )


def _not_default(name: str) -> MethodParams:
    other = {
        "BOIR": {"weight_angle": 0.3, "switch_probability": 0.05},
        "BOIR-AIRM": {"window_s": 1.5, "threshold_belief": 0.5},
        "RBII-1": {"rate_per_m": 1.5},
        "ECF": {"heading_gain": 3.0},
        "ECF-geometric": {"heading_gain": 3.0},
    }[name]
    return get_method(name).params(other)


# ---- a toy method, registered from here and nowhere else -----------------------------------

GOALS = (Goal("a", 5.0, 0.0), Goal("b", 0.0, 5.0))


@pytest.fixture
def toy() -> Iterator[Method[Any]]:
    with registered(NEAREST) as method:
        yield method
    assert "Nearest" not in method_names()


def _trial(clicks: tuple[Click, ...] = (), scenario: str = "t", number: int = 1) -> Trial:
    obs = Observations(**toy_observations(12, 2, seed=number))
    return Trial(
        scenario,
        number,
        ("a", "b"),
        np.arange(12, dtype=np.float64) * 0.5,
        obs,
        truth_sequence=(0,),
        clicks=clicks,
    )


def test_toy_method_is_listed_with_its_parameters(toy: Method[Any]) -> None:
    assert method_names()[-1] == "Nearest"
    [spec] = get_method("Nearest").params_type.spec()
    assert (spec.name, spec.unit, spec.default, spec.fittable) == ("length_scale_m", "m", 2.0, True)
    with pytest.raises(ParameterError, match=r"Nearest\.length_scale_m: expected a number"):
        NearestParams(length_scale_m=-1.0)
    with pytest.raises(ParameterError, match="already registered"):
        register(NEAREST)


def test_toy_method_runs_in_evaluate(toy: Method[Any]) -> None:
    trials = [_trial(number=k) for k in (1, 2, 3)]
    cfg = MethodConfig({"Nearest": {"length_scale_m": 1.0}})
    result = evaluate(trials, ("BOIR", "Nearest"), config=cfg)
    assert {s.method for s in result.scores} == {"BOIR", "Nearest"}
    expected = nearest_log_beliefs(trials[0], NearestParams(length_scale_m=1.0))
    np.testing.assert_allclose(result.traces[("t", 1, "Nearest")].log_belief, expected)
    # With no method list, evaluate runs every registered method, the toy one included.
    assert "Nearest" in {s.method for s in evaluate(trials).scores}
    assert methods_for_trial(trials[0], ["Nearest", "BOIR-AIRM"]) == ["Nearest"]
    assert [r.method for r in result.table1] == ["BOIR", "Nearest"]


def test_toy_method_runs_in_the_streaming_api(toy: Method[Any]) -> None:
    def straight_line(x_m: float, y_m: float, yaw_rad: float) -> StepObservation:
        d = np.array([math.hypot(g.x - x_m, g.y - y_m) for g in GOALS])
        return StepObservation(angle_deg=np.array([0.0, 90.0]), path_m=d, euclid_m=d)

    stream = StreamingRecognizer(
        straight_line, GOALS, method="Nearest", params={"length_scale_m": 0.5}
    )
    assert stream.method == "Nearest"
    assert isinstance(stream.recognizer, Nearest)
    assert stream.recognizer.params == NearestParams(length_scale_m=0.5)
    belief = stream.update(4.0, 0.0, 0.0, 0.0)
    d = [1.0, math.hypot(4.0, 5.0)]
    assert belief.probabilities == pytest.approx(np.exp(nearest_row(d, 0.5)))
    assert stream.most_probable == "a"


def test_toy_method_in_the_cli(
    toy: Method[Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    trials = [_trial(number=k) for k in (1, 2, 3)]
    folder = tmp_path / "trials"
    save_trials(folder, trials, {"t": ScenarioInfo(name="t", goals=GOALS)})
    out = tmp_path / "out"
    code = main(["evaluate", str(folder), "--out", str(out), "--methods", "Nearest", "--quiet"])
    assert code == 0
    with (out / "per_trial.csv").open(encoding="utf-8") as f:
        rows = list(csv.DictReader(row for row in f if not row.startswith("#")))
    assert {r["method"] for r in rows} == {"Nearest"}
    assert len(rows) == 3
    capsys.readouterr()
    assert main(["methods"]) == 0
    listing = capsys.readouterr().out
    assert "Nearest" in listing
    assert "length_scale_m" in listing
    args = build_parser().parse_args(
        ["recognize", "x.bag", "--goals", "g.yaml", "--out", "o.bag", "--methods", "Nearest"]
    )
    assert args.methods == ["Nearest"]


def test_after_unregistering_the_toy_method_is_unknown() -> None:
    with registered(NEAREST):
        assert "Nearest" in method_names()
    with pytest.raises(ParameterError, match="unknown method 'Nearest'"):
        get_method("Nearest")
