"""RViz markers of the goals, sized and coloured by their probability."""

from __future__ import annotations

from collections.abc import Sequence

from boir.ros.records import MarkerOut
from boir.trial import Goal

# ---- markers -------------------------------------------------------------------------------


def goal_markers(goals: Sequence[Goal], probabilities: Sequence[float]) -> tuple[MarkerOut, ...]:
    """A sphere per goal, 0.4 m to 1.6 m across by probability and grey→green, plus a label.

    Examples
    --------
    >>> m = goal_markers([Goal("a", 0.0, 0.0), Goal("b", 1.0, 0.0)], [0.75, 0.25])
    >>> [(x.kind, x.goal_name, round(x.scale_m, 2)) for x in m]
    [('sphere', 'a', 1.3), ('sphere', 'b', 0.7), ('text', 'a', 0.5), ('text', 'b', 0.5)]
    """
    spheres, labels = [], []
    n = len(goals)
    for k, (goal, p) in enumerate(zip(goals, probabilities, strict=True)):
        p = min(max(float(p), 0.0), 1.0)
        # From grey (0.6, 0.6, 0.6) at p = 0 to green (0.1, 0.9, 0.1) at p = 1.
        rb = 0.6 - 0.5 * p
        spheres.append(
            MarkerOut(
                marker_id=k,
                kind="sphere",
                goal_name=goal.name,
                x_m=goal.x,
                y_m=goal.y,
                z_m=0.0,
                scale_m=0.4 + 1.2 * p,
                rgba=(rb, 0.6 + 0.3 * p, rb, 0.5 + 0.5 * p),
            )
        )
        labels.append(
            MarkerOut(
                marker_id=n + k,
                kind="text",
                goal_name=goal.name,
                x_m=goal.x,
                y_m=goal.y,
                z_m=1.0,
                scale_m=0.5,
                rgba=(1.0, 1.0, 1.0, 1.0),
                text=f"{goal.name} {100.0 * p:.0f}%",
            )
        )
    return tuple(spheres + labels)
