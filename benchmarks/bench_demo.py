"""Benchmark of ``boir demo``, the README's main-job command, against its parts.

Prints, in one run:

- the wall time of a first ``boir demo`` with an empty field cache (in process, through
  :func:`boir.cli.main.main`, into a temporary folder and a temporary ``--cache-dir``), and of
  a second one with the cache the first left (its baseline is the first: the issue's target is
  at most 0.8×);
- as baselines, the same run's two halves timed alone — the simulation of the trials
  (:func:`boir.cli.simulate.simulate_arenas`, fields from the cache) and the evaluation of the
  recognisers on them (:func:`boir.scoring.evaluation.evaluate`). What a demo spends beyond their
  sum is the report (CSV files, trial files, figures, ``index.html``): what it adds to the demo's
  wall time, as a helper process draws the figures while the trials are simulated
  (:mod:`boir.report.pool`); its share of the second demo is printed against the target of at
  most 35 %. The same in CPU time (this process's and the figure helper's, best of
  ``--repeat``), since the helper's drawing on the other core costs CPU that the wall time
  does not show;
- the same first and second demo as a user runs them: two ``python -m boir demo`` processes
  (imports included), the second's wall time against the first's (``--repeat`` pairs, each
  with a fresh cache; the medians of the walls and of the pairs' ratios).

Run: ``python benchmarks/bench_demo.py [--trials 20] [--seed 0] [--repeat 1]``. It asserts
nothing.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from boir.cli.demo import DEMO_METHODS
from boir.cli.main import main
from boir.cli.simulate import simulate_arenas
from boir.scoring.evaluation import evaluate
from boir.sim.arenas import builtin_arenas
from boir.trial import Trial


def _best_of(repeat: int, work: Callable[[], object]) -> float:
    """The shortest wall time of ``repeat`` runs of ``work``, seconds."""
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        work()
        best = min(best, time.perf_counter() - start)
    return best


def _cpu_s(work: Callable[[], object]) -> float:
    """CPU seconds of ``work``: this process's and its ended children's (the figure helper)."""

    def total() -> float:
        own = resource.getrusage(resource.RUSAGE_SELF)
        kids = resource.getrusage(resource.RUSAGE_CHILDREN)
        return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime

    start = total()
    work()
    return total() - start


def run(trials: int, seed: int, repeat: int) -> None:
    arenas = builtin_arenas()  # built (and cached in memory) once, outside every timing

    def demo(cache: Path) -> None:
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "demo"
            argv = ["demo", "--out", str(out), "--trials", str(trials), "--seed", str(seed)]
            code = main([*argv, "--cache-dir", str(cache), "--quiet"])
            if code != 0:
                raise SystemExit(f"boir demo failed (exit {code})")

    simulated: list[Trial] = []
    with tempfile.TemporaryDirectory() as caches:
        cold = []
        for k in range(repeat):  # each first run with its own empty cache
            cache = Path(caches) / f"cold{k}"
            start = time.perf_counter()
            demo(cache)
            cold.append(time.perf_counter() - start)
        cold_s = min(cold)
        warm_s = _best_of(repeat, lambda: demo(Path(caches) / "cold0"))

        def simulation() -> None:
            simulated[:] = simulate_arenas(arenas, trials, seed, cache_dir=Path(caches) / "cold0")

        simulation_s = _best_of(repeat, simulation)
        # CPU time as well: the figures are drawn by a helper process on the other core, so
        # the report costs more CPU than it adds to the wall time
        warm_cpu_s = min(_cpu_s(lambda: demo(Path(caches) / "cold0")) for _ in range(repeat))
        simulation_cpu_s = min(_cpu_s(simulation) for _ in range(repeat))
    evaluation_s = _best_of(repeat, lambda: evaluate(simulated, DEMO_METHODS))
    evaluation_cpu_s = min(_cpu_s(lambda: evaluate(simulated, DEMO_METHODS)) for _ in range(repeat))
    steps = sum(t.n_steps for t in simulated)
    report_s = warm_s - simulation_s - evaluation_s
    print(
        f"boir demo: {len(arenas)} scenarios x {trials} trials, seed {seed}, "
        f"{len(simulated)} trials, {steps} steps; {os.cpu_count()} CPUs; best of {repeat}"
    )
    print(f"{'run':52s} {'seconds':>8s} {'ratio':>8s}")
    for name, seconds, ratio in (
        ("first boir demo, empty field cache", cold_s, 1.0),
        ("second boir demo, fields from the cache / first", warm_s, warm_s / cold_s),
        (
            "baseline: simulation alone (cached fields) / second",
            simulation_s,
            simulation_s / warm_s,
        ),
        ("baseline: evaluation alone / second", evaluation_s, evaluation_s / warm_s),
        ("report (second demo − simulation − evaluation) / second", report_s, report_s / warm_s),
    ):
        print(f"{name:52s} {seconds:8.2f} {ratio:8.2f}")
    report_cpu_s = warm_cpu_s - simulation_cpu_s - evaluation_cpu_s
    for name, seconds, ratio in (
        ("CPU time: second demo (this process + figure helper)", warm_cpu_s, 1.0),
        (
            "CPU time: report (second − simulation − evaluation)",
            report_cpu_s,
            report_cpu_s / warm_cpu_s,
        ),
    ):
        print(f"{name:52s} {seconds:8.2f} {ratio:8.2f}")
    firsts, seconds_, ratios = [], [], []
    for _pair in range(repeat):  # first and second alternate; each pair with its own cache
        with tempfile.TemporaryDirectory() as tmp:
            cache = Path(tmp) / "cache"
            argv = ["--trials", str(trials), "--seed", str(seed), "--cache-dir", str(cache)]
            walls = []
            for k in range(2):
                start = time.perf_counter()
                subprocess.run(
                    [
                        sys.executable,
                        "-m",
                        "boir",
                        "demo",
                        "--out",
                        str(Path(tmp) / f"d{k}"),
                        *argv,
                    ],
                    check=True,
                    capture_output=True,
                    env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
                )
                walls.append(time.perf_counter() - start)
        firsts.append(walls[0])
        seconds_.append(walls[1])
        ratios.append(walls[1] / walls[0])
    med = statistics.median
    label = f"(own process; median of {repeat} pairs)"
    print(
        f"{'first python -m boir demo, empty cache':40s}{label:>12s} {med(firsts):8.2f} {1.0:8.2f}"
    )
    print(
        f"{'second python -m boir demo / first':40s}{label:>12s} {med(seconds_):8.2f} "
        f"{med(ratios):8.2f}"
    )
    print(
        f"target second / first ≤ 0.80: {warm_s / cold_s:.2f} in process, {med(ratios):.2f} as "
        f"processes; target report share of the demo (wall) ≤ 0.35: {report_s / warm_s:.2f} "
        f"(of its CPU time: {report_cpu_s / warm_cpu_s:.2f})"
    )


def _parse() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20, help="trials per scenario (20)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (0)")
    parser.add_argument("--repeat", type=int, default=1, help="runs of each, best kept (1)")
    return parser.parse_args()


if __name__ == "__main__":
    args = _parse()
    run(args.trials, args.seed, max(1, args.repeat))
