"""Benchmark of ``boir demo``, the README's main-job command, against its parts.

Prints, in one run: the wall time of ``boir demo`` (in process, through
:func:`boir.cli.main.main`, into a temporary folder), and as baselines the same run's two
halves timed alone — the simulation of the trials (:func:`boir.cli.simulate.simulate_arenas`)
and the evaluation of the recognisers on them (:func:`boir.evaluation.evaluate`) — with the
ratio of the demo's time to each. What the demo spends beyond their sum is the report (CSV
files, trial files, figures, ``index.html``). The issue's target: the demo finishes in under a
minute on a 2-core machine.

Run: ``python benchmarks/bench_demo.py [--trials 20] [--seed 0] [--repeat 1]``. It asserts
nothing.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from boir.cli.demo import DEMO_METHODS
from boir.cli.main import main
from boir.cli.simulate import simulate_arenas
from boir.evaluation import evaluate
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


def run(trials: int, seed: int, repeat: int) -> None:
    arenas = builtin_arenas()  # built (and cached) once, outside every timing

    def demo() -> None:
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "demo"
            argv = ["demo", "--out", str(out), "--trials", str(trials), "--seed", str(seed)]
            code = main([*argv, "--quiet"])
            if code != 0:
                raise SystemExit(f"boir demo failed (exit {code})")

    simulated: list[Trial] = []

    def simulation() -> None:
        simulated[:] = simulate_arenas(arenas, trials, seed)

    demo_s = _best_of(repeat, demo)
    simulation_s = _best_of(repeat, simulation)
    evaluation_s = _best_of(repeat, lambda: evaluate(simulated, DEMO_METHODS))
    steps = sum(t.n_steps for t in simulated)
    print(
        f"boir demo: {len(arenas)} scenarios x {trials} trials, seed {seed}, "
        f"{len(simulated)} trials, {steps} steps; {os.cpu_count()} CPUs; best of {repeat}"
    )
    print(f"{'run':40s} {'seconds':>8s} {'demo / run':>11s}")
    for name, seconds in (
        ("boir demo (simulate, evaluate, report)", demo_s),
        ("baseline: simulation alone", simulation_s),
        ("baseline: evaluation alone", evaluation_s),
        ("simulation + evaluation", simulation_s + evaluation_s),
    ):
        print(f"{name:40s} {seconds:8.2f} {demo_s / seconds:11.2f}")
    print(f"report writing (the rest): {demo_s - simulation_s - evaluation_s:.2f} s")


def _parse() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20, help="trials per scenario (20)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (0)")
    parser.add_argument("--repeat", type=int, default=1, help="runs of each, best kept (1)")
    return parser.parse_args()


if __name__ == "__main__":
    args = _parse()
    run(args.trials, args.seed, max(1, args.repeat))
