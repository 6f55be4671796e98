"""A reader that stops early (``boir methods | head -1``) ends boir quietly."""

from __future__ import annotations

import subprocess
import sys


def test_a_closed_stdout_ends_the_command_without_a_traceback() -> None:
    # The pipe's reader closes after the first line; boir's later writes hit a closed pipe.
    with subprocess.Popen(
        [sys.executable, "-m", "boir", "methods"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    ) as proc:
        assert proc.stdout is not None
        assert proc.stderr is not None
        first = proc.stdout.readline()
        proc.stdout.close()
        stderr = proc.stderr.read().decode()
        code = proc.wait(timeout=300)
    assert first.strip() == b"BOIR"
    assert "Traceback" not in stderr
    assert stderr == ""
    assert code == 141
