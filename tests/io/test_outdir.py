"""Output folders: a run record decides what ``--force`` may replace, and the
staging folders of killed runs neither block nor survive the next run."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from boir.errors import OutputError
from boir.io.outdir import STAGING_PREFIX, OutputFolder, remove_stale_staging
from boir.io.runrecord import RUN_RECORD_NAME, files_written


def _write(target: Path, files: dict[str, str], *, force: bool = False) -> None:
    with OutputFolder(target, force=force) as staging:
        for name, text in files.items():
            (staging / name).parent.mkdir(parents=True, exist_ok=True)
            (staging / name).write_text(text)


def _dead_pid() -> int:
    """The id of a process that has just exited (and so is not alive)."""
    child = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                           capture_output=True, text=True, check=True)  # fmt: skip
    return int(child.stdout)


def _staging_names(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(STAGING_PREFIX))


def test_every_run_records_the_files_it_wrote(tmp_path: Path) -> None:
    out = tmp_path / "out"
    _write(out, {"table1.csv": "a\n", "plots/x.png": "p"})
    assert files_written(out) == frozenset({"table1.csv", "plots/x.png", RUN_RECORD_NAME})
    record = json.loads((out / RUN_RECORD_NAME).read_text())
    assert record["files"] == sorted(["table1.csv", "plots/x.png", RUN_RECORD_NAME])
    # a second run writing less keeps the earlier run's files as boir's own
    _write(out, {"table1.csv": "b\n"}, force=True)
    assert files_written(out) == frozenset({"table1.csv", "plots/x.png", RUN_RECORD_NAME})
    assert (out / "table1.csv").read_text() == "b\n"


def test_force_replaces_only_files_a_boir_run_recorded(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "table1.csv").write_text("the user's own table")
    (out / "notes.txt").write_text("keep me")
    with pytest.raises(OutputError, match=r"table1\.csv: exists and was not written by boir"):
        _write(out, {"table1.csv": "boir's\n", "table2.csv": "x\n"}, force=True)
    # nothing was written: not table2.csv, not a record
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt", "table1.csv"]
    assert (out / "table1.csv").read_text() == "the user's own table"
    # a folder a boir run wrote: --force replaces its files, and keeps the user's others
    (out / "table1.csv").unlink()
    _write(out, {"table1.csv": "first\n"}, force=True)
    _write(out, {"table1.csv": "second\n"}, force=True)
    assert (out / "table1.csv").read_text() == "second\n"
    assert (out / "notes.txt").read_text() == "keep me"
    # a user's file with the record's name is not a record
    other = tmp_path / "other"
    other.mkdir()
    (other / RUN_RECORD_NAME).write_text("[1, 2]")
    with pytest.raises(OutputError, match=r"boir-run\.json: exists and was not written by boir"):
        _write(other, {"a.csv": "x"}, force=True)
    assert (other / RUN_RECORD_NAME).read_text() == "[1, 2]"


def test_force_through_the_cli_names_the_users_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from boir.cli.main import main
    from tests.builders import make_trial_files, toy_observations

    root = tmp_path / "data_collection"
    for trial in (1, 2):
        make_trial_files(root / "data1", trial, toy_observations(8, 3, seed=trial),
                         change_steps=[4])  # fmt: skip
    out = tmp_path / "out"
    out.mkdir()
    (out / "table1.csv").write_text("mine")
    assert main(["reproduce", str(root), "--out", str(out), "--quiet", "--force"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith("boir reproduce: error: ")
    assert "table1.csv: exists and was not written by boir" in err[0]
    assert sorted(p.name for p in out.iterdir()) == ["table1.csv"]
    assert (out / "table1.csv").read_text() == "mine"


def test_stale_staging_of_a_dead_run_neither_blocks_nor_survives(
    tmp_path: Path,
) -> None:
    import socket

    pid = _dead_pid()
    host = "".join(c if c.isalnum() or c in "_-" else "-" for c in socket.gethostname())[:64]
    out = tmp_path / "out"
    out.mkdir()
    inside = out / f"{STAGING_PREFIX}out.{host}.{pid}.abc123"
    beside = tmp_path / f"{STAGING_PREFIX}out.{host}.{pid}.def456"
    old_style = out / f"{STAGING_PREFIX}out.k3j4h5g6"  # before run ids were in the name
    for folder in (inside, beside, old_style):
        folder.mkdir()
        (folder / "table1.csv").write_text("half written")
    live = tmp_path / f"{STAGING_PREFIX}out.{host}.{os.getpid()}.live99"
    live.mkdir()  # a running process's staging is left alone
    _write(out, {"table1.csv": "done\n"})  # no --force: the stale folders do not count
    assert (out / "table1.csv").read_text() == "done\n"
    assert _staging_names(out) == []
    assert _staging_names(tmp_path) == [live.name]
    assert remove_stale_staging(out) == []


@contextlib.contextmanager
def _sigkilled_after(proc: subprocess.Popen[Any]) -> Iterator[None]:
    """Run the block, then SIGKILL ``proc`` and reap it; it is killed also if the block fails."""
    try:
        yield
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


_SLOW_WRITER = """
import sys, time
from pathlib import Path
from boir.io.outdir import OutputFolder
with OutputFolder(sys.argv[1], force=True) as staging:
    for k in range(1000):
        (staging / f"part{k}.csv").write_text("x" * 1000)
        if k == 3:
            print("writing", flush=True)
        time.sleep(0.01)
"""


@pytest.mark.parametrize("existing", [False, True])
def test_a_run_killed_while_writing_leaves_nothing_the_next_run_trips_on(
    tmp_path: Path, existing: bool
) -> None:
    out = tmp_path / "out"
    if existing:
        _write(out, {"table1.csv": "old\n"})
    with (
        subprocess.Popen(
            [sys.executable, "-c", _SLOW_WRITER, str(out)], stdout=subprocess.PIPE, text=True
        ) as writer,
        _sigkilled_after(writer),
    ):
        assert writer.stdout is not None
        assert writer.stdout.readline().strip() == "writing"
        where = out if existing else tmp_path
        assert _staging_names(where), "the writer has a staging folder"
    assert writer.returncode == -signal.SIGKILL
    assert _staging_names(where)  # the killed run left its staging folder behind
    if existing:
        assert (out / "table1.csv").read_text() == "old\n"  # and nothing else changed
    else:
        assert not out.exists()
    _write(out, {"table1.csv": "new\n"}, force=existing)
    assert (out / "table1.csv").read_text() == "new\n"
    assert _staging_names(out) == []
    assert _staging_names(tmp_path) == []
    assert not list(out.glob("part*.csv"))


def test_sigkill_of_boir_demo_then_run_again(tmp_path: Path) -> None:
    out = tmp_path / "demo"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    demo = subprocess.Popen(
        [sys.executable, "-m", "boir", "demo", "--out", str(out), "--trials", "2", "--quiet"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=env,
    )
    with _sigkilled_after(demo):
        deadline = time.monotonic() + 120
        while not _staging_names(tmp_path) and demo.poll() is None:
            assert time.monotonic() < deadline, "demo never started writing"
            time.sleep(0.005)
    if demo.returncode != -signal.SIGKILL:
        pytest.skip("the demo finished before it could be killed")
    rerun = subprocess.run(
        [sys.executable, "-m", "boir", "demo", "--out", str(out), "--trials", "2", "--quiet"],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert rerun.returncode == 0, rerun.stderr
    assert (out / "table1.csv").exists()
    assert _staging_names(tmp_path) == []
    assert _staging_names(out) == []
