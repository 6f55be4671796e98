"""A reader that goes away (``boir methods | head -1``) ends boir quietly."""

from __future__ import annotations

import os
import subprocess
import sys


def test_a_closed_stdout_ends_the_command_without_a_traceback() -> None:
    # The pipe's reader is gone before boir writes anything, so its first write to stdout
    # fails with EPIPE whatever the machine's load (a reader that stops after one line can
    # lose the race with a command whose output fits the pipe's buffer).
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        result = subprocess.run(
            [sys.executable, "-m", "boir", "methods"],
            stdout=write_end,
            stderr=subprocess.PIPE,
            text=True,
            timeout=300,  # a hang guard only
        )
    finally:
        os.close(write_end)
    assert "Traceback" not in result.stderr
    assert result.stderr == ""
    assert result.returncode == 141
