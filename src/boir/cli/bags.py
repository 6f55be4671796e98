"""``boir bag2trial`` and ``boir recognize``: ROS bags to trials, and beliefs into a bag copy.

Both read poses, maps, clicks and goal sets (the goals topic, ``--goals-topic``) with
:mod:`boir.io.bags` (extra ``bag``); a goal-set change becomes the trial's goal events, which
``recognize`` replays through the recogniser's ``add_goal`` / ``remove_goal``. ``recognize``
is where bags meet recognisers: it runs one recogniser over the bag's trial, step by step
exactly as :func:`boir.filters.recognizers.run` does, and writes the beliefs into a copy of the bag.

Numeric options and ``--transform`` are read as text and checked by :func:`check_options`, so
a bad value ends, like every other bad input, with one line naming the option and exit code 1.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from boir.cli.options import (
    InputPaths,
    add_field_memory_option,
    add_subcommand,
    field_memory_limit,
    parse_methods,
    read_params_file,
)
from boir.cli.output import output_folder
from boir.errors import OutputError, ParameterError
from boir.filters.methods import get_method, method_names
from boir.filters.params import DEFAULT_AIRM_WINDOW_S
from boir.filters.recognizers import Recognizer, run
from boir.geometry.grid import COSTMAPS
from boir.io.bags import (
    DEFAULT_CLICK_TOPICS,
    DEFAULT_GOALS_TOPIC,
    BagTrial,
    FixedTransform,
    bag_to_trial,
    check_belief_bag_target,
    check_click_radius,
    check_rate,
    check_topic_names,
    make_observer_factory,
    read_bag,
    write_belief_bag,
)
from boir.io.goals import read_goals
from boir.io.outdir import check_output_folder
from boir.scoring.evaluation import MethodConfig

__all__ = [
    "add_bag2trial_parser",
    "add_recognize_parser",
    "check_options",
    "make_bag_recognizer",
    "run_bag2trial",
    "run_recognize",
]


_BAG_INPUT = InputPaths("bag", "BAG", "a ROS 1 .bag file or a ROS 2 bag folder (sqlite3 or MCAP)")


def _add_input_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--goals",
        required=True,
        type=Path,
        metavar="GOALS.yaml",
        help="the goal set (name, x, y in the map frame)",
    )
    parser.add_argument(
        "--map",
        type=Path,
        metavar="MAP.yaml",
        help="a map_server map to use instead of the bag's map topic",
    )
    parser.add_argument(
        "--pose-topic",
        default="/amcl_pose",
        metavar="TOPIC",
        help="robot pose: PoseWithCovarianceStamped, PoseStamped or Odometry (default /amcl_pose)",
    )
    parser.add_argument(
        "--map-topic",
        default="/map",
        metavar="TOPIC",
        help="nav_msgs/OccupancyGrid topic (default /map); each step uses the latest map before it",
    )
    parser.add_argument(
        "--click-topics",
        nargs="*",
        default=list(DEFAULT_CLICK_TOPICS),
        metavar="TOPIC",
        help="PointStamped or PoseStamped click topics (default "
        f"{' '.join(DEFAULT_CLICK_TOPICS)}); none to ignore clicks",
    )
    parser.add_argument(
        "--goals-topic",
        default=DEFAULT_GOALS_TOPIC,
        metavar="TOPIC",
        help="std_msgs/String goal sets (goal-file YAML documents, the live node's ~goals) that "
        f"replace the goal set by name from the next step (default {DEFAULT_GOALS_TOPIC}; "
        "none to ignore them); --goals is the set before the first",
    )
    parser.add_argument(
        "--rate",
        metavar="HZ",
        help="sample poses at a fixed rate (the authors used 4 Hz; at most 1000 Hz and "
        "1,000,000 steps); default: one step per pose message",
    )
    parser.add_argument(
        "--map-frame",
        metavar="FRAME",
        help="frame of goals and map (default: the goal file's frame_id)",
    )
    parser.add_argument(
        "--transform",
        action="append",
        default=[],
        metavar="FRAME:X,Y,YAW",
        help="fixed pose of FRAME in the map frame (m, m, rad), for poses or "
        "clicks recorded in FRAME; may be repeated",
    )
    parser.add_argument(
        "--click-radius",
        default="4.0",
        metavar="M",
        help="a click selects the nearest goal within this distance (4 m)",
    )
    parser.add_argument(
        "--costmap",
        choices=sorted(COSTMAPS),
        default="ros",
        help="costmap of the path-length fields: costmap_2d defaults or the "
        "paper's experiment (default ros)",
    )
    parser.add_argument(
        "--metric",
        choices=("cost", "geodesic", "euclidean"),
        default="cost",
        help="path-length metric (default cost)",
    )
    add_field_memory_option(parser)
    parser.add_argument("--force", action="store_true", help="replace an existing output")


def _add_bag_command(
    sub: Any,
    name: str,
    run_command: Callable[[argparse.Namespace], int],
    *,
    out_metavar: str,
    out_help: str,
) -> argparse.ArgumentParser:
    """A subcommand reading a bag: the input options, then what ``--out`` (required) writes."""
    parser = add_subcommand(sub, name, run_command, _BAG_INPUT, quiet="no summary line")
    _add_input_options(parser)
    parser.add_argument("--out", required=True, type=Path, metavar=out_metavar, help=out_help)
    return parser


def add_bag2trial_parser(sub: Any) -> None:
    """Register ``bag2trial``."""
    p = _add_bag_command(
        sub,
        "bag2trial",
        run_bag2trial,
        out_metavar="TRIAL",
        out_help="the trial folder to write (boir's trial files; refused if it exists "
        "and is not empty, unless --force)",
    )
    p.add_argument(
        "--truth",
        metavar="A>B",
        help="true goal names in order, separated by '>'; changes at the clicks "
        "selecting the next goal (default: the goal nearest the last pose)",
    )
    p.add_argument("--scenario", default="bag", help="scenario label (default bag)")
    p.add_argument("--trial", default="1", help="trial number, >= 1 (default 1)")


def add_recognize_parser(sub: Any) -> None:
    """Register ``recognize``."""
    r = _add_bag_command(
        sub,
        "recognize",
        run_recognize,
        out_metavar="OUT_BAG",
        out_help="the bag to write, same format as BAG: a .bag file for a ROS 1 BAG, a folder "
        "(not named .bag, .mcap or .db3) for a ROS 2 BAG; refused if it exists, unless --force",
    )
    r.add_argument(
        "--methods",
        nargs="+",
        default=["BOIR-AIRM"],
        metavar="METHOD",
        help=f"the recogniser, one: {', '.join(method_names())} or a --params variant "
        "(default BOIR-AIRM)",
    )
    r.add_argument(
        "--params",
        type=Path,
        metavar="YAML",
        help="a parameter file (variants and built-ins' parameters, as for 'boir evaluate'); "
        "its parameters replace the defaults and --airm-window",
    )
    r.add_argument(
        "--airm-window",
        default=str(DEFAULT_AIRM_WINDOW_S),
        metavar="S",
        help=f"AIRM's window in seconds (default {DEFAULT_AIRM_WINDOW_S:g}, as boir evaluate)",
    )
    r.add_argument("--belief-topic", default="/boir/belief", metavar="TOPIC")
    r.add_argument("--goal-topic", default="/boir/most_probable_goal", metavar="TOPIC")


def _positive(option: str, value: object, what: str) -> float:
    """``value`` (text or a number) as a positive, finite float, or a ParameterError."""
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(f"{option}: expected {what}, got {value!r}") from None
    if not (math.isfinite(number) and number > 0):
        raise ParameterError(f"{option}: expected {what}, got {value!r}")
    return number


def check_options(args: argparse.Namespace) -> None:
    """Turn the numeric options and ``--transform`` into checked values, in place.

    Raises
    ------
    ParameterError
        An option's value is not a number, not positive and finite, or out of its range,
        naming the option and the value.
    """
    if args.rate is not None:
        args.rate = check_rate(_positive("--rate", args.rate, "a positive number of Hz"), "--rate")
    args.click_radius = check_click_radius(
        _positive("--click-radius", args.click_radius, "a positive distance"), "--click-radius"
    )
    args.transform = [
        t if isinstance(t, FixedTransform) else FixedTransform.parse(t) for t in args.transform
    ]
    if hasattr(args, "airm_window"):
        args.airm_window = _positive(
            "--airm-window", args.airm_window, "a positive number of seconds"
        )
    if hasattr(args, "trial"):
        try:
            trial = int(str(args.trial))
        except ValueError:
            trial = 0
        if trial < 1:
            raise ParameterError(f"--trial: expected a whole number >= 1, got {args.trial!r}")
        args.trial = trial


def _bag_trial(args: argparse.Namespace, truth: list[str] | None = None) -> BagTrial:
    goal_set = read_goals(args.goals)
    goals = tuple(goal_set)
    grid = None
    if args.map is not None:
        from boir.io.mapfile import read_map

        grid = read_map(args.map)
    recording = read_bag(
        args.bag,
        pose_topic=args.pose_topic,
        map_topic=None if grid is not None else args.map_topic,
        click_topics=tuple(args.click_topics),
        map_frame=args.map_frame or goal_set.frame_id,
        transforms=tuple(args.transform),
        goals_topic=None if args.goals_topic.lower() == "none" else args.goals_topic,
    )
    return bag_to_trial(
        recording,
        goals,
        grid=grid,
        rate_hz=args.rate,
        click_radius_m=args.click_radius,
        truth=truth,
        scenario=getattr(args, "scenario", "bag"),
        trial=getattr(args, "trial", 1),
        observer_factory=make_observer_factory(
            args.costmap, args.metric, max_memory_bytes=field_memory_limit(args)
        ),
    )


def run_bag2trial(args: argparse.Namespace) -> int:
    """Run ``boir bag2trial``: a trial folder with the trial, its goals and its map.

    Read poses, maps and clicks from a ROS bag and write a boir trial folder (trials.csv,
    steps.csv, observations.csv, events.csv, manifest.json and the map as map.yaml + map.pgm;
    needs boir[bag]).
    """
    from boir.io.mapfile import write_map
    from boir.io.trials import ScenarioInfo, save_trials

    check_options(args)
    check_output_folder(args.out, force=args.force)
    truth = [n.strip() for n in args.truth.split(">")] if args.truth else None
    made = _bag_trial(args, truth)
    trial = made.trial
    goals = made.goals  # every goal the trial has, the goals topic's included
    inputs = [p for p in (args.bag, args.goals, args.map) if p is not None]
    with output_folder(args, inputs=inputs) as staging:
        # The map goes with the trial (as map_server files), so the folder stands on its own.
        write_map(made.grid, staging / "map.yaml")
        info = ScenarioInfo(
            name=trial.scenario, goals=goals, map_path="map.yaml", title=f"from {args.bag}"
        )
        save_trials(staging, [trial], {trial.scenario: info})
    if not args.quiet:
        print(
            f"wrote {args.out}: {trial.n_steps} steps, {trial.n_goals} goals, "
            f"{len(trial.clicks)} clicks, {trial.time_s[-1]:.1f} s"
            + (f", {len(trial.goal_events)} goal events" if trial.goal_events else "")
        )
    return 0


def make_bag_recognizer(
    method: str,
    airm_window_s: float = DEFAULT_AIRM_WINDOW_S,
    config: MethodConfig | None = None,
) -> Recognizer:
    """The recogniser ``recognize`` runs: the registry defaults, AIRM's window in seconds.

    With ``config`` (a ``--params`` file), the method or variant runs with the file's
    parameters instead (its window included).

    Examples
    --------
    >>> make_bag_recognizer("BOIR-AIRM").name
    'BOIR-AIRM'
    """
    if config is not None:
        config.check_methods([method])
        return config.recognizer(method)
    spec = get_method(method)
    params = spec.params()
    if "window_s" in params.to_dict():
        params = spec.params({**params.to_dict(), "window_steps": None, "window_s": airm_window_s})
    return spec.recognizer(params)


def run_recognize(args: argparse.Namespace) -> int:
    """Run ``boir recognize``.

    Copy a ROS bag and add the belief over the goals (std_msgs/Float32MultiArray, goal names in
    the layout label) and the most probable goal (std_msgs/String) at every step (needs
    boir[bag]).
    """
    out: Path = args.out
    check_options(args)
    # Before the (long) recognition: a name asking for another format than the input's.
    check_topic_names(belief_topic=args.belief_topic, goal_topic=args.goal_topic)
    check_belief_bag_target(args.bag, out)
    if (out.exists() or out.is_symlink()) and not args.force:
        raise OutputError(f"{out}: exists; pass --force to replace it")
    config = None if args.params is None else read_params_file(args.params)
    chosen = parse_methods(args.methods, config, default=["BOIR-AIRM"])
    if len(chosen) != 1:
        raise ParameterError(
            f"--methods: recognize runs one method, got {len(chosen)} ({', '.join(chosen)})"
        )
    method = chosen[0]
    recognizer = make_bag_recognizer(method, args.airm_window, config)
    made = _bag_trial(args)
    trace = run(recognizer, made.trial)
    write_belief_bag(
        args.bag,
        out,
        stamps_ns=made.stamps_ns,
        goal_names=made.trial.goal_names,
        probabilities=trace.belief,
        belief_topic=args.belief_topic,
        goal_topic=args.goal_topic,
        force=args.force,
        # After a goal-set change each belief names the goals present then, as the node's does.
        present=made.trial.present_per_step if made.trial.goal_events else None,
    )
    if not args.quiet:
        final = made.trial.goal_names[int(trace.estimate[-1])]
        print(
            f"wrote {out}: {made.trial.n_steps} beliefs on {args.belief_topic} "
            f"({method}); final most probable goal {final!r}"
        )
    return 0
