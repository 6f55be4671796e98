"""Fits and sweeps on Dask give exactly the local result: a LocalCluster, and a real scheduler
with two worker processes started here on loopback ports."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

import boir
from boir.errors import ParameterError
from boir.fitting.plan import Fold, fit
from boir.fitting.sweep import sweep
from boir.trial import Trial
from tests.builders import free_port, simulate_boir_trials, stop_process

distributed = pytest.importorskip("distributed")

from boir.fitting.cluster import dask_runner  # noqa: E402


def _trials() -> list[Trial]:
    return simulate_boir_trials(
        0.03, 0.12, 0.15, n_trials=6, n_steps=25, seed=3, scenario="a"
    ) + simulate_boir_trials(
        0.02, 0.2, 0.1, n_trials=4, n_steps=30, n_goals=4, seed=4, scenario="b"
    )


FOLDS = [Fold("x", (0, 1, 2, 6, 7)), Fold("y", (3, 4, 5, 8, 9))]
GRID = {"angle_rate": [0.01, 0.03, 0.05], "switch_probability": [0.05, 0.2]}


@pytest.fixture
def cluster() -> Iterator[str]:
    """``dask scheduler`` and two ``dask worker`` processes on loopback; stopped by PID."""
    dask_cli = shutil.which("dask", path=str(Path(sys.executable).parent)) or shutil.which("dask")
    if dask_cli is None:
        pytest.skip("the dask command is not installed")
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ)
    src = str(Path(boir.__file__).resolve().parents[1])
    root = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = os.pathsep.join([src, root, env.get("PYTHONPATH", "")])
    procs: list[subprocess.Popen[bytes]] = []
    try:
        procs.append(
            subprocess.Popen(
                [
                    dask_cli,
                    "scheduler",
                    "--host",
                    "127.0.0.1",
                    "--port",
                    str(port),
                    "--no-dashboard",
                ],
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )
        )
        for _ in range(2):
            procs.append(
                subprocess.Popen(
                    [
                        dask_cli,
                        "worker",
                        address,
                        "--nthreads",
                        "1",
                        "--nworkers",
                        "1",
                        "--host",
                        "127.0.0.1",
                        "--no-dashboard",
                        "--no-nanny",
                    ],
                    env=env,
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                )
            )
        from distributed import Client

        deadline = time.monotonic() + 30
        while True:
            try:
                with Client(address, timeout="2s") as client:
                    client.wait_for_workers(2, timeout=20)
                break
            except (OSError, TimeoutError):
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)
        yield address
    finally:
        for proc in reversed(procs):
            stop_process(proc)


def test_scheduler_and_two_workers_give_the_local_result(cluster: str) -> None:
    trials = _trials()
    local = fit(trials, ["BOIR"], folds=FOLDS, by_scenario=True, starts=2, seed=1)
    local_sweep = sweep(trials, "BOIR", GRID, by_scenario=False, chunk_size=2)
    with dask_runner(scheduler=cluster) as runner:
        remote = fit(
            trials, ["BOIR"], folds=FOLDS, by_scenario=True, starts=2, seed=1, runner=runner
        )
        remote_sweep = sweep(
            trials, "BOIR", GRID, by_scenario=False, chunk_size=2, trials_per_task=3, runner=runner
        )
    assert remote == local
    assert remote_sweep == local_sweep


def test_local_cluster_gives_the_local_result() -> None:
    trials = _trials()
    local = fit(trials, ["BOIR", "RBII-1"], starts=2, seed=2)
    with dask_runner(workers=2) as runner:
        remote = fit(trials, ["BOIR", "RBII-1"], starts=2, seed=2, runner=runner)
    assert remote == local


def test_local_cluster_starts_while_another_program_holds_the_dashboard_port() -> None:
    # Dask's default HTTP port (8787) taken by another cluster or program must not stop a fit.
    holder = socket.socket()
    try:
        holder.bind(("0.0.0.0", 8787))
    except OSError:
        pass  # already held by something else: the case under test anyway
    else:
        holder.listen()
    try:
        trials = _trials()[:2]
        local = fit(trials, ["BOIR"], starts=1, seed=3)
        with dask_runner(workers=1) as runner:
            assert fit(trials, ["BOIR"], starts=1, seed=3, runner=runner) == local
    finally:
        holder.close()


def test_runner_options_are_checked() -> None:
    with pytest.raises(ParameterError, match="exactly one"), dask_runner():
        pass
    with pytest.raises(ParameterError, match="workers"), dask_runner(workers=0):
        pass
    with (
        pytest.raises(ParameterError, match="cannot connect"),
        dask_runner(scheduler=f"tcp://127.0.0.1:{free_port()}", connect_timeout_s=1.0),
    ):
        pass


def test_cli_workers_option_writes_the_local_fit(tmp_path: Path) -> None:
    import json

    from boir.cli.main import main
    from boir.io.trials import save_trials

    folder = tmp_path / "trials"
    save_trials(folder, _trials())
    common = ["fit", str(folder), "--cv", "2", "--starts", "1", "--quiet"]
    assert main([*common, "--out", str(tmp_path / "local")]) == 0
    assert main([*common, "--workers", "2", "--out", str(tmp_path / "dask")]) == 0
    for name in ("fit.json", "cv.csv", "params.yaml"):
        local = (tmp_path / "local" / name).read_text(encoding="utf-8")
        remote = (tmp_path / "dask" / name).read_text(encoding="utf-8")
        assert remote == local, name
    assert json.loads((tmp_path / "local" / "fit.json").read_text(encoding="utf-8"))["fits"]
