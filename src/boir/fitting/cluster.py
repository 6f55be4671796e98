"""Fits and sweeps beyond one process: Dask (``pip install 'boir[dask]'``).

:func:`dask_runner` gives a runner for :func:`boir.fitting.plan.fit` and
:func:`boir.fitting.sweep.sweep`: with ``workers=N`` it starts a ``dask.distributed.LocalCluster``
of N single-threaded worker processes (stopped afterwards); with ``scheduler="tcp://host:8786"`` it
uses an existing cluster (``dask scheduler`` and ``dask worker`` on other machines, each with boir
installed).

The work is already split into independent tasks — one L-BFGS-B start on one fold's training
trials (:class:`boir.fitting.plan.FitTask`), or one chunk of settings on one batch of trials
(:class:`boir.fitting.sweep.SweepTask`) — and each task is a pure function of the trials and itself,
so the results are identical to a local run. The trials are shipped to each worker once
(scattered with ``broadcast=True``), and each task carries only indices into them.

Examples
--------
>>> from boir.fitting.plan import fit
>>> with dask_runner(workers=2) as runner:  # doctest: +SKIP
...     fits = fit(trials, ["BOIR"], starts=8, runner=runner)
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

from boir.errors import MissingExtraError, ParameterError
from boir.fitting.plan import Runner
from boir.trial import Trial

__all__ = ["DASK_EXTRA_NOTE", "dask_runner", "run_on_client"]

#: What to install when Dask is missing.
DASK_EXTRA_NOTE = "distributed runs need Dask: pip install 'boir[dask]'"


def _apply(task: Any, *, fn: Callable[[Sequence[Trial], Any], Any], trials: Any) -> Any:
    return fn(trials, task)


def run_on_client(
    client: Any, fn: Callable[[Sequence[Trial], Any], Any], trials: Sequence[Trial], tasks: Any
) -> list[Any]:
    """Run ``fn(trials, task)`` for every task on a ``dask.distributed.Client``, in order.

    The trials travel to each worker once; each task is sent with a reference to them.
    """
    tasks = list(tasks)
    if not tasks:
        return []
    [shipped] = client.scatter([tuple(trials)], broadcast=True, hash=False)
    futures = client.map(_apply, tasks, fn=fn, trials=shipped, pure=False)
    results: list[Any] = client.gather(futures)
    return results


@contextmanager
def dask_runner(
    *, workers: int | None = None, scheduler: str | None = None, connect_timeout_s: float = 10.0
) -> Iterator[Runner]:
    """A runner on Dask: a fresh local cluster of ``workers`` processes, or ``scheduler``'s
    (given up on after ``connect_timeout_s``).

    Raises
    ------
    MissingExtraError
        If Dask is not installed.
    ParameterError
        For a bad worker count, both or neither option, or a scheduler that cannot be reached.
    """
    if (workers is None) == (scheduler is None):
        raise ParameterError("dask: give exactly one of workers and scheduler")
    if workers is not None and (
        isinstance(workers, bool) or int(workers) != workers or workers < 1
    ):
        raise ParameterError(f"workers: expected an integer >= 1, got {workers!r}")
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as err:
        raise MissingExtraError(DASK_EXTRA_NOTE) from err
    cluster = None
    # Dask logs its cluster's life at INFO; a boir command shows warnings only.
    dask_logger = logging.getLogger("distributed")
    level = dask_logger.level
    dask_logger.setLevel(max(level, logging.WARNING))
    try:
        if scheduler is not None:
            try:
                client = Client(scheduler, timeout=f"{connect_timeout_s}s")
            except (OSError, TimeoutError, ValueError) as err:
                raise ParameterError(
                    f"scheduler {scheduler!r}: cannot connect to a Dask scheduler there ({err})"
                ) from err
        else:
            cluster = LocalCluster(
                n_workers=int(workers or 1),
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                # ":0", not None: with None the scheduler still serves HTTP on 8787 and fails
                # to start when anything else (another cluster, another run) holds that port.
                dashboard_address=":0",
                silence_logs=logging.ERROR,
            )
            client = Client(cluster)
        try:
            yield lambda fn, trials, tasks: run_on_client(client, fn, trials, tasks)
        finally:
            client.close()
    finally:
        if cluster is not None:
            cluster.close()
        dask_logger.setLevel(level)
