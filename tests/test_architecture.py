"""The architecture, enforced: imports point down only; the core keeps to arrays; the tree's shape.

Every check is a function of a source root (``src/boir`` or a copy of it), so that
:func:`test_each_violation_fails_the_checks_on_a_copy` can apply the violations it must catch to
a copy of the tree and see each one found.
"""

from __future__ import annotations

import ast
import functools
import importlib
import re
import shutil
import subprocess
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

import boir

SRC = Path(boir.__file__).resolve().parent
REPO = Path(__file__).resolve().parents[1]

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
    "boir.io": [
        *FILTERS,
        "boir.scoring.metrics",
        "boir.scoring.stats",
        *GEOMETRY,
        "boir.io",
    ],
    "boir.sim": [*GEOMETRY, "boir.sim"],
    "boir.report": [*CORE, "boir.geometry.grid", "boir.report"],
    "boir.ros": [*CORE, *GEOMETRY, "boir.stream", "boir.ros"],
    "boir.helper": ["boir.errors"],
    "boir.cli": ["boir"],
    "boir.__main__": ["boir.cli"],
    "boir": [],  # the package's __init__ is checked separately
}
# The adapters, at the edges; they import each other only along ADAPTER_EDGES.
ADAPTERS = ("boir.io", "boir.report", "boir.cli", "boir.sim", "boir.ros", "boir.helper")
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
    ("boir.ros.node", "boir.helper"),  # the field solver runs in a helper process
    ("boir.report.pool", "boir.helper"),  # so do some of the report's figures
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

# Below the adapters (plain data, filters, scoring, fitting, geometry, the stream and the
# package's __init__) the code takes arrays and returns arrays: it does no file I/O and prints
# nothing, starts no process, imports nothing by a computed name and changes no process-wide
# state. The exemptions, each (module, what it uses: a dotted name or a prefix of one, or a
# ".method"), with the reason. Not an exemption but outside these checks: numba's on-disk cache
# of the compiled length sweep (boir.geometry.fields, ``njit(cache=True)``) is written by numba,
# a compiler cache like __pycache__, and falls back to compiling in memory where it cannot be.
CORE_EXEMPTIONS: dict[tuple[str, str], str] = {
    ("boir.fitting.cluster", "dask.distributed"): (
        "the Dask backend of boir fit and boir sweep: starting worker processes (or connecting "
        "to a scheduler) is what it is for, and it closes what it started when the run ends"
    ),
    ("boir.fitting.cluster", ".setLevel"): (
        "Dask logs its cluster's life at INFO; the backend holds the 'distributed' logger at "
        "WARNING while its cluster runs and restores the level in a finally block"
    ),
    ("boir", "importlib"): (
        "the package's lazy loader (PEP 562) imports each public name's module by name; "
        "test_public_names_are_imported_on_first_use checks that table against the typed imports"
    ),
}

# At most this many modules directly in src/boir/ besides __init__ and __main__: the rest of
# the tree is a package per layer.
MAX_TOP_MODULES = 8
MAX_MODULE_LINES = 900
# The field solver (one cost-aware eikonal solver: its scheme, the compiled sweep, the solver
# class and the goal fields it serves) is the one module longer than that.
LONG_MODULES = {"boir.geometry.fields"}


@dataclass(frozen=True)
class Module:
    """One module of a source tree: its dotted name, its syntax tree and what is derived from it."""

    name: str
    is_package: bool  # an __init__.py
    tree: ast.Module
    known: frozenset[str]  # every module of the tree (``from pkg import mod`` imports pkg.mod)
    lines: int

    @property
    def package(self) -> str:
        """The package relative imports start from."""
        return self.name if self.is_package else self.name.rpartition(".")[0]

    @functools.cached_property
    def aliases(self) -> dict[str, str]:
        return _aliases(self)

    @functools.cached_property
    def imports(self) -> list[tuple[str, int]]:
        return imports(self)

    @functools.cached_property
    def findings(self) -> list[Finding]:
        return core_findings_of(self)


@dataclass(frozen=True)
class Finding:
    """Something a core module does that only an adapter may do."""

    module: str
    line: int
    kind: str  # "file I/O", "process", "dynamic import", "global state" or "heavy import"
    subject: str  # the dotted name used, "builtins" for open/print..., or ".method"
    what: str

    def __str__(self) -> str:
        return f"{self.module}:{self.line}: {self.what} ({self.kind})"


def _within(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


@functools.lru_cache(maxsize=8)
def modules(root: Path) -> tuple[Module, ...]:
    """Every module under ``root`` (a package folder named ``boir``), parsed."""
    named = {}
    for path in sorted(root.rglob("*.py")):
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        named[".".join(parts)] = path
    known = frozenset(named)
    return tuple(
        _module(name, path.name == "__init__.py", path.read_text(encoding="utf-8"), known)
        for name, path in named.items()
    )


@functools.lru_cache(maxsize=1024)
def _module(name: str, is_package: bool, text: str, known: frozenset[str]) -> Module:
    # By content: the copies of the tree the self-tests make share the unchanged modules.
    return Module(name, is_package, ast.parse(text), known, len(text.splitlines()))


def _names(root: Path) -> frozenset[str]:
    return frozenset(m.name for m in modules(root))


def _from_base(module: Module, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    parts = module.package.split(".")
    base = parts[: len(parts) - node.level + 1]
    return ".".join([*base, node.module] if node.module else base)


_IMPORT_FUNCTIONS = ("importlib.import_module", "importlib.__import__", "__import__")


def _constant_import(module: Module, call: ast.Call, aliases: dict[str, str]) -> str | None:
    """The module a dynamic import call imports, if its name is a constant."""
    if _qualified(call.func, aliases) not in _IMPORT_FUNCTIONS or not call.args:
        return None
    arg = call.args[0]
    if not (isinstance(arg, ast.Constant) and isinstance(arg.value, str)):
        return None
    name = arg.value
    if name.startswith("."):  # import_module(".x", package="boir.y")
        package = next((k.value for k in call.keywords if k.arg == "package"), None)
        if not (isinstance(package, ast.Constant) and isinstance(package.value, str)):
            return None
        level = len(name) - len(name.lstrip("."))
        parts = package.value.split(".")
        name = ".".join([*parts[: len(parts) - level + 1], name.lstrip(".")]).rstrip(".")
    return name


def imports(module: Module) -> list[tuple[str, int]]:
    """Every module ``module`` imports, with its line: statements anywhere and dynamic imports
    (``importlib.import_module``, ``__import__``) of a constant name.

    ``from pkg import name`` imports ``pkg.name`` when that is a module of the tree.
    """
    aliases, known = module.aliases, module.known
    out: list[tuple[str, int]] = []
    for node in ast.walk(module.tree):
        if isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _from_base(module, node)
            out += [
                (f"{base}.{a.name}" if f"{base}.{a.name}" in known else base, node.lineno)
                for a in node.names
            ]
        elif isinstance(node, ast.Call):
            name = _constant_import(module, node, aliases)
            if name is not None:
                out.append((name, node.lineno))
    return out


def boir_imports(module: Module) -> set[str]:
    return {n for n, _ in module.imports if _within(n, "boir")}


def _rule_for(module: str) -> list[str]:
    best = max((key for key in ALLOWED if _within(module, key)), key=len)
    return ALLOWED[best] + [dst for src, dst in ADAPTER_EDGES if _within(module, src)]


def _adapter_of(module: str) -> str | None:
    return next((a for a in ADAPTERS if _within(module, a)), None)


# -- the layers ----------------------------------------------------------------------------------


def layer_violations_of(module: Module) -> list[str]:
    """The imports of ``module`` its layer does not allow (ALLOWED and ADAPTER_EDGES)."""
    if module.name == "boir":
        return []
    allowed = _rule_for(module.name)
    return [
        f"{module.name} imports {name}; allowed: {allowed}"
        for name in sorted(boir_imports(module))
        if name != module.name and not any(_within(name, a) for a in allowed)
    ]


def layer_violations(root: Path) -> list[str]:
    return [v for m in modules(root) for v in layer_violations_of(m)]


def cli_import_violations(root: Path) -> list[str]:
    """Modules other than the CLI and ``__main__`` that import the CLI."""
    return [
        f"{m.name} imports {name}: nothing but the CLI and __main__ imports the CLI"
        for m in modules(root)
        if not _within(m.name, "boir.cli") and m.name != "boir.__main__"
        for name in sorted(boir_imports(m))
        if _within(name, "boir.cli")
    ]


def _cross_adapter_imports(root: Path) -> list[tuple[str, str]]:
    out = []
    for module in modules(root):
        source = _adapter_of(module.name)
        if source is None:
            continue
        for name in sorted(boir_imports(module)):
            target = _adapter_of(name)
            if target is not None and target != source:
                out.append((module.name, name))
    return out


def adapter_edge_violations(root: Path) -> list[str]:
    """Imports between adapters along no declared edge, and declared edges no import uses."""
    used = _cross_adapter_imports(root)
    undeclared = [
        f"{m} imports {n}: not a declared edge between adapters (ADAPTER_EDGES)"
        for m, n in used
        if not any(_within(m, src) and _within(n, dst) for src, dst in ADAPTER_EDGES)
    ]
    # The declarations describe the code as it is: a stale edge is as wrong as a missing one.
    stale = [
        f"ADAPTER_EDGES declares {src} -> {dst}, which no import uses"
        for src, dst in ADAPTER_EDGES
        if not any(_within(m, src) and _within(n, dst) for m, n in used)
    ]
    return undeclared + stale


def cycle_violations(root: Path) -> list[str]:
    """An import cycle between modules (the package ``boir`` itself re-exports: left out)."""
    known = _names(root)
    graph = {
        m.name: {n for n, _ in m.imports if n in known and n not in (m.name, "boir")}
        for m in modules(root)
    }
    state: dict[str, int] = {}  # 1 on the path, 2 done
    found: list[str] = []

    def visit(node: str, trail: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                cycle = trail[trail.index(nxt) :] if nxt in trail else trail
                found.append(f"import cycle: {' -> '.join([*cycle, nxt])}")
            elif nxt not in state:
                visit(nxt, [*trail, nxt])
        state[node] = 2

    for name in sorted(graph):
        if name not in state and name != "boir":
            visit(name, [name])
    return found


# -- below the adapters: no I/O, no processes, no dynamic imports, no global state ---------------

# Modules whose import alone is refused below the adapters, by kind (the first dotted prefix).
_REFUSED_IMPORTS = {
    "file I/O": (
        *("pathlib", "shutil", "tempfile", "io", "pickle", "shelve", "dbm", "sqlite3", "csv"),
        *("yaml", "json", "glob", "fileinput", "zipfile", "tarfile", "gzip", "bz2", "lzma"),
        *("mmap", "socket", "urllib", "http", "scipy.io"),
    ),
    "process": (
        *("subprocess", "multiprocessing", "concurrent.futures.process", "pty"),
        *("dask.distributed", "distributed"),
    ),
    "global state": ("atexit", "signal", "faulthandler"),
    "dynamic import": ("runpy", "pkgutil"),
    # optional extras and heavy libraries: `import boir` stays light (test_import_boir_stays_light)
    "heavy import": ("matplotlib", "rosbags", "rospy", "rclpy", "tqdm"),
}
_BUILTINS = {
    "open": "file I/O",
    "print": "file I/O",
    "input": "file I/O",
    "breakpoint": "file I/O",
    "exec": "dynamic import",
    "eval": "dynamic import",
    "__import__": "dynamic import",
}
# What a core module may use of os: string operations on paths and facts about the machine.
_OS_PURE = {
    *("os.cpu_count", "os.fspath", "os.getpid", "os.sep", "os.linesep", "os.PathLike"),
    *("os.path.join", "os.path.basename", "os.path.dirname", "os.path.splitext"),
    *("os.path.split", "os.path.normpath", "os.path.sep", "os.environ.get", "os.getenv"),
}
_OS_PROCESS = (
    *("os.system", "os.popen", "os.fork", "os.forkpty", "os.exec", "os.spawn", "os.posix_spawn"),
    *("os.kill", "os.killpg", "os.wait", "os.waitpid", "os.abort", "os._exit"),
)
_OS_STATE = ("os.environ", "os.putenv", "os.unsetenv", "os.chdir", "os.umask", "os.nice")
_NUMPY_IO = {
    *("numpy.save", "numpy.savez", "numpy.savez_compressed", "numpy.load", "numpy.loadtxt"),
    *("numpy.savetxt", "numpy.genfromtxt", "numpy.fromfile", "numpy.memmap", "numpy.DataSource"),
    *("numpy.lib.npyio", "numpy.lib.format"),
}
_NUMPY_STATE = {
    *("numpy.seterr", "numpy.seterrcall", "numpy.setbufsize", "numpy.set_printoptions"),
    *("numpy.random.seed", "numpy.random.set_state"),
}
_WARNINGS_OK = {"warnings.warn", "warnings.warn_explicit", "warnings.catch_warnings"}
# Filters may change inside ``with warnings.catch_warnings():``, which restores them.
_WARNINGS_SCOPED = {"warnings.simplefilter", "warnings.filterwarnings", "warnings.resetwarnings"}
_LOGGING_OK = {
    *("logging.getLogger", "logging.Logger", "logging.LoggerAdapter", "logging.getLevelName"),
    *("logging.DEBUG", "logging.INFO", "logging.WARNING", "logging.WARN", "logging.ERROR"),
    *("logging.CRITICAL", "logging.NOTSET"),
}
_SYS_OK = {
    *("sys.maxsize", "sys.float_info", "sys.int_info", "sys.hash_info", "sys.version_info"),
    *("sys.platform", "sys.byteorder", "sys.getsizeof"),
}
_OTHER_STATE = ("locale.setlocale", "gc.disable", "gc.set_threshold", "threading.excepthook")
# Methods and attributes that reconfigure a logger (or handler), whatever the object's name.
_LOGGER_METHODS = {"setLevel", "addHandler", "removeHandler", "addFilter", "removeFilter"}
_LOGGER_ATTRIBUTES = {"propagate", "disabled"}
_IO_METHODS = {
    *("read_text", "read_bytes", "write_text", "write_bytes", "open", "tofile", "touch"),
    *("mkdir", "unlink", "rmdir", "symlink_to", "hardlink_to", "chmod"),
}


def _aliases(module: Module) -> dict[str, str]:
    """Local name → the dotted name it was imported as (``keep`` → ``numpy.save``)."""
    out: dict[str, str] = {}
    for node in ast.walk(module.tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.asname:
                    out[a.asname] = a.name
                else:
                    top = a.name.split(".")[0]
                    out[top] = top
        elif isinstance(node, ast.ImportFrom):
            base = _from_base(module, node)
            for a in node.names:
                if a.name != "*":
                    out[a.asname or a.name] = f"{base}.{a.name}"
    return out


def _qualified(node: ast.expr, aliases: dict[str, str]) -> str | None:
    """The dotted name an expression stands for (``np.save`` → ``numpy.save``), if it is one."""
    if isinstance(node, ast.Name):
        name = aliases.get(node.id, node.id if node.id in _BUILTINS else None)
    elif isinstance(node, ast.Attribute):
        base = _qualified(node.value, aliases)
        name = f"{base}.{node.attr}" if base is not None else None
    else:
        return None
    return name.removeprefix("builtins.") if name else None


def _kind_of(name: str, *, restored: bool) -> str | None:
    """What using the dotted ``name`` does, if it is refused below the adapters.

    ``restored``: inside ``with warnings.catch_warnings():``.
    """
    if name in _BUILTINS:
        return _BUILTINS[name]
    for kind, prefixes in _REFUSED_IMPORTS.items():
        if any(_within(name, p) for p in prefixes):
            return kind
    top = name.split(".")[0]
    if top == "os":
        if name in _OS_PURE:
            return None
        if any(name.startswith(p) for p in _OS_PROCESS):
            return "process"
        return "global state" if any(_within(name, p) for p in _OS_STATE) else "file I/O"
    if any(_within(name, p) for p in _NUMPY_IO):
        return "file I/O"
    if name in _NUMPY_STATE:
        return "global state"
    if top == "importlib":  # import_module of a constant name is an import (see imports())
        return "dynamic import"
    if top == "sys":
        if name in _SYS_OK:
            return None
        if _within(name, "sys.modules"):
            return "dynamic import"
        return "file I/O" if name.split(".")[1] in ("stdout", "stderr", "stdin") else "global state"
    if top == "concurrent" and _within(name, "concurrent.futures.ProcessPoolExecutor"):
        return "process"
    if top == "warnings":
        ok = name in _WARNINGS_OK or (restored and name in _WARNINGS_SCOPED)
        return None if ok else "global state"
    if top == "logging":
        return None if name in _LOGGING_OK else "global state"
    if any(_within(name, p) for p in _OTHER_STATE):
        return "global state"
    return None


def _walk_scoped(
    node: ast.AST, aliases: dict[str, str], restored: bool = False
) -> Iterator[tuple[ast.AST, bool]]:
    """Every node under ``node``, with whether it is inside ``with warnings.catch_warnings()``."""
    yield node, restored
    if isinstance(node, (ast.With, ast.AsyncWith)):
        inner = restored or any(
            isinstance(item.context_expr, ast.Call)
            and _qualified(item.context_expr.func, aliases) == "warnings.catch_warnings"
            for item in node.items
        )
        for item in node.items:
            yield from _walk_scoped(item, aliases, restored)
        for stmt in node.body:
            yield from _walk_scoped(stmt, aliases, inner)
        return
    for child in ast.iter_child_nodes(node):
        yield from _walk_scoped(child, aliases, restored)


def core_findings_of(module: Module) -> list[Finding]:
    """Everything ``module`` does that only an adapter may do (exemptions not applied)."""
    aliases = module.aliases
    found: list[Finding] = []

    def add(node: ast.AST, kind: str, subject: str, what: str) -> None:
        found.append(Finding(module.name, getattr(node, "lineno", 0), kind, subject, what))

    for name, line in module.imports:
        for kind, prefixes in _REFUSED_IMPORTS.items():
            if any(_within(name, p) for p in prefixes):
                found.append(Finding(module.name, line, kind, name, f"imports {name}"))
    inner: set[int] = set()  # nodes that are part of a longer dotted name
    constant_imports: set[int] = set()  # import_module("constant"): checked as an import above
    for node in ast.walk(module.tree):
        if isinstance(node, ast.Attribute):
            inner.add(id(node.value))
        if isinstance(node, ast.Call) and _constant_import(module, node, aliases) is not None:
            constant_imports.add(id(node.func))
    for node, restored in _walk_scoped(module.tree, aliases):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
            attr = node.func.attr
            if attr in _IO_METHODS and _qualified(node.func, aliases) is None:
                add(node, "file I/O", f".{attr}", f"calls .{attr}()")
            elif attr in _LOGGER_METHODS:
                add(node, "global state", f".{attr}", f"calls .{attr}()")
        elif (
            isinstance(node, ast.Attribute)
            and isinstance(node.ctx, (ast.Store, ast.Del))
            and node.attr in _LOGGER_ATTRIBUTES
        ):
            add(node, "global state", f".{node.attr}", f"sets .{node.attr}")
        if not isinstance(node, (ast.Name, ast.Attribute)) or id(node) in inner:
            continue
        if id(node) in constant_imports:
            continue
        used = _qualified(node, aliases)
        if used is None:
            continue
        effect = _kind_of(used, restored=restored)
        if effect is None:
            continue
        if used in _IMPORT_FUNCTIONS:
            what = f"uses {used} (a dynamic import whose name is not a constant)"
        else:
            what = f"uses {used}"
        add(node, effect, used, what)
    return found


def _core_modules(root: Path) -> list[Module]:
    """Everything below the adapters: plain data, the numeric core, geometry, the stream, and
    the package's ``__init__`` (``__main__`` is the CLI's entry point, one of the adapters)."""
    return [m for m in modules(root) if _adapter_of(m.name) is None and m.name != "boir.__main__"]


def _exempts(exemption: tuple[str, str], finding: Finding) -> bool:
    module, used = exemption
    return finding.module == module and _within(finding.subject, used)


def _exempt(finding: Finding) -> bool:
    return any(_exempts(e, finding) for e in CORE_EXEMPTIONS)


def _core_findings(root: Path) -> list[Finding]:
    return [f for m in _core_modules(root) for f in m.findings]


def stale_exemptions(root: Path) -> list[str]:
    """Exemptions that nothing uses: the table describes the code as it is."""
    found = _core_findings(root)
    return [
        f"CORE_EXEMPTIONS exempts {used} in {module}, which does not use it"
        for module, used in CORE_EXEMPTIONS
        if not any(_exempts((module, used), f) for f in found)
    ]


def core_violations(root: Path) -> list[str]:
    """What the modules below the adapters do that only an adapter may (exemptions applied),
    and exemptions nothing uses."""
    return [str(f) for f in _core_findings(root) if not _exempt(f)] + stale_exemptions(root)


# -- the tree's shape ----------------------------------------------------------------------------


def structure_violations(root: Path) -> list[str]:
    """Too many modules directly in the package, too long a module, or a subpackage whose
    ``__init__`` does not open with an index naming each of its modules."""
    out = []
    top = [p.stem for p in sorted(root.glob("*.py")) if p.stem not in ("__init__", "__main__")]
    if len(top) > MAX_TOP_MODULES:
        out.append(
            f"{len(top)} modules directly in {root.name}/ (at most {MAX_TOP_MODULES}): {top}"
        )
    for module in modules(root):
        if module.lines > MAX_MODULE_LINES and module.name not in LONG_MODULES:
            out.append(f"{module.name}: {module.lines} lines (at most {MAX_MODULE_LINES})")
    for init in sorted(root.rglob("__init__.py")):
        if init.parent == root:
            continue
        package = ".".join(init.parent.relative_to(root.parent).parts)
        index = ast.get_docstring(ast.parse(init.read_text(encoding="utf-8"))) or ""
        if not index:
            out.append(f"{package}: its __init__ opens with no docstring (an index of its modules)")
            continue
        members = sorted(
            [p.stem for p in init.parent.glob("*.py") if p.stem != "__init__"]
            + [p.parent.name for p in init.parent.glob("*/__init__.py")]
        )
        for name in members:
            named = re.search(rf"``{name}``|\b{re.escape(package)}\.{name}\b", index)
            if not named:
                out.append(
                    f"{package}: the index in its __init__ docstring does not name {name} "
                    f"(as ``{name}`` or {package}.{name})"
                )
    return out


def violations(root: Path) -> list[str]:
    """Every architecture check on the source tree at ``root``."""
    return [
        *layer_violations(root),
        *cli_import_violations(root),
        *adapter_edge_violations(root),
        *cycle_violations(root),
        *core_violations(root),
        *structure_violations(root),
    ]


# -- the checks on boir's own tree ---------------------------------------------------------------


@pytest.mark.parametrize("module", modules(SRC), ids=lambda m: m.name)
def test_imports_point_down(module: Module) -> None:
    assert layer_violations_of(module) == []


def test_nothing_imports_the_cli() -> None:
    assert cli_import_violations(SRC) == []


def test_adapters_import_each_other_only_along_declared_edges() -> None:
    assert adapter_edge_violations(SRC) == []


def test_no_import_cycles() -> None:
    assert cycle_violations(SRC) == []


@pytest.mark.parametrize("module", _core_modules(SRC), ids=lambda m: m.name)
def test_core_modules_do_no_io_start_no_process_and_change_no_global_state(module: Module) -> None:
    found = [str(f) for f in module.findings if not _exempt(f)]
    assert found == [], "only an adapter may do this (boir.io for files; the CLI for the rest)"


def test_every_core_exemption_is_used() -> None:
    assert stale_exemptions(SRC) == []


def test_the_tree_has_few_top_modules_short_modules_and_indexed_packages() -> None:
    assert structure_violations(SRC) == []


def test_the_core_is_every_layer_below_the_adapters() -> None:
    names = {m.name for m in _core_modules(SRC)}
    assert names >= {"boir", "boir.trial", "boir.geometry.fields", "boir.fitting.cluster"}
    assert names >= {"boir.stream", "boir.filters.models", "boir.scoring.evaluation"}
    assert not any(_adapter_of(n) for n in names)


# -- the checks catch what they must: rules one by one, then violations applied to a copy --------


def _findings(code: str, name: str = "boir.filters.models") -> list[str]:
    module = Module(name, False, ast.parse(code), frozenset({name}), code.count("\n") + 1)
    return [f.what for f in module.findings]


@pytest.mark.parametrize(
    ("code", "found"),
    [
        ("import os\nos.replace('a', 'b')", ["uses os.replace"]),
        ("import os.path\nos.path.exists('a')", ["uses os.path.exists"]),
        ("from os import makedirs as md\nmd('d')", ["uses os.makedirs"]),
        ("from os import remove\nremove('a')", ["uses os.remove"]),
        ("import os\nos.open('a', 0)", ["uses os.open"]),
        ("import os\nos.environ['X'] = '1'", ["uses os.environ"]),
        ("import os\nos.system('true')", ["uses os.system"]),
        ("from numpy import save as keep\nkeep('x', 1)", ["uses numpy.save"]),
        ("import numpy as np\nnp.load('x')", ["uses numpy.load"]),
        ("import numpy as np\nnp.seterr(all='ignore')", ["uses numpy.seterr"]),
        ("from pathlib import Path", ["imports pathlib"]),
        ("p.write_text('b')", ["calls .write_text()"]),
        ("print(1)", ["uses print"]),
        ("import sys\nsys.stdout.write('x')", ["uses sys.stdout.write"]),
        ("import subprocess", ["imports subprocess"]),
        (
            "from concurrent.futures import ProcessPoolExecutor as P\nP()",
            ["uses concurrent.futures.ProcessPoolExecutor"],
        ),
        ("import importlib\nimportlib.import_module('subprocess')", ["imports subprocess"]),
        (
            "import importlib\nimportlib.import_module(name)",
            ["uses importlib.import_module (a dynamic import whose name is not a constant)"],
        ),
        ("__import__(name)", ["uses __import__ (a dynamic import whose name is not a constant)"]),
        ("__import__('subprocess')", ["imports subprocess"]),
        ("import sys\nsys.modules['boir.cli']", ["uses sys.modules"]),
        ("import warnings\nwarnings.simplefilter('ignore')", ["uses warnings.simplefilter"]),
        ("import warnings as w\nw.filterwarnings('ignore')", ["uses warnings.filterwarnings"]),
        ("import warnings\nwarnings.showwarning = f", ["uses warnings.showwarning"]),
        ("import logging\nlogging.basicConfig()", ["uses logging.basicConfig"]),
        ("import logging\nlogging.disable()", ["uses logging.disable"]),
        ("log.setLevel(10)", ["calls .setLevel()"]),
        ("log.addHandler(h)", ["calls .addHandler()"]),
        ("log.propagate = False", ["sets .propagate"]),
        ("import matplotlib.pyplot", ["imports matplotlib.pyplot"]),
        ("import os\nos.path.join('a', 'b')\nos.cpu_count()\nos.environ.get('X')", []),
        ("import numpy as np\nwith np.errstate(all='ignore'):\n    np.log(0.0)", []),
        ("import warnings\nwith warnings.catch_warnings():\n    warnings.simplefilter('x')", []),
        ("import warnings\nwarnings.warn('x')", []),
        ("import logging\nlog = logging.getLogger(__name__)\nlog.debug('x')", []),
        ("import importlib\nimportlib.import_module('boir.trial')", []),
    ],
)
def test_the_core_rules_refuse_what_only_adapters_may_do(code: str, found: list[str]) -> None:
    assert _findings(code) == found


def test_a_constant_dynamic_import_is_an_import_for_the_layer_rules() -> None:
    module = Module(
        "boir.filters.models",
        False,
        ast.parse("import importlib\nimportlib.import_module('.cli.main', package='boir')"),
        frozenset(),
        2,
    )
    assert boir_imports(module) == {"boir.cli.main"}
    assert layer_violations_of(module) != []


# Each of the five kinds of violation, appended to a core module of a copy of the tree, and
# what the checks say about it.
MUTATIONS = {
    "os-replace": ("import os\nos.replace('a', 'b')\n", "uses os.replace (file I/O)"),
    "os-makedirs": ("import os\nos.makedirs('d', exist_ok=True)\n", "uses os.makedirs (file I/O)"),
    "os-remove": ("from os import remove\nremove('a')\n", "uses os.remove (file I/O)"),
    "numpy-save-alias": (
        "from numpy import save as keep\nkeep('x.npy', 1)\n",
        "uses numpy.save (file I/O)",
    ),
    "subprocess-run": (
        "import subprocess\nsubprocess.run(['true'], check=True)\n",
        "uses subprocess.run (process)",
    ),
    "import-module-cli": (
        "import importlib\nimportlib.import_module('boir.cli.main')\n",
        "boir.filters.models imports boir.cli.main; allowed: ['boir.errors', 'boir.trial']",
    ),
    "import-module-computed": (
        "import importlib\nNAME = 'boir.cli'\nimportlib.import_module(NAME)\n",
        "uses importlib.import_module (a dynamic import whose name is not a constant)",
    ),
    "dunder-import-cli": (
        "__import__('boir.cli.main')\n",
        "boir.filters.models imports boir.cli.main: nothing but the CLI and __main__ imports",
    ),
    "warnings-simplefilter": (
        "import warnings\nwarnings.simplefilter('ignore')\n",
        "uses warnings.simplefilter (global state)",
    ),
    "warnings-filterwarnings": (
        "import warnings\nwarnings.filterwarnings('ignore')\n",
        "uses warnings.filterwarnings (global state)",
    ),
    "logging-basicconfig": (
        "import logging\nlogging.basicConfig(level=logging.DEBUG)\n",
        "uses logging.basicConfig (global state)",
    ),
    "logging-disable": (
        "import logging\nlogging.disable(logging.CRITICAL)\n",
        "uses logging.disable (global state)",
    ),
    "logging-setlevel": (
        "import logging\nlogging.getLogger('boir').setLevel(logging.DEBUG)\n",
        "calls .setLevel() (global state)",
    ),
}


@pytest.fixture(scope="module")
def tree_copy(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A copy of src/boir, which the mutation tests copy again."""
    root = tmp_path_factory.mktemp("src") / "boir"
    shutil.copytree(SRC, root, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    return root


def test_the_unmutated_copy_passes_the_checks(tree_copy: Path) -> None:
    assert violations(tree_copy) == []


@pytest.mark.parametrize("mutation", sorted(MUTATIONS))
def test_each_violation_fails_the_checks_on_a_copy(
    mutation: str, tree_copy: Path, tmp_path: Path
) -> None:
    root = tmp_path / "boir"
    shutil.copytree(tree_copy, root)
    models = root / "filters" / "models.py"
    code, expected = MUTATIONS[mutation]
    models.write_text(models.read_text(encoding="utf-8") + code, encoding="utf-8")
    found = violations(root)
    assert any(v.startswith("boir.filters.models") and expected in v for v in found), found


def test_a_long_module_a_crowded_package_and_an_unindexed_module_fail(
    tree_copy: Path, tmp_path: Path
) -> None:
    root = tmp_path / "boir"
    shutil.copytree(tree_copy, root)
    (root / "scoring" / "extra.py").write_text('"""x."""\n' + "X = 1\n" * MAX_MODULE_LINES)
    top = [p.stem for p in tree_copy.glob("*.py") if p.stem not in ("__init__", "__main__")]
    for i in range(MAX_TOP_MODULES):
        (root / f"flat{i}.py").write_text('"""x."""\n')
    assert structure_violations(root) == [
        f"{MAX_TOP_MODULES + len(top)} modules directly in boir/ (at most {MAX_TOP_MODULES}): "
        f"{sorted([*top, *(f'flat{i}' for i in range(MAX_TOP_MODULES))])}",
        f"boir.scoring.extra: {MAX_MODULE_LINES + 1} lines (at most {MAX_MODULE_LINES})",
        "boir.scoring: the index in its __init__ docstring does not name extra "
        "(as ``extra`` or boir.scoring.extra)",
    ]


# -- the package -----------------------------------------------------------------------------------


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


# -- the docs describe the tree ------------------------------------------------------------------

_DOCS = ("README.md", "CONTRIBUTING.md", *(f"docs/{p.name}" for p in (REPO / "docs").glob("*.md")))
_FILE_SUFFIXES = (".bag", ".launch", ".py", ".yaml", ".yml", ".toml", ".csv", ".json", ".html")


def _resolves(dotted: str) -> bool:
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj: object = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for attr in parts[i:]:
            if not hasattr(obj, attr):
                return False
            obj = getattr(obj, attr)
        return True
    return False


@pytest.mark.parametrize("doc", sorted(_DOCS))
def test_the_docs_name_modules_that_exist(doc: str) -> None:
    # Dotted boir names and boir/... paths in code spans: the tree was moved once, and prose
    # that names the old modules sends a reader to files that are not there.
    text = (REPO / doc).read_text(encoding="utf-8")
    missing = []
    for span in re.findall(r"`([^`\n]+)`", text):
        for name in re.findall(r"(?<![\w/.-])boir(?:\.\w+)+", span):
            if not name.endswith(_FILE_SUFFIXES) and not _resolves(name):
                missing.append(name)
        for path in re.findall(r"(?<![\w/.-])boir/[\w/]+(?:\.py)?", span):
            if not (SRC.parent / path).exists():
                missing.append(path)
    assert missing == [], f"{doc} names what is not in the tree"
