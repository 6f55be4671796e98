"""Geometry benchmark: field precomputation, per-pose observation, and the original approach.

On a synthetic map of about 2000 × 2000 cells (0.025 m, random boxes inside a walled arena) with
5 goals, measure

- the path-length field precomputation per goal (:class:`boir.geometry.fields.FieldSolver`);
- the median latency of one per-pose observation of all goals
  (:meth:`boir.geometry.observe.Observer.values` — the fast path — and
  :meth:`~boir.geometry.observe.Observer.step`);
- the median latency of one streaming update through the public API
  (:meth:`boir.stream.StreamingRecognizer.update`: observation and filter step), per recogniser
  (the issue's target for BOIR-AIRM: at most 15 µs at 5 goals);
- the same update with ``--many-goals`` goals (100) on a smaller map of the same kind, with the
  automatic choice (numpy over the goals from ``boir.trial.VECTOR_MIN_GOALS`` on) and, as the
  baseline, the plain-float loops forced (target for BOIR-AIRM: at most 40 µs at 100 goals);
- the same quantity computed as the authors' ROS node did: a fresh planner run per goal per step
  (scipy's Dijkstra on the 4-connected grid graph with global_planner cell costs, and a fresh
  scikit-fmm run), and the ratio;
- peak memory (tracemalloc for the precomputation, and the process's peak RSS).

A benchmark prints numbers; it asserts nothing. To add a measurement (the streaming ``update()``
latency is one), write a function taking the :class:`Setup` and returning a list of
``(label, value, unit)`` rows, and append it to ``MEASUREMENTS``.

Run: ``python benchmarks/bench_geometry.py [--size 2000] [--goals 5] [--baseline-steps 1]
[--many-goals 100]``.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import resource
import statistics
import time
import tracemalloc
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import scipy.sparse as sps
import skfmm
from scipy.sparse.csgraph import dijkstra

from boir.filters import bayes, models
from boir.geometry import fields as fields_module
from boir.geometry import observe
from boir.geometry.fields import FieldSolver, GoalFields
from boir.geometry.grid import ERL_COSTMAP, OccupancyGrid
from boir.geometry.observe import Observer
from boir.stream import StreamingRecognizer
from boir.trial import Goal

Row = tuple[str, float, str]


@dataclass
class Setup:
    """Everything the measurements share."""

    grid: OccupancyGrid
    goals: list[Goal]
    solver: FieldSolver
    fields: GoalFields
    observer: Observer
    poses: npt.NDArray[np.float64]
    args: argparse.Namespace
    results: dict[str, float] = field(default_factory=dict)


def synthetic_grid(size: int, resolution_m: float, seed: int) -> OccupancyGrid:
    """A walled square arena with random boxes (rooms-and-clutter), row 0 at the bottom."""
    rng = np.random.default_rng(seed)
    occ = np.zeros((size, size), dtype=np.int8)
    wall = max(2, size // 400)
    occ[:wall, :] = occ[-wall:, :] = occ[:, :wall] = occ[:, -wall:] = 100
    for _ in range(size // 20):
        h, w = rng.integers(size // 100, size // 12, size=2)
        r, c = rng.integers(0, size - max(h, w), size=2)
        occ[r : r + h, c : c + w] = 100
    return OccupancyGrid(
        occ, resolution_m, origin_x_m=-size * resolution_m / 2, origin_y_m=-size * resolution_m / 2
    )


def free_points(
    solver: FieldSolver, count: int, rng: np.random.Generator, margin_m: float = 0.3
) -> npt.NDArray[np.float64]:
    """Random world points in the largest traversable component, away from obstacles."""
    labels = solver.labels
    biggest = int(np.argmax(np.bincount(labels.ravel())[1:])) + 1
    ok = labels == biggest
    from scipy import ndimage

    ok &= ndimage.distance_transform_edt(ok) * solver.grid.resolution_m > margin_m
    rows, cols = np.nonzero(ok)
    pick = rng.choice(rows.size, size=count, replace=rows.size < count)
    g = solver.grid
    x = g.origin_x_m + (cols[pick] + rng.uniform(0, 1, count)) * g.resolution_m
    y = g.origin_y_m + (rows[pick] + rng.uniform(0, 1, count)) * g.resolution_m
    return np.column_stack([x, y])


def median_latency_us(
    fn: Callable[[float, float, float], object], poses: npt.NDArray[np.float64]
) -> float:
    """Median wall time of one call, µs (each call timed on its own)."""
    clock = time.perf_counter_ns
    times = []
    for x, y, yaw in poses.tolist():
        t0 = clock()
        fn(x, y, yaw)
        times.append(clock() - t0)
    return statistics.median(times) / 1000.0


def measure_observe(s: Setup) -> list[Row]:
    values_us = median_latency_us(s.observer.values, s.poses)
    step_us = median_latency_us(s.observer.step, s.poses)
    path_us = median_latency_us(lambda x, y, _yaw: s.fields.path_m(x, y), s.poses)
    s.results["observe_us"] = values_us
    return [
        (f"path lengths of all {len(s.goals)} goals, GoalFields.path_m (median)", path_us, "µs"),
        ("observation, Observer.values (median; the fast path)", values_us, "µs"),
        ("observation, Observer.step → StepObservation (median)", step_us, "µs"),
    ]


def _grid_graph(cost: npt.NDArray[np.float64], h: float) -> sps.csr_matrix:
    """4-connected grid graph; edge weight h · mean of the two cell costs (global_planner)."""
    rows, cols = cost.shape
    idx = np.arange(rows * cols).reshape(rows, cols)
    src, dst, wts = [], [], []
    for a, b, ca, cb in (
        (idx[:, :-1], idx[:, 1:], cost[:, :-1], cost[:, 1:]),
        (idx[:-1, :], idx[1:, :], cost[:-1, :], cost[1:, :]),
    ):
        ok = np.isfinite(ca) & np.isfinite(cb)
        w = 0.5 * h * (ca[ok] + cb[ok])
        src += [a[ok], b[ok]]
        dst += [b[ok], a[ok]]
        wts += [w, w]
    return sps.csr_matrix(
        (np.concatenate(wts), (np.concatenate(src), np.concatenate(dst))),
        shape=(rows * cols, rows * cols),
    )


def measure_original(s: Setup) -> list[Row]:
    """A fresh planner run per goal per step, as the authors' node called ROS's planner."""
    g = s.grid
    steps = s.poses[: s.args.baseline_steps]
    t0 = time.perf_counter()
    graph = _grid_graph(s.solver.cost, g.resolution_m)
    graph_s = time.perf_counter() - t0
    dij = []
    fmm = []
    for x, y, _yaw in steps.tolist():
        robot = g.world_to_cell(x, y)
        source = robot[0] * g.cols + robot[1]
        t0 = time.perf_counter()
        for goal in s.goals:
            gr, gc = g.world_to_cell(goal.x, goal.y)
            # one single-source search per goal, stopped at nothing (like a full plan)
            dist = dijkstra(graph, directed=True, indices=source)
            _ = dist[gr * g.cols + gc]
        dij.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        for goal in s.goals:
            phi = np.ones(g.shape)
            phi[robot] = -1.0
            phi = np.ma.MaskedArray(phi, mask=~s.solver.traversable)
            speed = np.where(
                s.solver.traversable, 1.0 / np.where(s.solver.traversable, s.solver.cost, 1.0), 1.0
            )
            t = skfmm.travel_time(phi, speed, dx=g.resolution_m)
            _ = t[g.world_to_cell(goal.x, goal.y)]
        fmm.append(time.perf_counter() - t0)
    dij_s = statistics.median(dij)
    fmm_s = statistics.median(fmm)
    obs_us = s.results.get("observe_us", math.nan)
    update_us = s.results.get("update_us", math.nan)
    return [
        ("grid graph construction (once, not counted)", graph_s, "s"),
        (
            f"original: scipy Dijkstra per goal per step ({len(s.goals)} runs, median)",
            dij_s,
            "s/step",
        ),
        (
            f"original: fresh skfmm run per goal per step ({len(s.goals)} runs, median)",
            fmm_s,
            "s/step",
        ),
        ("ratio Dijkstra-per-step / StreamingRecognizer.update", dij_s * 1e6 / update_us, "×"),
        ("ratio skfmm-per-step / StreamingRecognizer.update", fmm_s * 1e6 / update_us, "×"),
        ("ratio Dijkstra-per-step / Observer.values", dij_s * 1e6 / obs_us, "×"),
    ]


def _timed_updates(stream: StreamingRecognizer) -> Callable[[float, float, float], object]:
    """``update`` with a clock that advances 0.25 s per call (4 Hz, as the authors' node)."""
    clock = [0.0]

    def update(x: float, y: float, yaw: float) -> object:
        clock[0] += 0.25
        return stream.update(x, y, yaw, clock[0])

    return update


def measure_stream(s: Setup) -> list[Row]:
    """The streaming update through the public API: pose in, belief out (all goals)."""
    rows: list[Row] = []
    for method in ("BOIR-AIRM", "BOIR", "RBII-1", "ECF"):
        stream = StreamingRecognizer(
            s.observer.step, s.goals, method=method, observe_values=s.observer.values
        )
        stream.click(s.goals[0].name, 0.0)
        update = _timed_updates(stream)
        latency = median_latency_us(update, s.poses)
        if method == "BOIR-AIRM":
            s.results["update_us"] = latency
        target = " (target ≤ 15)" if method == "BOIR-AIRM" else ""
        label = f"StreamingRecognizer.update, {method}, {len(s.goals)} goals (median){target}"
        rows.append((label, latency, "µs"))
    return rows


@contextlib.contextmanager
def plain_loops() -> Iterator[None]:
    """Every per-step kernel in its plain-float form, whatever the number of goals."""
    modules = (bayes, models, observe, fields_module)
    saved = [getattr(m, "VECTOR_MIN_GOALS") for m in modules]  # noqa: B009
    try:
        for m in modules:
            setattr(m, "VECTOR_MIN_GOALS", 10**9)  # noqa: B010
        yield
    finally:
        for m, value in zip(modules, saved, strict=True):
            setattr(m, "VECTOR_MIN_GOALS", value)  # noqa: B010


def measure_many_goals(s: Setup) -> list[Row]:
    """The streaming update with many goals: automatic form against the plain loops."""
    n = s.args.many_goals
    if n < 1:
        return []
    size = min(s.args.size, 400)
    grid = synthetic_grid(size, s.args.resolution, s.args.seed)
    solver = FieldSolver(grid, ERL_COSTMAP)
    rng = np.random.default_rng(s.args.seed + 2)
    points = free_points(solver, n, rng, margin_m=0.3)
    goals = [Goal(f"g{k}", float(x), float(y)) for k, (x, y) in enumerate(points)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        path_fields = solver.solve_all(goals)
    xy = free_points(solver, len(s.poses), rng)
    poses = np.column_stack([xy, rng.uniform(-math.pi, math.pi, len(s.poses))])

    def latency() -> float:
        observer = Observer(goals, GoalFields(path_fields))
        stream = StreamingRecognizer(
            observer.step, goals, method="BOIR-AIRM", observe_values=observer.values
        )
        stream.click(goals[0].name, 0.0)
        return median_latency_us(_timed_updates(stream), poses)

    auto_us = latency()
    with plain_loops():
        loop_us = latency()
    return [
        (f"StreamingRecognizer.update, BOIR-AIRM, {n} goals (median; target ≤ 40)", auto_us, "µs"),
        (f"baseline: the same with the plain-float loops, {n} goals", loop_us, "µs"),
        (f"ratio plain loops / automatic, {n} goals", loop_us / auto_us, "×"),
    ]


MEASUREMENTS: list[Callable[[Setup], list[Row]]] = [
    measure_observe,
    measure_stream,
    measure_many_goals,
    measure_original,
]


def build(args: argparse.Namespace) -> tuple[Setup, list[Row]]:
    rows: list[Row] = []
    grid = synthetic_grid(args.size, args.resolution, args.seed)
    rng = np.random.default_rng(args.seed + 1)
    tracemalloc.start()
    t0 = time.perf_counter()
    solver = FieldSolver(grid, ERL_COSTMAP)
    _ = solver.labels, solver.nearest_cell
    rows.append(
        (
            "costmap, planner costs, components, nearest-cell table (once)",
            time.perf_counter() - t0,
            "s",
        )
    )
    points = free_points(solver, args.goals, rng, margin_m=1.5)
    goals = [Goal(chr(ord("a") + k), float(x), float(y)) for k, (x, y) in enumerate(points)]
    per_goal = []
    fields = []
    for goal in goals:
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            fields.append(solver.solve(goal))
        per_goal.append(time.perf_counter() - t0)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    rows.append(("field precomputation per goal (median)", statistics.median(per_goal), "s"))
    rows.append(("field precomputation per goal (max)", max(per_goal), "s"))
    rows.append(("peak traced memory during precomputation", peak / 2**20, "MiB"))
    t0 = time.perf_counter()
    goal_fields = GoalFields(fields)
    rows.append(("stacking the fields for fast lookup", time.perf_counter() - t0, "s"))
    rows.append(("stacked fields size", goal_fields.stack.nbytes / 2**20, "MiB"))
    xy = free_points(solver, args.poses, rng)
    poses = np.column_stack([xy, rng.uniform(-math.pi, math.pi, args.poses)])
    observer = Observer(goals, goal_fields)
    return Setup(grid, goals, solver, goal_fields, observer, poses, args), rows


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=2000, help="map edge in cells (2000)")
    parser.add_argument("--resolution", type=float, default=0.025, help="m per cell (0.025)")
    parser.add_argument("--goals", type=int, default=5, help="number of goals (5)")
    parser.add_argument("--poses", type=int, default=20000, help="poses for latencies (20000)")
    parser.add_argument(
        "--baseline-steps",
        type=int,
        default=1,
        help="steps timed with the original approach (1; each is slow)",
    )
    parser.add_argument(
        "--many-goals", type=int, default=100, help="goals of the many-goals update (100; 0 skips)"
    )
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args(argv)
    print(
        f"boir geometry benchmark: {args.size}×{args.size} cells at {args.resolution} m, "
        f"{args.goals} goals, ERL costmap settings"
    )
    setup, rows = build(args)
    for measurement in MEASUREMENTS:
        rows += measurement(setup)
    rows.append(
        (
            "peak RSS of the process",
            resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "MiB",
        )
    )
    width = max(len(label) for label, _, _ in rows)
    for label, value, unit in rows:
        text = f"{value:,.3g}" if abs(value) < 1000 else f"{value:,.0f}"
        print(f"  {label:<{width}}  {text:>12} {unit}")


if __name__ == "__main__":
    main()
