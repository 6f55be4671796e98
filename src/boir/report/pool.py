"""A helper process that draws report figures while this process does other work.

Drawing a report's figures with matplotlib takes longer than anything else a ``boir demo``
does after its evaluation, and it runs on one core. :func:`figure_pool` starts one helper
process (``python -P -c ...``, so it imports this very boir) as early as the caller likes —
the demo starts it before simulating, so it imports matplotlib on the otherwise idle core.
Figure jobs (:class:`boir.report.figures.FigureJob`) given to :meth:`FigurePool.add` are
drawn by the helper at once (the demo hands it each scenario's figures as soon as the
scenario is evaluated); :meth:`FigurePool.run` adds the last ones and shares what is left
between the helper and the calling process: the helper takes the costliest from the front
of the list, this process the cheapest from the back (once enough are waiting to repay
importing matplotlib here, if it has not), until they meet. Every figure is drawn by
:func:`boir.report.figures.draw_job`, which gives the same files whichever process draws
it, so the report does not depend on how the jobs were shared.

How it behaves:

* Nothing is printed: the helper's results come back through a pipe, its warnings are
  re-issued here (:func:`warnings.warn`), and an error raised while drawing a figure is
  raised here, as if the figure had been drawn here (a :class:`~boir.errors.BoirError` stays
  one); only a crash of the helper itself would reach its standard error, this process's.
* The helper is optional: where it cannot help (one CPU, no matplotlib, not POSIX) or cannot
  start, :func:`figure_pool` gives None and the figures are drawn here; if it stops or is
  not ready yet, this process draws what it has not.
* It stops with the pool (:meth:`FigurePool.close`, the ``with`` block's end: by its PID,
  SIGTERM then SIGKILL), ignores Ctrl-C (this process handles it and stops it), and exits
  by itself when this process dies, since its input pipe then closes.
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
import pickle
import queue
import struct
import subprocess
import sys
import threading
import warnings
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from boir.errors import BoirError

__all__ = ["FigurePool", "figure_pool", "serve"]

#: Each message is a pickle after its length, as 8 bytes (big-endian).
_HEADER = struct.Struct(">Q")
#: Bytes each pipe to and from the helper holds (Linux; at most /proc/sys/fs/pipe-max-size).
_PIPE_BYTES = 1 << 20
#: Seconds run() waits for the helper to be ready before drawing everything itself.
_READY_S = 60.0
#: Seconds the helper has to exit after its input closes, before it is terminated.
_STOP_S = 5.0


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]


def _read_exactly(fd: int, size: int) -> bytes | None:
    """``size`` bytes from ``fd``, or None at the end of the stream."""
    chunks = []
    while size:
        chunk = os.read(fd, min(size, 1 << 20))
        if not chunk:
            return None
        chunks.append(chunk)
        size -= len(chunk)
    return b"".join(chunks)


def _send(fd: int, message: object) -> None:
    data = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
    _write_all(fd, _HEADER.pack(len(data)) + data)


def _receive_frame(fd: int) -> bytes | None:
    header = _read_exactly(fd, _HEADER.size)
    if header is None:
        return None
    return _read_exactly(fd, _HEADER.unpack(header)[0])


class _HelperGoneError(Exception):
    """The helper process stopped or its pipe closed."""


class FigurePool:
    """One helper process drawing figure jobs; see the module's docstring.

    Made by :func:`figure_pool`; a :class:`boir.report.figures.FigureDrawer`. Jobs given to
    :meth:`add` are drawn by the helper as soon as it is ready, one after the other, by a
    thread here that hands it the next as soon as it sends back the last; :meth:`run` adds
    the last jobs and draws, here, whatever the helper has not taken yet.
    """

    def __init__(self, process: subprocess.Popen[bytes]) -> None:
        assert process.stdin is not None
        assert process.stdout is not None
        self._process = process
        self._to_helper = process.stdin.fileno()
        self._from_helper = process.stdout.fileno()
        import fcntl  # POSIX only, as the pool (figure_pool)

        if hasattr(fcntl, "F_SETPIPE_SZ"):  # Linux: a map's job fits the pipe, sent at once
            for fd in (self._to_helper, self._from_helper):
                with contextlib.suppress(OSError):
                    fcntl.fcntl(fd, fcntl.F_SETPIPE_SZ, _PIPE_BYTES)
        self._greeted = threading.Event()  # the helper has said it is ready (or has gone)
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
        return self._process.pid

    # -- the feeder thread -------------------------------------------------------------------
    def _receive(self) -> Any:
        try:
            frame = _receive_frame(self._from_helper)
        except OSError as err:
            raise _HelperGoneError from err
        if frame is None:
            raise _HelperGoneError
        return pickle.loads(frame)

    def _feed(self) -> None:
        """Hand the helper job after job, for as long as the pool lives and the helper too."""
        changed = self._changed
        try:
            try:
                status, _message = self._receive()
                self._ready = status == "ready"
            finally:
                self._greeted.set()
            if not self._ready:
                return
            while True:
                with changed:
                    while not self._closed and not self._can_take():
                        changed.wait()
                    if self._closed:
                        return
                    index = self._pending.popleft()
                    self._in_flight = index
                    job = self._jobs[index]
                try:
                    _send(self._to_helper, (index, job))
                except OSError as err:
                    raise _HelperGoneError from err
                got, ok, payload, issued = self._receive()
                with changed:
                    self._in_flight = None
                    self._caught.extend(issued)
                    if ok:
                        self._results[got] = payload
                    elif self._failure is None:
                        self._failure = payload
                    changed.notify_all()
        except _HelperGoneError:
            pass
        except BaseException as err:  # raised in run(), in the caller's thread
            with changed:
                if self._failure is None:
                    self._failure = err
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
    def close(self, *, now: bool = False) -> None:
        """Stop the helper: its input closes and it exits; terminated if it does not.

        ``now``: terminate it at once (on an error, nothing more is to be drawn).
        """
        with self._changed:
            self._closed = True
            self._changed.notify_all()
        process = self._process
        with contextlib.suppress(OSError):
            assert process.stdin is not None
            process.stdin.close()
        if not now:
            with contextlib.suppress(subprocess.TimeoutExpired):
                process.wait(_STOP_S)
        for stop in (process.terminate, process.kill):
            if process.poll() is not None:
                break
            with contextlib.suppress(ProcessLookupError):
                stop()
            with contextlib.suppress(subprocess.TimeoutExpired):
                process.wait(1.0)
        self._feeder.join()  # it ends once the helper has gone (its pipe at its end)
        assert process.stdout is not None
        process.stdout.close()


def _usable_cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not on every platform
        return os.cpu_count() or 1


def _bootstrap() -> str:
    # The helper must import this very boir, wherever it came from: its folder goes first on
    # the helper's path, unless it is a site folder (which must not shadow the standard
    # library; the helper finds boir there anyway). Ctrl-C is for this process to handle.
    here = str(Path(__file__).resolve().parents[2])
    add = (
        f"sys.path.append({here!r})"
        if Path(here).name.endswith("-packages")
        else f"sys.path.insert(0, {here!r})"
    )
    # It leaves with os._exit: it has nothing to flush, and tearing matplotlib down costs a
    # fifth of a second that the caller would wait for.
    return (
        "import signal; signal.signal(signal.SIGINT, signal.SIG_IGN); "
        f"import os, sys; {add}; from boir.report.pool import serve; os._exit(serve())"
    )


@contextlib.contextmanager
def figure_pool(enabled: bool = True) -> Iterator[FigurePool | None]:
    """A :class:`FigurePool` for the ``with`` block, or None where it would not help.

    None when ``enabled`` is false, on fewer than 2 usable CPUs, without matplotlib, on a
    platform that is not POSIX, or when the helper cannot be started. The helper is stopped
    when the block ends (at once if it ends with an exception).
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
        process = subprocess.Popen(
            [sys.executable, "-P", "-c", _bootstrap()],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
        )
    except OSError:
        yield None
        return
    pool = FigurePool(process)
    failed = True
    try:
        yield pool
        failed = False
    finally:
        pool.close(now=failed)


# -- the helper's side -------------------------------------------------------------------------
def _read_jobs(fd: int, inbox: queue.Queue[bytes | None]) -> None:
    """Move every message from ``fd`` to ``inbox`` (None at the end), so the sender never
    waits for a figure to be finished."""
    try:
        while (frame := _receive_frame(fd)) is not None:
            inbox.put(frame)
    except OSError:
        pass
    inbox.put(None)


def _warm_up() -> None:
    """Import what drawing needs and render a text once (fonts loaded, caches filled)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    import boir.report.figures  # noqa: F401  (the jobs' classes and draw_job)

    fig = Figure(figsize=(1.0, 1.0), dpi=50)
    fig.text(0.5, 0.5, "boir")
    FigureCanvasAgg(fig).draw()  # type: ignore[no-untyped-call]


def _picklable(category: type[Warning]) -> type[Warning]:
    """``category``, or UserWarning if it cannot be sent (a class defined in a function)."""
    try:
        pickle.dumps(category)
    except (pickle.PicklingError, TypeError, AttributeError):
        return UserWarning
    return category


def serve() -> int:
    """The helper's main loop: draw each job it receives and send back its files.

    Its standard input carries the jobs, its standard output the results; anything printed
    goes to standard error instead. Returns the exit status: 0 when its input ends.
    """
    out = os.dup(1)  # the results' pipe; print() and the like now go to stderr
    os.dup2(2, 1)
    inbox: queue.Queue[bytes | None] = queue.Queue()
    threading.Thread(target=_read_jobs, args=(0, inbox), daemon=True).start()
    try:
        try:
            _warm_up()
        except Exception as err:
            _send(out, ("failed", f"{type(err).__name__}: {err}"))
            return 1
        _send(out, ("ready", None))
        from boir.report.figures import draw_job

        canvases: dict[str, Any] = {}
        while (frame := inbox.get()) is not None:
            index, job = pickle.loads(frame)
            with warnings.catch_warnings(record=True) as caught:
                try:
                    reply: tuple[Any, ...] = (index, True, draw_job(job, canvases))
                except Exception as err:
                    reply = (index, False, err)
            issued = [(str(w.message), _picklable(w.category)) for w in caught]
            try:
                _send(out, (*reply, issued))
            except (pickle.PicklingError, TypeError, AttributeError):
                error = BoirError(f"drawing a {job.kind} figure failed: {reply[2]!r}")
                _send(out, (index, False, error, issued))
    except BrokenPipeError:  # the parent has gone: nothing is waiting for the figures
        return 1
    return 0
