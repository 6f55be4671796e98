"""Work run in a helper process: the one way boir runs work in a child process.

boir runs two kinds of work in a child process: the report's figures, drawn on another core
while this process goes on (:mod:`boir.report.pool`), and the ROS node's field solve, which
must stop at any moment (:class:`boir.ros.node.NodeCore`). Both use :class:`HelperProcess`:
one ``python -P -c ...`` process that imports this very boir (this process's ``sys.path``)
and runs module-level functions sent to it, one after the other, with pickled arguments,
over two pipes (:class:`multiprocessing.connection.Connection`). What it guarantees:

* **It never outlives this process**, SIGKILL of this process included: on Linux the kernel
  kills it when the thread that started it ends (``prctl(PR_SET_PDEATHSIG, SIGKILL)``);
  elsewhere a thread of the helper watches this process's PID and exits when it has gone.
* **Errors come back**: :meth:`HelperProcess.call` raises here what the work raised there (a
  :class:`~boir.errors.BoirError` stays the same class; an error that cannot be sent comes
  as a ``BoirError`` naming it) and returns the warnings it issued with its value. A helper
  that died (killed, crashed) raises :class:`HelperGoneError`.
* **Ctrl-C is this process's**: the helper starts with SIGINT blocked and ignores it, so it
  prints no traceback; this process stops it.
* **Stopped at once**: :meth:`HelperProcess.kill` (from any thread, a :meth:`~HelperProcess.call`
  in progress included) and :meth:`HelperProcess.close` kill it by its PID: it holds nothing
  that must be written, and the work in progress is abandoned.

Unlike :class:`concurrent.futures.ProcessPoolExecutor` with the ``spawn`` method, the helper
does not run this process's main script again (a ROS node started from a script without a
``__main__`` guard would start a second node), kills its worker with public means, and
cannot be left with a thread waiting for good on a killed worker (Python 3.11).

Examples
--------
>>> import math
>>> with HelperProcess() as helper:
...     value, caught = helper.call(math.sqrt, 16.0)
>>> value, caught
(4.0, [])
"""

from __future__ import annotations

import contextlib
import os
import pickle
import signal
import subprocess
import sys
import threading
import time
import warnings
from collections.abc import Callable, Iterator
from multiprocessing.connection import Connection
from types import TracebackType
from typing import Any, TypeVar

from boir.errors import BoirError

__all__ = ["Caught", "HelperGoneError", "HelperProcess", "serve"]

T = TypeVar("T")
#: A warning issued by the work: its text and its category.
Caught = tuple[str, type[Warning]]

#: prctl(2)'s option: the signal this process gets when the thread that started it ends.
_PR_SET_PDEATHSIG = 1
#: Seconds between two looks at the parent's PID, where prctl is not available.
_WATCH_S = 0.5
#: The helper's program: ``PARENT_PID JOBS_FD RESULTS_FD`` after it. The first message
#: is the parent's ``sys.path``, so that the helper imports the parent's boir.
_BOOTSTRAP = (
    "import signal; signal.signal(signal.SIGINT, signal.SIG_IGN); "
    "import sys; from multiprocessing.connection import Connection; "
    "jobs = Connection(int(sys.argv[2]), writable=False); sys.path[:] = jobs.recv(); "
    "from boir.helper import serve; "
    "serve(int(sys.argv[1]), jobs, Connection(int(sys.argv[3]), readable=False))"
)


class HelperGoneError(BoirError):
    """The helper process stopped (killed, crashed) or cannot start: the work was not done."""


@contextlib.contextmanager
def _sigint_blocked() -> Iterator[None]:
    """SIGINT blocked in this thread: a process started meanwhile starts with it blocked."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


class HelperProcess:
    """One helper process, started now, running the work given to :meth:`call`.

    On Linux it dies with the thread that made it: make it in a thread that lives as long
    as the helper is wanted. A context manager (:meth:`close` at the block's end). See the
    module's docstring.

    Raises
    ------
    HelperGoneError
        The process cannot be started.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()  # one call at a time
        jobs_r, jobs_w = os.pipe()
        results_r, results_w = os.pipe()
        argv = (str(os.getpid()), str(jobs_r), str(results_w))
        try:
            with _sigint_blocked():
                self._process = subprocess.Popen(
                    [sys.executable, "-P", "-c", _BOOTSTRAP, *argv],
                    stdin=subprocess.DEVNULL,
                    pass_fds=(jobs_r, results_w),
                )
        except OSError as err:
            for fd in (jobs_w, results_r):
                os.close(fd)
            raise HelperGoneError(f"the helper process cannot start: {err}") from err
        finally:
            for fd in (jobs_r, results_w):
                os.close(fd)
        self._jobs = Connection(jobs_w, readable=False)
        self._results = Connection(results_r, writable=False)
        with contextlib.suppress(OSError):  # if it has died already, call() says so
            self._jobs.send(sys.path)

    @property
    def pid(self) -> int:
        """The helper's PID."""
        return self._process.pid

    @property
    def returncode(self) -> int | None:
        """None while the helper runs; its exit status once it has gone (-9: killed)."""
        return self._process.poll()

    def call(self, fn: Callable[..., T], /, *args: Any) -> tuple[T, list[Caught]]:
        """``fn(*args)`` run in the helper: its value and the warnings it issued there.

        ``fn`` is a function of a module (sent by name), ``args`` are pickled. Calls from
        several threads take turns.

        Raises
        ------
        HelperGoneError
            The helper stopped (:meth:`kill`, a crash) before the work was done.
        Exception
            What the work raised, raised here.
        """
        job = pickle.dumps((fn, args), protocol=pickle.HIGHEST_PROTOCOL)
        with self._lock:
            try:
                self._jobs.send_bytes(job)
                ok, payload, caught = self._results.recv()
            except (OSError, EOFError) as err:
                self.kill()
                raise HelperGoneError(
                    f"the helper process {self.pid} stopped before the work was done"
                ) from err
            except BaseException:  # Ctrl-C here: a message half sent or a reply unread
                self.kill()
                raise
        if not ok:
            raise payload
        return payload, caught

    def kill(self) -> None:
        """Stop the helper at once (SIGKILL), from any thread; its work is abandoned."""
        with contextlib.suppress(ProcessLookupError):
            self._process.kill()

    def close(self) -> None:
        """Kill the helper (:meth:`kill`) and wait until it has gone; idempotent."""
        self.kill()
        self._process.wait()
        self._jobs.close()
        self._results.close()

    def __enter__(self) -> HelperProcess:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


# -- the helper's side -----------------------------------------------------------------------
def _die_with_parent() -> bool:
    """Ask Linux to SIGKILL this process when its parent (thread) ends; whether it will."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        return int(libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)) == 0
    except (OSError, AttributeError):
        return False


def _watch_parent(parent_pid: int) -> None:
    while os.getppid() == parent_pid:
        time.sleep(_WATCH_S)
    os._exit(1)


def _sendable(err: BaseException) -> BaseException:
    """``err``, or a BoirError naming it if it does not survive pickling."""
    try:
        pickle.loads(pickle.dumps(err))
    except Exception:
        return BoirError(f"{type(err).__name__}: {err}")
    return err


def _sendable_category(category: type[Warning]) -> type[Warning]:
    try:
        pickle.dumps(category)
    except Exception:  # a class defined in a function
        return UserWarning
    return category


def _run(job: bytes) -> tuple[bool, Any, list[Caught]]:
    """One job, run here: (True, value, warnings) or (False, the error, warnings)."""
    with warnings.catch_warnings(record=True) as issued:
        try:
            fn, args = pickle.loads(job)
            reply: tuple[bool, Any] = (True, fn(*args))
        except Exception as err:
            reply = (False, _sendable(err))
    return (*reply, [(str(w.message), _sendable_category(w.category)) for w in issued])


def serve(parent_pid: int, jobs: Connection, results: Connection) -> None:
    """The helper's loop: run each job it receives and send back what came of it.

    Leaves the process with :func:`os._exit` when ``jobs`` ends (its parent closed it or
    has gone): the helper has nothing to flush, and tearing its imports down would only
    cost time.
    """
    if hasattr(signal, "pthread_sigmask"):  # ignored now: pending Ctrl-Cs are dropped
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    if not _die_with_parent():
        threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True).start()
    if os.getppid() != parent_pid:  # the parent died before the kernel was asked
        os._exit(1)
    try:
        while True:
            ok, payload, caught = _run(jobs.recv_bytes())
            try:
                results.send((ok, payload, caught))
            except (pickle.PicklingError, TypeError, AttributeError) as err:
                results.send((False, BoirError(f"the work's result cannot be sent: {err}"), []))
    except (EOFError, OSError):
        pass
    os._exit(0)
