"""Every docstring example in the package runs: the one place doctests are collected.

Each module of ``src/boir`` is a test case. A module that needs an optional dependency which is
not installed (an extra such as ``boir[plot]`` or ``boir[bag]``, or ROS) is skipped, naming it.
"""

from __future__ import annotations

import doctest
import importlib
import re
from pathlib import Path

import pytest

import boir

SRC = Path(boir.__file__).resolve().parent
#: Running ``python -m boir`` is not a module to import.
NOT_IMPORTABLE = {"boir.__main__"}
#: Optional dependencies (top-level names): a module that cannot import one of them is skipped.
OPTIONAL = {"matplotlib", "rosbags", "rospy", "rclpy", "rosgraph", "geometry_msgs", "nav_msgs"}
OPTIONAL |= {"std_msgs", "visualization_msgs", "builtin_interfaces"}
#: Modules whose docstrings must keep runnable examples.
HAS_EXAMPLES = {"boir.scoring.metrics", "boir.scoring.stats", "boir.report.tables"}


def _module_names() -> list[str]:
    names = []
    for path in sorted(SRC.rglob("*.py")):
        parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        name = ".".join(parts)
        if name not in NOT_IMPORTABLE:
            names.append(name)
    return names


def _source(name: str) -> str:
    module_path = SRC.parent.joinpath(*name.split("."))
    path = module_path / "__init__.py" if module_path.is_dir() else module_path.with_suffix(".py")
    return path.read_text(encoding="utf-8")


@pytest.mark.parametrize("name", _module_names())
def test_docstring_examples_run(name: str) -> None:
    try:
        module = importlib.import_module(name)
    except ModuleNotFoundError as err:
        if (err.name or "").partition(".")[0] not in OPTIONAL:
            raise
        pytest.skip(f"{name} needs {err.name}, which is not installed")
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} docstring example(s) failed in {name}"
    if name in HAS_EXAMPLES or ">>> " in _source(name):
        # The examples written in the module were found and run, not silently passed over.
        assert result.attempted > 0, f"doctest found none of the examples in {name}"


def test_docstrings_cite_sections_of_docs_methods_that_exist() -> None:
    methods_md = SRC.parents[1] / "docs" / "methods.md"
    if not methods_md.exists():
        pytest.skip("docs/methods.md is not beside the installed package")
    sections = set(re.findall(r"^#+ (\d+(?:\.\d+)*)\.? ", methods_md.read_text("utf-8"), re.M))
    assert {"1", "4.2", "8"} <= sections
    cited = 0
    for path in sorted(SRC.rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        # METHODS.md and maps/README.md are not in the repository: cite docs/methods.md.
        assert "METHODS.md" not in text, path
        assert "maps/README.md" not in text, path
        for ref in re.findall(r"docs/methods\.md §(\d+(?:\.\d+)*)", text):
            assert ref in sections, f"{path} cites docs/methods.md §{ref}, which does not exist"
            cited += 1
    assert cited > 0
