"""The helper process (boir.helper): work runs there, its errors and warnings come back here,
it is stopped at once, ignores Ctrl-C and never outlives its parent."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import threading
import time
import warnings
from collections.abc import Iterator
from pathlib import Path

import pytest

from boir.errors import BoirError, ParameterError
from boir.geometry.grid import costmap_named
from boir.helper import HelperGoneError, HelperProcess

pytestmark = [
    pytest.mark.skipif(os.name != "posix", reason="the helper process is POSIX only"),
    pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc"),
]


@pytest.fixture
def helper() -> Iterator[HelperProcess]:
    made = HelperProcess()
    try:
        yield made
    finally:
        made.close()


def _raise_a_local_error() -> None:
    class LocalError(Exception):  # defined here: it cannot be pickled
        pass

    raise LocalError("only here")


def _gone(pid: int) -> bool:
    """Whether process ``pid`` has exited (or is a zombie), waiting up to a minute for it."""
    for _ in range(600):  # a hang guard only
        try:
            stat = Path(f"/proc/{pid}/stat").read_text(encoding="ascii")
        except FileNotFoundError:
            return True
        if stat.rsplit(")", 1)[1].split()[0] == "Z":
            return True
        time.sleep(0.1)
    return False


def _parent(script: str) -> subprocess.Popen[str]:
    """A Python process running ``script`` in its own process group, stdout and stderr piped."""
    return subprocess.Popen(
        [sys.executable, "-c", script],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        process_group=0,
    )


def test_work_runs_in_the_helper_and_its_value_and_warnings_come_back(
    helper: HelperProcess,
) -> None:
    assert helper.call(os.getpid) == (helper.pid, [])
    assert helper.pid != os.getpid()
    assert helper.call(math.hypot, 3.0, 4.0) == (5.0, [])
    value, caught = helper.call(warnings.warn, "careful", RuntimeWarning)
    assert (value, caught) == (None, [("careful", RuntimeWarning)])


def test_an_error_of_the_work_is_raised_here_as_its_class(helper: HelperProcess) -> None:
    with pytest.raises(ParameterError, match="nope"):
        helper.call(costmap_named, "nope")
    assert helper.call(math.sqrt, 9.0) == (3.0, [])  # and it goes on working


def test_an_error_that_cannot_be_sent_comes_as_a_boir_error_naming_it(
    helper: HelperProcess,
) -> None:
    with pytest.raises(BoirError, match="LocalError: only here"):
        helper.call(_raise_a_local_error)


def test_kill_stops_a_call_in_progress(helper: HelperProcess) -> None:
    outcome: list[BaseException] = []

    def wait_for_a_long_sleep() -> None:
        try:
            helper.call(time.sleep, 600.0)
        except BaseException as err:
            outcome.append(err)

    waiting = threading.Thread(target=wait_for_a_long_sleep)
    waiting.start()
    helper.kill()
    waiting.join(60)  # a hang guard only
    assert not waiting.is_alive()
    assert len(outcome) == 1
    assert isinstance(outcome[0], HelperGoneError)
    helper.close()
    assert helper.returncode == -signal.SIGKILL  # killed, not left to finish
    with pytest.raises(HelperGoneError):
        helper.call(math.sqrt, 4.0)


def test_a_helper_that_crashes_is_gone(helper: HelperProcess) -> None:
    with pytest.raises(HelperGoneError, match=str(helper.pid)):
        helper.call(os._exit, 3)
    helper.close()
    assert helper.returncode in (3, -signal.SIGKILL)  # it exited, or was killed meanwhile


def test_the_helper_ignores_ctrl_c(helper: HelperProcess) -> None:
    assert helper.call(math.sqrt, 1.0) == (1.0, [])  # started
    os.kill(helper.pid, signal.SIGINT)
    assert helper.call(math.sqrt, 4.0) == (2.0, [])
    assert helper.returncode is None


def test_ctrl_c_stops_the_parent_with_no_traceback_from_the_helper() -> None:
    script = (
        "import time\n"
        "from boir.helper import HelperProcess\n"
        "helper = HelperProcess()\n"
        "try:\n"
        "    print(helper.pid, flush=True)\n"
        "    helper.call(time.sleep, 600.0)\n"
        "except KeyboardInterrupt:\n"
        "    helper.close()\n"
        "    print('interrupted', helper.returncode, flush=True)\n"
    )
    with _parent(script) as parent:
        assert parent.stdout is not None
        pid = int(parent.stdout.readline())
        os.killpg(parent.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole group
        out, err = parent.communicate(timeout=60)  # a hang guard only
    assert parent.returncode == 0, err
    assert out.split() == ["interrupted", str(-signal.SIGKILL)]
    assert err == ""  # no traceback, from either process
    assert _gone(pid)


@pytest.mark.parametrize("busy", [False, True], ids=["idle", "working"])
def test_the_helper_dies_with_its_parent_killed(busy: bool) -> None:
    script = (
        "import time\n"
        "from boir.helper import HelperProcess\n"
        "helper = HelperProcess()\n"
        "print(helper.pid, flush=True)\n"
        + ("helper.call(time.sleep, 600.0)\n" if busy else "time.sleep(600.0)\n")
    )
    with _parent(script) as parent:
        assert parent.stdout is not None
        pid = int(parent.stdout.readline())
        parent.kill()
        parent.communicate(timeout=60)
    assert _gone(pid), f"helper {pid} outlived its parent"


def test_where_the_kernel_cannot_be_asked_the_helper_watches_its_parent() -> None:
    # The fallback of platforms without prctl, run alone: a process that watches its parent.
    watcher = "import sys; from boir.helper import _watch_parent; _watch_parent(int(sys.argv[1]))"
    script = (
        "import os, subprocess, sys, time\n"
        f"child = subprocess.Popen([sys.executable, '-c', {watcher!r}, str(os.getpid())])\n"
        "print(child.pid, flush=True)\n"
        "time.sleep(600.0)\n"
    )
    with _parent(script) as parent:
        assert parent.stdout is not None
        pid = int(parent.stdout.readline())
        parent.kill()
        parent.communicate(timeout=60)  # a hang guard: the watcher holds these pipes too
    assert _gone(pid), f"watcher {pid} outlived its parent"
