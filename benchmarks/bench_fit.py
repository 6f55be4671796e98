"""Benchmark of the batched engine and of the acceptance fit on the shared recordings.

Prints, in one run:

* evaluations per second (one evaluation = one BOIR setting scored on one trial) of 1,000
  random BOIR settings over every shared trial, through the batched engine
  (:mod:`boir.fitting.batch`) and through the per-trial function form (``boir_log_beliefs`` +
  ``boir.scoring.metrics.logloss``, the hand-written loop a user would write), the latter timed on
  the first settings only, and the ratio (target >= 50);
* the wall time of the acceptance fit — ``boir fit DATA --methods BOIR --by scenario --groups``
  with trials 1-5 and 6-10 as two groups — locally and with ``--workers 2`` (target <= 30 s on
  the 2-core machine).

Run: ``python benchmarks/bench_fit.py [DATA_DIR] [--no-fit]``. It asserts nothing.
"""

from __future__ import annotations

import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from boir.cli.main import main
from boir.filters.recognizers import BOIRParams, boir_log_beliefs
from boir.fitting.batch import batch_trials, score_settings
from boir.io.erl import read_recordings
from boir.scoring.metrics import logloss

DEFAULT_DATA = Path(__file__).resolve().parents[2] / "shared" / "erl" / "data_collection"
N_SETTINGS = 1000
N_FUNCTION_FORM = 50  # settings timed through the function form (the rate is per evaluation)


def _settings(rng: np.random.Generator, n: int) -> dict[str, np.ndarray]:
    return {
        "weight_angle": rng.uniform(0.05, 2.0, n),
        "weight_path": rng.uniform(0.05, 2.0, n),
        "switch_probability": rng.uniform(0.01, 0.66, n),
    }


def _acceptance_fit(data_dir: Path, tmp: Path, extra: list[str]) -> float:
    groups = tmp / "groups.csv"
    rows = ["scenario,trial,group"] + [
        f"{s},{t},{'A' if t <= 5 else 'B'}" for s in range(1, 5) for t in range(1, 11)
    ]
    groups.write_text("\n".join(rows) + "\n", encoding="utf-8")
    out = tmp / f"fit{len(extra)}"
    start = time.perf_counter()
    code = main(
        [
            "fit",
            str(data_dir),
            "--methods",
            "BOIR",
            "--by",
            "scenario",
            "--groups",
            str(groups),
            "--out",
            str(out),
            "--quiet",
            *extra,
        ]
    )
    wall = time.perf_counter() - start
    if code != 0:
        raise SystemExit(f"boir fit failed (exit {code})")
    return wall


def run(data_dir: Path, with_fit: bool = True) -> None:
    if not data_dir.is_dir():
        print(f"no recordings at {data_dir}; pass DATA_DIR")
        return
    trials = read_recordings(data_dir)
    print(f"{len(trials)} trials, {sum(t.n_steps for t in trials)} steps")
    settings = _settings(np.random.default_rng(0), N_SETTINGS)
    groups = batch_trials(trials)

    # Each timing is the best of five runs, the two alternating so that both meet the same
    # load (the machine is shared with other jobs).
    batched = np.empty((N_SETTINGS, len(trials)))
    direct = np.empty((N_FUNCTION_FORM, len(trials)))
    batched_s = direct_s = math.inf
    for _ in range(5):
        start = time.perf_counter()
        for idx, batch in groups:
            batched[:, idx] = score_settings(
                "BOIR",
                batch,
                settings,
                chunk_size=N_SETTINGS,
                with_earliness=False,
                with_accuracy=False,
            ).logloss
        batched_s = min(batched_s, time.perf_counter() - start)
        start = time.perf_counter()
        for k in range(N_FUNCTION_FORM):
            params = BOIRParams(**{name: float(v[k]) for name, v in settings.items()})
            for j, trial in enumerate(trials):
                lb = boir_log_beliefs(trial.observations, params=params)
                direct[k, j] = logloss(lb, trial.truth_per_step)
        direct_s = min(direct_s, time.perf_counter() - start)
    batched_rate = N_SETTINGS * len(trials) / batched_s
    direct_rate = N_FUNCTION_FORM * len(trials) / direct_s
    # Same numbers before comparing speeds.
    np.testing.assert_allclose(batched[:N_FUNCTION_FORM], direct, rtol=1e-12, atol=1e-12)
    print(
        f"batched engine: {N_SETTINGS} settings x {len(trials)} trials in {batched_s:.2f} s = "
        f"{batched_rate:,.0f} evaluations/s"
    )
    print(
        f"function form: {N_FUNCTION_FORM} settings x {len(trials)} trials in {direct_s:.2f} s = "
        f"{direct_rate:,.0f} evaluations/s "
        f"({N_SETTINGS * len(trials) / direct_rate:.1f} s for all {N_SETTINGS})"
    )
    print(f"ratio batched / function form: {batched_rate / direct_rate:.0f}x (target >= 50x)")
    if not with_fit:
        return
    with tempfile.TemporaryDirectory() as tmp:
        local = _acceptance_fit(data_dir, Path(tmp), [])
        print(
            f"acceptance fit (--by scenario --groups, 4 starts), local: {local:.1f} s "
            "(target <= 30 s)"
        )
        try:
            workers = _acceptance_fit(data_dir, Path(tmp), ["--workers", "2"])
            print(f"acceptance fit with --workers 2 (LocalCluster): {workers:.1f} s")
        except SystemExit as err:
            print(f"acceptance fit with --workers 2: not run ({err})")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    run(Path(args[0]) if args else DEFAULT_DATA, with_fit="--no-fit" not in sys.argv)
