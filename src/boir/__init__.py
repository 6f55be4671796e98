"""boir: Bayesian Operator Intent Recognition for teleoperated mobile robots."""

from __future__ import annotations

__version__ = "0.1.0"
