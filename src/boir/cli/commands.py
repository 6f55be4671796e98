"""The subcommands of ``boir``, in the order ``boir --help`` lists them, with their summaries.

Plain data, importing nothing: ``boir --help`` and ``boir --version`` list the commands from
here without importing the modules that run them (and numpy, scipy with them).
"""

from __future__ import annotations

__all__ = ["COMMANDS"]

#: name -> the line ``boir --help`` shows for it.
COMMANDS: dict[str, str] = {
    "demo": "simulate the built-in scenarios, compare every method, write a report",
    "reproduce": "reproduce the paper's Table I and II from the published recordings",
    "replay": "recompute observations from robot poses on the map and evaluate them",
    "simulate": "simulate teleoperation trials in a built-in scenario or on your map",
    "evaluate": "evaluate the recognisers on a boir trial folder",
    "fit": "learn recognisers' parameters from trials, validated on held-out trials",
    "sweep": "score a grid of parameter settings (accuracy, log-loss, earliness)",
    "bag2trial": "make a boir trial from a ROS 1 or ROS 2 bag",
    "recognize": "run a recogniser over a ROS bag and write the belief into a copy",
    "methods": "list the recognisers and their parameters",
    "completion": "print a shell completion script (bash or zsh) built from boir's options",
}
