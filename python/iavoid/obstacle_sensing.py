"""How an agent senses the static obstacles: a box that holds its position in the
obstacles' frame, the obstacle part of its observation (``position`` of
``iavoid.Observations``, shape ``(B, N, D, 2)``).

**Ideal** (condition A): the map is known and so is the agent's position; the box is
the true position (zero width).

**Representative** (condition B, Tables 6.1 / 7.2): the map is known, and the agent
places itself on it by two readings, each with its model's noise:

* its own position estimate ``p^ = p + sigma_p z_p`` (the one its preferred velocity
  uses, ``Observation.position_estimate``);
* a range/bearing reading of the obstacles' nearest feature (the surface point nearest
  its true position): the true range ``d`` and bearing ``psi`` (elevation ``theta`` in
  3D) read as ``d~ = d + sigma_r z_r``, ``psi~ = psi + sigma_c z_psi``,
  ``theta~ = theta + sigma_c z_theta`` (range finder and camera; ``d~`` clipped at 0).

The reading's error ``e = x(d~, psi~, theta~) - x(d, psi, theta)`` (``x`` the Cartesian
point of eqs. 6.7 / 7.1) shifts the obstacles as the agent sees them, so it places itself
at ``p_o = p^ - e``: the box's midpoint, which the point methods use. The box is

    [p] = p_o + [-k sigma_p, k sigma_p]^D + (x(d~, psi~, theta~) - X),

``X = position_box([d~ +- k sigma_r], [psi~ +- k sigma_c], [theta~ +- k sigma_c])``, in
the rigorous interval arithmetic of ``iavoid.interval``: since ``p = p_o - (p^ - p) + e``,
it holds the true position whenever every deviate is within ``k`` sigma, with ``k`` the
model's confidence or :data:`OBSTACLE_CONFIDENCE` (5) if larger: an agent flies along a
wall for hundreds of steps, and with the 3 sigma of ``iavoid.sensors`` its guard, flying
the box's edge, met the tail beyond it. IA builds each obstacle piece's
relative box from it (``crates/avoid/src/obstacle_features.rs``).

The deviates ``z_r, z_psi, z_theta`` come from a stream of their own per run, derived
from the run's seed sequence (spawn key 17), so a scenario without obstacles draws the
same numbers as before and a run's numbers depend on its seed alone.

>>> import numpy as np
>>> from iavoid.obstacles import wall
>>> from iavoid.sensors import IDEAL, REPRESENTATIVE_2D
>>> walls = (wall([[2.0, -5.0], [2.0, 5.0]]),)
>>> p = np.zeros((1, 1, 2))
>>> position_box(IDEAL, walls, p, p, np.zeros((1, 1, 2)))[0, 0].tolist()
[[0.0, 0.0], [0.0, 0.0]]
>>> b = position_box(REPRESENTATIVE_2D, walls, p, p + 0.3, np.ones((1, 1, 2)))
>>> bool(np.all(b[..., 0] <= 0.0) and np.all(0.0 <= b[..., 1]))
True
"""

from __future__ import annotations

from typing import List, Sequence

import numpy as np
from numpy.typing import NDArray

from iavoid import interval as _iv
from iavoid.obstacles import Obstacle, signed_distance
from iavoid.sensors import SensorModel
from iavoid.sensors import position_box as _reading_box

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = ["ObstacleNoise", "position_box", "OBSTACLE_CONFIDENCE", "SPAWN_KEY"]

#: The spawn key of the obstacle-sensing stream under a run's seed sequence.
SPAWN_KEY = 17

#: The confidence factor of the obstacle box (at least the model's own): an agent may
#: fly along a wall for hundreds of steps, and at 3 sigma (some of its 4 deviates beyond
#: it in about 1 % of steps) a guard flying the box's edge met that tail (docs/obstacles.md).
OBSTACLE_CONFIDENCE = 5.0

#: Step of the central differences that give the nearest feature's direction (m).
_H = 1e-5


def _nearest_direction(obstacles: Sequence[Obstacle], p: FloatArray) -> FloatArray:
    """Unit direction ``(..., D)`` from ``p`` toward the nearest obstacle surface point:
    minus the signed distance's gradient (central differences), +x where it vanishes."""
    dim = p.shape[-1]
    grad = np.empty(p.shape)
    for k in range(dim):
        step = np.zeros(dim)
        step[k] = _H
        grad[..., k] = signed_distance(obstacles, p + step) - signed_distance(obstacles, p - step)
    u = -grad
    n = np.sqrt((u * u).sum(axis=-1, keepdims=True))
    fallback = np.zeros(dim)
    fallback[0] = 1.0
    ok = n > 0.0
    return np.where(ok, u / np.where(ok, n, 1.0), fallback)


def _point(d: FloatArray, psi: FloatArray, theta: FloatArray | None) -> FloatArray:
    """The Cartesian point of range ``d``, bearing ``psi`` (and elevation ``theta``)."""
    if theta is None:
        return np.stack([d * np.cos(psi), d * np.sin(psi)], axis=-1)
    ct = np.cos(theta)
    return np.stack([d * np.cos(psi) * ct, d * np.sin(psi) * ct, d * np.sin(theta)], axis=-1)


def position_box(
    model: SensorModel,
    obstacles: Sequence[Obstacle],
    positions: FloatArray,
    estimate: FloatArray,
    z: FloatArray,
) -> FloatArray:
    """The box ``(..., D, 2)`` that holds each agent's position in the obstacles' frame
    (module docstring).

    Args:
        model: the sensing condition (ideal: the true positions, zero width).
        obstacles: the scenario's obstacles (not empty).
        positions: true positions ``(..., D)``.
        estimate: the agents' own position estimates ``(..., D)``.
        z: standard normal deviates ``(..., D)``: range, bearing (and elevation).
    """
    p = np.asarray(positions, dtype=np.float64)
    if model.is_ideal:
        return _iv.points(p)
    dim = p.shape[-1]
    k = max(model.confidence, OBSTACLE_CONFIDENCE)
    d = np.maximum(signed_distance(obstacles, p), 0.0)
    u = _nearest_direction(obstacles, p)
    psi = np.arctan2(u[..., 1], u[..., 0])
    theta = np.arcsin(np.clip(u[..., 2], -1.0, 1.0)) if dim == 3 else None
    d_read = np.maximum(d + model.sigma_range * z[..., 0], 0.0)
    psi_read = psi + model.sigma_angle * z[..., 1]
    theta_read = None if theta is None else theta + model.sigma_angle * z[..., 2]
    x_true = _point(d, psi, theta)
    x_read = _point(d_read, psi_read, theta_read)
    placed = np.asarray(estimate, dtype=np.float64) - (x_read - x_true)
    wr, wa = _iv.mul(k, model.sigma_range)[1], _iv.mul(k, model.sigma_angle)[1]
    d_box = np.maximum(_iv.add(_iv.points(d_read), np.array([-wr, wr])), 0.0)
    psi_box = _iv.add(_iv.points(psi_read), np.array([-wa, wa]))
    theta_box = None
    if theta_read is not None:
        theta_box = _iv.add(_iv.points(theta_read), np.array([-wa, wa]))
    reading = _reading_box(d_box, psi_box, theta_box)  # (..., D, 2): holds x_true
    error = _iv.sub(_iv.points(x_read), reading)  # holds e
    wp = _iv.mul(k, model.sigma_position)[1]
    own = _iv.add(_iv.points(placed), np.array([-wp, wp]))
    return np.asarray(_iv.add(own, error))


class ObstacleNoise:
    """Per-run standard normal deviates ``(N, D)`` per step for :func:`position_box`,
    one stream per run under its seed sequence (spawn key :data:`SPAWN_KEY`)."""

    def __init__(self, gens: Sequence[np.random.Generator], agents: int, dim: int) -> None:
        self.gens: List[np.random.Generator] = []
        for g in gens:
            ss = g.bit_generator.seed_seq
            if not isinstance(ss, np.random.SeedSequence):  # pragma: no cover - numpy's own
                raise TypeError("run generators must be seeded by a SeedSequence")
            child = np.random.SeedSequence(ss.entropy, spawn_key=(*ss.spawn_key, SPAWN_KEY))
            self.gens.append(np.random.default_rng(child))
        self.shape = (agents, dim)

    def next(self, runs: IntArray) -> FloatArray:
        """The next step's deviates ``(A, N, D)`` of the runs ``runs`` (each run's stream
        advances only when it is drawn, as runs only ever drop out)."""
        out = np.empty((len(runs),) + self.shape)
        for i, r in enumerate(runs):
            out[i] = self.gens[int(r)].standard_normal(self.shape)
        return out
