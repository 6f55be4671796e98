"""``boir replay``: the experiment again, from robot poses and the map instead of recordings."""

from __future__ import annotations

import argparse
import logging
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from boir.cli.options import (
    InputPaths,
    add_evaluation_options,
    add_field_memory_option,
    add_subcommand,
    field_memory_limit,
)
from boir.cli.output import progress_bar
from boir.cli.pipeline import evaluation_request, finish_evaluation
from boir.errors import GoalError, ParameterError, TrajectoryError, TruthError
from boir.geometry.fields import GoalFields
from boir.geometry.grid import COSTMAPS, OccupancyGrid
from boir.geometry.observe import Observer
from boir.io.erl import (
    PUBLISHED_TRUTH,
    TruthTable,
    read_events,
    read_truth_csv,
    recorded_goal_count,
)
from boir.io.events import Event, events_for, read_events_csv
from boir.io.fieldcache import FieldCache
from boir.io.goals import GoalSet, read_goals
from boir.io.mapfile import read_map
from boir.io.observationsfile import write_observations_csv
from boir.io.outdir import check_output_folder
from boir.io.trajectories import TrajectoryTable, read_trajectory_csv
from boir.scoring.evaluation import Evaluation, MethodConfig
from boir.trial import Click, Trial

__all__ = ["add_parser", "goal_files", "run"]

_log = logging.getLogger(__name__)

_INPUTS = InputPaths(
    "trajectories",
    "TRAJ_CSV",
    "pose tables with columns scenario,trial,step,t,x,y,yaw (also boir's own steps.csv)",
    many=True,
)


def add_parser(sub: Any) -> None:
    """Register the subcommand."""
    parser = add_subcommand(sub, "replay", run, _INPUTS)
    parser.add_argument(
        "--map", required=True, type=Path, metavar="MAP.yaml", help="map_server map (YAML + PGM)"
    )
    parser.add_argument(
        "--goals",
        required=True,
        action="append",
        metavar="GOALS",
        help="goal YAML: one file for every scenario, S=FILE (repeat per scenario), or a "
        "folder holding scenario{S}.yaml",
    )
    parser.add_argument(
        "--truth",
        type=Path,
        metavar="CSV",
        help="ground truth (scenario,trial,goals); default: the published table",
    )
    parser.add_argument(
        "--events",
        type=Path,
        metavar="CSV",
        help="intent changes and clicks by time for your own recordings: trial,t,kind,goal"
        "[,x,y][,scenario] with kind change (goal = the new goal's name) or click (goal name, "
        "or the clicked point x,y); replaces --truth and --recordings",
    )
    parser.add_argument(
        "--recordings",
        type=Path,
        metavar="DATA_DIR",
        help="the authors' data_collection folder, for the change and click steps (default: "
        "data_collection beside the trajectories' folder, if there)",
    )
    parser.add_argument(
        "--costmap",
        choices=sorted(COSTMAPS),
        default="erl",
        help="costmap settings: the experiment's (erl, default) or ROS's defaults",
    )
    parser.add_argument(
        "--metric",
        choices=("cost", "geodesic", "euclidean"),
        default="cost",
        help="path length: cost-aware planner path (default), unit-cost geodesic, or straight line",
    )
    parser.add_argument(
        "--cache-dir",
        type=Path,
        metavar="DIR",
        help="keep solved path-length fields here between runs",
    )
    parser.add_argument(
        "--threads",
        type=int,
        default=1,
        metavar="N",
        help="solve the goals' path-length fields in N threads of this process (default 1)",
    )
    add_field_memory_option(parser)
    add_evaluation_options(parser)


def goal_files(values: list[str], scenarios: list[str]) -> dict[str, Path]:
    """Map each scenario to its goal file from the ``--goals`` values."""
    out: dict[str, Path] = {}
    single: Path | None = None
    for value in values:
        if "=" in value:
            scenario, _, name = value.partition("=")
            out[str(int(scenario)) if scenario.strip().isdigit() else scenario.strip()] = Path(name)
        elif Path(value).is_dir():
            for scenario in scenarios:
                out.setdefault(scenario, Path(value) / f"scenario{scenario}.yaml")
        else:
            single = Path(value)
    for scenario in scenarios:
        if scenario not in out:
            if single is None:
                raise GoalError(
                    f"--goals: no goal file for scenario {scenario} (give "
                    f"{scenario}=FILE, a folder with scenario{scenario}.yaml, or "
                    "one file for all)"
                )
            out[scenario] = single
    return out


def _check_on_map(table: TrajectoryTable, grid: OccupancyGrid) -> None:
    for step, (x, y, _yaw) in enumerate(table.poses.tolist()):
        if not grid.contains(x, y):
            x0, x1, y0, y1 = grid.extent_m
            raise TrajectoryError(
                f"{table.source}: scenario {table.scenario} trial {table.trial} step {step}: pose "
                f"({x}, {y}) is outside the map (x {x0:g}..{x1:g} m, y {y0:g}..{y1:g} m)"
            )


def _trial(
    table: TrajectoryTable,
    goals: GoalSet,
    observer: Observer,
    truth: TruthTable,
    recordings: Path | None,
    events: Mapping[tuple[str | None, int], Sequence[Event]] | None = None,
    events_source: str = "events file",
) -> Trial:
    key = (table.scenario, table.trial)

    def trial(
        truth_sequence: tuple[int, ...],
        change_steps: tuple[int, ...],
        clicks: tuple[Click, ...],
        source: str,
    ) -> Trial:
        return Trial(
            scenario=table.scenario,
            trial=table.trial,
            goal_names=goals.names,
            time_s=table.time_s,
            observations=observer.trajectory(table.poses),
            truth_sequence=truth_sequence,
            change_steps=change_steps,
            clicks=clicks,
            poses=table.poses,
            source=source,
        )

    if events is not None:
        # Your own recordings: truth, changes and clicks by time from the events CSV.
        made = events_for(
            events, table.scenario, table.trial, table.time_s, goals.goals, source=events_source
        )
        if made is None:
            raise TruthError(
                f"scenario {key[0]} trial {key[1]}: the events file has no rows for this trial"
            )
        return trial(
            made.truth_sequence,
            made.change_steps,
            made.clicks,
            f"replay of scenario {table.scenario} with events",
        )
    sequence = truth.get(key)
    if sequence is None:
        raise TruthError(f"no ground truth for scenario {key[0]} trial {key[1]}; give --truth")
    bad = [g for g in sequence if g > len(goals)]
    if bad:
        raise TruthError(
            f"scenario {key[0]} trial {key[1]}: truth names goal {bad[0]}, but "
            f"{goals.source or 'the goal file'} has goals 1..{len(goals)}"
        )
    changes: list[int] = []
    clicks: list[int] = []
    if recordings is not None:
        recorded = recorded_goal_count(recordings, table.scenario, table.trial)
        if recorded != len(goals):
            raise GoalError(
                f"{goals.source or 'the goal file'} has {len(goals)} goals, but scenario "
                f"{table.scenario} trial {table.trial} in {recordings} was recorded with "
                f"{recorded}; is it the goal file of scenario {table.scenario}?"
            )
        changes, clicks = read_events(recordings, table.scenario, table.trial)
    elif len(sequence) > 1:
        raise ParameterError(
            f"scenario {key[0]} trial {key[1]} changes goal; give "
            "--recordings DATA_DIR for the change steps"
        )
    n_steps = len(table.time_s)
    if any(s >= n_steps for s in changes + clicks):
        raise TruthError(
            f"scenario {key[0]} trial {key[1]}: events at steps {changes + clicks} "
            f"but the trajectory has {n_steps} steps"
        )
    if len(sequence) < len(changes) + 1:
        raise TruthError(
            f"scenario {key[0]} trial {key[1]}: {len(sequence)} truth goals for "
            f"{len(changes)} changes"
        )
    return trial(
        tuple(g - 1 for g in sequence),
        tuple(changes),
        tuple(Click(s, sequence[k] - 1) for k, s in enumerate(clicks[: len(sequence)])),
        f"replay of scenario {table.scenario}",
    )


def run(args: argparse.Namespace) -> int:
    """Run ``boir replay``.

    Compute angle, path length and distance to every goal from each recorded pose (path lengths
    from cost-aware fast-marching fields on the map, like ROS's global_planner), write
    observations.csv, and evaluate the methods on them as 'boir reproduce' does (per_trial.csv,
    table1.csv, table2.csv, effect_sizes.csv).
    """
    # The authors' trajectories: their settings (AIRM over 10 steps, RBII-1 per scenario),
    # with a --params file on top.
    # Your own recordings (--events) run with the registry defaults.
    request = evaluation_request(args, MethodConfig() if args.events else MethodConfig.paper())
    if args.threads < 1:
        raise ParameterError(f"--threads: expected an integer >= 1, got {args.threads}")
    check_output_folder(args.out, force=args.force)
    truth: TruthTable = PUBLISHED_TRUTH if args.truth is None else read_truth_csv(args.truth)
    events = None if args.events is None else read_events_csv(args.events)
    # A boir trial folder stands for its steps.csv, whose scenarios may have any name.
    sources = [p / "steps.csv" if p.is_dir() else p for p in args.trajectories]
    tables = [
        t
        for path in sources
        for t in read_trajectory_csv(path, scenario_names=path.name == "steps.csv")
    ]
    scenarios = list(dict.fromkeys(t.scenario for t in tables))
    files = goal_files(args.goals, scenarios)
    recordings = args.recordings
    if recordings is None and events is None:
        beside = args.trajectories[0].resolve().parent.parent / "data_collection"
        recordings = beside if beside.is_dir() else None
    grid = read_map(args.map)
    costmap = COSTMAPS[args.costmap]
    cache = FieldCache(args.cache_dir) if args.cache_dir is not None else None
    trials: list[Trial] = []
    for scenario in scenarios:
        goals = read_goals(files[scenario])
        with progress_bar(
            len(goals), f"fields, scenario {scenario}", quiet=args.quiet, unit="goal"
        ) as bar:
            fields = GoalFields.build(
                grid,
                goals.goals,
                costmap,
                metric=args.metric,
                cache=cache,
                workers=args.threads,
                max_memory_bytes=field_memory_limit(args),
            )
            bar.update(len(goals))
        observer = Observer(goals.goals, fields)
        for table in (t for t in tables if t.scenario == scenario):
            _check_on_map(table, grid)
            trial = _trial(table, goals, observer, truth, recordings, events, str(args.events))
            blocked = np.isinf(trial.observations.path_m).all(axis=1)
            if blocked.any():
                _log.warning(
                    "scenario %s trial %s: every goal is unreachable at %d step(s) (first: step "
                    "%d); the belief is carried over there",
                    table.scenario,
                    table.trial,
                    int(blocked.sum()),
                    int(np.argmax(blocked)),
                )
            trials.append(trial)
    inputs = [*args.trajectories, args.map, *files.values()]
    inputs += [p for p in (args.truth, args.params, args.events) if p is not None]

    def observations(staging: Path, _result: Evaluation, _written: list[Path]) -> list[str]:
        write_observations_csv(
            staging / "observations.csv", [(t.scenario, t.trial, t.observations) for t in trials]
        )
        return []

    return finish_evaluation(args, request, trials, inputs=inputs, also_write=observations)
