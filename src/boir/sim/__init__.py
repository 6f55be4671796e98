"""Simulated teleoperation: built-in scenarios (:mod:`boir.sim.arenas`) and a simulated operator
(:mod:`boir.sim.operator`) that drives a differential-drive robot through them.

The simulator uses boir's geometry (grid, path-length fields, observations) and never a
recogniser: a simulator that knew the recogniser could flatter it.

Examples
--------
>>> import numpy as np
>>> from boir.sim import builtin_arena, simulate_trials
>>> trials = simulate_trials(builtin_arena("1"), n_trials=1, rng=np.random.default_rng(0))
>>> trials[0].goal_names, trials[0].truth_sequence
(('a', 'b', 'c'), (1, 0))
"""

from __future__ import annotations

from boir.sim.arenas import (
    ARENA_NAMES,
    Arena,
    IntentScript,
    StartPose,
    arena_from_files,
    builtin_arena,
    builtin_arenas,
    export_arena,
)
from boir.sim.operator import OperatorParams, Simulator, simulate_trials

__all__ = [
    "ARENA_NAMES",
    "Arena",
    "IntentScript",
    "OperatorParams",
    "Simulator",
    "StartPose",
    "arena_from_files",
    "builtin_arena",
    "builtin_arenas",
    "export_arena",
    "simulate_trials",
]
