"""Issue 9's acceptance on the command line: every bad input of points 1-13 ends the command
with exit code 1 and one line ``boir <command>: error: ...`` on stderr — no traceback — within
10 s, with the process capped at 3 GiB of address space.

Each case runs ``python -m boir`` in a subprocess whose address space is limited with
``resource.setrlimit(RLIMIT_AS)`` (in ``preexec_fn``), never the test process itself.
``BOIR_CLI_DEADLINE_S`` raises the 10 s deadline on a very slow machine.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

resource = pytest.importorskip("resource")

CAP_BYTES = 3 * 1024**3
DEADLINE_S = float(os.environ.get("BOIR_CLI_DEADLINE_S", "10"))
GOALS = "goals:\n  - {name: a, x: 1.25, y: 1.25}\n  - {name: b, x: 3.75, y: 3.75}\n"
MAP_YAML = "image: m.pgm\nresolution: 0.25\norigin: [0.0, 0.0, 0.0]\n"


def _cap() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (CAP_BYTES, CAP_BYTES))


def run_capped(args: list[str], cwd: Path) -> tuple[int, str, float]:
    """``python -m boir ARGS`` under the memory cap: (exit code, stderr, seconds)."""
    start = time.monotonic()
    result = subprocess.run(
        [sys.executable, "-m", "boir", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=DEADLINE_S * 3,
        preexec_fn=_cap,
        check=False,
        env={**os.environ, "TQDM_DISABLE": "1"},
    )
    return result.returncode, result.stderr, time.monotonic() - start


def _map(folder: Path, pgm: bytes = b"P5\n20 20\n255\n" + bytes([254]) * 400) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "m.pgm").write_bytes(pgm)
    (folder / "m.yaml").write_text(MAP_YAML, "utf-8")
    return folder / "m.yaml"


def _simulate(map_file: str, goals_file: str = "goals.yaml") -> list[str]:
    return ["simulate", "--map", map_file, "--goals", goals_file, "--start", "2.5,2.5,0",
            "--out", "out", "--trials", "1", "--quiet"]  # fmt: skip


def _alias_bomb() -> str:
    lines = ["a0: &a0 [" + ", ".join(["x"] * 9) + "]"]
    lines += [f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]" for k in range(1, 10)]
    return "\n".join(lines) + "\n"


# Each case: (command name, build(tmp) -> argv); all run in tmp with goals.yaml present.
def _p1(tmp: Path) -> list[str]:
    _map(tmp / "p1", b"P2\n2 1\n255\n0 " + str(2**70).encode() + b"\n")
    return _simulate("p1/m.yaml")


def _p2(tmp: Path) -> list[str]:
    path = _map(tmp / "p2")
    path.write_text(MAP_YAML.replace("m.pgm", '"m\\0.pgm"'), "utf-8")
    return _simulate("p2/m.yaml")


def _p3(tmp: Path) -> list[str]:
    _map(tmp / "p3")
    (tmp / "deep.yaml").write_text("goals: " + "[" * 5000 + "]" * 5000 + "\n", "utf-8")
    return _simulate("p3/m.yaml", "deep.yaml")


def _p4(tmp: Path) -> list[str]:
    _map(tmp / "p4")
    (tmp / "bomb.yaml").write_text(_alias_bomb() + "goals: *a9\n", "utf-8")
    return _simulate("p4/m.yaml", "bomb.yaml")


def _p5(tmp: Path) -> list[str]:
    from tests.conftest import make_trial_files, toy_observations

    root = tmp / "data_collection"
    for trial in (1, 2):
        make_trial_files(
            root / "data1", trial, toy_observations(6, 3, seed=trial), change_steps=[3]
        )
    path = root / "data1" / "angle" / "angle2_02.text"
    path.write_text(path.read_text() + f"{2**64},1.0\n")
    return ["reproduce", str(root), "--out", "out", "--quiet"]


def _p6(tmp: Path) -> list[str]:
    from tests.io.test_input_limits import _trial_folder

    folder = _trial_folder(tmp / "trials")
    text = (folder / "trials.csv").read_text().splitlines()
    header = text[0].split(",")
    cells = text[1].split(",")
    cells[header.index("n_steps")] = str(2**32)
    (folder / "trials.csv").write_text("\n".join([text[0], ",".join(cells), *text[2:]]) + "\n")
    return ["evaluate", str(folder), "--out", "out", "--quiet"]


def _p7(tmp: Path) -> list[str]:
    path = _map(tmp / "p7")
    path.write_text(MAP_YAML.replace("[0.0, 0.0, 0.0]", "[1.7e+308, 0.0, 0.0]"), "utf-8")
    return _simulate("p7/m.yaml")


def _p7_bag(tmp: Path) -> list[str]:
    pytest.importorskip("rosbags")
    from tests.cli.test_bags import T0_NS, amcl_msg, map_msg, tiny_grid, write_bag

    messages = [map_msg(T0_NS - 1, tiny_grid())]
    messages += [amcl_msg(T0_NS + k, 1.7e308, 1.5, 0.0) for k in range(3)]
    bag = write_bag(tmp / "huge", "ros1", messages)
    return ["bag2trial", str(bag), "--goals", "goals.yaml", "--out", "out"]


def _p8(kind: str) -> Callable[[Path], list[str]]:
    def build(tmp: Path) -> list[str]:
        from tests.io.test_input_limits import _patch, _ros1_bag_layout

        bag, chunk_pos, index_pos, message_pos = _ros1_bag_layout(tmp)
        if kind == "assert":
            _patch(bag, index_pos, 48)
        elif kind == "messages":
            _patch(bag, message_pos, 0x00FFFFFF)
        else:
            _patch(bag, chunk_pos, 0xF0000000)
        return ["bag2trial", str(bag), "--goals", "goals.yaml", "--out", "out"]

    return build


def _p9(tmp: Path) -> list[str]:
    bag = tmp / "bag2"
    bag.mkdir()
    (bag / "metadata.yaml").write_bytes(b"rosbag2_bagfile_information:\n  x: \xff\xfe\n")
    return ["bag2trial", str(bag), "--goals", "goals.yaml", "--out", "out"]


def _p10(tmp: Path) -> list[str]:
    if not Path("/dev/zero").exists():
        pytest.skip("needs /dev/zero")
    (tmp / "zero.yaml").symlink_to("/dev/zero")
    return _simulate("zero.yaml")


def _p11(tmp: Path) -> list[str]:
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


def _p12(tmp: Path) -> list[str]:
    from tests.conftest import make_trial_files, toy_observations

    root = tmp / "data_collection"
    for trial in (1, 2):
        make_trial_files(
            root / "data1", trial, toy_observations(6, 3, seed=trial), change_steps=[3]
        )
    (tmp / "mine").mkdir()
    (tmp / "mine" / "table1.csv").write_text("the user's own")
    return ["reproduce", str(root), "--out", "mine", "--quiet", "--force"]


def _p13(tmp: Path) -> list[str]:
    _map(tmp / "p13")
    (tmp / "poses.csv").write_text(
        "scenario,trial,step,t,x,y,yaw\n1,1,0,0,1.0,1.0,0\n1,1,1,0.5,1e400,1.0,0\n", "utf-8"
    )
    return ["replay", "poses.csv", "--map", "p13/m.yaml", "--goals", "goals.yaml",
            "--out", "out", "--quiet"]  # fmt: skip


# case -> (build(tmp) -> argv, what the one line must say)
CASES: dict[str, tuple[Callable[[Path], list[str]], str]] = {
    "p1 P2 pixel beyond int64": (_p1, "P2 PGM pixels: expected integers 0..255"),
    "p2 NUL byte in image": (_p2, "holds a NUL byte"),
    "p3 YAML nested 5000 deep": (_p3, "deep.yaml: YAML nested deeper than"),
    "p4 YAML alias bomb": (_p4, "bomb.yaml: YAML document has more than"),
    "p5 recording time beyond int64": (_p5, "angle2_02.text, line 8: time"),
    "p6 n_steps 2**32": (_p6, "n_steps is 4294967296 but steps.csv has 3 steps"),
    "p7 map origin 1.7e308": (_p7, "origin_x_m: expected a number of magnitude at most"),
    "p7 bag poses 1.7e308": (_p7_bag, "holds no usable pose messages (3 dropped"),
    "p8 ROS 1 assertion": (_p8("assert"), "run.bag: cannot open the bag (AssertionError"),
    "p8 ROS 1 reader error in messages": (_p8("messages"), "run.bag: the bag is damaged"),
    "p8 ROS 1 huge size field": (_p8("size"), "run.bag: cannot open the bag (MemoryError"),
    "p9 ROS 2 metadata not UTF-8": (_p9, "metadata.yaml: ROS 2 bag metadata is not UTF-8"),
    "p10 map is /dev/zero": (_p10, "zero.yaml: cannot read map file: not a regular file"),
    "p11 map of 10**8 cells": (_p11, "10000 x 10000 = 100,000,000 cells at 0.05 m"),
    "p12 --force over a user's file": (_p12, "table1.csv: exists and was not written by boir"),
    "p13 pose of 1e400": (_p13, "poses.csv"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_issue9_cli_case_is_one_line_exit_1_fast_and_capped(tmp_path: Path, case: str) -> None:
    (tmp_path / "goals.yaml").write_text(GOALS, "utf-8")
    build, expected = CASES[case]
    argv = build(tmp_path)
    code, stderr, seconds = run_capped(argv, tmp_path)
    lines = stderr.strip().splitlines()
    assert code == 1, (case, stderr[-2000:])
    assert len(lines) == 1, (case, stderr[-2000:])
    assert lines[0].startswith(f"boir {argv[0]}: error: "), (case, lines[0])
    assert expected in lines[0], (case, lines[0])
    assert "Traceback" not in stderr
    assert seconds < DEADLINE_S, (case, seconds)
    assert not (tmp_path / "out").exists(), case  # nothing written


def test_the_cap_is_real(tmp_path: Path) -> None:
    # the same cap makes a 4 GiB allocation fail in the child
    code = "import numpy as np\ntry:\n    np.ones(2**29)\nexcept MemoryError:\n    print('capped')"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            preexec_fn=_cap, check=False, timeout=60)  # fmt: skip
    assert result.stdout.strip() == "capped"
    assert np.ones(4).sum() == 4  # the test process itself is not capped
