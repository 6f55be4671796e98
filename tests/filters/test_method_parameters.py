"""Every entry point that takes a method's parameters refuses a foreign or out-of-range one
with the registry's one ParameterError."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

import pytest

from boir.cli.main import main
from boir.errors import ParameterError
from boir.filters.config import MethodConfig
from boir.filters.methods import make_recognizer
from boir.fitting.sweep import sweep
from boir.io.paramsfile import read_params_file
from boir.io.trials import ScenarioInfo, save_trials
from boir.ros.config import NodeConfig
from boir.scoring.evaluation import evaluate
from boir.stream import StreamingRecognizer
from boir.trial import Goal
from tests.builders import free_grid, heading_trial, straight_line

GOALS = (Goal("a", 3.0, 2.0), Goal("b", 2.0, 3.0))
OUT_OF_RANGE = "RBII-1.rate_per_m: expected a number in (0.0, inf), got -3.0"
FOREIGN = "BOIR: unknown parameter 'rate_per_m'; expected some of weight_angle"


def _params_file(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "params.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def _entry_points(tmp_path: Path) -> dict[str, dict[str, Callable[[], object]]]:
    trials = [heading_trial(k, n_goals=2) for k in (1, 2)]
    observe = straight_line(None, GOALS)
    return {
        OUT_OF_RANGE: {
            "make_recognizer": lambda: make_recognizer("RBII-1", rate_per_m=-3.0),
            "StreamingRecognizer": lambda: StreamingRecognizer(
                observe, GOALS, method="RBII-1", rbii1_rate_per_m=-3.0
            ),
            "StreamingRecognizer.from_map": lambda: StreamingRecognizer.from_map(
                free_grid(), GOALS, method="RBII-1", rbii1_rate_per_m=-3.0
            ),
            "evaluate": lambda: evaluate(
                trials, ["RBII-1"], config=MethodConfig({"RBII-1": {"rate_per_m": -3.0}})
            ),
            "NodeConfig": lambda: NodeConfig(goals=GOALS, method="BOIR", rbii1_rate_per_m=-3.0),
            "params file": lambda: read_params_file(
                _params_file(tmp_path, "methods:\n  RBII-1: {rate_per_m: -3.0}\n")
            ),
            "sweep grid": lambda: sweep(trials, "RBII-1", {"rate_per_m": [1.0, -3.0]}),
        },
        FOREIGN: {
            "make_recognizer": lambda: make_recognizer("BOIR", rate_per_m=3.0),
            "evaluate": lambda: evaluate(
                trials, ["BOIR"], config=MethodConfig({"BOIR": {"rate_per_m": 3.0}})
            ),
            "params file": lambda: read_params_file(
                _params_file(tmp_path, "methods:\n  BOIR: {rate_per_m: 3.0}\n")
            ),
            "sweep grid": lambda: sweep(trials, "BOIR", {"rate_per_m": [3.0]}),
        },
    }


@pytest.mark.parametrize("expected", [OUT_OF_RANGE, FOREIGN])
def test_every_entry_point_gives_the_same_message(expected: str, tmp_path: Path) -> None:
    for where, call in _entry_points(tmp_path)[expected].items():
        with pytest.raises(ParameterError, match=re.escape(expected)):
            call()
        assert where


def test_the_stream_refuses_keywords_its_method_does_not_take() -> None:
    observe = straight_line(None, GOALS)
    with pytest.raises(
        ParameterError,
        match=r"^BOIR: unknown parameter 'airm_window_s', 'rbii1_rate_per_m'; BOIR takes its "
        r"parameters through params= only$",
    ):
        StreamingRecognizer(observe, GOALS, method="BOIR", rbii1_rate_per_m=-3.0, airm_window_s=-1)
    with pytest.raises(
        ParameterError, match=r"^RBII-1: unknown parameter 'ecf_heading_gain'; expected some of "
    ):
        StreamingRecognizer(observe, GOALS, method="RBII-1", ecf_heading_gain=3.0)
    with pytest.raises(ParameterError, match=r"^AIRM.window_s: expected a number in \(0.0"):
        StreamingRecognizer(observe, GOALS, method="BOIR-AIRM", airm_window_s=-1)
    # A ready recogniser has its parameters: a keyword beside it is refused, not ignored.
    ready = make_recognizer("BOIR")
    with pytest.raises(ParameterError, match="airm_window_s: only for a method given by name"):
        StreamingRecognizer(observe, GOALS, method=ready, airm_window_s=3.0)
    stream = StreamingRecognizer(observe, GOALS, method="RBII-1", rbii1_rate_per_m=3.0)
    assert stream.recognizer.rate_per_m == 3.0  # type: ignore[attr-defined]


def test_the_cli_grid_gives_the_same_message(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "trials"
    save_trials(folder, [heading_trial(1, n_goals=2)], {"t": ScenarioInfo("t", GOALS)})
    args = ["sweep", str(folder), "--methods", "RBII-1", "--out", str(tmp_path / "out")]
    assert main([*args, "--grid", "rate_per_m=1,-3"]) != 0
    assert OUT_OF_RANGE in capsys.readouterr().err
    assert main([*args, "--methods", "BOIR", "--grid", "rate_per_m=3", "--force"]) != 0
    assert FOREIGN in capsys.readouterr().err
