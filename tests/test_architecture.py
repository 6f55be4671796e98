"""The architecture, enforced: imports point down only; ``import boir`` stays light."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

import boir

SRC = Path(boir.__file__).resolve().parent

# Which boir modules each layer may import (prefix match on dotted names).
CORE = [
    "boir.errors",
    "boir.trial",
    "boir.models",
    "boir.bayes",
    "boir.recognizers",
    "boir.metrics",
    "boir.stats",
]
GEOMETRY = ["boir.errors", "boir.trial", "boir.grid", "boir.fields", "boir.observe"]
ALLOWED: dict[str, list[str]] = {
    "boir.errors": [],
    "boir.trial": ["boir.errors"],
    "boir.models": ["boir.errors", "boir.trial"],
    "boir.bayes": ["boir.errors", "boir.trial"],
    "boir.recognizers": ["boir.errors", "boir.trial", "boir.models", "boir.bayes"],
    "boir.metrics": ["boir.errors", "boir.trial"],
    "boir.stats": ["boir.errors", "boir.trial", "boir.metrics"],
    "boir.evaluation": CORE,
    "boir.batch": ["boir.errors", "boir.trial"],
    "boir.fit": [*CORE, "boir.batch"],
    "boir.dist": [*CORE, "boir.batch", "boir.fit"],
    "boir.grid": ["boir.errors", "boir.trial"],
    "boir.fields": ["boir.errors", "boir.trial", "boir.grid"],
    "boir.observe": GEOMETRY,
    "boir.stream": [*GEOMETRY, "boir.models", "boir.bayes", "boir.recognizers"],
    "boir.io": [
        "boir.errors",
        "boir.trial",
        "boir.grid",
        "boir.fields",
        "boir.observe",
        "boir.io",
        "boir.metrics",
        "boir.stats",
    ],
    "boir.sim": [*GEOMETRY, "boir.io", "boir.sim"],
    "boir.report": [
        "boir.errors",
        "boir.trial",
        "boir.metrics",
        "boir.stats",
        "boir.grid",
        "boir.io",
        "boir.report",
    ],
    "boir.ros": [*CORE, *GEOMETRY, "boir.stream", "boir.io", "boir.ros"],
    "boir.cli": ["boir"],
    "boir.__main__": ["boir.cli"],
    "boir": [],  # the package's __init__ is checked separately
}
# Numeric core modules must not touch files, print or import heavy/optional libraries.
PURE = [
    "boir.models",
    "boir.bayes",
    "boir.recognizers",
    "boir.metrics",
    "boir.stats",
    "boir.evaluation",
    "boir.batch",
    "boir.fit",
    "boir.grid",
    "boir.fields",
]


def _modules() -> list[tuple[str, Path]]:
    out = []
    for path in sorted(SRC.rglob("*.py")):
        parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out.append((".".join(parts), path))
    return out


def _boir_imports(path: Path, module: str) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                names.add(".".join([*base, node.module] if node.module else base))
            elif node.module:
                names.add(node.module)
    return {n for n in names if n == "boir" or n.startswith("boir.")}


def _rule_for(module: str) -> list[str]:
    best = max((key for key in ALLOWED if module == key or module.startswith(key + ".")), key=len)
    return ALLOWED[best]


@pytest.mark.parametrize(("module", "path"), _modules(), ids=lambda v: str(v))
def test_imports_point_down(module: str, path: Path) -> None:
    if module == "boir":
        return
    allowed = _rule_for(module)
    for name in _boir_imports(path, module):
        if name == module:
            continue
        ok = any(name == a or name.startswith(a + ".") for a in allowed)
        assert ok, f"{module} imports {name}; allowed: {allowed}"


def test_nothing_imports_the_cli() -> None:
    for module, path in _modules():
        if module.startswith("boir.cli") or module == "boir.__main__":
            continue
        assert not any(n.startswith("boir.cli") for n in _boir_imports(path, module)), module


@pytest.mark.parametrize("module", PURE)
def test_numeric_core_does_no_io(module: str) -> None:
    path = SRC.parent / (module.replace(".", "/") + ".py")
    if not path.exists():
        pytest.skip(f"{module} not present")
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
            assert node.func.id not in ("print", "open", "input"), f"{module} calls {node.func.id}"
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            names = (
                [a.name for a in node.names]
                if isinstance(node, ast.Import)
                else [node.module or ""]
            )
            for name in names:
                assert not name.startswith(("matplotlib", "rosbags", "rospy", "rclpy", "tqdm")), (
                    f"{module} imports {name}"
                )


def test_import_boir_stays_light() -> None:
    code = (
        "import sys, boir; heavy = [m for m in ('matplotlib', 'rosbags', 'rospy', 'rclpy', "
        "'tqdm', 'boir.cli') if m in sys.modules]; print(','.join(heavy))"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == ""


def test_public_api_is_complete() -> None:
    for name in boir.__all__:
        assert hasattr(boir, name), name
    assert len(set(boir.__all__)) == len(boir.__all__)
    for required in (
        "BoirError",
        "BOIR",
        "make_recognizer",
        "Trial",
        "evaluate",
        "read_recordings",
        "StreamingRecognizer",
    ):
        assert required in boir.__all__
