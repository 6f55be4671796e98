"""The ``boir`` command line: the composition root, the only module that imports everything.

Each subcommand lives in its own module with an ``add_parser(subparsers)`` function, listed
with its summary in :mod:`boir.cli.commands` and built only when it runs; errors boir raises on
purpose (:class:`~boir.errors.BoirError`) become one line on stderr and exit code 1, usage
errors (:mod:`boir.cli.usage`) one line and exit code 2.
"""

from __future__ import annotations

from boir.cli.main import main

__all__ = ["main"]
