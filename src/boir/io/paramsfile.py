"""Parameter files: named variants of the registered methods, and built-ins' parameters (YAML).

The one format boir reads with ``--params FILE`` and writes where it produces parameters (a
fit). Every key is optional::

    variants:                      # new names, each based on a registered method
      - name: BOIR-sharp
        method: BOIR               # the base: a name from 'boir methods'
        params:                    # by the base's parameter names; others keep its defaults
          switch_probability: 0.05
        scenarios:                 # optional: per scenario, over 'params'
          "3": {weight_angle: 1.0}
    methods:                       # optional: parameters of built-in methods under their names
      RBII-1: {rate_per_m: 10.0}
    scenarios:                     # optional: built-ins' parameters per scenario
      "4": {RBII-1: {rate_per_m: 9.0}}

It is :meth:`boir.filters.config.MethodConfig.to_dict`; files of the earlier form (``methods``
and ``scenarios`` only) read unchanged. :func:`write_variants` writes every parameter of every
variant, so a file read back gives the same recognisers whatever the defaults become.

Examples
--------
>>> import tempfile, pathlib
>>> from boir.filters.config import Variant
>>> path = pathlib.Path(tempfile.mkdtemp()) / "params.yaml"
>>> _ = write_variants(path, [Variant("BOIR-sharp", "BOIR", {"switch_probability": 0.05})])
>>> [(v.name, v.base, v.params["switch_probability"]) for v in read_variants(path)]
[('BOIR-sharp', 'BOIR', 0.05)]
>>> read_params_file(path).params_for("BOIR-sharp", "1").switch_probability
0.05
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

import yaml

from boir.errors import DataError, OutputError, ParameterError
from boir.filters.config import MethodConfig, Variant
from boir.io.yamlfile import load_yaml_file

__all__ = ["read_params_file", "read_variants", "write_params_file", "write_variants"]


def read_params_file(path: str | Path) -> MethodConfig:
    """A parameter file as a :class:`~boir.filters.config.MethodConfig` (variants included).

    Raises
    ------
    DataError
        The file is missing, unreadable or not YAML (naming it).
    ParameterError
        A key or value is not valid (naming the file, the variant or method, and the field).
    """
    data = load_yaml_file(path, error=DataError, what="parameter file")
    try:
        return MethodConfig.from_dict(data if data is not None else {})
    except ParameterError as err:
        raise ParameterError(f"{path}: {err}") from err


def read_variants(path: str | Path) -> tuple[Variant, ...]:
    """The variants of a parameter file, in the file's order (see :func:`read_params_file`)."""
    return tuple(read_params_file(path).variants.values())


def write_params_file(path: str | Path, config: MethodConfig) -> Path:
    """Write ``config`` as a parameter file (every parameter written); returns the path.

    The file is written whole or not at all (a temporary file renamed into place).
    """
    target = Path(path)
    text = yaml.safe_dump(config.to_dict(), sort_keys=False, default_flow_style=False)
    tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, target)
    except OSError as err:
        tmp.unlink(missing_ok=True)
        raise OutputError(f"{target}: cannot write the parameter file ({err})") from err
    return target


def write_variants(
    path: str | Path, variants: Iterable[Variant], *, config: MethodConfig | None = None
) -> Path:
    """Write ``variants`` (and, with ``config``, its built-ins' parameters) as a parameter file.

    Returns the path; :func:`read_variants` gives the variants back, equal.
    """
    base = config or MethodConfig()
    merged = MethodConfig(
        params=base.params,
        per_scenario=base.per_scenario,
        variants={**base.variants, **{v.name: v for v in variants}},
    )
    return write_params_file(path, merged)
