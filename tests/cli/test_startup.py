"""``boir --help`` and ``boir --version`` load no numerics: neither numpy nor scipy."""

from __future__ import annotations

import subprocess
import sys

import pytest

_PROBE = """
import sys
from boir.cli.main import main
try:
    main({argv!r})
except SystemExit as exit:
    code = exit.code
print("exit", code, "loaded", sorted(m for m in ("numpy", "scipy") if m in sys.modules))
"""


@pytest.mark.parametrize("argv", [["--help"], ["--version"], ["-h"]])
def test_help_and_version_import_neither_numpy_nor_scipy(argv: list[str]) -> None:
    result = subprocess.run(
        [sys.executable, "-c", _PROBE.format(argv=argv)],
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    assert result.stdout.splitlines()[-1] == "exit 0 loaded []", result.stdout
    if argv != ["--version"]:
        assert "completion" in result.stdout  # every command is listed nonetheless


def test_a_command_still_loads_what_it_needs() -> None:
    # The probe sees numpy once a command's options are built: the test above can fail.
    result = subprocess.run(
        [sys.executable, "-c", _PROBE.format(argv=["methods", "--help"])],
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    assert result.stdout.splitlines()[-1].startswith("exit 0 loaded ['numpy'"), result.stdout
