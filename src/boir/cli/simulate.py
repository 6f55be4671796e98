"""``boir simulate``: simulated teleoperation trials, written as a boir trial folder."""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

import boir.sim.arenas as sim_arenas
from boir.cli.options import (
    add_field_memory_option,
    add_output_options,
    add_subcommand,
    field_memory_limit,
)
from boir.cli.output import output_folder, progress_bar
from boir.errors import BoirError, ParameterError
from boir.io.fieldcache import FieldCache
from boir.io.outdir import check_output_folder
from boir.io.trials import ScenarioInfo, save_trials
from boir.sim.arenas import GOAL_EVENT_ARENA, Arena, IntentScript, StartPose
from boir.sim.goal_events import GoalEventSpec, parse_goal_events
from boir.sim.operator import OperatorParams, Simulator, simulate_trials
from boir.trial import Trial

__all__ = [
    "add_parser",
    "add_trial_options",
    "arena_seed",
    "check_seed",
    "run",
    "simulate_arenas",
    "write_trial_folder",
]


def add_trial_options(parser: argparse.ArgumentParser, *, seed_help: str) -> None:
    """``--trials N`` (per scenario, default 20) and ``--seed K`` (default 0), as ``boir
    simulate`` and ``boir demo`` take them."""
    parser.add_argument(
        "--trials", type=int, default=20, metavar="N", help="trials per scenario (default 20)"
    )
    parser.add_argument("--seed", type=int, default=0, metavar="K", help=seed_help)


def add_parser(sub: Any) -> None:
    """Register the subcommand."""
    parser = add_subcommand(sub, "simulate", run, quiet="no progress bar, no summary")
    parser.add_argument(
        "--scenario",
        nargs="+",
        default=None,
        metavar="S",
        help=f"built-in scenarios ({' '.join(sim_arenas.ARENA_NAMES)}, or S1 .. S4, or 'all'; "
        f"default all; {GOAL_EVENT_ARENA}: goals that come and go)",
    )
    add_trial_options(
        parser, seed_help="random seed; the same seed gives the same trials (default 0)"
    )
    add_output_options(parser, "folder for the trial files", metavar="DIR")
    own = parser.add_argument_group("your own map (instead of --scenario)")
    own.add_argument("--map", type=Path, metavar="MAP.yaml", help="a map_server YAML")
    own.add_argument(
        "--goals",
        type=Path,
        metavar="GOALS.yaml",
        help="goal file (frame_id, goals: [{name, x, y}])",
    )
    own.add_argument(
        "--start",
        metavar="X,Y,YAW|START.yaml",
        help="start pose in metres and radians, or a start file as 'boir simulate' "
        "writes next to the maps",
    )
    own.add_argument(
        "--sequence",
        metavar="A,B,...",
        help="goal names visited in order (default: two goals drawn per trial)",
    )
    own.add_argument(
        "--random-goals",
        type=int,
        metavar="K",
        help="draw K distinct goals per trial (default 2 without --sequence)",
    )
    own.add_argument(
        "--clicks",
        action="store_true",
        help="the operator clicks (AIRM) at the start and at every change",
    )
    own.add_argument(
        "--name",
        default="custom",
        help="scenario name in the files (custom); it does not change the random stream, so "
        "the same --seed gives the same trajectories whatever the name",
    )
    add_field_memory_option(own)
    parser.add_argument(
        "--click-probability",
        type=float,
        metavar="P",
        help="probability of a click at each change (default 0.9)",
    )
    parser.add_argument(
        "--period",
        type=float,
        metavar="SECONDS",
        help="sampling period of the steps (default 0.6 s)",
    )
    parser.add_argument(
        "--goal-events",
        metavar="EVENTS",
        help="goals appearing and disappearing during every trial, e.g. "
        "'add:d@20,remove:b@35' (goal names, seconds since the start); a goal first added is "
        "absent before; the operator may turn to a goal that has just appeared",
    )


def _parse_start(text: str) -> tuple[StartPose, dict[str, Any]]:
    path = Path(text)
    if path.suffix.lower() in (".yaml", ".yml") or path.exists():
        return sim_arenas.read_start(path)
    parts = [p.strip() for p in text.split(",")]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise ParameterError(
            f"--start {text!r}: expected X,Y,YAW (metres, radians) or a start YAML file"
        ) from None
    if len(values) != 3:
        raise ParameterError(f"--start {text!r}: expected three numbers X,Y,YAW")
    return StartPose(*values), {}


def _custom_arena(args: argparse.Namespace) -> Arena:
    from boir.io.goals import read_goals

    if args.map is None or args.goals is None:
        raise ParameterError("--map and --goals go together: give both")
    if args.start is None:
        raise ParameterError("--start X,Y,YAW is needed with --map (where does the robot start?)")
    goals = read_goals(args.goals)
    start, extra = _parse_start(args.start)
    sequence = (
        tuple(s.strip() for s in args.sequence.split(",") if s.strip())
        if args.sequence
        else tuple(extra.get("sequence") or ())
    )
    random_goals = (
        args.random_goals
        if args.random_goals is not None
        else int(extra.get("random_goals", 0 if sequence else 2))
    )
    if sequence and args.random_goals is not None:
        raise ParameterError("give either --sequence or --random-goals, not both")
    switch = extra.get("switch_at_progress")
    script = IntentScript(
        sequence=sequence,
        random_goals=0 if sequence else random_goals,
        switch_at_progress=tuple(switch) if switch else None,
        clicks=bool(args.clicks or extra.get("clicks", False)),
    )
    return sim_arenas.arena_from_files(
        args.map,
        tuple(goals),
        start,
        script,
        name=args.name,
        max_field_memory_bytes=field_memory_limit(args),
    )


def _arenas(args: argparse.Namespace) -> list[Arena]:
    if args.map is not None or args.goals is not None:
        if args.scenario:
            raise ParameterError("give either --scenario or --map/--goals, not both")
        return [_custom_arena(args)]
    names = args.scenario or ["all"]
    if any(n.lower() == "all" for n in names):
        names = list(sim_arenas.ARENA_NAMES)
    arenas = [sim_arenas.builtin_arena(n) for n in names]
    return list({a.name: a for a in arenas}.values())


def operator_params(args: argparse.Namespace) -> OperatorParams:
    """OperatorParams from the command-line overrides."""
    overrides: dict[str, float] = {}
    if getattr(args, "click_probability", None) is not None:
        overrides["click_probability"] = args.click_probability
    if getattr(args, "period", None) is not None:
        overrides["period_s"] = args.period
    return OperatorParams(**overrides)  # type: ignore[arg-type]


def check_trials(n_trials: int) -> int:
    """ParameterError unless ``n_trials`` >= 1."""
    if n_trials < 1:
        raise ParameterError(f"--trials: expected at least 1 trial, got {n_trials}")
    return n_trials


def check_seed(seed: object) -> int:
    """The seed, or ParameterError unless it is an integer >= 0 (as numpy's seeds must be).

    Examples
    --------
    >>> check_seed(7)
    7
    >>> check_seed(-1)
    Traceback (most recent call last):
    ...
    boir.errors.ParameterError: seed -1: expected an integer >= 0
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"seed {seed!r}: expected an integer >= 0")
    return int(seed)


def arena_seed(seed: int, arena: Arena) -> np.random.Generator:
    """The generator of one arena: the seed and the arena's number, so that simulating one
    scenario alone gives the same trials as simulating it with the others.

    Raises
    ------
    ParameterError
        The seed is not an integer >= 0.
    """
    seed = check_seed(seed)
    # Built-in scenarios have their own streams; any other arena (a map of your own) stream 0,
    # whatever its name: --name changes the files, never the trajectories.
    key = _stream_key(arena)
    return np.random.default_rng(np.random.SeedSequence([seed, key]))


def _stream_key(arena: Arena) -> int:
    """The second entry of the arena's SeedSequence (see :func:`arena_seed`)."""
    return int(arena.name) if arena.name.isdigit() and arena is _builtin_or_none(arena.name) else 0


def _builtin_or_none(name: str) -> Arena | None:
    try:
        return sim_arenas.builtin_arena(name)
    except BoirError:
        return None


def simulate_arenas(
    arenas: Sequence[Arena],
    n_trials: int,
    seed: int,
    params: OperatorParams | None = None,
    progress: Callable[[int], object] | None = None,
    max_field_memory_bytes: int | None = None,
    cache_dir: Path | None = None,
    goal_events: Sequence[GoalEventSpec] = (),
) -> list[Trial]:
    """Simulate ``n_trials`` trials in each arena (``progress`` gets each arena's count).

    ``max_field_memory_bytes`` limits the memory of each arena's path-length fields
    (:func:`boir.geometry.fields.check_field_memory`). ``cache_dir``: the field cache folder
    (:class:`boir.io.fieldcache.FieldCache`), so a second run loads the arenas' fields.
    ``goal_events`` make goals appear and disappear in every trial of every arena.

    Raises
    ------
    ParameterError
        The seed is not an integer >= 0, or ``n_trials`` < 1.
    """
    check_seed(seed)
    trials: list[Trial] = []
    cache = FieldCache(cache_dir) if cache_dir is not None else None
    for arena in arenas:
        sim = Simulator(arena, params, max_field_memory_bytes=max_field_memory_bytes, cache=cache)
        trials += simulate_trials(
            arena,
            n_trials,
            arena_seed(seed, arena),
            params,
            simulator=sim,
            goal_events=goal_events,
        )
        if progress is not None:
            progress(n_trials)
    return trials


def write_trial_folder(
    folder: Path, arenas: Sequence[Arena], trials: Sequence[Trial]
) -> list[Path]:
    """Write ``trials`` with their arenas' maps (``maps/``) into ``folder``."""
    infos = {}
    written: list[Path] = []
    for arena in arenas:
        paths = sim_arenas.export_arena(arena, folder / "maps")
        written += paths.values()
        infos[arena.name] = ScenarioInfo(
            arena.name, arena.goals, paths["map"].relative_to(folder).as_posix(), arena.title
        )
    written += save_trials(folder, trials, infos)
    return written


def run(args: argparse.Namespace) -> int:
    """Run ``boir simulate``.

    Simulate an operator driving a robot to intended goals and write the trials as a boir trial
    folder (manifest.json, trials.csv, steps.csv, observations.csv, events.csv, and the maps).
    Evaluate them with 'boir evaluate DIR'.
    """
    check_trials(args.trials)
    check_seed(args.seed)
    params = operator_params(args)
    goal_events = parse_goal_events(args.goal_events) if args.goal_events else ()
    check_output_folder(args.out, force=args.force)
    arenas = _arenas(args)
    with progress_bar(args.trials * len(arenas), "simulating", quiet=args.quiet) as bar:
        trials = simulate_arenas(
            arenas,
            args.trials,
            args.seed,
            params,
            progress=bar.update,
            max_field_memory_bytes=field_memory_limit(args),
            goal_events=goal_events,
        )
    inputs = [p for p in (args.map, args.goals) if p is not None]
    if args.start is not None and Path(args.start).is_file():
        inputs.append(Path(args.start))
    with output_folder(
        args,
        inputs=inputs,
        seeds={
            "seed": args.seed,
            "streams": {a.name: [args.seed, _stream_key(a)] for a in arenas},
        },
        extra={
            "trials_per_scenario": args.trials,
            "scenarios": [a.name for a in arenas],
            "operator": dataclasses.asdict(params),
            "scripts": {a.name: dataclasses.asdict(a.script) for a in arenas},
        },
    ) as staging:
        write_trial_folder(staging, arenas, trials)
    if not args.quiet:
        for arena in arenas:
            mine = [t for t in trials if t.scenario == arena.name]
            steps = sum(t.n_steps for t in mine)
            print(f"scenario {arena.name} ({arena.title}): {len(mine)} trials, {steps} steps")
        print(f"wrote {args.out}")
    return 0
