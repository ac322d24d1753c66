"""Agent-obstacle contacts of a simulation, beside ``iavoid.metrics`` (which counts
agent-agent collisions), and the solver arguments a scenario's obstacles add.

Per run (arrays of shape ``(B,)``, present in ``Result.metrics`` when the scenario
has obstacles):

``obstacle_contacts``
    distinct agents that at some step were closer than ``r_i - iota`` to an obstacle
    (centre to the obstacle's surface; inside a solid obstacle counts), the same
    tolerance as the agent-agent collision test.
``min_obstacle_distance``
    the smallest centre-to-surface distance over the run and the agents, minus
    the agent's radius (negative: a contact).

>>> import numpy as np
>>> from iavoid.obstacles import wall
>>> acc = ContactAccumulator((wall([[1.0, -1.0], [1.0, 1.0]]),), np.zeros((1, 1, 2)),
...                          np.full((1, 1), 0.5), 1e-3)
>>> acc.update(np.array([[[0.6, 0.0]]]), np.array([0]))
>>> m = acc.result()
>>> int(m["obstacle_contacts"][0]), round(float(m["min_obstacle_distance"][0]), 6)
(1, -0.1)
"""

from __future__ import annotations

from typing import Any, Dict, Sequence

import numpy as np
from numpy.typing import NDArray

from iavoid.obstacles import Obstacle, native_obstacles, signed_distance

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: The metrics this module adds, in column order.
OBSTACLE_METRICS = ("obstacle_contacts", "min_obstacle_distance")


def solver_arguments(obstacles: Sequence[Obstacle]) -> Dict[str, Any]:
    """Keyword arguments for the solver call: ``{"obstacles": [...]}`` (the native
    form, ``iavoid.obstacles.native_obstacles``), or none without obstacles."""
    if not obstacles:
        return {}
    return {"obstacles": native_obstacles(obstacles)}


class ContactAccumulator:
    """Agent-obstacle contacts over ``(B, N)`` agents, updated after every step.

    With no obstacles it does nothing and :meth:`result` is empty.
    """

    def __init__(
        self,
        obstacles: Sequence[Obstacle],
        positions: FloatArray,
        radius: FloatArray,
        tolerance: float,
    ) -> None:
        self.obstacles = tuple(obstacles)
        self.radius = np.asarray(radius, dtype=np.float64)
        self.tolerance = float(tolerance)
        b, n = self.radius.shape
        self.touched = np.zeros((b, n), dtype=bool)
        self.min_gap = np.full(b, np.inf)
        if self.obstacles:
            self.update(np.asarray(positions), np.arange(b))

    def update(self, positions: FloatArray, runs: IntArray) -> None:
        """Positions ``(A, N, D)`` of the runs ``runs`` after a step."""
        if not self.obstacles:
            return
        gap = signed_distance(self.obstacles, positions) - self.radius[runs]
        self.touched[runs] |= gap < -self.tolerance
        if gap.size:
            self.min_gap[runs] = np.minimum(self.min_gap[runs], gap.min(axis=1))

    def result(self) -> Dict[str, FloatArray]:
        """``{name: (B,) array}`` for :data:`OBSTACLE_METRICS` (empty without obstacles)."""
        if not self.obstacles:
            return {}
        return {
            "obstacle_contacts": self.touched.sum(axis=1).astype(np.float64),
            "min_obstacle_distance": self.min_gap.copy(),
        }
