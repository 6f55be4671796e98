"""Report figures drawn by a helper process (boir.report.pool): the same files, errors raised
here, the helper stopped by its PID and gone when its parent dies."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from boir.errors import ParameterError
from boir.geometry.grid import OccupancyGrid
from boir.report.figures import Figure, FigureJob, ReportFigures, draw_job, write_figures
from boir.report.pool import FigurePool, figure_pool
from boir.scoring.evaluation import Evaluation, evaluate
from boir.sim.arenas import builtin_arena
from boir.sim.operator import simulate_trials
from boir.trial import Goal, Trial

T = TypeVar("T")

pytestmark = pytest.mark.skipif(os.name != "posix", reason="the helper process is POSIX only")


@pytest.fixture(scope="module")
def evaluated() -> tuple[list[Trial], Evaluation]:
    trials = simulate_trials(builtin_arena("1"), 2, np.random.default_rng(4)) + simulate_trials(
        builtin_arena("3"), 2, np.random.default_rng(4)
    )
    return trials, evaluate(trials)


def _maps() -> dict[str, tuple[OccupancyGrid, tuple[Goal, ...]]]:
    return {s: (builtin_arena(s).grid, builtin_arena(s).goals) for s in ("1", "3")}


@contextlib.contextmanager
def _ready_pool() -> Iterator[FigurePool]:
    with figure_pool() as pool:
        if pool is None or not pool.wait_ready(120.0):
            pytest.skip("no helper process here (one CPU?)")
        yield pool


def _write(folder: Path, evaluated: tuple[list[Trial], Evaluation], **kwargs: Any) -> list[Figure]:
    folder.mkdir()
    trials, result = evaluated
    return write_figures(
        folder,
        trials,
        result.traces,
        result.table1,
        result.scores,
        _maps(),
        formats=("png", "svg"),
        segments=evaluated[1].segments,
        metrics=("accuracy", "logloss", "earliness"),
        **kwargs,
    )


def _names(figures: list[Figure]) -> list[str]:
    return [f.path.name for f in figures]


def _jobs(folder: Path, evaluated: tuple[list[Trial], Evaluation]) -> list[FigureJob]:
    trials, result = evaluated
    return ReportFigures(folder, _maps()).jobs(trials, result)


def _png_pixels(path: Path) -> bytes:
    from PIL import Image

    with Image.open(path) as image:
        return image.tobytes()


def test_the_helper_draws_the_same_figures(
    tmp_path: Path, evaluated: tuple[list[Trial], Evaluation]
) -> None:
    alone = _names(_write(tmp_path / "alone", evaluated))
    here: list[str] = []
    with _ready_pool() as pool:
        import boir.report.figures as figures

        original = figures.draw_job

        def counted(job: FigureJob, canvases: dict[str, object]) -> list[Path]:
            here.append(job.kind)
            time.sleep(0.3)  # the helper takes its share meanwhile
            return original(job, canvases)

        figures.draw_job = counted
        try:
            shared = _names(_write(tmp_path / "shared", evaluated, drawer=pool))
        finally:
            figures.draw_job = original
    assert shared == alone  # the same figures, in the same order, with the same captions
    n_files = len(list((tmp_path / "alone").iterdir()))
    assert n_files == 2 * len(alone)  # each in PNG and SVG
    assert 0 < len(here) < len(alone)  # both processes drew some
    for name in alone:
        assert _png_pixels(tmp_path / "shared" / name) == _png_pixels(tmp_path / "alone" / name)


def test_figures_begun_scenario_by_scenario_are_the_report_s(
    tmp_path: Path, evaluated: tuple[list[Trial], Evaluation]
) -> None:
    from boir.report.figures import ReportFigures

    trials, result = evaluated
    plain = _write(tmp_path / "alone", evaluated)
    alone = _names(plain)
    (tmp_path / "early").mkdir()

    def captions(figures: list[Figure]) -> list[tuple[str, str, str]]:
        return [(f.path.name, f.caption, f.section) for f in figures]

    with _ready_pool() as pool:
        plan = ReportFigures(
            tmp_path / "early",
            _maps(),
            formats=("png", "svg"),
            metrics=("accuracy", "logloss", "earliness"),
            drawer=pool,
        )
        for scenario in ("1", "3"):
            mine = [t for t in trials if t.scenario == scenario]
            plan.add_scenario(mine, result.traces, result.scores, result.segments)
        time.sleep(1.0)  # the helper draws meanwhile
        early = plan.finish(trials, result.traces, result.table1, result.scores, result.segments)
    assert _names(early) == alone
    assert [c[1:] for c in captions(early)] == [c[1:] for c in captions(plain)]
    for name in alone:
        assert _png_pixels(tmp_path / "early" / name) == _png_pixels(tmp_path / "alone" / name)


def test_an_error_in_the_helper_is_raised_here(tmp_path: Path) -> None:
    bad = FigureJob("pie", {})
    with _ready_pool() as pool:
        with pytest.raises(ParameterError, match="pie"):
            # this process takes from the back and is busy meanwhile: the helper gets "pie"
            pool.run([bad, bad], lambda job: [], meanwhile=lambda: time.sleep(0.5))
        # and it keeps drawing afterwards
        assert pool.run([], lambda job: []) == []


def test_what_a_stopped_helper_leaves_is_drawn_here(
    tmp_path: Path, evaluated: tuple[list[Trial], Evaluation]
) -> None:
    jobs = _jobs(tmp_path, evaluated)
    canvases: dict[str, object] = {}
    with _ready_pool() as pool:
        os.kill(pool.pid, signal.SIGKILL)
        written = pool.run(jobs, lambda job: draw_job(job, canvases))
    assert [len(paths) for paths in written] == [1] * len(jobs)
    assert all(p.exists() for paths in written for p in paths)


def test_with_few_jobs_waiting_the_helper_draws_them_all(
    tmp_path: Path, evaluated: tuple[list[Trial], Evaluation]
) -> None:
    jobs = _jobs(tmp_path, evaluated)
    here: list[FigureJob] = []

    def draw_here(job: FigureJob) -> list[Path]:
        here.append(job)
        return []

    with figure_pool() as pool:  # not waited for: run() waits for it
        if pool is None:
            pytest.skip("no helper process here (one CPU?)")
        written = pool.run(jobs, draw_here, share_from=len(jobs) + 1)
    assert here == []
    assert all(p.exists() for paths in written for p in paths)
    assert sum(len(paths) for paths in written) == len(jobs)


def _gone(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as handle:
            return handle.read().rsplit(")", 1)[1].split()[0] == "Z"  # exited, not reaped
    except FileNotFoundError:
        return True


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_the_helper_stops_with_the_pool_and_with_an_error() -> None:
    with figure_pool() as pool:
        if pool is None:
            pytest.skip("no helper process here (one CPU?)")
        pid = pool.pid
    assert _gone(pid)
    pids = []

    def fail_inside() -> None:
        with figure_pool() as pool:
            assert pool is not None
            pids.append(pool.pid)
            raise ZeroDivisionError

    with pytest.raises(ZeroDivisionError):
        fail_inside()
    assert _gone(pids[0])


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_the_helper_exits_when_its_parent_is_killed() -> None:
    script = (
        "import sys, time\n"
        "from boir.report.pool import figure_pool\n"
        "with figure_pool() as pool:\n"
        "    print(pool.pid if pool else 0, flush=True)\n"
        "    time.sleep(600)\n"
    )
    with subprocess.Popen(
        [sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, env=os.environ
    ) as parent:
        try:
            assert parent.stdout is not None
            pid = int(parent.stdout.readline())
            if pid == 0:
                pytest.skip("no helper process here (one CPU?)")
            os.kill(parent.pid, signal.SIGKILL)
            parent.wait(30)
            deadline = time.monotonic() + 60
            while not _gone(pid):
                assert time.monotonic() < deadline, f"helper {pid} outlived its parent"
                time.sleep(0.05)
        finally:
            if parent.poll() is None:
                parent.kill()
                parent.wait()
