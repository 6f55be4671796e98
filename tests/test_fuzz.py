"""Fuzzing every loader: a damaged input is a BoirError or a valid result, never
anything else — no other exception, no warning, no unbounded memory.

Each loader gets a valid input built here, which hypothesis then damages: bytes overwritten,
inserted, deleted, the file cut short; YAML files also get random documents. The runs are
seeded (``derandomize``) and bounded: ``BOIR_FUZZ_EXAMPLES`` examples per loader (default 100,
well under three minutes in all on two cores). The long profile, by hand::

    BOIR_FUZZ_EXAMPLES=2000 python -m pytest -m fuzz -q

Every case the fuzzing found is also a named regression test in tests/io/test_input_limits.py.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from boir.errors import BoirError

pytestmark = pytest.mark.fuzz

EXAMPLES = int(os.environ.get("BOIR_FUZZ_EXAMPLES", "100"))
FUZZ = settings(
    max_examples=EXAMPLES,
    derandomize=True,  # seeded: the same examples on every run
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


# ---- damage ------------------------------------------------------------------------------------

# One edit: ("set", position, byte), ("insert", position, bytes), ("delete", position, length)
# or ("cut", position); positions are fractions of the length, so they fit any file.
_EDIT = st.one_of(
    st.tuples(st.just("set"), st.floats(0, 1), st.integers(0, 255)),
    st.tuples(st.just("insert"), st.floats(0, 1), st.binary(min_size=1, max_size=16)),
    st.tuples(st.just("delete"), st.floats(0, 1), st.integers(1, 64)),
    st.tuples(st.just("cut"), st.floats(0, 1)),
    st.tuples(
        st.just("text"),
        st.floats(0, 1),
        st.sampled_from(
            [
                b"-1",
                b"1e400",
                b"nan",
                b"inf",
                b"9" * 30,
                b"\x00",
                b"\xff",
                b",",
                b"\n",
                b"&a [*a]",
                b"[[[[",
                b"{",
                b"'",
                b'"',
                b"-",
            ]
        ),
    ),
)
EDITS = st.lists(_EDIT, min_size=1, max_size=6)


def damage(data: bytes, edits: list[tuple[Any, ...]]) -> bytes:
    """``data`` with ``edits`` applied in order."""
    out = bytearray(data)
    for edit in edits:
        kind, where = edit[0], edit[1]
        pos = min(int(where * len(out)), max(len(out) - 1, 0))
        if kind == "set" and out:
            out[pos] = edit[2]
        elif kind in ("insert", "text"):
            out[pos:pos] = edit[2]
        elif kind == "delete":
            del out[pos : pos + edit[2]]
        elif kind == "cut":
            del out[pos:]
    return bytes(out)


def check(load: Callable[[], object]) -> None:
    """``load()`` returns, or raises a BoirError; anything else fails the test."""
    with suppress(BoirError):
        load()


@contextmanager
def copy_of(folder: Path) -> Iterator[Path]:
    """A fresh copy of ``folder`` for one example, removed afterwards."""
    where = Path(tempfile.mkdtemp(prefix="boir-fuzz-"))
    try:
        target = where / folder.name
        shutil.copytree(folder, target) if folder.is_dir() else shutil.copy2(folder, target)
        yield target
    finally:
        shutil.rmtree(where, ignore_errors=True)


@cache
def _seed_dir() -> Path:
    return Path(tempfile.mkdtemp(prefix="boir-fuzz-seeds-"))


def _edit_file(path: Path, edits: list[tuple[Any, ...]]) -> None:
    path.write_bytes(damage(path.read_bytes(), edits))


# ---- YAML documents (maps and goals) -----------------------------------------------------------

_SCALARS = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
)
_VALUES = st.recursive(
    _SCALARS,
    lambda inner: st.one_of(
        st.lists(inner, max_size=5), st.dictionaries(st.text(max_size=8), inner, max_size=5)
    ),
    max_leaves=25,
)


def _goal_item() -> st.SearchStrategy[Any]:
    return st.one_of(
        st.fixed_dictionaries({"name": _SCALARS, "x": _SCALARS, "y": _SCALARS}),
        _VALUES,
    )


# ---- maps: YAML + PGM ------------------------------------------------------------------------


@cache
def map_seed() -> Path:
    from boir.geometry.grid import OccupancyGrid
    from boir.io.mapfile import write_map

    folder = _seed_dir() / "map"
    folder.mkdir()
    occ = np.zeros((6, 8), dtype=np.int8)
    occ[2, 1:5] = 100
    occ[4, 6] = -1
    write_map(OccupancyGrid(occ, resolution_m=0.5, origin_x_m=-1.0), folder / "m.yaml")
    return folder


@FUZZ
@given(edits=EDITS, which=st.sampled_from(["m.yaml", "m.pgm"]))
def test_fuzz_map_files(edits: list[tuple[Any, ...]], which: str) -> None:
    from boir.io.mapfile import read_map

    with copy_of(map_seed()) as folder:
        _edit_file(folder / which, edits)
        check(lambda: read_map(folder / "m.yaml"))


@FUZZ
@given(
    doc=st.fixed_dictionaries(
        {"image": st.one_of(st.just("m.pgm"), _SCALARS), "resolution": _SCALARS,
         "origin": st.one_of(st.lists(_SCALARS, max_size=4), _VALUES)},
        optional={"negate": _SCALARS, "occupied_thresh": _SCALARS, "free_thresh": _SCALARS,
                  "mode": st.one_of(st.sampled_from(["trinary", "scale", "raw"]), _SCALARS)},
    ),
    pgm=st.one_of(
        st.just(None),
        st.builds(lambda w, h, m, body: b"P5\n%d %d\n%d\n" % (w, h, m) + body,
                  st.integers(-2, 9), st.integers(-2, 9), st.integers(-1, 70000),
                  st.binary(max_size=200)),
        st.builds(lambda w, h, m, vals: b"P2\n%d %d\n%d\n" % (w, h, m) + b" ".join(
                  str(v).encode() for v in vals), st.integers(0, 5), st.integers(0, 5),
                  st.integers(0, 300), st.lists(st.integers(-5, 2**70), max_size=30)),
    ),
)  # fmt: skip
def test_fuzz_map_documents(doc: dict[str, Any], pgm: bytes | None) -> None:
    from boir.io.mapfile import read_map

    with copy_of(map_seed()) as folder:
        if pgm is not None:
            (folder / "m.pgm").write_bytes(pgm)
        (folder / "m.yaml").write_text(yaml.safe_dump(doc), "utf-8")
        check(lambda: read_map(folder / "m.yaml"))


# ---- goals ------------------------------------------------------------------------------------


@cache
def goals_seed() -> Path:
    from boir.io.goals import GoalSet, write_goals
    from boir.trial import Goal

    path = _seed_dir() / "goals.yaml"
    write_goals(GoalSet((Goal("a", 1.0, 2.0), Goal("b", 3.5, -4.0), Goal("c", 0, 0))), path)
    return path


@FUZZ
@given(edits=EDITS)
def test_fuzz_goal_files(edits: list[tuple[Any, ...]]) -> None:
    from boir.io.goals import read_goals

    with copy_of(goals_seed()) as path:
        _edit_file(path, edits)
        check(lambda: read_goals(path))


@FUZZ
@given(doc=st.one_of(_VALUES, st.fixed_dictionaries({"goals": st.lists(_goal_item(), max_size=6)})))
def test_fuzz_goal_documents(doc: Any) -> None:
    from boir.io.goals import goals_from, read_goals

    with copy_of(goals_seed()) as path:
        path.write_text(yaml.safe_dump(doc), "utf-8")
        check(lambda: read_goals(path))
    check(lambda: goals_from(doc))


# ---- trial folders ----------------------------------------------------------------------------


@cache
def trials_seed() -> Path:
    from boir.io.trials import ScenarioInfo, save_trials
    from boir.trial import Click, Goal, Observations, Trial

    rng = np.random.default_rng(0)
    n = 6
    euclid = rng.uniform(1, 5, (n, 2))
    trial = Trial(
        scenario="1",
        trial=1,
        goal_names=("a", "b"),
        time_s=np.arange(n, dtype=np.float64) * 0.6,
        observations=Observations(
            angle_deg=rng.uniform(0, 180, (n, 2)), path_m=euclid * 1.2, euclid_m=euclid,
            term_deg=rng.uniform(0, 180, (n, 2)),
        ),
        truth_sequence=(0, 1),
        change_steps=(3,),
        clicks=(Click(0, 0), Click(3, 1)),
        poses=np.column_stack([np.arange(n) * 0.5, np.ones(n), np.zeros(n)]),
    )  # fmt: skip
    folder = _seed_dir() / "trials"
    info = ScenarioInfo("1", (Goal("a", 1.0, 1.0), Goal("b", 4.0, 1.0)), None, "fuzz")
    save_trials(folder, [trial], {"1": info})
    return folder


_TRIAL_FILES = ["manifest.json", "trials.csv", "steps.csv", "observations.csv", "events.csv"]


@FUZZ
@given(edits=EDITS, which=st.sampled_from(_TRIAL_FILES))
def test_fuzz_trial_folders(edits: list[tuple[Any, ...]], which: str) -> None:
    from boir.io.trials import load_trials

    with copy_of(trials_seed()) as folder:
        _edit_file(folder / which, edits)
        check(lambda: load_trials(folder))


# ---- the authors' recordings and truth CSV ---------------------------------------------


@cache
def recordings_seed() -> Path:
    from tests.builders import make_trial_files, toy_observations

    root = _seed_dir() / "data_collection"
    make_trial_files(root / "data3", 1, toy_observations(8, 3, seed=1), change_steps=[4, 6],
                     click_steps=[0, 4])  # fmt: skip
    return root


_RECORDING_FILES = [
    "angle/angle1_01.text",
    "path/path1_01.text",
    "path/path2_01.text",
    "euclidean/dis3_01.text",
    "term/term2_01.text",
    "change/change_01.text",
    "click/click_01.text",
]


@FUZZ
@given(edits=EDITS, which=st.sampled_from(_RECORDING_FILES))
def test_fuzz_recordings(edits: list[tuple[Any, ...]], which: str) -> None:
    from boir.io.erl import read_recordings

    with copy_of(recordings_seed()) as root:
        _edit_file(root / "data3" / which, edits)
        truth = {("3", 1): (1, 2, 3)}
        check(lambda: read_recordings(root, truth=truth))


@FUZZ
@given(edits=EDITS)
def test_fuzz_truth_csv(edits: list[tuple[Any, ...]]) -> None:
    from boir.io.erl import read_truth_csv

    path = _seed_dir() / "truth.csv"
    if not path.exists():
        path.write_text("scenario,trial,goals,source\n1,1,2>1,x\n3,2,1>2>3,y\n", "utf-8")
    with copy_of(path) as damaged:
        _edit_file(damaged, edits)
        check(lambda: read_truth_csv(damaged))


# ---- trajectories -----------------------------------------------------------------------------


@FUZZ
@given(edits=EDITS, names=st.booleans())
def test_fuzz_trajectories(edits: list[tuple[Any, ...]], names: bool) -> None:
    from boir.io.trajectories import read_trajectory_csv

    path = _seed_dir() / "poses.csv"
    if not path.exists():
        rows = "".join(f"1,1,{k},{0.5 * k},{0.1 * k},1.0,0.0\n" for k in range(6))
        path.write_text("scenario,trial,step,t,x,y,yaw\n" + rows, "utf-8")
    with copy_of(path) as damaged:
        _edit_file(damaged, edits)
        check(lambda: read_trajectory_csv(damaged, scenario_names=names))


# ---- the files of fit, sweep and replay ------------------------------------------------------


@cache
def fit_files_seed() -> Path:
    from types import SimpleNamespace

    from boir.io.fitfiles import fit_record, write_cv_csv, write_fit_json
    from boir.io.groupsfile import write_groups_csv
    from boir.io.observationsfile import write_observations_csv
    from boir.io.sweepfile import write_sweep_csv
    from boir.trial import Observations

    folder = _seed_dir() / "fit-files"
    folder.mkdir()
    write_groups_csv(folder / "groups.csv", {("1", 1): "A", ("1", 2): "B", ("2", 1): "A"})
    cv: dict[str, Any] = {
        "fold": "1", "held_out": "0 1", "scenario": "1", "method": "BOIR", "n_trials": 2,
        "accuracy": 81.5, "logloss": 0.25, "earliness": 0.375,
    }  # fmt: skip
    rows = [SimpleNamespace(**cv, variant=v) for v in ("BOIR", "BOIR-fit")]
    write_cv_csv(folder / "cv.csv", rows)
    fold = SimpleNamespace(name="1", held_out=(0, 1))
    record = fit_record([], [fold], weighting="step", by=None, starts=2, seed=0)
    record["fits"] = [{"method": "BOIR", "scenario": "*", "fold": "all", "objective": 0.2,
                       "default_objective": float("inf"), "values": {"angle_rate": 0.02},
                       "params": {"weight_angle": 0.9}}]  # fmt: skip
    record["in_sample"] = [{**cv, "variant": "BOIR-fit"}]
    write_fit_json(folder / "fit.json", record)
    sweep = [SimpleNamespace(setting=k, point={"angle_rate": 0.01 * k, "switch_probability": 0.1},
                             scenario="1", method="BOIR", n_trials=3, accuracy=70.0 + k,
                             logloss=0.3, earliness=0.5) for k in range(3)]  # fmt: skip
    write_sweep_csv(folder / "sweep.csv", ["angle_rate", "switch_probability"], sweep)
    rng = np.random.default_rng(3)
    euclid = rng.uniform(1, 5, (4, 3))
    obs = Observations(angle_deg=rng.uniform(0, 180, (4, 3)), path_m=euclid * 1.5,
                       euclid_m=euclid)  # fmt: skip
    write_observations_csv(folder / "observations.csv", [("1", 1, obs), ("2", 7, obs)])
    return folder


def _fit_file_readers() -> dict[str, Callable[[Path], object]]:
    from boir.io.fitfiles import read_cv_csv, read_fit_json
    from boir.io.groupsfile import read_groups_csv
    from boir.io.observationsfile import read_observations_csv
    from boir.io.sweepfile import read_sweep_csv

    return {
        "groups.csv": read_groups_csv,
        "cv.csv": read_cv_csv,
        "fit.json": read_fit_json,
        "sweep.csv": read_sweep_csv,
        "observations.csv": read_observations_csv,
    }


_FIT_FILES = ["groups.csv", "cv.csv", "fit.json", "sweep.csv", "observations.csv"]


def test_fit_file_seeds_read_back() -> None:
    # The undamaged seeds are valid: the fuzzing starts from files the readers accept.
    for name, read in _fit_file_readers().items():
        assert read(fit_files_seed() / name), name


@FUZZ
@given(edits=EDITS, which=st.sampled_from(_FIT_FILES))
def test_fuzz_fit_sweep_and_replay_files(edits: list[tuple[Any, ...]], which: str) -> None:
    read = _fit_file_readers()[which]
    with copy_of(fit_files_seed() / which) as damaged:
        _edit_file(damaged, edits)
        check(lambda: read(damaged))


@FUZZ
@given(doc=st.one_of(_VALUES, st.fixed_dictionaries({"objective": _SCALARS,
       "folds": st.lists(_VALUES, max_size=3), "fits": st.lists(_VALUES, max_size=3),
       "in_sample": st.lists(_VALUES, max_size=3)})))  # fmt: skip
def test_fuzz_fit_json_documents(doc: Any) -> None:
    import json

    from boir.io.fitfiles import read_fit_json

    with copy_of(fit_files_seed() / "fit.json") as damaged:
        damaged.write_text(json.dumps(doc), "utf-8")
        check(lambda: read_fit_json(damaged))


# ---- ROS bags ----------------------------------------------------------------------------------


@cache
def bag_seed(kind: str) -> Path:
    pytest.importorskip("rosbags")
    from tests.builders import standard_messages, write_bag

    return write_bag(_seed_dir() / f"bag-{kind}", kind, standard_messages())


def _bag_file(bag: Path, kind: str) -> Path:
    if kind == "ros1":
        return bag
    return next(p for p in bag.iterdir() if p.suffix in (".db3", ".mcap"))


@pytest.mark.parametrize("kind", ["ros1", "sqlite3", "mcap"])
def test_fuzz_bags(kind: str) -> None:
    from boir.io.bags import read_bag

    seed = bag_seed(kind)

    @FUZZ
    @given(edits=EDITS, metadata=st.booleans())
    def damaged_bag(edits: list[tuple[Any, ...]], metadata: bool) -> None:
        with copy_of(seed) as bag:
            target = bag / "metadata.yaml" if metadata and kind != "ros1" else _bag_file(bag, kind)
            _edit_file(target, edits)
            check(lambda: read_bag(bag))

    damaged_bag()


@pytest.mark.parametrize("kind", ["ros1", "mcap"])
def test_fuzz_bags_to_trials(kind: str) -> None:
    """Damaged bags through the whole bag → trial path, as ``boir bag2trial`` runs it."""
    from boir.io.bags import bag_to_trial, make_observer_factory, read_bag
    from tests.builders import BAG_GOALS

    seed = bag_seed(kind)
    factory = make_observer_factory("ros", "euclidean")

    def load(bag: Path) -> object:
        return bag_to_trial(read_bag(bag), BAG_GOALS, observer_factory=factory)

    @settings(FUZZ, max_examples=max(1, EXAMPLES // 2))
    @given(edits=EDITS)
    def damaged_bag(edits: list[tuple[Any, ...]]) -> None:
        with copy_of(seed) as bag:
            _edit_file(_bag_file(bag, kind), edits)
            check(lambda: load(bag))

    damaged_bag()
