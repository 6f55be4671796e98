"""Every docstring example in the package runs (the ROS bindings need ROS and are excluded)."""

from __future__ import annotations

import doctest
import importlib
from pathlib import Path

import pytest

import boir

SRC = Path(boir.__file__).resolve().parent
EXCLUDED = {"boir.ros.ros1", "boir.ros.ros2", "boir.__main__"}


def _module_names() -> list[str]:
    names = []
    for path in sorted(SRC.rglob("*.py")):
        parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        name = ".".join(parts)
        if name not in EXCLUDED:
            names.append(name)
    return names


@pytest.mark.parametrize("name", _module_names())
def test_docstring_examples_run(name: str) -> None:
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} docstring example(s) failed in {name}"
