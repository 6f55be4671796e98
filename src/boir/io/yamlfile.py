"""The one YAML loader of boir's input files (maps, goal sets, parameter files).

:func:`load_yaml_file` reads a file with :func:`boir.io.files.read_regular_file` (regular files
only, at most :data:`MAX_YAML_BYTES`) and :func:`parse_yaml` parses it with PyYAML's safe
loader, after a first pass over the parser's events — which needs no recursion — has checked
two limits:

* nesting depth at most :data:`MAX_YAML_DEPTH` (PyYAML builds nested values recursively, so a
  document nested thousands deep would end in ``RecursionError``);
* at most :data:`MAX_YAML_NODES` nodes, counting every alias as the whole value it stands for
  (nine levels of nine aliases are 387 million nodes once expanded: a few hundred bytes that
  would take minutes and gigabytes to walk or print).

Every failure is one error of the class the caller names (``MapError``, ``GoalError``, ...),
naming the file.

Examples
--------
>>> from boir.errors import GoalError
>>> parse_yaml("goals: [{name: a, x: 1, y: 2}]", where="g.yaml", error=GoalError)
{'goals': [{'name': 'a', 'x': 1, 'y': 2}]}
>>> parse_yaml("[" * 500 + "]" * 500, where="deep.yaml", error=GoalError)
Traceback (most recent call last):
...
boir.errors.GoalError: deep.yaml: YAML nested deeper than 64 levels; boir's files need a few
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from boir.errors import BoirError
from boir.io.files import read_regular_text

__all__ = ["MAX_YAML_BYTES", "MAX_YAML_DEPTH", "MAX_YAML_NODES", "load_yaml_file", "parse_yaml"]

#: The largest YAML file read (16 MiB; a goal set of 100,000 goals is about 5 MiB).
MAX_YAML_BYTES = 16 * 1024 * 1024
#: The deepest nesting of mappings and sequences accepted (boir's own files use 3).
MAX_YAML_DEPTH = 64
#: The most nodes (scalars, sequences, mappings) a document may hold, every alias counted as
#: the whole value it repeats.
MAX_YAML_NODES = 1_000_000


def _check_limits(
    text: str, where: str, error: type[BoirError], max_depth: int, max_nodes: int
) -> None:
    # One pass over the events, which PyYAML produces without recursion. ``sizes`` holds the
    # expanded node count of every anchor, so an alias costs its value's size at once and the
    # pass stays linear in the text however much the aliases would expand.
    sizes: dict[str, int] = {}
    open_nodes: list[tuple[str | None, int]] = []  # (anchor, total at its start) per collection
    total = 0
    for event in yaml.parse(text, Loader=yaml.SafeLoader):
        if isinstance(event, yaml.AliasEvent):
            total += sizes.get(str(event.anchor), 1)
        elif isinstance(event, yaml.ScalarEvent):
            total += 1
            if event.anchor is not None:
                sizes[str(event.anchor)] = 1
        elif isinstance(event, (yaml.SequenceStartEvent, yaml.MappingStartEvent)):
            if len(open_nodes) >= max_depth:
                raise error(
                    f"{where}: YAML nested deeper than {max_depth} levels; boir's files need a few"
                )
            open_nodes.append((None if event.anchor is None else str(event.anchor), total))
            total += 1
        elif isinstance(event, (yaml.SequenceEndEvent, yaml.MappingEndEvent)):
            anchor, start = open_nodes.pop()
            if anchor is not None:
                sizes[anchor] = total - start
        if total > max_nodes:
            raise error(
                f"{where}: YAML document has more than {max_nodes} nodes (an alias counts as "
                "the value it repeats); boir's files are far smaller"
            )


def parse_yaml(
    text: str,
    *,
    where: str,
    error: type[BoirError],
    max_depth: int = MAX_YAML_DEPTH,
    max_nodes: int = MAX_YAML_NODES,
) -> Any:
    """Parse YAML ``text`` with the safe loader, within the nesting and node limits.

    Parameters
    ----------
    text : str
    where : str
        The file (or other source) for messages.
    error : type of BoirError
        The class raised on any failure.
    max_depth, max_nodes : int
        Limits (defaults :data:`MAX_YAML_DEPTH`, :data:`MAX_YAML_NODES`).

    Raises
    ------
    BoirError
        Of class ``error``: not valid YAML, nested too deep, or too many nodes.
    """
    try:
        _check_limits(text, where, error, max_depth, max_nodes)
        return yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise error(f"{where}: not valid YAML: {err}") from err
    except RecursionError as err:  # pragma: no cover - the depth limit comes first
        raise error(f"{where}: YAML nested too deeply") from err


def load_yaml_file(
    path: str | Path,
    *,
    error: type[BoirError],
    what: str,
    max_bytes: int = MAX_YAML_BYTES,
    max_depth: int = MAX_YAML_DEPTH,
    max_nodes: int = MAX_YAML_NODES,
) -> Any:
    """Read and parse a UTF-8 YAML file (see :func:`parse_yaml` and the module's limits).

    Parameters
    ----------
    path : str or Path
    error : type of BoirError
        The class raised on any failure (``MapError``, ``GoalError``, ...).
    what : str
        What the file is, for messages (``"goal file"``).
    max_bytes, max_depth, max_nodes : int
        Limits (defaults :data:`MAX_YAML_BYTES`, :data:`MAX_YAML_DEPTH`,
        :data:`MAX_YAML_NODES`).

    Raises
    ------
    BoirError
        Of class ``error``: missing, unreadable, not a regular file, too large, not UTF-8, not
        valid YAML, nested too deep or too many nodes — naming the file.
    """
    p = Path(path)
    text = read_regular_text(p, error=error, what=what, max_bytes=max_bytes)
    return parse_yaml(text, where=str(p), error=error, max_depth=max_depth, max_nodes=max_nodes)
