"""The ``boir`` command line: the composition root, the only module that imports everything.

Each subcommand lives in its own module with an ``add_parser(subparsers)`` function, listed
with its summary in :mod:`boir.cli.commands` and built only when it runs; errors boir raises on
purpose (:class:`~boir.errors.BoirError`) become one line on stderr and exit code 1, usage
errors (:mod:`boir.cli.usage`) one line and exit code 2.

=================  ==============================================================================
``main``           the ``boir`` entry point: one parser over every subcommand
``options``        the options the subcommands share, and how their values are parsed
``pipeline``       the evaluating subcommands' pipeline: request, evaluation, files, run record
``output``         progress bars, terminal tables, summaries, output folders
``reproduce``      ``boir reproduce``: the paper's Tables I and II from the published recordings
``replay``         ``boir replay``: the experiment again, from robot poses and the map
``evaluate``       ``boir evaluate``: the recognisers on a boir trial folder
``simulate``       ``boir simulate``: simulated teleoperation trials as a trial folder
``demo``           ``boir demo``: the built-in scenarios simulated, every method compared
``bags``           ``boir bag2trial`` and ``boir recognize``: ROS bags in, beliefs into a copy
``methods``        ``boir methods``: the registered methods, their data and parameters
``fit``            ``boir fit``: parameters learnt from trials, cross-validated
``sweep``          ``boir sweep``: a grid of parameter settings scored on trials
``fitdata``        what ``fit`` and ``sweep`` share: reading DATA and the Dask options
``commands``       every subcommand's name and summary (``boir --help`` builds no other)
``usage``          usage errors (exit code 2) and their "did you mean"
``completion``     ``boir completion bash|zsh``: shell completion built from the parser
=================  ==============================================================================
"""

from __future__ import annotations

from boir.cli.main import main

__all__ = ["main"]
