"""Bad input on the command line: every damaged map, YAML file, recording, trial folder, bag,
output folder and pose table ends the command with exit code 1 and one line
``boir <command>: error: ...`` on stderr — no traceback, nothing written — with the process
capped at 3 GiB of address space.

Each case runs ``python -m boir`` in a subprocess whose address space is limited with
``resource.setrlimit(RLIMIT_AS)`` (in ``preexec_fn``), never the test process itself. The
subprocess's ``timeout`` is a hang guard only: how long a case takes is not checked (a loaded
machine is slow for reasons that are not boir's).
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from tests.builders import alias_bomb

resource = pytest.importorskip("resource")

CAP_BYTES = 3 * 1024**3
HANG_GUARD_S = 300.0
GOALS = "goals:\n  - {name: a, x: 1.25, y: 1.25}\n  - {name: b, x: 3.75, y: 3.75}\n"
MAP_YAML = "image: m.pgm\nresolution: 0.25\norigin: [0.0, 0.0, 0.0]\n"


def _cap() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (CAP_BYTES, CAP_BYTES))


def run_capped(args: list[str], cwd: Path) -> tuple[int, str]:
    """``python -m boir ARGS`` under the memory cap: (exit code, stderr)."""
    result = subprocess.run(
        [sys.executable, "-m", "boir", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=HANG_GUARD_S,
        preexec_fn=_cap,
        check=False,
        env={**os.environ, "TQDM_DISABLE": "1"},
    )
    return result.returncode, result.stderr


def _map(folder: Path, pgm: bytes = b"P5\n20 20\n255\n" + bytes([254]) * 400) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "m.pgm").write_bytes(pgm)
    (folder / "m.yaml").write_text(MAP_YAML, "utf-8")
    return folder / "m.yaml"


def _simulate(map_file: str, goals_file: str = "goals.yaml") -> list[str]:
    return ["simulate", "--map", map_file, "--goals", goals_file, "--start", "2.5,2.5,0",
            "--out", "out", "--trials", "1", "--quiet"]  # fmt: skip


# Each case: (command name, build(tmp) -> argv); all run in tmp with goals.yaml present.
def _pgm_huge_pixel(tmp: Path) -> list[str]:
    _map(tmp / "p1", b"P2\n2 1\n255\n0 " + str(2**70).encode() + b"\n")
    return _simulate("p1/m.yaml")


def _map_nul_byte(tmp: Path) -> list[str]:
    path = _map(tmp / "p2")
    path.write_text(MAP_YAML.replace("m.pgm", '"m\\0.pgm"'), "utf-8")
    return _simulate("p2/m.yaml")


def _yaml_deep(tmp: Path) -> list[str]:
    _map(tmp / "p3")
    (tmp / "deep.yaml").write_text("goals: " + "[" * 5000 + "]" * 5000 + "\n", "utf-8")
    return _simulate("p3/m.yaml", "deep.yaml")


def _yaml_bomb(tmp: Path) -> list[str]:
    _map(tmp / "p4")
    (tmp / "bomb.yaml").write_text(alias_bomb() + "goals: *a9\n", "utf-8")
    return _simulate("p4/m.yaml", "bomb.yaml")


def _huge_time(tmp: Path) -> list[str]:
    from tests.builders import make_trial_files, toy_observations

    root = tmp / "data_collection"
    for trial in (1, 2):
        make_trial_files(
            root / "data1", trial, toy_observations(6, 3, seed=trial), change_steps=[3]
        )
    path = root / "data1" / "angle" / "angle2_02.text"
    path.write_text(path.read_text() + f"{2**64},1.0\n")
    return ["reproduce", str(root), "--out", "out", "--quiet"]


def _huge_n_steps(tmp: Path) -> list[str]:
    from tests.builders import trial_folder

    folder = trial_folder(tmp / "trials")
    text = (folder / "trials.csv").read_text().splitlines()
    header = text[0].split(",")
    cells = text[1].split(",")
    cells[header.index("n_steps")] = str(2**32)
    (folder / "trials.csv").write_text("\n".join([text[0], ",".join(cells), *text[2:]]) + "\n")
    return ["evaluate", str(folder), "--out", "out", "--quiet"]


def _huge_origin(tmp: Path) -> list[str]:
    path = _map(tmp / "p7")
    path.write_text(MAP_YAML.replace("[0.0, 0.0, 0.0]", "[1.7e+308, 0.0, 0.0]"), "utf-8")
    return _simulate("p7/m.yaml")


def _huge_bag_poses(tmp: Path) -> list[str]:
    pytest.importorskip("rosbags")
    from tests.builders import T0_NS, amcl_msg, map_msg, tiny_grid, write_bag

    messages = [map_msg(T0_NS - 1, tiny_grid())]
    messages += [amcl_msg(T0_NS + k, 1.7e308, 1.5, 0.0) for k in range(3)]
    bag = write_bag(tmp / "huge", "ros1", messages)
    return ["bag2trial", str(bag), "--goals", "goals.yaml", "--out", "out"]


def _ros1_bag(kind: str) -> Callable[[Path], list[str]]:
    def build(tmp: Path) -> list[str]:
        from tests.builders import patch_u32, ros1_bag_layout

        bag, chunk_pos, index_pos, message_pos = ros1_bag_layout(tmp)
        if kind == "assert":
            patch_u32(bag, index_pos, 48)
        elif kind == "messages":
            patch_u32(bag, message_pos, 0x00FFFFFF)
        else:
            patch_u32(bag, chunk_pos, 0xF0000000)
        return ["bag2trial", str(bag), "--goals", "goals.yaml", "--out", "out"]

    return build


def _ros2_latin1(tmp: Path) -> list[str]:
    bag = tmp / "bag2"
    bag.mkdir()
    (bag / "metadata.yaml").write_bytes(b"rosbag2_bagfile_information:\n  x: \xff\xfe\n")
    return ["bag2trial", str(bag), "--goals", "goals.yaml", "--out", "out"]


def _dev_zero(tmp: Path) -> list[str]:
    if not Path("/dev/zero").exists():
        pytest.skip("needs /dev/zero")
    (tmp / "zero.yaml").symlink_to("/dev/zero")
    return _simulate("zero.yaml")


def _huge_map(tmp: Path) -> list[str]:
    n = 10_000  # 10⁸ cells, 100 MB of P5
    folder = tmp / "p11"
    folder.mkdir()
    with (folder / "m.pgm").open("wb") as handle:
        handle.write(b"P5\n%d %d\n255\n" % (n, n))
        row = bytes([254]) * n
        for _ in range(n):
            handle.write(row)
    (folder / "m.yaml").write_text(MAP_YAML.replace("0.25", "0.05"), "utf-8")
    return _simulate("p11/m.yaml")


def _users_file(tmp: Path) -> list[str]:
    from tests.builders import make_trial_files, toy_observations

    root = tmp / "data_collection"
    for trial in (1, 2):
        make_trial_files(
            root / "data1", trial, toy_observations(6, 3, seed=trial), change_steps=[3]
        )
    (tmp / "mine").mkdir()
    (tmp / "mine" / "table1.csv").write_text("the user's own")
    return ["reproduce", str(root), "--out", "mine", "--quiet", "--force"]


def _huge_pose(tmp: Path) -> list[str]:
    _map(tmp / "p13")
    (tmp / "poses.csv").write_text(
        "scenario,trial,step,t,x,y,yaw\n1,1,0,0,1.0,1.0,0\n1,1,1,0.5,1e400,1.0,0\n", "utf-8"
    )
    return ["replay", "poses.csv", "--map", "p13/m.yaml", "--goals", "goals.yaml",
            "--out", "out", "--quiet"]  # fmt: skip


# case -> (build(tmp) -> argv, what the one line must say)
CASES: dict[str, tuple[Callable[[Path], list[str]], str]] = {
    "P2 pixel beyond int64": (_pgm_huge_pixel, "P2 PGM pixels: expected integers 0..255"),
    "NUL byte in image": (_map_nul_byte, "holds a NUL byte"),
    "YAML nested 5000 deep": (_yaml_deep, "deep.yaml: YAML nested deeper than"),
    "YAML alias bomb": (_yaml_bomb, "bomb.yaml: YAML document has more than"),
    "recording time beyond int64": (_huge_time, "angle2_02.text, line 8: time"),
    "n_steps 2**32": (_huge_n_steps, "n_steps is 4294967296 but steps.csv has 3 steps"),
    "map origin 1.7e308": (_huge_origin, "origin_x_m: expected a number of magnitude at most"),
    "bag poses 1.7e308": (_huge_bag_poses, "holds no usable pose messages (3 dropped"),
    "ROS 1 assertion": (_ros1_bag("assert"), "run.bag: cannot open the bag (AssertionError"),
    "ROS 1 reader error in messages": (_ros1_bag("messages"), "run.bag: the bag is damaged"),
    "ROS 1 huge size field": (_ros1_bag("size"), "run.bag: cannot open the bag (MemoryError"),
    "ROS 2 metadata not UTF-8": (_ros2_latin1, "metadata.yaml: ROS 2 bag metadata is not UTF-8"),
    "map is /dev/zero": (_dev_zero, "zero.yaml: cannot read map file: not a regular file"),
    "map of 10**8 cells": (_huge_map, "10000 x 10000 = 100,000,000 cells at 0.05 m"),
    "--force over a user's file": (_users_file, "table1.csv: exists and was not written by boir"),
    "pose of 1e400": (_huge_pose, "poses.csv"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_input_is_one_line_and_exit_1_under_a_memory_cap(tmp_path: Path, case: str) -> None:
    (tmp_path / "goals.yaml").write_text(GOALS, "utf-8")
    build, expected = CASES[case]
    argv = build(tmp_path)
    code, stderr = run_capped(argv, tmp_path)
    lines = stderr.strip().splitlines()
    assert code == 1, (case, stderr[-2000:])
    assert len(lines) == 1, (case, stderr[-2000:])
    assert lines[0].startswith(f"boir {argv[0]}: error: "), (case, lines[0])
    assert expected in lines[0], (case, lines[0])
    assert "Traceback" not in stderr
    assert not (tmp_path / "out").exists(), case  # nothing written


def test_the_cap_is_real(tmp_path: Path) -> None:
    # the same cap makes a 4 GiB allocation fail in the child
    code = "import numpy as np\ntry:\n    np.ones(2**29)\nexcept MemoryError:\n    print('capped')"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            preexec_fn=_cap, check=False, timeout=60)  # fmt: skip
    assert result.stdout.strip() == "capped"
    assert np.ones(4).sum() == 4  # the test process itself is not capped
