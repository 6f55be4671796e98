"""Work run in a helper process: the one way boir runs work in a child process (POSIX).

The report's figures are drawn on another core while the demo goes on (:mod:`boir.report.pool`)
and the ROS node's field solve must stop at any moment (:class:`boir.ros.node.NodeCore`): both
run in a :class:`HelperProcess`, a ``python -P -c ...`` process that imports this very boir (it
gets this process's ``sys.path``) and runs the module-level functions sent to it, one after
the other, over two pipes (:class:`multiprocessing.connection.Connection`). It guarantees:

* **it never outlives this process**, SIGKILL included: on Linux the kernel kills it when the
  thread that started it ends (``prctl(PR_SET_PDEATHSIG, SIGKILL)``); elsewhere a thread of
  the helper watches this process's PID;
* **errors come back**: :meth:`HelperProcess.call` raises here what the work raised there (a
  :class:`~boir.errors.BoirError` stays its class; an error that cannot be sent comes as a
  ``BoirError`` naming it) and returns the work's warnings with its value; a helper that died
  raises :class:`HelperGoneError`;
* **Ctrl-C is this process's**: the helper starts with SIGINT blocked and ignores it, so it
  prints no traceback;
* **it stops at once**: :meth:`HelperProcess.kill` (any thread, a call in progress included)
  and :meth:`HelperProcess.close` kill it by its PID; it holds nothing that must be written.

Not :class:`concurrent.futures.ProcessPoolExecutor` with ``spawn``: that runs this process's
main script again in the worker (a node started by a script without a ``__main__`` guard would
start a second node) and has no public way to kill its worker before Python 3.14.

Examples
--------
>>> import contextlib, math
>>> with contextlib.closing(HelperProcess()) as helper:
...     helper.call(math.sqrt, 16.0)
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
from collections.abc import Callable
from multiprocessing.connection import Connection
from typing import Any, TypeVar

from boir.errors import BoirError

__all__ = ["Caught", "HelperGoneError", "HelperProcess", "serve"]

T = TypeVar("T")
#: A warning issued by the work: its text and its category.
Caught = tuple[str, type[Warning]]

#: prctl(2)'s option: the signal this process gets when the thread that started it ends.
_PR_SET_PDEATHSIG = 1
#: The helper's program, with ``PARENT_PID JOBS_FD RESULTS_FD`` after it; the first message
#: on the jobs' pipe is the parent's ``sys.path``.
_BOOTSTRAP = (
    "import signal; signal.signal(signal.SIGINT, signal.SIG_IGN); "
    "import sys; from multiprocessing.connection import Connection; "
    "jobs = Connection(int(sys.argv[2]), writable=False); sys.path[:] = jobs.recv(); "
    "from boir.helper import serve; "
    "serve(int(sys.argv[1]), jobs, Connection(int(sys.argv[3]), readable=False))"
)


class HelperGoneError(BoirError):
    """The helper process stopped (killed, crashed) or cannot start: the work was not done."""


class HelperProcess:
    """One helper process, started now, running the work given to :meth:`call`.

    On Linux it dies with the thread that made it: make it in a thread that lives as long
    as the helper is wanted. See the module's docstring.

    Raises
    ------
    HelperGoneError
        The process cannot be started.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()  # one call at a time
        jobs_r, jobs_w = os.pipe()
        results_r, results_w = os.pipe()
        argv = [sys.executable, "-P", "-c", _BOOTSTRAP, str(os.getpid()), str(jobs_r)]
        mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})  # inherited
        try:
            self._process = subprocess.Popen(
                [*argv, str(results_w)], stdin=subprocess.DEVNULL, pass_fds=(jobs_r, results_w)
            )
        except OSError as err:
            os.close(jobs_w)
            os.close(results_r)
            raise HelperGoneError(f"the helper process cannot start: {err}") from err
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)
            os.close(jobs_r)
            os.close(results_w)
        self._jobs = Connection(jobs_w, readable=False)
        self._results = Connection(results_r, writable=False)
        with contextlib.suppress(OSError):  # it has died already: call() will say so
            self._jobs.send(sys.path)  # the pipe holds it: nothing is waited for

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
        self._process.kill()  # nothing if it has gone and been waited for

    def close(self) -> None:
        """Kill the helper (:meth:`kill`) and wait until it has gone; idempotent."""
        self.kill()
        self._process.wait()
        self._jobs.close()
        self._results.close()


# -- the helper's side -----------------------------------------------------------------------
def _die_with_parent(parent_pid: int) -> None:
    """Die when the parent does: Linux kills this process, elsewhere a thread watches."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        asked = int(libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)) == 0
    except (OSError, AttributeError):  # not Linux
        asked = False
    if not asked:
        threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True).start()
    if os.getppid() != parent_pid:  # the parent died before the kernel was asked
        os._exit(1)


def _watch_parent(parent_pid: int) -> None:
    while os.getppid() == parent_pid:
        time.sleep(0.5)
    os._exit(1)


def _sendable(thing: Any, fallback: Any) -> Any:
    """``thing`` if it survives pickling, else ``fallback``."""
    try:
        pickle.loads(pickle.dumps(thing))
    except Exception:  # a class defined in a function, a lambda in the arguments, ...
        return fallback
    return thing


def _run(job: bytes) -> tuple[bool, Any, list[Caught]]:
    """One job, run here: (True, value, warnings) or (False, the error, warnings)."""
    with warnings.catch_warnings(record=True) as issued:
        try:
            fn, args = pickle.loads(job)
            reply: tuple[bool, Any] = (True, fn(*args))
        except Exception as err:
            reply = (False, _sendable(err, BoirError(f"{type(err).__name__}: {err}")))
    caught = [(str(w.message), _sendable(w.category, UserWarning)) for w in issued]
    return (*reply, caught)


def serve(parent_pid: int, jobs: Connection, results: Connection) -> None:
    """The helper's loop: run each job it receives and send back what came of it.

    Leaves with :func:`os._exit` when ``jobs`` ends (the parent closed it or has gone): there
    is nothing to flush, and tearing the imports down would only cost time.
    """
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})  # ignored: pending ones drop
    _die_with_parent(parent_pid)
    try:
        while True:
            ok, payload, caught = _run(jobs.recv_bytes())
            try:
                results.send((ok, payload, caught))
            except (pickle.PicklingError, TypeError, AttributeError) as err:
                results.send((False, BoirError(f"the work's value cannot be sent: {err}"), []))
    except (EOFError, OSError):
        os._exit(0)
