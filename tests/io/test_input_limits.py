"""The loaders' limits: every bad input is one BoirError, read in bounded memory.

One named regression test per case found so far: a P2 pixel beyond int64, a NUL byte in a
map's ``image:``, YAML nested 5,000 deep, a YAML alias bomb, a ROS 2 ``metadata.yaml`` that is
not UTF-8, input files that are symlinks to ``/dev/zero`` (or FIFOs, or too large), time stamps
and coordinates beyond the number formats, damaged bags, maps too large for memory and the
streaming API's arguments.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

from boir.errors import SHORT_REPR_LIMIT, BagError, DataError, GoalError, MapError, short_repr
from boir.io.files import read_regular_file
from boir.io.goals import goals_from, read_goals
from boir.io.mapfile import read_map, read_pgm
from boir.io.yamlfile import MAX_YAML_DEPTH, MAX_YAML_NODES, load_yaml_file, parse_yaml
from tests.builders import alias_bomb, patch_u32, ros1_bag_layout, straight_line, trial_folder

GOALS_OK = "goals:\n  - {name: a, x: 1, y: 2}\n  - {name: b, x: 3, y: 4}\n"


def _map_yaml(folder: Path, image: str = "m.pgm") -> Path:
    (folder / "m.pgm").write_bytes(b"P2\n2 1\n255\n0 254\n")
    path = folder / "m.yaml"
    path.write_text(f"image: {image}\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\n", "utf-8")
    return path


# ---- a P2 pixel beyond int64 ---------------------------------------------------------------------


def test_pixel_beyond_int64_is_a_map_error(tmp_path: Path) -> None:
    image = tmp_path / "big.pgm"
    image.write_bytes(b"P2\n2 1\n255\n0 " + str(2**70).encode() + b"\n")
    with pytest.raises(MapError, match=r"big\.pgm: P2 PGM pixels: expected integers 0\.\.255"):
        read_pgm(image)


# ---- a NUL byte in the map's image field ---------------------------------------------------------


def test_nul_byte_in_map_image_is_a_map_error(tmp_path: Path) -> None:
    path = _map_yaml(tmp_path, image='"m\\0.pgm"')  # YAML's escape gives a real NUL character
    with pytest.raises(MapError, match=r"m\.yaml: field 'image': .* NUL byte"):
        read_map(path)


def test_nul_byte_in_a_path_is_a_data_error_not_a_value_error() -> None:
    with pytest.raises(GoalError, match="cannot read goal file"):
        read_regular_file("goals\0.yaml", error=GoalError, what="goal file")


# ---- deep nesting --------------------------------------------------------------------------------


@pytest.mark.parametrize("style", ["flow", "block"])
def test_yaml_nested_5000_deep_is_refused(tmp_path: Path, style: str) -> None:
    if style == "flow":
        deep = " " + "[" * 5000 + "]" * 5000 + "\n"
    else:
        deep = "\n" + "".join(" " * k + "- \n" for k in range(1, 5001))
    path = tmp_path / "deep.yaml"
    path.write_text("goals:" + deep, "utf-8")
    with pytest.raises(GoalError, match=rf"deep\.yaml: YAML nested deeper than {MAX_YAML_DEPTH}"):
        read_goals(path)
    (tmp_path / "m.pgm").write_bytes(b"P2\n1 1\n255\n0\n")
    path.write_text("image: m.pgm\nresolution: 0.5\norigin:" + deep, "utf-8")
    with pytest.raises(MapError, match="nested deeper"):
        read_map(path)


def test_nesting_at_the_limit_is_read() -> None:
    text = "[" * MAX_YAML_DEPTH + "]" * MAX_YAML_DEPTH
    value = parse_yaml(text, where="ok", error=GoalError)
    for _ in range(MAX_YAML_DEPTH - 1):
        assert isinstance(value, list)
        assert len(value) == 1
        value = value[0]
    assert value == []
    with pytest.raises(GoalError, match="nested deeper"):
        parse_yaml("[" + text + "]", where="one more", error=GoalError)


# ---- alias bombs and long quotes -----------------------------------------------------------------


@pytest.mark.parametrize("reader", [read_goals, read_map])
def test_alias_bomb_is_refused_by_node_count(tmp_path: Path, reader: object) -> None:
    path = tmp_path / "bomb.yaml"
    path.write_text(alias_bomb() + "goals: *a9\nimage: *a9\n", "utf-8")
    with pytest.raises(DataError, match=rf"more than {MAX_YAML_NODES} nodes") as info:
        reader(path)  # type: ignore[operator]
    assert isinstance(info.value, (GoalError, MapError))
    assert len(str(info.value)) < 300


def test_alias_counting_is_exact_at_the_limit() -> None:
    # [1, 2, 3] is 1 + 3 nodes and each alias of it counts 4: the mapping, two keys, the two
    # lists and the aliases are 1 + 2 + 4 + 1 + 3·4 = 20 nodes
    text = "a: &x [1, 2, 3]\nb: [*x, *x, *x]\n"
    assert parse_yaml(text, where="t", error=GoalError, max_nodes=20)["b"][2] == [1, 2, 3]
    with pytest.raises(GoalError, match="more than 19 nodes"):
        parse_yaml(text, where="t", error=GoalError, max_nodes=19)


def test_messages_quote_a_short_repr(tmp_path: Path) -> None:
    # A value that is enormous once expanded, but within the node limit, is quoted briefly.
    path = tmp_path / "g.yaml"
    path.write_text(alias_bomb(levels=4, fan=9) + "goals:\n  - {name: *a4, x: 1, y: 2}\n")
    with pytest.raises(GoalError, match="field 'name': expected a non-empty string") as info:
        read_goals(path)
    assert len(str(info.value)) < len(str(path)) + 150
    (tmp_path / "m.pgm").write_bytes(b"P2\n1 1\n255\n0\n")
    path.write_text(alias_bomb(levels=4, fan=9) + "image: m.pgm\nresolution: *a4\norigin: [0, 0]\n")
    with pytest.raises(MapError, match="field 'resolution': expected a finite number") as err:
        read_map(path)
    assert len(str(err.value)) < len(str(path)) + 150


def test_short_repr_is_bounded_and_cheap() -> None:
    shared: list[object] = [1]
    for _ in range(40):  # 9**40 elements if printed in full
        shared = [shared] * 9
    for value in (shared, "x" * 10_000, 10**5000, {"k" * 100: list(range(1000))}):
        text = short_repr(value)
        assert len(text) <= SHORT_REPR_LIMIT
    assert short_repr("abc") == "'abc'"
    assert short_repr([1, 2]) == "[1, 2]"
    assert len(short_repr("y" * 100, limit=10)) == 10


# ---- a ROS 2 metadata.yaml that is not UTF-8 -----------------------------------------------------


def test_ros2_metadata_not_utf8_is_a_bag_error(tmp_path: Path) -> None:
    from boir.io.bags import read_bag

    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "metadata.yaml").write_bytes(b"rosbag2_bagfile_information:\n  x: \xff\xfe\n")
    with pytest.raises(BagError, match=r"metadata.* is not UTF-8"):
        read_bag(bag)


# ---- not regular files, too large ----------------------------------------------------------------


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
def test_symlinks_to_dev_zero_are_refused(tmp_path: Path) -> None:
    zero = tmp_path / "zero.yaml"
    zero.symlink_to("/dev/zero")
    with pytest.raises(GoalError, match=r"zero\.yaml: cannot read goal file: not a regular file"):
        read_goals(zero)
    with pytest.raises(MapError, match=r"zero\.yaml: cannot read map file: not a regular file"):
        read_map(zero)
    with pytest.raises(GoalError, match="not a regular file"):
        goals_from(str(zero))
    # the map's image, too
    (tmp_path / "img.pgm").symlink_to("/dev/zero")
    path = _map_yaml(tmp_path, image="img.pgm")
    with pytest.raises(MapError, match=r"img\.pgm: cannot read map image: not a regular file"):
        read_map(path)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path: Path) -> None:
    fifo = tmp_path / "goals.yaml"
    os.mkfifo(fifo)
    with pytest.raises(GoalError, match=r"not a regular file \(a FIFO\)"):
        read_goals(fifo)


def test_a_folder_and_a_missing_file_are_refused(tmp_path: Path) -> None:
    with pytest.raises(MapError, match=r"not a regular file \(a folder\)"):
        read_map(tmp_path)
    with pytest.raises(MapError, match=r"absent\.yaml: file not found \(cannot read map file\)"):
        read_map(tmp_path / "absent.yaml")


def test_files_over_the_size_limit_are_refused_before_reading(tmp_path: Path) -> None:
    path = tmp_path / "goals.yaml"
    path.write_text(GOALS_OK, "utf-8")
    size = path.stat().st_size
    assert load_yaml_file(path, error=GoalError, what="goal file", max_bytes=size)["goals"]
    with pytest.raises(GoalError, match=rf"is {size} bytes, more than the limit of {size - 1}"):
        load_yaml_file(path, error=GoalError, what="goal file", max_bytes=size - 1)
    with pytest.raises(MapError, match="more than the limit of 3 bytes"):
        read_regular_file(path, error=MapError, what="map image", max_bytes=3)


# ---- the command line: one line on stderr, exit 1 ------------------------------------------------


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
def test_cli_reports_each_case_in_one_line(tmp_path: Path) -> None:
    import subprocess
    import sys

    goals = tmp_path / "goals.yaml"
    goals.write_text(GOALS_OK, "utf-8")
    cases: dict[str, tuple[str, str]] = {}  # name -> (map file, goal file)
    (tmp_path / "zero.yaml").symlink_to("/dev/zero")
    cases["map is /dev/zero"] = ("zero.yaml", "goals.yaml")
    (tmp_path / "bomb.yaml").write_text(alias_bomb() + "goals: *a9\n", "utf-8")
    cases["alias bomb"] = ("zero.yaml", "bomb.yaml")
    (tmp_path / "deep.yaml").write_text("goals: " + "[" * 5000 + "]" * 5000 + "\n", "utf-8")
    cases["deep nesting"] = ("zero.yaml", "deep.yaml")
    nul = tmp_path / "nul"
    nul.mkdir()
    _map_yaml(nul, image='"m\\0.pgm"')
    cases["NUL in image"] = ("nul/m.yaml", "goals.yaml")
    big = tmp_path / "big"
    big.mkdir()
    _map_yaml(big)
    (big / "m.pgm").write_bytes(b"P2\n2 1\n255\n0 " + str(2**70).encode() + b"\n")
    cases["P2 pixel beyond int64"] = ("big/m.yaml", "goals.yaml")
    for name, (map_file, goal_file) in cases.items():
        result = subprocess.run(
            [sys.executable, "-m", "boir", "simulate", "--map", map_file, "--goals", goal_file,
             "--start", "0.25,0.25,0", "--out", "out", "--trials", "1", "--quiet"],
            cwd=tmp_path, capture_output=True, text=True, timeout=120, check=False,
        )  # fmt: skip
        lines = result.stderr.strip().splitlines()
        assert result.returncode == 1, (name, result.stderr)
        assert len(lines) == 1, (name, result.stderr)
        assert lines[0].startswith("boir simulate: error: "), (name, lines[0])
        assert not (tmp_path / "out").exists(), name  # nothing written


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
def test_every_file_reader_refuses_dev_zero(tmp_path: Path) -> None:
    from boir.errors import (
        ParameterError,
        RecordingError,
        TrajectoryError,
        TrialFileError,
        TruthError,
    )
    from boir.io.erl import read_truth_csv, read_value_file
    from boir.io.trajectories import read_trajectory_csv
    from boir.io.trials import load_trials
    from boir.sim.arenas import read_start

    zero = tmp_path / "zero"
    zero.symlink_to("/dev/zero")
    readers: list[tuple[type[Exception], object]] = [
        (RecordingError, lambda: read_value_file(zero)),
        (TruthError, lambda: read_truth_csv(zero)),
        (TrajectoryError, lambda: read_trajectory_csv(zero)),
        (ParameterError, lambda: read_start(zero)),
    ]
    folder = tmp_path / "trials"
    folder.mkdir()
    (folder / "manifest.json").symlink_to("/dev/zero")
    readers.append((TrialFileError, lambda: load_trials(folder)))
    for error, read in readers:
        with pytest.raises(error, match=r"not a regular file \(a character device\)"):
            read()  # type: ignore[operator]


# ---- a recording time stamp beyond int64 ---------------------------------------------------------


def test_recording_timestamp_beyond_int64_is_a_recording_error(tmp_path: Path) -> None:
    from boir.errors import RecordingError
    from boir.io.erl import read_value_file

    path = tmp_path / "path1_01.text"
    path.write_text(f"\n1000,2.5\n{2**64},2.0\n", "utf-8")
    with pytest.raises(RecordingError, match=r"path1_01\.text, line 3: time .* is outside 0\.\."):
        read_value_file(path)
    path.write_text("\n-5,2.5\n", "utf-8")
    with pytest.raises(RecordingError, match="line 2: time '-5' ns is outside"):
        read_value_file(path)
    path.write_text(f"\n{2**63 - 1},2.5\n", "utf-8")  # the largest int64 is a time
    times, values = read_value_file(path)
    assert times.tolist() == [2**63 - 1]
    assert values.tolist() == [2.5]


# ---- n_steps in trials.csv is not trusted for allocation -----------------------------------------


@pytest.mark.parametrize("n_steps", [10**8, 2**32, 10**30])
def test_n_steps_is_not_trusted_for_allocation(tmp_path: Path, n_steps: int) -> None:
    import tracemalloc

    from boir.errors import TrialFileError
    from boir.io.trials import load_trials

    folder = trial_folder(tmp_path / "t")
    trials_csv = folder / "trials.csv"
    lines = trials_csv.read_text("utf-8").splitlines()
    header = lines[0].split(",")
    cells = lines[1].split(",")
    cells[header.index("n_steps")] = str(n_steps)
    trials_csv.write_text("\n".join([lines[0], ",".join(cells), *lines[2:]]) + "\n", "utf-8")
    tracemalloc.start()
    try:
        with pytest.raises(TrialFileError, match=rf"n_steps is {n_steps} but steps\.csv has 3"):
            load_trials(folder)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 50 * 1024 * 1024  # the old code asked numpy for n_steps × goals × 4 floats


def test_trial_folder_round_trip_and_missing_observation(tmp_path: Path) -> None:
    from boir.errors import TrialFileError
    from boir.io.trials import load_trials

    folder = trial_folder(tmp_path / "t", n_steps=4)
    (trial,) = load_trials(folder).trials
    assert trial.observations.path_m.tolist() == [[2.0, 5.0]] * 4
    assert trial.observations.angle_deg.tolist() == [[10.0, 90.0]] * 4
    obs_csv = folder / "observations.csv"
    lines = obs_csv.read_text("utf-8").splitlines()
    obs_csv.write_text("\n".join(lines[:5] + lines[6:]) + "\n", "utf-8")  # drop one row
    with pytest.raises(TrialFileError, match=r"has no angle_deg for step 2, goal 1"):
        load_trials(folder)


# ---- coordinates near the float limit ------------------------------------------------------------


def test_huge_coordinates_never_overflow_the_geometry() -> None:
    from boir.geometry.fields import GoalFields
    from boir.geometry.grid import CostmapParams, OccupancyGrid
    from boir.trial import Goal

    grid = OccupancyGrid(np.zeros((10, 20), dtype=np.int8), resolution_m=0.5)
    fields = GoalFields.build(
        grid, [Goal("a", 1.25, 1.25), Goal("b", 8.75, 3.75)], CostmapParams(0.0, 0.0)
    )
    for x, y in ((1.7e308, 1.0), (1.0, -1.7e308), (math.inf, 1.0), (-1.7e308, -1.7e308)):
        assert fields.path_m(x, y) == [math.inf, math.inf]
        assert np.isinf(fields.path_m_many([x], [y])).all()
        assert not grid.contains(x, y)
        rows, cols = grid.world_to_cells([x], [y])
        assert not grid.contains_cell(int(rows[0]), int(cols[0]))
    with pytest.raises(MapError, match="expected a finite number"):
        grid.world_to_cell(math.nan, 1.0)


def test_map_origin_near_the_float_limit_is_a_map_error(tmp_path: Path) -> None:
    from boir.geometry.grid import OccupancyGrid

    for origin in (1.7e308, 10**400, -1e10):
        with pytest.raises(MapError, match="origin_x_m: expected a"):
            OccupancyGrid([[0, 0]], resolution_m=0.1, origin_x_m=origin)  # type: ignore[arg-type]
    (tmp_path / "m.pgm").write_bytes(b"P2\n2 1\n255\n0 254\n")
    path = tmp_path / "m.yaml"
    path.write_text("image: m.pgm\nresolution: 0.5\norigin: [1.7e+308, 0.0, 0.0]\n", "utf-8")
    with pytest.raises(MapError, match=r"m\.yaml: origin_x_m: expected a number of magnitude"):
        read_map(path)


def test_huge_poses_and_clicks_in_bags_are_dropped(tmp_path: Path) -> None:
    pytest.importorskip("rosbags")
    from boir.io.bags import read_bag
    from tests.builders import T0_NS, amcl_msg, map_msg, point_msg, tiny_grid, write_bag

    for kind in ("ros1", "sqlite3"):
        messages = [map_msg(T0_NS - 1, tiny_grid())]
        messages += [amcl_msg(T0_NS + k, 1.5 + 0.1 * k, 1.5, 0.0) for k in range(3)]
        messages += [amcl_msg(T0_NS + 10, 1.7e308, 1.5, 0.0), amcl_msg(T0_NS + 11, 1.5, -1e300, 0)]
        messages.append(point_msg(T0_NS + 12, 1.7e308, 2.0))
        bag = write_bag(tmp_path / f"run-{kind}", kind, messages)
        rec = read_bag(bag)
        assert rec.poses.shape == (3, 3)
        assert rec.clicks == ()
    # a map origin near the limit, inside the bag: a MapError naming the topic
    from types import SimpleNamespace

    grid = tiny_grid()
    far = SimpleNamespace(
        resolution_m=grid.resolution_m,
        cols=grid.cols,
        rows=grid.rows,
        origin_x_m=1.7e308,
        origin_y_m=0.0,
        to_flat=grid.to_flat,
    )
    bag = write_bag(
        tmp_path / "far-map",
        "ros1",
        [map_msg(T0_NS - 1, far), amcl_msg(T0_NS, 1.5, 1.5, 0.0)],  # type: ignore[arg-type]
    )
    with pytest.raises(MapError, match=r"/map@.*origin_x_m: expected a number of magnitude"):
        read_bag(bag)


def test_streaming_api_refuses_huge_poses_and_times() -> None:
    from boir.errors import TrajectoryError
    from boir.stream import StreamingRecognizer
    from boir.trial import Goal

    goals = (Goal("a", 5.0, 0.0), Goal("b", 0.0, 5.0))

    observe = straight_line(None, goals)

    stream = StreamingRecognizer(observe, goals, method="BOIR")
    for args in (
        (1.7e308, 0.0, 0.0, 0.0),
        (0.0, 10**400, 0.0, 0.0),
        (0.0, 0.0, 0.0, 10**400),
        (0.0, 0.0, 1e300, 0.0),
    ):
        with pytest.raises(TrajectoryError, match="expected a finite"):
            stream.update(*args)
    assert stream.update(0.0, 0.0, 0.0, 0.0).probabilities.sum() == pytest.approx(1.0)


# ---- corrupt ROS 1 bags --------------------------------------------------------------------------


def test_ros1_assertion_in_rosbags_is_a_bag_error(tmp_path: Path) -> None:
    from boir.io.bags import read_bag

    bag, _, index_pos, _ = ros1_bag_layout(tmp_path)
    patch_u32(bag, index_pos, 48)  # rosbags asserts that an index data header is 47 bytes
    with pytest.raises(BagError, match=r"run\.bag: cannot open the bag \(AssertionError"):
        read_bag(bag)


def test_ros1_reader_error_while_reading_messages_is_a_bag_error(
    tmp_path: Path,
) -> None:
    from boir.io.bags import read_bag, read_beliefs

    bag, _, _, message_pos = ros1_bag_layout(tmp_path)
    patch_u32(bag, message_pos, 0x00FFFFFF)  # the record's header length runs past the chunk
    with pytest.raises(BagError, match=r"run\.bag: the bag is damaged; cannot read its messages"):
        read_bag(bag)
    with pytest.raises(BagError, match=r"damaged|no topic"):
        read_beliefs(bag)


_CAPPED_READ = """
import resource, sys
cap = 3 * 1024**3
resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
from boir.errors import BagError
from boir.io.bags import read_bag
try:
    read_bag(sys.argv[1])
except BagError as err:
    print("BagError:", err)
"""


def test_ros1_huge_size_field_is_a_bag_error_under_a_memory_cap(
    tmp_path: Path,
) -> None:
    import subprocess
    import sys

    bag, chunk_pos, _, _ = ros1_bag_layout(tmp_path)
    patch_u32(bag, chunk_pos, 0xF0000000)  # the chunk header claims 3.75 GiB
    result = subprocess.run(
        [sys.executable, "-c", _CAPPED_READ, str(bag)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("BagError:"), result.stdout
    assert "run.bag: cannot open the bag" in result.stdout


def test_damaged_sqlite3_time_stamp_is_a_bag_error(tmp_path: Path) -> None:
    pytest.importorskip("rosbags")
    import sqlite3

    from boir.io.bags import read_bag
    from tests.builders import standard_messages, write_bag

    bag = write_bag(tmp_path / "run", "sqlite3", standard_messages())
    (db,) = bag.glob("*.db3")
    with sqlite3.connect(db) as con:
        con.execute("UPDATE messages SET timestamp = 'abc' WHERE id = 2")
    con.close()
    with pytest.raises(BagError, match=r"damaged; a message on .* has the time stamp 'abc'"):
        read_bag(bag)


# ---- a map too large for memory ------------------------------------------------------------------


def test_map_memory_is_estimated_before_allocating() -> None:
    from boir.geometry.fields import (
        MAX_FIELD_MEMORY_BYTES,
        FieldSolver,
        GoalFields,
        check_field_memory,
        field_memory_bytes,
    )
    from boir.geometry.grid import OccupancyGrid
    from boir.trial import Goal

    # a 10⁸-cell map: refused by the estimate, before any field array exists
    huge = OccupancyGrid(
        np.broadcast_to(np.int8(0), (10_000, 10_000)), resolution_m=0.05, source="big.yaml"
    )
    assert field_memory_bytes(huge.shape, 2) > MAX_FIELD_MEMORY_BYTES
    with pytest.raises(MapError) as info:
        FieldSolver(huge)
    message = str(info.value)
    assert message.startswith("big.yaml: 10000 x 10000 = 100,000,000 cells at 0.05 m")
    assert "GiB" in message
    assert "coarser map" in message
    assert "crop" in message
    assert "--max-field-memory" in message
    # the limit is an option: a small map fits the default, not a tiny limit
    small = OccupancyGrid(np.zeros((20, 20), dtype=np.int8), resolution_m=0.5)
    goals = [Goal("a", 1.25, 1.25), Goal("b", 8.75, 8.75)]
    need = check_field_memory(small, 2)
    assert need == field_memory_bytes((20, 20), 2) == 400 * (96 + 24)
    assert GoalFields.build(small, goals, max_memory_bytes=need).n_goals == 2
    with pytest.raises(MapError, match="more than the limit"):
        GoalFields.build(small, goals, max_memory_bytes=need - 1)
    # more goals and more threads need more
    assert field_memory_bytes((20, 20), 5, workers=2) > field_memory_bytes((20, 20), 5)


def test_large_maps_are_read_in_little_memory(tmp_path: Path) -> None:
    import tracemalloc

    n = 2000
    (tmp_path / "m.pgm").write_bytes(b"P5\n%d %d\n255\n" % (n, n) + bytes([254]) * (n * n))
    path = tmp_path / "m.yaml"
    path.write_text("image: m.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\n", "utf-8")
    tracemalloc.start()
    try:
        grid = read_map(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert grid.shape == (n, n)
    assert int(grid.occupancy.max()) == 0
    # file bytes, one int8 grid and its copy: the old conversion took some 30 bytes per cell
    assert peak < 6 * n * n


# ---- streaming-API inputs ------------------------------------------------------------------------


def test_every_update_and_click_argument_is_checked() -> None:
    from boir.errors import BoirError
    from boir.stream import StreamingRecognizer
    from boir.trial import Goal

    goals = (Goal("a", 5.0, 0.0), Goal("b", 0.0, 5.0))

    observe = straight_line(None, goals)

    stream = StreamingRecognizer(observe, goals, method="BOIR-AIRM")
    bad_values: list[object] = [
        math.nan,
        math.inf,
        -math.inf,
        10**400,
        -(10**400),
        np.float64(1.7e308),
        np.float32("nan"),
        np.int64(2**62),
        True,
        "1.0",
        None,
        [1.0],
        np.array([1.0, 2.0]),
        complex(1, 0),
    ]
    for bad in bad_values:
        for position in range(4):
            args: list[object] = [1.0, 1.0, 0.0, 1.0]
            args[position] = bad
            with pytest.raises(BoirError):
                stream.update(*args)  # type: ignore[arg-type]
        if bad is not None:  # no stamp at all is allowed: the click applies at the next update
            with pytest.raises(BoirError):
                stream.click("a", bad)  # type: ignore[arg-type]
        with pytest.raises(BoirError):
            stream.click((bad, 1.0), 1.0)  # type: ignore[arg-type]
    for bad_target in (None, 3, (1.0,), (1.0, 2.0, 3.0), b"a", "nope"):
        with pytest.raises(BoirError):
            stream.click(bad_target, 1.0)  # type: ignore[arg-type]
    # sane numpy scalars and ints are accepted
    belief = stream.update(np.float32(1.0), np.int64(1), np.float64(0.0), 2)  # type: ignore[arg-type]
    assert belief.probabilities.sum() == pytest.approx(1.0)
    assert stream.click((np.float64(5.0), np.int32(0)), np.float64(3.0)) == "a"  # type: ignore[arg-type]
