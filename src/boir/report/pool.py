"""A helper process that draws report figures while this process does other work.

Drawing a report's figures with matplotlib takes longer than anything else a ``boir demo``
does after its evaluation, and it runs on one core. :func:`figure_pool` starts one helper
process (``python -P -c ...``, so it imports this very boir) as early as the caller likes —
the demo starts it before simulating, so it imports matplotlib on the otherwise idle core.
:meth:`FigurePool.run` then shares the figure jobs (:class:`boir.report.figures.FigureJob`)
between the helper and the calling process: the helper takes the costliest from the front
of the list, this process the cheapest from the back, until they meet. Every figure is
drawn by :func:`boir.report.figures.draw_job`, which gives the same files whichever process
draws it, so the report does not depend on how the jobs were shared.

How it behaves:

* Nothing is printed: the helper's results come back through a pipe, its warnings are
  re-issued here (:func:`warnings.warn`), and an error raised while drawing a figure is
  raised here, as if the figure had been drawn here (a :class:`~boir.errors.BoirError` stays
  one).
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
import select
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

    Made by :func:`figure_pool`; a :class:`boir.report.figures.FigureDrawer`.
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
        self._ready = False  # the helper said it has imported what it draws with
        self._gone = False
        self._feeder: threading.Thread | None = None  # the thread that talks to the helper

    @property
    def pid(self) -> int:
        """The helper process's PID."""
        return self._process.pid

    # -- talking to the helper ---------------------------------------------------------------
    def _receive(self) -> Any:
        try:
            frame = _receive_frame(self._from_helper)
        except OSError as err:
            raise _HelperGoneError from err
        if frame is None:
            raise _HelperGoneError
        return pickle.loads(frame)

    def _wait_ready(self) -> None:
        """Read the helper's greeting (once): it has imported what it draws with."""
        if self._gone:
            raise _HelperGoneError
        if not self._ready:
            status, message = self._receive()
            if status != "ready":
                raise _HelperGoneError(message)
            self._ready = True

    def wait_ready(self, timeout_s: float | None = None) -> bool:
        """Whether the helper can draw, waiting up to ``timeout_s`` (None: for good) for it.

        :meth:`run` does not need this (it draws here until the helper is ready); a caller
        that wants the helper's share from the first job on may wait first.
        """
        if self._feeder is not None:  # a run's feeder may be reading the greeting
            self._feeder.join(timeout_s)
            if self._feeder.is_alive():
                return self._ready
        if not (self._ready or self._gone):
            readable, _, _ = select.select([self._from_helper], [], [], timeout_s)
            if readable:
                try:
                    self._wait_ready()
                except _HelperGoneError:
                    self._gone = True
        return self._ready

    # -- the work ----------------------------------------------------------------------------
    def run(
        self,
        jobs: Sequence[Any],
        draw_here: Callable[[Any], list[Path]],
        meanwhile: Callable[[], object] | None = None,
    ) -> list[list[Path]]:
        """Draw every job, the helper from the front, ``draw_here`` from the back.

        A thread here hands the helper its next job as soon as it has sent back the last
        (once it is ready), while this thread runs ``meanwhile`` (once) and then draws from
        the back, until no job is left. Returns each job's files, in the jobs' order. An
        error raised drawing a job is raised here; a job the helper could not draw (it
        stopped) is drawn here.
        """
        if self._feeder is not None:  # the last run's, still waiting for the greeting
            self._feeder.join()
        results: dict[int, list[Path]] = {}
        pending = deque(range(len(jobs)))
        lock = threading.Lock()
        failures: list[BaseException] = []
        caught: list[tuple[str, type[Warning]]] = []
        in_flight: list[int] = []  # the job the helper is drawing
        stop = threading.Event()  # this thread failed: hand out nothing more

        def feed_helper() -> None:
            try:
                self._wait_ready()
                while True:
                    with lock:
                        if failures or stop.is_set() or not pending:
                            return
                        in_flight.append(pending.popleft())
                    try:
                        _send(self._to_helper, (in_flight[0], jobs[in_flight[0]]))
                    except OSError as err:
                        raise _HelperGoneError from err
                    index, ok, payload, issued = self._receive()
                    caught.extend(issued)
                    with lock:
                        in_flight.clear()
                        if ok:
                            results[index] = payload
                        else:
                            failures.append(payload)
            except _HelperGoneError:
                self._gone = True
                with lock:  # its job is drawn here instead
                    pending.extendleft(in_flight)
                    in_flight.clear()
            except BaseException as err:  # raised in the caller's thread
                with lock:
                    failures.append(err)
                    in_flight.clear()

        def settle() -> None:
            # Wait for the helper's job in flight, if any: none of its files comes after this.
            # A helper not ready yet is not waited for (the feeder then finds nothing to do).
            with lock:
                busy = bool(in_flight)
            if busy:
                feeder.join()

        feeder = threading.Thread(target=feed_helper, name="boir-figures-feeder", daemon=True)
        self._feeder = feeder
        feeder.start()
        try:
            if meanwhile is not None:
                meanwhile()
            while True:
                with lock:
                    if failures or not pending:
                        break
                    index = pending.pop()
                results[index] = draw_here(jobs[index])
            settle()
            while True:  # a job the helper gave back after this thread had finished
                with lock:
                    if failures or not pending:
                        break
                    index = pending.pop()
                results[index] = draw_here(jobs[index])
        except BaseException:
            stop.set()  # an error here: the helper gets nothing more
            settle()
            raise
        for text, category in caught:
            warnings.warn(text, category, stacklevel=2)
        if failures:
            raise failures[0]
        return [results[i] for i in range(len(jobs))]

    # -- the end -----------------------------------------------------------------------------
    def close(self, *, now: bool = False) -> None:
        """Stop the helper: its input closes and it exits; terminated if it does not.

        ``now``: terminate it at once (on an error, nothing more is to be drawn).
        """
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
        if self._feeder is not None:  # it reads from the helper: done once the helper is
            self._feeder.join()
            self._feeder = None
        assert process.stdout is not None
        process.stdout.close()
        self._gone = True
        self._ready = False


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
