"""A helper process that draws report figures while this process does other work.

Drawing a report's figures with matplotlib takes longer than anything else a ``boir demo``
does after its evaluation, and it runs on one core. :func:`figure_pool` starts one helper
process (:class:`boir.helper.HelperProcess`) as early as the caller likes — the demo starts
it before simulating, so it imports matplotlib on the otherwise idle core. Figure jobs
(:class:`boir.report.figures.FigureJob`) given to :meth:`FigurePool.add` are drawn by the
helper at once (the demo hands it each scenario's figures as soon as the scenario is
evaluated); :meth:`FigurePool.run` adds the last ones and shares what is left between the
helper and the calling process: the helper takes the costliest from the front of the list,
this process the cheapest from the back (once enough are waiting to repay importing
matplotlib here, if it has not), until they meet. Every figure is drawn by
:func:`boir.report.figures.draw_job`, which gives the same files whichever process draws
it, so the report does not depend on how the jobs were shared.

How it behaves:

* Nothing is printed: the helper's warnings are re-issued here (:func:`warnings.warn`), and
  an error raised while drawing a figure is raised here, as if the figure had been drawn
  here (a :class:`~boir.errors.BoirError` stays one).
* The helper is optional: where it cannot help (one CPU, no matplotlib, not POSIX) or cannot
  start, :func:`figure_pool` gives None and the figures are drawn here; if it stops or is
  not ready yet, this process draws what it has not.
* It stops with the pool (:meth:`FigurePool.close`, the ``with`` block's end: killed by its
  PID), ignores Ctrl-C (this process handles it and stops it), and dies with this process
  (:mod:`boir.helper`).
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
import sys
import threading
import warnings
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from boir.helper import HelperGoneError, HelperProcess

__all__ = ["FigurePool", "figure_pool"]

#: Seconds run() waits for the helper to be ready before drawing everything itself.
_READY_S = 60.0


class FigurePool:
    """One helper process drawing figure jobs; see the module's docstring.

    Made by :func:`figure_pool`; a :class:`boir.report.figures.FigureDrawer`. Jobs given to
    :meth:`add` are drawn by the helper as soon as it is ready, one after the other, by a
    thread here that hands it the next as soon as it is done with the last; :meth:`run`
    adds the last jobs and draws, here, whatever the helper has not taken yet.
    """

    def __init__(self, helper: HelperProcess) -> None:
        self._helper = helper
        self._greeted = threading.Event()  # the helper is ready (or has gone)
        self._ready = False
        self._closed = False
        # The jobs of the current batch (since the last run) and what became of them; all
        # guarded by the condition, which the feeder and run() wait on.
        self._changed = threading.Condition()
        self._jobs: list[Any] = []
        self._pending: deque[int] = deque()
        self._results: dict[int, list[Path]] = {}
        self._in_flight: int | None = None
        self._failure: BaseException | None = None
        self._abandoned = False  # run() failed: the helper gets nothing more of this batch
        self._caught: list[tuple[str, type[Warning]]] = []
        self._feeder = threading.Thread(target=self._feed, name="boir-figures", daemon=True)
        self._feeder.start()

    @property
    def pid(self) -> int:
        """The helper process's PID."""
        return self._helper.pid

    # -- the feeder thread -------------------------------------------------------------------
    def _feed(self) -> None:
        """Hand the helper job after job, for as long as the pool lives and the helper too."""
        changed = self._changed
        try:
            try:
                self._helper.call(_warm_up)
                self._ready = True
            except Exception:  # no matplotlib there, or no helper: figures are drawn here
                return
            finally:
                self._greeted.set()
            while True:
                with changed:
                    while not self._closed and not self._can_take():
                        changed.wait()
                    if self._closed:
                        return
                    index = self._pending.popleft()
                    self._in_flight = index
                    job = self._jobs[index]
                failure: Exception | None = None
                try:
                    drawn, issued = self._helper.call(_draw, job)
                except HelperGoneError:
                    raise
                except Exception as err:  # raised in run(), in the caller's thread
                    drawn, issued, failure = [], [], err
                with changed:
                    self._in_flight = None
                    self._caught.extend(issued)
                    self._results[index] = drawn
                    self._failure = self._failure or failure
                    changed.notify_all()
        except HelperGoneError:
            pass
        finally:
            with changed:  # the helper's job in flight, if any, is drawn here instead
                self._ready = False
                if self._in_flight is not None:
                    self._pending.appendleft(self._in_flight)
                    self._in_flight = None
                changed.notify_all()

    def _can_take(self) -> bool:
        return bool(self._pending) and self._failure is None and not self._abandoned

    # -- the work ----------------------------------------------------------------------------
    def wait_ready(self, timeout_s: float | None = None) -> bool:
        """Whether the helper can draw, waiting up to ``timeout_s`` (None: for good) for it.

        :meth:`run` does not need this (it draws here until the helper is ready); a caller
        that wants the helper's share from the first job on may wait first.
        """
        self._greeted.wait(timeout_s)
        return self._ready

    def add(self, jobs: Sequence[Any]) -> None:
        """Queue ``jobs``: the helper draws them (once ready) while this process goes on."""
        with self._changed:
            start = len(self._jobs)
            self._jobs.extend(jobs)
            self._pending.extend(range(start, len(self._jobs)))
            self._changed.notify_all()

    def run(
        self,
        jobs: Sequence[Any],
        draw_here: Callable[[Any], list[Path]],
        meanwhile: Callable[[], object] | None = None,
        *,
        share_from: int = 0,
    ) -> list[list[Path]]:
        """Draw ``jobs`` and those added before: the helper from the front, here from the back.

        ``meanwhile`` runs once, here, first (while the helper draws). This process joins in
        once ``share_from`` jobs at least are waiting (0: at once), and draws what the helper
        cannot (it stopped, or is not ready after a minute): a caller that has not imported
        matplotlib leaves the last few figures to the helper, as importing it costs about
        as much as drawing three. Returns the files of every job since the last run,
        :meth:`add`'s first, in order. An error raised drawing a job, here or in the helper,
        is raised here (after the helper's job in flight is done: no file of this batch is
        written after this returns).
        """
        changed = self._changed
        self.add(jobs)
        try:
            if meanwhile is not None:
                meanwhile()
            if share_from > 0 and not self.wait_ready(_READY_S):
                share_from = 0
            while True:
                with changed:
                    if self._failure is not None:
                        break
                    # not ready: the helper has stopped
                    here = len(self._pending) >= share_from or not self._ready
                    if not (self._pending and here):
                        if self._pending or self._in_flight is not None:
                            changed.wait()  # for the helper's jobs (or one it gives back)
                            continue
                        break
                    index = self._pending.pop()
                    job = self._jobs[index]
                share_from = 0  # drawing here from now on
                drawn = draw_here(job)
                with changed:
                    self._results[index] = drawn
        except BaseException:
            with changed:
                self._abandoned = True
            raise
        finally:
            with changed:
                while self._in_flight is not None:
                    changed.wait()
                results, failure, caught = self._results, self._failure, self._caught
                n_jobs = len(self._jobs)
                self._jobs, self._results, self._caught = [], {}, []
                self._pending.clear()
                self._failure, self._abandoned = None, False
        for text, category in caught:
            warnings.warn(text, category, stacklevel=2)
        if failure is not None:
            raise failure
        return [results[i] for i in range(n_jobs)]

    # -- the end -----------------------------------------------------------------------------
    def close(self) -> None:
        """Stop the helper (killed by its PID) and the thread feeding it."""
        with self._changed:
            self._closed = True
            self._changed.notify_all()
        self._helper.close()
        self._feeder.join()  # it ends once the helper has gone, or at once if idle


def _usable_cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not on every platform
        return os.cpu_count() or 1


@contextlib.contextmanager
def figure_pool(enabled: bool = True) -> Iterator[FigurePool | None]:
    """A :class:`FigurePool` for the ``with`` block, or None where it would not help.

    None when ``enabled`` is false, on fewer than 2 usable CPUs, without matplotlib, on a
    platform that is not POSIX, or when the helper cannot be started. The helper is stopped
    when the block ends.
    """
    if (
        not enabled
        or os.name != "posix"
        or _usable_cpus() < 2
        or not sys.executable
        or importlib.util.find_spec("matplotlib") is None
    ):
        yield None
        return
    try:
        helper = HelperProcess()
    except HelperGoneError:
        yield None
        return
    pool = FigurePool(helper)
    try:
        yield pool
    finally:
        pool.close()


# -- the helper's side -------------------------------------------------------------------------
#: The helper's Figures, one per layout, reused from job to job.
_CANVASES: dict[str, Any] = {}


def _warm_up() -> None:
    """Import what drawing needs and render a text once (fonts loaded, caches filled)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    import boir.report.figures  # noqa: F401  (the jobs' classes and draw_job)

    fig = Figure(figsize=(1.0, 1.0), dpi=50)
    fig.text(0.5, 0.5, "boir")
    FigureCanvasAgg(fig).draw()  # type: ignore[no-untyped-call]


def _draw(job: Any) -> list[Path]:
    """Draw one figure job in the helper (:func:`boir.report.figures.draw_job`)."""
    from boir.report.figures import draw_job

    return draw_job(job, _CANVASES)
