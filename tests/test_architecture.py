"""The architecture, enforced: imports point down only; ``import boir`` stays light."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

import boir

SRC = Path(boir.__file__).resolve().parent

# Which boir modules each layer may import (prefix match on dotted names). The layers, bottom up:
# plain data (errors, trial); the numeric core (filters, then scoring and fitting over it);
# geometry beside the core; the stream over both; the adapters at the edges; the CLI on top.
DATA = ["boir.errors", "boir.trial"]
FILTERS = [*DATA, "boir.filters"]
CORE = [*FILTERS, "boir.scoring"]
GEOMETRY = [*DATA, "boir.geometry"]
ALLOWED: dict[str, list[str]] = {
    "boir.errors": [],
    "boir.trial": ["boir.errors"],
    "boir.filters": FILTERS,
    # Within the filters: models and the Bayes step know no method; the registry knows all.
    "boir.filters.models": DATA,
    "boir.filters.bayes": DATA,
    "boir.filters.params": ["boir.errors"],
    "boir.filters.recognizers": [
        *DATA,
        "boir.filters.models",
        "boir.filters.bayes",
        "boir.filters.params",
        "boir.filters.recognizers",
    ],
    "boir.scoring": CORE,
    "boir.scoring.metrics": DATA,
    "boir.fitting": [*CORE, "boir.fitting"],
    "boir.geometry": GEOMETRY,
    "boir.geometry.grid": DATA,
    "boir.stream": [*GEOMETRY, *FILTERS],
    # Adapters list the layers below them and their own package; imports between adapters are
    # allowed only along ADAPTER_EDGES.
    "boir.io": [*CORE, *GEOMETRY, "boir.io"],
    "boir.sim": [*GEOMETRY, "boir.sim"],
    "boir.report": [*CORE, "boir.geometry.grid", "boir.report"],
    "boir.ros": [*CORE, *GEOMETRY, "boir.stream", "boir.ros"],
    "boir.cli": ["boir"],
    "boir.__main__": ["boir.cli"],
    "boir": [],  # the package's __init__ is checked separately
}
# The adapters, at the edges; they import each other only along ADAPTER_EDGES.
ADAPTERS = ("boir.io", "boir.report", "boir.cli", "boir.sim", "boir.ros")
# (importing module or package, imported module or package): every edge between two adapters.
# boir.ros.messages and boir.ros.limits import no adapter, so the bag reader may share them
# with the live nodes without an import cycle (test_no_import_cycles).
ADAPTER_EDGES: tuple[tuple[str, str], ...] = (
    ("boir.io.bags", "boir.ros.messages"),  # the message table and duck-typed parsing
    ("boir.io.bags", "boir.ros.limits"),  # sampling rate and click radius limits
    ("boir.ros.config", "boir.io.goals"),  # the goals parameter is a goal file or list
    ("boir.ros.node", "boir.io.goals"),  # a goal set received on ~goals
    ("boir.ros.config", "boir.io.yamlfile"),  # ROS 2 --params-file, with the YAML limits
    ("boir.ros.fieldsolver", "boir.io.fieldcache"),  # the solver process hands over fields
    ("boir.ros.config", "boir.io.paramsfile"),  # the params_file parameter
    ("boir.ros.ros1", "boir.io.mapfile"),  # the map_file parameter
    ("boir.ros.ros2", "boir.io.mapfile"),
    ("boir.sim.arenas", "boir.io.goals"),  # the packaged arenas are map + goal files
    ("boir.sim.arenas", "boir.io.mapfile"),
    ("boir.sim.arenas", "boir.io.yamlfile"),  # start files
    ("boir.cli", "boir.io"),
    ("boir.cli", "boir.report"),
    ("boir.cli", "boir.sim"),
)
# Numeric core modules must not touch files, print or import heavy/optional libraries.
PURE = [
    "boir.filters.models",
    "boir.filters.bayes",
    "boir.filters.params",
    "boir.filters.methods",
    "boir.scoring.metrics",
    "boir.scoring.stats",
    "boir.scoring.evaluation",
    "boir.fitting.batch",
    "boir.fitting.space",
    "boir.fitting.objective",
    "boir.fitting.plan",
    "boir.fitting.cv",
    "boir.fitting.sweep",
    "boir.geometry.grid",
    "boir.geometry.fields",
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


def _within(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


def _rule_for(module: str) -> list[str]:
    best = max((key for key in ALLOWED if _within(module, key)), key=len)
    return ALLOWED[best] + [dst for src, dst in ADAPTER_EDGES if _within(module, src)]


def _adapter_of(module: str) -> str | None:
    return next((a for a in ADAPTERS if _within(module, a)), None)


def _cross_adapter_imports() -> list[tuple[str, str]]:
    out = []
    for module, path in _modules():
        source = _adapter_of(module)
        if source is None:
            continue
        for name in sorted(_boir_imports(path, module)):
            target = _adapter_of(name)
            if target is not None and target != source:
                out.append((module, name))
    return out


def test_adapters_import_each_other_only_along_declared_edges() -> None:
    for module, name in _cross_adapter_imports():
        assert any(_within(module, src) and _within(name, dst) for src, dst in ADAPTER_EDGES), (
            f"{module} imports {name}: not a declared edge between adapters (ADAPTER_EDGES)"
        )


def test_every_declared_adapter_edge_is_used() -> None:
    # The declarations describe the code as it is: a stale edge is as wrong as a missing one.
    used = _cross_adapter_imports()
    for src, dst in ADAPTER_EDGES:
        assert any(_within(m, src) and _within(n, dst) for m, n in used), (src, dst)


def test_no_import_cycles() -> None:
    # Between modules (the package ``boir`` itself re-exports, so it is left out).
    graph: dict[str, set[str]] = {module: set() for module, _ in _modules()}
    for module, path in _modules():
        package = module if path.name == "__init__.py" else module.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join([*parts, node.module] if node.module else parts)
                # "from boir.cli import bags" imports the module boir.cli.bags
                targets = [
                    f"{base}.{a.name}" if f"{base}.{a.name}" in graph else base for a in node.names
                ]
            else:
                continue
            graph[module] |= {t for t in targets if t in graph and t not in (module, "boir")}
    state: dict[str, int] = {}  # 1 on the path, 2 done

    def visit(node: str, trail: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                cycle = trail[trail.index(nxt) :] if nxt in trail else trail
                raise AssertionError(f"import cycle: {' -> '.join([*cycle, nxt])}")
            if nxt not in state:
                visit(nxt, [*trail, nxt])
        state[node] = 2

    for module in sorted(graph):
        if module not in state and module != "boir":
            visit(module, [module])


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


# What counts as file I/O or printing in a core module.
_IO_NAMES = {"open", "print", "input"}
_IO_METHODS = {"read_text", "read_bytes", "write_text", "write_bytes", "open", "tofile"}
_NUMPY_IO = {
    "save",
    "savez",
    "savez_compressed",
    "load",
    "loadtxt",
    "savetxt",
    "genfromtxt",
    "fromfile",
}
_IO_MODULES = ("pathlib", "shutil", "tempfile", "io", "pickle", "sqlite3", "csv", "yaml", "json")


def _core_modules() -> list[tuple[str, Path]]:
    return [
        (m, p)
        for m, p in _modules()
        if m != "boir" and _adapter_of(m) is None and m != "boir.__main__"
    ]


def _io_in(tree: ast.AST) -> list[str]:
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            func = node.func
            if isinstance(func, ast.Name) and func.id in _IO_NAMES:
                found.append(f"calls {func.id}()")
            elif isinstance(func, ast.Attribute):
                owner = func.value.id if isinstance(func.value, ast.Name) else ""
                if owner in ("np", "numpy") and func.attr in _NUMPY_IO:
                    found.append(f"calls {owner}.{func.attr}()")
                elif func.attr in _IO_METHODS:
                    found.append(f"calls .{func.attr}()")
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names = (
                [a.name for a in node.names]
                if isinstance(node, ast.Import)
                else [node.module or ""]
            )
            found += [f"imports {n}" for n in names if n.split(".")[0] in _IO_MODULES]
    return found


@pytest.mark.parametrize(("module", "path"), _core_modules(), ids=lambda v: str(v))
def test_core_modules_do_no_io(module: str, path: Path) -> None:
    # Everything below the adapters: plain data, the numeric core, geometry and the stream.
    found = _io_in(ast.parse(path.read_text(encoding="utf-8")))
    assert not found, f"{module} does I/O: {', '.join(found)}; move it to an adapter (boir.io)"


def test_io_check_finds_io() -> None:
    code = "\n".join(
        [
            "import numpy as np",
            "from pathlib import Path",
            "np.save('x', 1)",
            "Path('a').write_text('b')",
            "print(1)",
        ]
    )
    assert sorted(_io_in(ast.parse(code))) == [
        "calls .write_text()",
        "calls np.save()",
        "calls print()",
        "imports pathlib",
    ]
    assert {m for m, _ in _core_modules()} >= {
        "boir.geometry.fields",
        "boir.geometry.grid",
        "boir.stream",
    }


def test_import_boir_stays_light() -> None:
    code = (
        "import sys, boir; heavy = [m for m in ('matplotlib', 'rosbags', 'rospy', 'rclpy', "
        "'tqdm', 'numba', 'llvmlite', 'boir.cli') if m in sys.modules]; print(','.join(heavy))"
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


def test_public_names_are_imported_on_first_use() -> None:
    # boir/__init__.py names each public name's module twice: for type checkers (an import
    # under TYPE_CHECKING) and for the lazy lookup (_HOMES); they must agree.
    tree = ast.parse((SRC / "__init__.py").read_text(encoding="utf-8"))
    typed: dict[str, str] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and getattr(node.test, "id", "") == "TYPE_CHECKING":
            for stmt in node.body:
                assert isinstance(stmt, ast.ImportFrom)
                assert stmt.module
                typed.update({a.name: stmt.module for a in stmt.names})
    assert typed == boir._HOMES
    assert set(typed) == set(boir.__all__) - {"__version__"}
    alone = "import sys, boir; "
    used = "import sys, boir; assert boir.OccupancyGrid and boir.evaluate; "
    for code, heavy in (
        (alone, ("numpy", "scipy", "matplotlib")),
        (used, ("scipy.sparse", "skfmm")),
    ):
        loaded = f"print(','.join(m for m in {heavy!r} if m in sys.modules))"
        result = subprocess.run(
            [sys.executable, "-c", code + loaded], capture_output=True, text=True, check=True
        )
        # `import boir` loads nothing heavy, nor do the grid and the evaluation the field solver
        assert result.stdout.strip() == "", code
