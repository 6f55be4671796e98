"""Benchmark of the numeric core and of ``boir reproduce`` on the shared recordings.

Prints, in one run: the wall time of ``boir reproduce`` on ``../shared/erl/data_collection``;
steps per second of BOIR's filter in its function form (whole trial) and class form (one step
at a time, as a streaming user calls it); and the same for a baseline measured here, a plain
Python loop in probability space like the authors' scripts — with the ratios against it.

Run: ``python benchmarks/bench_core.py [DATA_DIR]``. Without DATA_DIR it looks for
``shared/erl/data_collection`` beside the checkout (``../shared``) or beside any folder above
it, so it also finds them from a git worktree. It asserts nothing; it exits 1 if there are no
recordings to measure.
"""

from __future__ import annotations

import math
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from boir.cli.main import main
from boir.filters.recognizers import BOIR, boir_log_beliefs
from boir.io.erl import read_recordings
from boir.trial import Trial

RECORDINGS = Path("shared") / "erl" / "data_collection"


def find_recordings(start: Path) -> Path | None:
    """``shared/erl/data_collection`` in the first folder above ``start`` that has it."""
    for folder in start.resolve().parents:
        if (folder / RECORDINGS).is_dir():
            return folder / RECORDINGS
    return None


def _naive_boir(trial: Trial) -> list[list[float]]:
    """BOIR as a plain loop over lists in probability space (the baseline)."""
    n = trial.n_goals
    prior = [1.0 / n] * n
    out = []
    angle, path = trial.observations.angle_deg.tolist(), trial.observations.path_m.tolist()
    for t in range(trial.n_steps):
        predicted = [
            sum(prior[i] * (0.8 if i == j else 0.2 / (n - 1)) for i in range(n)) for j in range(n)
        ]
        joint = [
            predicted[j] * math.exp(-(angle[t][j] / 180) / 0.6) * math.exp(-(path[t][j] / 25) / 0.4)
            for j in range(n)
        ]
        total = sum(joint)
        prior = [v / total for v in joint]
        out.append(prior)
    return out


def _class_form(trial: Trial) -> None:
    rec = BOIR()
    rec.reset(trial.n_goals)
    for t in range(trial.n_steps):
        rec.step(trial.observations.at(t))


def _steps_per_second(trials: list[Trial], work: Callable[[Trial], object], repeat: int) -> float:
    steps = sum(t.n_steps for t in trials) * repeat
    start = time.perf_counter()
    for _ in range(repeat):
        for trial in trials:
            work(trial)
    return steps / (time.perf_counter() - start)


def run(data_dir: Path) -> int:
    """Measure and print; returns the exit code."""
    if not data_dir.is_dir():
        print(f"bench_core: no recordings at {data_dir}; pass DATA_DIR", file=sys.stderr)
        return 1
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        code = main(["reproduce", str(data_dir), "--out", str(Path(tmp) / "out"), "--quiet"])
        wall = time.perf_counter() - start
    print(f"boir reproduce: {wall:.2f} s (exit {code})")
    trials = read_recordings(data_dir)
    total = sum(t.n_steps for t in trials)
    print(f"{len(trials)} trials, {total} steps")
    # Check the baseline computes the same numbers before timing it.
    np.testing.assert_allclose(
        np.log(np.array(_naive_boir(trials[0]))),
        boir_log_beliefs(trials[0].observations),
        atol=1e-9,
    )
    baseline = _steps_per_second(trials, _naive_boir, 5)
    results = {
        "baseline (plain Python, probability space)": baseline,
        "function form (boir_log_beliefs)": _steps_per_second(
            trials, lambda t: boir_log_beliefs(t.observations), 5
        ),
        "class form (BOIR.step)": _steps_per_second(trials, _class_form, 5),
    }
    print(f"{'filter core':45s} {'steps/s':>12s} {'ratio':>8s}")
    for name, rate in results.items():
        print(f"{name:45s} {rate:12.0f} {rate / baseline:8.2f}")
    return 0


if __name__ == "__main__":
    if len(sys.argv) > 1:
        sys.exit(run(Path(sys.argv[1])))
    found = find_recordings(Path(__file__))
    if found is None:
        print(
            f"bench_core: no {RECORDINGS} beside the checkout or above it; pass DATA_DIR",
            file=sys.stderr,
        )
        sys.exit(1)
    sys.exit(run(found))
