"""Builders the tests share: recordings, trials, bags, the toy method, free ports, process stop.

Plain functions and constants; fixtures live in ``tests/conftest.py``. Test modules import from
here and never from one another. Optional dependencies (rosbags) are imported where used, so
that importing this module needs only boir's own.
"""

from __future__ import annotations

import importlib.util
import math
import signal
import socket
import subprocess
import threading
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any, ClassVar

import numpy as np
import pytest

from boir.filters.bayes import log_normalize_values
from boir.filters.methods import Method
from boir.filters.params import MethodParams, param
from boir.geometry.grid import OccupancyGrid
from boir.io.trials import save_trials
from boir.stream import Observe
from boir.trial import Click, FloatArray, Goal, Observations, StepObservation, Trial

REPO = Path(__file__).resolve().parents[1]
"""The checkout."""
SHARED = REPO.parent / "shared"
"""The authors' recordings and the specs (``../shared``); tests that need them skip without."""


# ---- recordings in the authors' layout and trials --------------------------------------------


def write_value_file(path: Path, times_ns: Iterable[int], values: Iterable[float]) -> None:
    """One recording file: an empty first line, then ``ROS_time_ns,value`` rows."""
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = "".join(f"{t},{v}\n" for t, v in zip(times_ns, values, strict=True))
    path.write_text("\n" + rows, encoding="utf-8")


def make_trial_files(
    scenario_dir: Path,
    trial: int,
    obs: dict[str, np.ndarray],
    *,
    change_steps: Sequence[int] = (),
    click_steps: Sequence[int] = (),
    t0_ns: int = 10_000_000_000_000,
    period_ns: int = 600_000_000,
) -> list[int]:
    """Write one trial (arrays steps × goals) in the authors' layout; returns path1's times."""
    angle_deg, path_m, euclid_m = obs["angle_deg"], obs["path_m"], obs["euclid_m"]
    term_deg = obs["term_deg"]
    n_steps, n_goals = angle_deg.shape
    times = [t0_ns + period_ns * i for i in range(n_steps)]
    tag = f"{trial:02d}"
    for k in range(n_goals):
        # Other files' times differ slightly from path1's, as in the recordings.
        jitter = [t + 1_000 * (k + 1) for t in times]
        write_value_file(
            scenario_dir / "angle" / f"angle{k + 1}_{tag}.text", jitter, angle_deg[:, k]
        )
        write_value_file(
            scenario_dir / "path" / f"path{k + 1}_{tag}.text",
            times if k == 0 else jitter,
            path_m[:, k],
        )
        write_value_file(
            scenario_dir / "euclidean" / f"dis{k + 1}_{tag}.text", jitter, euclid_m[:, k]
        )
        write_value_file(scenario_dir / "term" / f"term{k + 1}_{tag}.text", jitter, term_deg[:, k])
    if change_steps:
        write_value_file(
            scenario_dir / "change" / f"change_{tag}.text",
            [times[s] for s in change_steps],
            [1] * len(change_steps),
        )
    if click_steps:
        write_value_file(
            scenario_dir / "click" / f"click_{tag}.text",
            [times[s] for s in click_steps],
            [1] * len(click_steps),
        )
    return times


def toy_observations(n_steps: int, n_goals: int, seed: int) -> dict[str, np.ndarray]:
    """Plausible random observations: angles 0..180, paths >= distances."""
    rng = np.random.default_rng(seed)
    euclid = rng.uniform(0.5, 20.0, (n_steps, n_goals))
    return {
        "angle_deg": rng.uniform(0.0, 180.0, (n_steps, n_goals)),
        "path_m": euclid * rng.uniform(1.0, 1.5, (n_steps, n_goals)),
        "euclid_m": euclid,
        "term_deg": rng.uniform(0.0, 180.0, (n_steps, n_goals)),
    }


def trial_folder(folder: Path, n_steps: int = 3) -> Path:
    """One small trial (two goals, ``n_steps`` steps) saved as a trial folder."""
    obs = Observations(
        angle_deg=np.array([[10.0, 90.0]] * n_steps),
        path_m=np.array([[2.0, 5.0]] * n_steps),
        euclid_m=np.array([[2.0, 4.0]] * n_steps),
    )
    trial = Trial(
        scenario="1",
        trial=1,
        goal_names=("a", "b"),
        time_s=0.6 * np.arange(n_steps, dtype=np.float64),
        observations=obs,
        truth_sequence=(0,),
    )
    save_trials(folder, [trial])
    return folder


def _truncated_exponential(rng: np.random.Generator, rate: float, top: float, n: int) -> np.ndarray:
    # Inverse CDF of the density ∝ exp(-rate·x) on [0, top].
    u = rng.uniform(size=n)
    return -np.log1p(-u * (1.0 - math.exp(-rate * top))) / rate


def simulate_boir_trials(
    angle_rate: float,
    path_rate: float,
    switch_probability: float,
    *,
    n_trials: int,
    n_steps: int,
    n_goals: int = 3,
    seed: int = 0,
    scenario: str = "syn",
) -> list[Trial]:
    """Trials for which BOIR's filter is the exact Bayes posterior.

    Each goal's (angle, path) is drawn i.i.d. from uniform base densities, except the true
    goal's, drawn from the base tilted by exp(-angle_rate·angle - path_rate·path). Then
    p(observation | goal g) = base(observation)·exp(-rates·features_g)/Z with Z the same for
    every g, so the posterior is BOIR's with these rates; the goal follows Eq. 3's chain.
    """
    rng = np.random.default_rng(seed)
    trials = []
    for k in range(n_trials):
        goals = [int(rng.integers(n_goals))]
        for _ in range(n_steps - 1):
            g = goals[-1]
            if rng.uniform() < switch_probability:
                g = int(rng.choice([j for j in range(n_goals) if j != g]))
            goals.append(g)
        angle = rng.uniform(0.0, 180.0, (n_steps, n_goals))
        path = rng.uniform(0.0, 30.0, (n_steps, n_goals))
        idx = np.arange(n_steps)
        angle[idx, goals] = _truncated_exponential(rng, angle_rate, 180.0, n_steps)
        path[idx, goals] = _truncated_exponential(rng, path_rate, 30.0, n_steps)
        changes = tuple(t for t in range(1, n_steps) if goals[t] != goals[t - 1])
        sequence = (goals[0], *(goals[t] for t in changes))
        obs = Observations(angle_deg=angle, path_m=path, euclid_m=path.copy())
        trials.append(
            Trial(
                scenario,
                k + 1,
                tuple(f"g{j}" for j in range(n_goals)),
                np.arange(float(n_steps)),
                obs,
                sequence,
                changes,
            )
        )
    return trials


# ---- the toy method ----------------------------------------------------------------------------

TOY_NAME = "Nearest"


@dataclass(frozen=True)
class NearestParams(MethodParams):
    """Softmin over straight-line distances."""

    owner: ClassVar[str] = TOY_NAME
    length_scale_m: float = param(2.0, "m", 0.0, math.inf, low_open=True, high_open=True)


def nearest_row(euclid_m: Sequence[float], scale: float) -> list[float]:
    """The toy method's log-belief of one step."""
    return list(log_normalize_values([-d / scale for d in euclid_m]))


class Nearest:
    """P(goal) ∝ exp(-distance / length scale), memoryless: the toy method's class form."""

    def __init__(self, params: NearestParams) -> None:
        self.params = params
        self._log_belief: list[float] = []

    @property
    def name(self) -> str:
        return TOY_NAME

    @property
    def log_belief(self) -> FloatArray:
        return np.array(self._log_belief, dtype=np.float64)

    def reset(self, n_goals: int) -> None:
        self._log_belief = [-math.log(n_goals)] * n_goals

    def step(
        self, observation: StepObservation, *, click: int | None = None, time_s: float | None = None
    ) -> FloatArray:
        self._log_belief = nearest_row(observation.euclid_m.tolist(), self.params.length_scale_m)
        return np.exp(self.log_belief)


def nearest_log_beliefs(trial: Trial, p: NearestParams) -> FloatArray:
    """The toy method's function form."""
    rows = [nearest_row(r, p.length_scale_m) for r in trial.observations.euclid_m.tolist()]
    return np.array(rows, dtype=np.float64)


def toy_method() -> Method[NearestParams]:
    """The toy method's registry entry (register it with ``boir.filters.methods.registered``)."""
    return Method(
        TOY_NAME, NearestParams, make=Nearest, log_beliefs=nearest_log_beliefs, colour="#000000"
    )


#: The toy method's entry, for ``with registered(NEAREST):``.
NEAREST = toy_method()

# ---- ROS bags, written with rosbags -----------------------------------------------------------


BAG_KINDS = ["ros1", "sqlite3", "mcap"]
"""The three bag formats: ROS 1, ROS 2 sqlite3, ROS 2 MCAP."""
BAG_GOALS = (Goal("a", 8.5, 1.5), Goal("b", 8.5, 6.0), Goal("c", 1.5, 6.0))
T0_NS = 1_700_000_000 * 1_000_000_000
PERIOD_NS = 200_000_000  # poses at 5 Hz
N_POSES = 30


def tiny_grid() -> OccupancyGrid:
    """10 m × 7.5 m at 0.25 m, walls around and a short wall in the middle."""
    occ = np.zeros((30, 40), dtype=np.int8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 100
    occ[10:20, 20] = 100
    return OccupancyGrid(occ, resolution_m=0.25, source="tiny")


def driven_poses() -> np.ndarray:
    """Towards goal a along y = 1.5, then turning up towards b."""
    xs = np.linspace(1.5, 8.0, N_POSES)
    ys = np.where(np.arange(N_POSES) < 20, 1.5, 1.5 + 0.3 * (np.arange(N_POSES) - 19))
    yaw = np.where(np.arange(N_POSES) < 20, 0.0, math.pi / 2)
    return np.column_stack([xs, ys, yaw])


@dataclass
class Msg:
    topic: str
    msgtype: str
    t_ns: int
    build: Callable[[Any, bool], Any]  # (typestore, is_ros1) -> message


def _header(store: Any, ros1: bool, t_ns: int, frame: str) -> Any:
    stamp = store.types["builtin_interfaces/msg/Time"](sec=t_ns // 10**9, nanosec=t_ns % 10**9)
    header_t = store.types["std_msgs/msg/Header"]
    if ros1:
        return header_t(seq=0, stamp=stamp, frame_id=frame)
    return header_t(stamp=stamp, frame_id=frame)


def _pose(store: Any, x: float, y: float, yaw: float) -> Any:
    t = store.types
    return t["geometry_msgs/msg/Pose"](
        position=t["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
        orientation=t["geometry_msgs/msg/Quaternion"](
            x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)
        ),
    )


def amcl_msg(
    t_ns: int, x: float, y: float, yaw: float, frame: str = "map", topic: str = "/amcl_pose"
) -> Msg:
    def build(store: Any, ros1: bool) -> Any:
        t = store.types
        cov = t["geometry_msgs/msg/PoseWithCovariance"](
            pose=_pose(store, x, y, yaw), covariance=np.zeros(36)
        )
        return t["geometry_msgs/msg/PoseWithCovarianceStamped"](
            header=_header(store, ros1, t_ns, frame), pose=cov
        )

    return Msg(topic, "geometry_msgs/msg/PoseWithCovarianceStamped", t_ns, build)


def pose_stamped_msg(
    t_ns: int, x: float, y: float, yaw: float, topic: str, frame: str = "map"
) -> Msg:
    def build(store: Any, ros1: bool) -> Any:
        return store.types["geometry_msgs/msg/PoseStamped"](
            header=_header(store, ros1, t_ns, frame), pose=_pose(store, x, y, yaw)
        )

    return Msg(topic, "geometry_msgs/msg/PoseStamped", t_ns, build)


def odom_msg(t_ns: int, x: float, y: float, yaw: float, frame: str = "odom") -> Msg:
    def build(store: Any, ros1: bool) -> Any:
        t = store.types
        twist = t["geometry_msgs/msg/TwistWithCovariance"](
            twist=t["geometry_msgs/msg/Twist"](
                linear=t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
                angular=t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
            ),
            covariance=np.zeros(36),
        )
        return t["nav_msgs/msg/Odometry"](
            header=_header(store, ros1, t_ns, frame),
            child_frame_id="base_link",
            pose=t["geometry_msgs/msg/PoseWithCovariance"](
                pose=_pose(store, x, y, yaw), covariance=np.zeros(36)
            ),
            twist=twist,
        )

    return Msg("/odom", "nav_msgs/msg/Odometry", t_ns, build)


def point_msg(t_ns: int, x: float, y: float, frame: str = "map") -> Msg:
    def build(store: Any, ros1: bool) -> Any:
        t = store.types
        return t["geometry_msgs/msg/PointStamped"](
            header=_header(store, ros1, t_ns, frame),
            point=t["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
        )

    return Msg("/clicked_point", "geometry_msgs/msg/PointStamped", t_ns, build)


def map_msg(t_ns: int, grid: OccupancyGrid, frame: str = "map", topic: str = "/map") -> Msg:
    def build(store: Any, ros1: bool) -> Any:
        t = store.types
        stamp = t["builtin_interfaces/msg/Time"](sec=t_ns // 10**9, nanosec=t_ns % 10**9)
        info = t["nav_msgs/msg/MapMetaData"](
            map_load_time=stamp,
            resolution=grid.resolution_m,
            width=grid.cols,
            height=grid.rows,
            origin=_pose(store, grid.origin_x_m, grid.origin_y_m, 0.0),
        )
        return t["nav_msgs/msg/OccupancyGrid"](
            header=_header(store, ros1, t_ns, frame),
            info=info,
            data=np.asarray(grid.to_flat(), dtype=np.int8),
        )

    return Msg(topic, "nav_msgs/msg/OccupancyGrid", t_ns, build)


def string_msg(t_ns: int, text: str, topic: str) -> Msg:
    def build(store: Any, ros1: bool) -> Any:
        return store.types["std_msgs/msg/String"](data=text)

    return Msg(topic, "std_msgs/msg/String", t_ns, build)


def write_bag(
    path: Path, kind: str, messages: list[Msg], topics: Sequence[tuple[str, str]] = ()
) -> Path:
    """Write ``messages`` (plus empty ``topics``) as a ROS 1, ROS 2 sqlite3 or MCAP bag."""
    from rosbags.rosbag1 import Writer as Writer1
    from rosbags.rosbag2 import StoragePlugin
    from rosbags.rosbag2 import Writer as Writer2
    from rosbags.typesys import Stores, get_typestore

    ros1 = kind == "ros1"
    store = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    target = path.with_suffix(".bag") if ros1 else path
    writer: Any = (
        Writer1(target)
        if ros1
        else Writer2(
            target,
            version=9,
            storage_plugin=StoragePlugin.MCAP if kind == "mcap" else StoragePlugin.SQLITE3,
        )
    )
    with writer:
        conns: dict[str, Any] = {}
        for topic, msgtype in [*((m.topic, m.msgtype) for m in messages), *topics]:
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msgtype, typestore=store)
        for m in sorted(messages, key=lambda m: m.t_ns):
            msg = m.build(store, ros1)
            data = (
                store.serialize_ros1(msg, m.msgtype)
                if ros1
                else store.serialize_cdr(msg, m.msgtype)
            )
            writer.write(conns[m.topic], m.t_ns, data)
    return target


def standard_messages(grid: OccupancyGrid | None = None) -> list[Msg]:
    """A latched map first, 30 poses at 5 Hz towards a then b, clicks on b and on c."""
    grid = grid or tiny_grid()
    poses = driven_poses()
    out = [map_msg(T0_NS - 1_000_000, grid)]
    out += [amcl_msg(T0_NS + k * PERIOD_NS, *poses[k]) for k in range(N_POSES)]
    out.append(point_msg(T0_NS + 18 * PERIOD_NS + 50_000_000, 8.0, 5.5))  # near b
    out.append(
        pose_stamped_msg(
            T0_NS + 25 * PERIOD_NS + 10_000_000, 1.8, 6.2, 0.0, "/move_base_simple/goal"
        )
    )  # near c
    out.append(string_msg(T0_NS + 3 * PERIOD_NS, "unrelated", "/chatter"))
    return out


def ros1_bag_layout(tmp_path: Path) -> tuple[Path, int, int, int]:
    """A small ROS 1 bag and, from rosbags' own index, where its first chunk, that chunk's
    index data and its first message record begin."""
    pytest.importorskip("rosbags")
    from rosbags.rosbag1 import Reader

    bag = write_bag(tmp_path / "run", "ros1", standard_messages())
    with Reader(bag) as reader:
        chunk_pos = reader.chunk_infos[0].pos
        chunk = reader.chunks[chunk_pos]
        first = min(min(entries) for entries in reader.indexes.values() if entries)
    return bag, chunk_pos, chunk.datapos + chunk.datasize, chunk.datapos + first.offset


def patch_u32(path: Path, offset: int, value: int) -> None:
    """Overwrite the 4 bytes at ``offset`` with ``value`` (little-endian)."""
    data = bytearray(path.read_bytes())
    data[offset : offset + 4] = value.to_bytes(4, "little")
    path.write_bytes(bytes(data))


# ---- processes --------------------------------------------------------------------------------


def free_port() -> int:
    """A TCP port on loopback that was free a moment ago."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def stop_process(proc: subprocess.Popen[Any]) -> None:
    """SIGINT (a clean shutdown for rospy and dask), then SIGTERM, then SIGKILL — this PID only.

    The waits are hang guards: a process that ignores one signal gets the next.
    """
    if proc.poll() is not None:
        return
    steps: list[tuple[Callable[[], None], float]] = [
        (lambda: proc.send_signal(signal.SIGINT), 5.0),
        (proc.terminate, 3.0),
        (proc.kill, 3.0),
    ]
    for stop, wait_s in steps:
        try:
            stop()
            proc.wait(wait_s)
            return
        except subprocess.TimeoutExpired:
            continue
        except ProcessLookupError:
            return


# ---- the node core's plain-data collaborators -------------------------------------------------


def straight_line(
    grid: OccupancyGrid | None, goals: Sequence[Goal], *, term: bool = False
) -> Observe:
    """An observer on an empty plane (path = Euclidean distance, the angle to each goal's
    bearing; with ``term`` the terminal angle its supplement): drives a recogniser without
    fields. Its signature is the node's observer factory's; ``grid`` is not used."""
    gx = np.array([g.x for g in goals])
    gy = np.array([g.y for g in goals])

    def observe(x_m: float, y_m: float, yaw_rad: float) -> StepObservation:
        d = np.hypot(gx - x_m, gy - y_m)
        bearing = np.degrees(np.arctan2(gy - y_m, gx - x_m) - yaw_rad)
        angle = np.abs((bearing + 180.0) % 360.0 - 180.0)
        if term:
            return StepObservation(angle_deg=angle, path_m=d, euclid_m=d, term_deg=180.0 - angle)
        return StepObservation(angle_deg=angle, path_m=d, euclid_m=d)

    return observe


class Recorder:
    """A LogSink that keeps the lines (thread-safe: the node logs from its worker)."""

    def __init__(self) -> None:
        self.lines: list[tuple[str, str]] = []
        self._lock = threading.Lock()

    def _add(self, level: str, message: str) -> None:
        with self._lock:
            self.lines.append((level, message))

    def info(self, message: str) -> None:
        self._add("info", message)

    def warning(self, message: str) -> None:
        self._add("warning", message)

    def error(self, message: str) -> None:
        self._add("error", message)

    def text(self) -> str:
        with self._lock:
            return "\n".join(f"{lvl}: {msg}" for lvl, msg in self.lines)


# ---- the command line and the checkout -----------------------------------------------------------


def recognize_live(monkeypatch: pytest.MonkeyPatch, argv: Sequence[str]) -> dict[str, FloatArray]:
    """Run ``boir <argv>`` (a ``recognize``) and return what it computed before the bag stored
    it as float32: ``"probabilities"`` (steps × goals, float64) and ``"stamps_ns"``."""
    import boir.cli.bags as cli_bags
    from boir.cli.main import main

    live: dict[str, FloatArray] = {}
    real_write = cli_bags.write_belief_bag  # type: ignore[attr-defined]

    def spy(*args: Any, **kwargs: Any) -> Any:
        live["probabilities"] = np.array(kwargs["probabilities"], dtype=np.float64)
        live["stamps_ns"] = np.asarray(kwargs["stamps_ns"])
        return real_write(*args, **kwargs)

    monkeypatch.setattr(cli_bags, "write_belief_bag", spy)
    assert main(list(argv)) == 0
    return live


def load_benchmark(name: str) -> ModuleType:
    """``benchmarks/<name>.py`` of the checkout, imported as a module."""
    spec = importlib.util.spec_from_file_location(name, REPO / "benchmarks" / f"{name}.py")
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def alias_bomb(levels: int = 9, fan: int = 9) -> str:
    """A YAML document whose anchors expand to ``fan ** (levels + 1)`` nodes."""
    lines = ["a0: &a0 [" + ", ".join(["x"] * fan) + "]"]
    for k in range(1, levels + 1):
        lines.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * fan) + "]")
    return "\n".join(lines) + "\n"


# ---- goals, observers, maps, trials ----------------------------------------------------------

#: Two goals 5 m from the origin, along x and along y.
TWO_GOALS = (Goal("a", 5.0, 0.0), Goal("b", 0.0, 5.0))


def free_grid(cells: int = 20, resolution_m: float = 0.5) -> OccupancyGrid:
    """An empty square map of ``cells`` × ``cells``."""
    return OccupancyGrid(np.zeros((cells, cells), dtype=np.int8), resolution_m=resolution_m)


def random_observations(n_steps: int, n_goals: int, seed: int) -> Observations:
    """Plausible random observations: angles 0..180, paths >= distances, and ``term``."""
    rng = np.random.default_rng(seed)
    euclid = rng.uniform(0.5, 20.0, (n_steps, n_goals))
    return Observations(
        angle_deg=rng.uniform(0.0, 180.0, (n_steps, n_goals)),
        path_m=euclid * rng.uniform(1.0, 1.5, (n_steps, n_goals)),
        euclid_m=euclid,
        term_deg=rng.uniform(0.0, 180.0, (n_steps, n_goals)),
    )


def heading_trial(
    number: int = 1,
    *,
    scenario: str = "t",
    n_steps: int = 12,
    n_goals: int = 3,
    truth: int = 0,
    clicks: Sequence[Click] = (),
) -> Trial:
    """A trial whose operator heads for goal ``truth``: it is the nearest and best aligned
    goal at most steps (with noise, so that every parameter of a fit matters)."""
    rng = np.random.default_rng(1000 + number)
    angle = rng.uniform(20.0, 170.0, (n_steps, n_goals))
    euclid = rng.uniform(4.0, 15.0, (n_steps, n_goals))
    angle[:, truth] = rng.uniform(0.0, 40.0, n_steps)
    euclid[:, truth] = np.linspace(8.0, 1.0, n_steps)
    obs = Observations(
        angle_deg=angle,
        path_m=euclid * 1.2,
        euclid_m=euclid,
        term_deg=180.0 - angle,
    )
    names = tuple("abcdefgh"[:n_goals])
    time_s = np.arange(n_steps, dtype=np.float64) * 0.5
    return Trial(scenario, number, names, time_s, obs, (truth,), clicks=tuple(clicks))


def one_line_error(capsys: pytest.CaptureFixture[str], argv: list[str], pattern: str) -> str:
    """Run ``boir <argv>``: it must fail with exit 1 and one line on stderr holding ``pattern``."""
    from boir.cli.main import main

    assert main(argv) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert pattern in err[0], err[0]
    assert err[0].startswith(f"boir {argv[0]}: error: ")
    return err[0]


def sharp_variant_file(tmp_path: Path) -> Path:
    """A parameter file with one variant, ``BOIR-sharp``: BOIR with Δ = 0.05, and in scenario 3
    ``weight_angle`` 1.2."""
    from boir.filters.config import Variant
    from boir.io.paramsfile import write_variants

    path = tmp_path / "params.yaml"
    variant = Variant(
        "BOIR-sharp", "BOIR", {"switch_probability": 0.05}, {"3": {"weight_angle": 1.2}}
    )
    write_variants(path, [variant])
    return path
