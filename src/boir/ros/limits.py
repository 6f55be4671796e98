"""Limits shared by the bag reader and the live nodes: sampling rate and click radius.

Imports nothing of ROS, rosbags or the bag module, so a node checks its parameters with the
same rules as ``boir recognize`` without loading the bag code.

Examples
--------
>>> check_rate(4)
4.0
>>> check_click_radius(2)
2.0
"""

from __future__ import annotations

import math

from boir.errors import ParameterError

__all__ = ["MAX_RATE_HZ", "MAX_SAMPLED_STEPS", "check_click_radius", "check_rate"]

#: The highest sampling rate (Hz) of ``--rate`` / ``rate_hz``, for bags and for the nodes' timers.
#: Pose topics run at 5-100 Hz; sampling faster only repeats poses.
MAX_RATE_HZ = 1000.0
#: The most steps fixed-rate sampling may make from one bag (69 hours at 4 Hz). Every step holds
#: an observation of every goal, so more would exhaust memory rather than help.
MAX_SAMPLED_STEPS = 1_000_000


def check_rate(rate_hz: float, name: str = "rate_hz (--rate)") -> float:
    """``rate_hz`` as a float if it is a positive, finite rate of at most :data:`MAX_RATE_HZ`.

    Raises
    ------
    ParameterError
        Naming ``name``, the value and the limit.

    Examples
    --------
    >>> check_rate(2000)
    Traceback (most recent call last):
    ...
    boir.errors.ParameterError: rate_hz (--rate): expected a rate of at most 1000 Hz, got 2000
    """
    if isinstance(rate_hz, bool) or not isinstance(rate_hz, (int, float)):
        raise ParameterError(f"{name}: expected a positive number of Hz, got {rate_hz!r}")
    rate = float(rate_hz)
    if not (math.isfinite(rate) and rate > 0):
        raise ParameterError(f"{name}: expected a positive number of Hz, got {rate_hz!r}")
    if rate > MAX_RATE_HZ:
        raise ParameterError(
            f"{name}: expected a rate of at most {MAX_RATE_HZ:g} Hz, got {rate_hz!r}"
        )
    return rate


def check_click_radius(click_radius_m: float, name: str = "click_radius_m") -> float:
    """``click_radius_m`` as a float if it is a positive, finite distance (as the stream checks).

    Examples
    --------
    >>> check_click_radius(-1.0)
    Traceback (most recent call last):
    ...
    boir.errors.ParameterError: click_radius_m: expected a positive distance, got -1.0
    """
    if (
        isinstance(click_radius_m, bool)
        or not isinstance(click_radius_m, (int, float))
        or not (math.isfinite(click_radius_m) and click_radius_m > 0)
    ):
        raise ParameterError(f"{name}: expected a positive distance, got {click_radius_m!r}")
    return float(click_radius_m)
