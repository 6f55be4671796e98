"""Regression tests of issue 9's loader cases: every bad input is one BoirError, quickly.

Points 1, 2, 3, 4, 9 and 10 of issue 9: a P2 pixel beyond int64, a NUL byte in a map's
``image:``, YAML nested 5,000 deep, a YAML alias bomb, a ROS 2 ``metadata.yaml`` that is not
UTF-8, and input files that are symlinks to ``/dev/zero`` (or FIFOs, or too large).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from boir.errors import SHORT_REPR_LIMIT, BagError, DataError, GoalError, MapError, short_repr
from boir.io.files import read_regular_file
from boir.io.goals import goals_from, read_goals
from boir.io.mapfile import read_map, read_pgm
from boir.io.yamlfile import MAX_YAML_DEPTH, MAX_YAML_NODES, load_yaml_file, parse_yaml

GOALS_OK = "goals:\n  - {name: a, x: 1, y: 2}\n  - {name: b, x: 3, y: 4}\n"


def _map_yaml(folder: Path, image: str = "m.pgm") -> Path:
    (folder / "m.pgm").write_bytes(b"P2\n2 1\n255\n0 254\n")
    path = folder / "m.yaml"
    path.write_text(f"image: {image}\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\n", "utf-8")
    return path


def _alias_bomb(levels: int = 9, fan: int = 9) -> str:
    lines = ["a0: &a0 [" + ", ".join(["x"] * fan) + "]"]
    for k in range(1, levels + 1):
        lines.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * fan) + "]")
    return "\n".join(lines) + "\n"


# ---- point 1: a P2 pixel beyond int64 ------------------------------------------------------


def test_issue9_p1_p2_pixel_beyond_int64_is_a_map_error(tmp_path: Path) -> None:
    image = tmp_path / "big.pgm"
    image.write_bytes(b"P2\n2 1\n255\n0 " + str(2**70).encode() + b"\n")
    with pytest.raises(MapError, match=r"big\.pgm: P2 PGM pixels: expected integers 0\.\.255"):
        read_pgm(image)


# ---- point 2: a NUL byte in the map's image field -------------------------------------------


def test_issue9_p2_nul_byte_in_map_image_is_a_map_error(tmp_path: Path) -> None:
    path = _map_yaml(tmp_path, image='"m\\0.pgm"')  # YAML's escape gives a real NUL character
    with pytest.raises(MapError, match=r"m\.yaml: field 'image': .* NUL byte"):
        read_map(path)


def test_nul_byte_in_a_path_is_a_data_error_not_a_value_error() -> None:
    with pytest.raises(GoalError, match="cannot read goal file"):
        read_regular_file("goals\0.yaml", error=GoalError, what="goal file")


# ---- point 3: deep nesting ------------------------------------------------------------------


@pytest.mark.parametrize("style", ["flow", "block"])
def test_issue9_p3_yaml_nested_5000_deep_is_refused(tmp_path: Path, style: str) -> None:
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


# ---- point 4: alias bombs and long quotes ---------------------------------------------------


@pytest.mark.parametrize("reader", [read_goals, read_map])
def test_issue9_p4_alias_bomb_is_refused_by_node_count(tmp_path: Path, reader: object) -> None:
    path = tmp_path / "bomb.yaml"
    path.write_text(_alias_bomb() + "goals: *a9\nimage: *a9\n", "utf-8")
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


def test_issue9_p4_messages_quote_a_short_repr(tmp_path: Path) -> None:
    # A value that is enormous once expanded, but within the node limit, is quoted briefly.
    path = tmp_path / "g.yaml"
    path.write_text(_alias_bomb(levels=4, fan=9) + "goals:\n  - {name: *a4, x: 1, y: 2}\n")
    with pytest.raises(GoalError, match="field 'name': expected a non-empty string") as info:
        read_goals(path)
    assert len(str(info.value)) < len(str(path)) + 150
    (tmp_path / "m.pgm").write_bytes(b"P2\n1 1\n255\n0\n")
    path.write_text(
        _alias_bomb(levels=4, fan=9) + "image: m.pgm\nresolution: *a4\norigin: [0, 0]\n"
    )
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


# ---- point 9: a ROS 2 metadata.yaml that is not UTF-8 ---------------------------------------


def test_issue9_p9_ros2_metadata_not_utf8_is_a_bag_error(tmp_path: Path) -> None:
    from boir.io.bags import read_bag

    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "metadata.yaml").write_bytes(b"rosbag2_bagfile_information:\n  x: \xff\xfe\n")
    with pytest.raises(BagError, match=r"metadata.* is not UTF-8"):
        read_bag(bag)


# ---- point 10: not regular files, too large -------------------------------------------------


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
def test_issue9_p10_symlinks_to_dev_zero_are_refused(tmp_path: Path) -> None:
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


# ---- the command line: one line on stderr, exit 1 -------------------------------------------


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
def test_cli_reports_each_case_in_one_line(tmp_path: Path) -> None:
    import subprocess
    import sys

    goals = tmp_path / "goals.yaml"
    goals.write_text(GOALS_OK, "utf-8")
    cases: dict[str, tuple[str, str]] = {}  # name -> (map file, goal file)
    (tmp_path / "zero.yaml").symlink_to("/dev/zero")
    cases["map is /dev/zero"] = ("zero.yaml", "goals.yaml")
    (tmp_path / "bomb.yaml").write_text(_alias_bomb() + "goals: *a9\n", "utf-8")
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
def test_issue9_p10_every_file_reader_refuses_dev_zero(tmp_path: Path) -> None:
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
