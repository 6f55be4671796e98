"""Field benchmark: one path-length field against a bare fast-marching run, time and memory.

On the synthetic map of ``bench_geometry.py`` (a walled arena with random boxes, 0.025 m,
the experiment's costmap settings) measure, in one run:

- the wall time of solving one goal's field (:meth:`boir.geometry.fields.FieldSolver.solve`, no
  cache) and, as its baseline, a bare ``skfmm.travel_time`` on the same speed grid (the first step
  of the solve), alternating the two ``--repeat`` times; the medians and their ratio (the
  issue's target: at most 1.5×). The CPU time of both is printed too: the machine is shared,
  and CPU time is what contention leaves least disturbed;
- the peak traced memory (tracemalloc) of one solve, setup excluded (target ≤ 300 MiB at
  2000 × 2000), and of the bare fast-marching run with its inputs, as the baseline;
- in a fresh subprocess per figure, the peak RSS of a process that builds the map and solves
  one field at ``--rss-size`` (4000 × 4000; target ≤ 1.2 GiB), and of the same process running
  only the setup and a bare fast-marching run instead (the baseline).

A benchmark prints numbers; it asserts nothing. Run:
``python benchmarks/bench_fields.py [--size 2000] [--repeat 3] [--rss-size 4000]``
(``--rss-size 0`` skips the subprocesses).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import time
import tracemalloc
import warnings
from pathlib import Path

import numpy as np
import numpy.typing as npt
import skfmm

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_geometry import free_points, synthetic_grid
from boir.geometry.fields import FieldSolver
from boir.geometry.grid import ERL_COSTMAP
from boir.trial import Goal

Row = tuple[str, float, str]


def _bare_inputs(
    solver: FieldSolver, goal: Goal
) -> tuple[np.ma.MaskedArray, npt.NDArray[np.float64]]:
    """φ and speed as the solver gives them to skfmm (a circle of two cells at the goal)."""
    g = solver.grid
    ok = solver.traversable
    speed = np.ones(g.shape)
    np.divide(1.0, solver.cost, out=speed, where=ok)
    xs = g.origin_x_m + (np.arange(g.cols) + 0.5) * g.resolution_m
    ys = g.origin_y_m + (np.arange(g.rows) + 0.5) * g.resolution_m
    phi = np.hypot(xs[None, :] - goal.x, ys[:, None] - goal.y) - 2.0 * g.resolution_m
    return np.ma.MaskedArray(phi, mask=~ok), speed


def _clock() -> tuple[float, float]:
    return time.perf_counter(), time.process_time()


def _setup(size: int, seed: int) -> tuple[FieldSolver, Goal]:
    grid = synthetic_grid(size, 0.025, seed)
    solver = FieldSolver(grid, ERL_COSTMAP)
    _ = solver.labels, solver.nearest_cell
    x, y = free_points(solver, 1, np.random.default_rng(seed + 1), margin_m=1.5)[0]
    return solver, Goal("a", float(x), float(y))


def measure_time_and_memory(size: int, seed: int, repeat: int) -> list[Row]:
    solver, goal = _setup(size, seed)
    phi, speed = _bare_inputs(solver, goal)
    h = solver.grid.resolution_m
    bare_wall, bare_cpu, solve_wall, solve_cpu = [], [], [], []
    for _ in range(repeat):
        w0, c0 = _clock()
        skfmm.travel_time(phi, speed, dx=h, order=2)
        w1, c1 = _clock()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            solver.solve(goal)
        w2, c2 = _clock()
        bare_wall.append(w1 - w0)
        bare_cpu.append(c1 - c0)
        solve_wall.append(w2 - w1)
        solve_cpu.append(c2 - c1)
    tracemalloc.start()
    solver.solve(goal)
    _, solve_peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    del phi, speed
    tracemalloc.start()
    phi, speed = _bare_inputs(solver, goal)
    skfmm.travel_time(phi, speed, dx=h, order=2)
    _, bare_peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    med = statistics.median
    return [
        ("one field: FieldSolver.solve, wall (median)", med(solve_wall), "s"),
        ("baseline: bare skfmm.travel_time, same speed grid, wall (median)", med(bare_wall), "s"),
        (
            "ratio solve / bare fast marching, wall (target ≤ 1.5)",
            med(solve_wall) / med(bare_wall),
            "×",
        ),
        ("one field: FieldSolver.solve, CPU (median)", med(solve_cpu), "s"),
        ("baseline: bare skfmm.travel_time, CPU (median)", med(bare_cpu), "s"),
        ("ratio solve / bare fast marching, CPU", med(solve_cpu) / med(bare_cpu), "×"),
        ("one field: peak traced memory of the solve (target ≤ 300)", solve_peak / 2**20, "MiB"),
        ("baseline: bare fast marching with its inputs, peak traced", bare_peak / 2**20, "MiB"),
    ]


def _child(mode: str, size: int, seed: int) -> None:
    """In a subprocess: set up, then solve one field (or run bare fast marching); print RSS."""
    solver, goal = _setup(size, seed)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    if mode == "solve":
        solver.solve(goal)
    else:
        phi, speed = _bare_inputs(solver, goal)
        skfmm.travel_time(phi, speed, dx=solver.grid.resolution_m, order=2)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps({"setup_kib": before, "peak_kib": peak}))


def measure_rss(size: int, seed: int) -> list[Row]:
    out = {}
    for mode in ("solve", "bare"):
        done = subprocess.run(
            [sys.executable, __file__, "--child", mode, "--size", str(size), "--seed", str(seed)],
            capture_output=True,
            text=True,
            check=True,
            env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
        )
        out[mode] = json.loads(done.stdout.strip().splitlines()[-1])
    gib = 2**20
    return [
        (
            f"{size}×{size}: peak RSS, setup + one field (target ≤ 1.2)",
            out["solve"]["peak_kib"] / gib,
            "GiB",
        ),
        (
            f"{size}×{size}: baseline, peak RSS of the setup alone",
            out["solve"]["setup_kib"] / gib,
            "GiB",
        ),
        (
            f"{size}×{size}: baseline, peak RSS of setup + bare fast marching",
            out["bare"]["peak_kib"] / gib,
            "GiB",
        ),
    ]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=2000, help="map edge in cells (2000)")
    parser.add_argument("--repeat", type=int, default=3, help="alternating runs of each (3)")
    parser.add_argument("--rss-size", type=int, default=4000, help="map edge for RSS (4000)")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--child", choices=("solve", "bare"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        _child(args.child, args.size, args.seed)
        return
    print(
        f"boir field benchmark: {args.size}×{args.size} cells at 0.025 m, ERL costmap settings; "
        f"{os.cpu_count()} CPUs; medians of {args.repeat} alternating runs"
    )
    rows = measure_time_and_memory(args.size, args.seed, max(1, args.repeat))
    if args.rss_size > 0:
        rows += measure_rss(args.rss_size, args.seed)
    width = max(len(label) for label, _, _ in rows)
    for label, value, unit in rows:
        text = f"{value:,.3g}" if math.isfinite(value) and abs(value) < 1000 else f"{value:,.0f}"
        print(f"  {label:<{width}}  {text:>10} {unit}")


if __name__ == "__main__":
    main()
