"""A drop-in for pyrvo 0.4.3 (the RVO2 binding IR-SIM uses) on iavoid's ORCA.

``import iavoid.compat.pyrvo as pyrvo`` switches a program over: the same
``RVOSimulator`` methods, arguments and ``Vector2`` results. Differences:
float64 state (pyrvo's is float32); bad input (an unknown agent number, NaN,
a wrong-length vector, an obstacle with fewer than 2 vertices, stepping
before ``set_time_step``) raises :class:`iavoid.InvalidArgumentError` where
pyrvo crashes or returns ``RVO_ERROR``; ``Vector2`` compares by value and has
RVO2's arithmetic (``+``, ``-``, ``*`` by a scalar or, between vectors, the
dot product, ``/``, ``abs``). Extras: ``set_agent_pref_velocities`` (and
``set_agent_positions``, ``set_agent_velocities``) take ``(N, 2)`` arrays,
``positions``, ``velocities`` and ``pref_velocities`` return them.

>>> import iavoid.compat.pyrvo as pyrvo
>>> sim = pyrvo.RVOSimulator()
>>> sim.set_time_step(0.25)
>>> sim.set_agent_defaults(15.0, 10, 10.0, 10.0, 0.5, 2.0)
>>> a = sim.add_agent((-5.0, 0.0)); b = sim.add_agent([5.0, 0.0])
>>> sim.set_agent_pref_velocity(a, (1.0, 0.0)); sim.set_agent_pref_velocity(b, (-1.0, 0.0))
>>> sim.do_step()
>>> sim.get_agent_position(a).x > -5.0
True
>>> sim.get_agent_velocity(a)
Vector2(0.450000, 0.000000)
"""

from __future__ import annotations

import math
from typing import Any, Iterator, Union

from iavoid.compat._core import OrcaCore, _pair

__all__ = ["RVOSimulator", "Vector2"]

_new = object.__new__


class Vector2:
    """An immutable 2D vector: ``.x``, ``.y``, ``to_tuple()``, RVO2's operators.

    >>> v = Vector2(3.0, 4.0)
    >>> v.to_tuple(), abs(v), (v + v).x, v * v, (2 * v).y
    ((3.0, 4.0), 5.0, 6.0, 25.0, 8.0)
    >>> Vector2.from_list([1, 2]) == Vector2.from_tuple((1.0, 2.0))
    True
    """

    __slots__ = ("_x", "_y")

    def __init__(self, x: float = 0.0, y: float = 0.0) -> None:
        self._x, self._y = _pair((x, y), "Vector2")

    @classmethod
    def _of(cls, x: float, y: float) -> Vector2:
        v = object.__new__(cls)
        v._x, v._y = x, y
        return v

    @property
    def x(self) -> float:
        return self._x

    @property
    def y(self) -> float:
        return self._y

    def to_tuple(self) -> tuple[float, float]:
        return (self._x, self._y)

    @staticmethod
    def from_list(values: Any) -> Vector2:
        return Vector2(*_pair(values, "values"))

    @staticmethod
    def from_tuple(values: Any) -> Vector2:
        return Vector2(*_pair(values, "values"))

    def __iter__(self) -> Iterator[float]:
        return iter((self._x, self._y))

    def __len__(self) -> int:
        return 2

    def __getitem__(self, i: int) -> float:
        return (self._x, self._y)[i]

    def __repr__(self) -> str:
        return f"Vector2({self._x:f}, {self._y:f})"

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Vector2):
            return self._x == other._x and self._y == other._y
        return NotImplemented

    def __hash__(self) -> int:
        return hash((self._x, self._y))

    def __add__(self, other: Vector2) -> Vector2:
        return Vector2._of(self._x + other._x, self._y + other._y)

    def __sub__(self, other: Vector2) -> Vector2:
        return Vector2._of(self._x - other._x, self._y - other._y)

    def __neg__(self) -> Vector2:
        return Vector2._of(-self._x, -self._y)

    def __mul__(self, other: Union[Vector2, float]) -> Any:
        if isinstance(other, Vector2):
            return self._x * other._x + self._y * other._y
        s = float(other)
        return Vector2._of(self._x * s, self._y * s)

    def __rmul__(self, other: float) -> Vector2:
        s = float(other)
        return Vector2._of(self._x * s, self._y * s)

    def __truediv__(self, other: float) -> Vector2:
        s = float(other)
        return Vector2._of(self._x / s, self._y / s)

    def __abs__(self) -> float:
        return math.hypot(self._x, self._y)


class RVOSimulator(OrcaCore):
    """pyrvo's ``RVOSimulator``: ``RVOSimulator()`` or ``RVOSimulator(time_step,
    neighbor_dist, max_neighbors, time_horizon, time_horizon_obst, radius,
    max_speed[, velocity])``; every method of pyrvo 0.4.3 (see the module doc).

    >>> sim = RVOSimulator(0.25, 15.0, 10, 10.0, 10.0, 0.5, 2.0)
    >>> sim.add_obstacle([(1.0, -1.0), (2.0, -1.0), (2.0, 1.0), (1.0, 1.0)])
    0
    >>> sim.process_obstacles()
    >>> sim.query_visibility((0.0, 0.0), (3.0, 0.0)), sim.get_num_obstacle_vertices()
    (False, 4)
    >>> sim.get_obstacle_vertex(sim.get_next_obstacle_vertex(0))
    Vector2(2.000000, -1.000000)
    """

    # The getters programs call for every agent every step, written out (see
    # OrcaCore's setters).

    def get_agent_position(self, agent_no: Any) -> Vector2:
        if agent_no.__class__ is int and 0 <= agent_no < self._n:
            i = agent_no + agent_no
        else:
            i = 2 * self._agent(agent_no)
        m = self._pos_m
        v = _new(Vector2)
        v._x = m[i]
        v._y = m[i + 1]
        return v

    def get_agent_velocity(self, agent_no: Any) -> Vector2:
        if agent_no.__class__ is int and 0 <= agent_no < self._n:
            i = agent_no + agent_no
        else:
            i = 2 * self._agent(agent_no)
        m = self._vel_m
        v = _new(Vector2)
        v._x = m[i]
        v._y = m[i + 1]
        return v

    def get_agent_pref_velocity(self, agent_no: Any) -> Vector2:
        return Vector2._of(*self.agent_pref_velocity(agent_no))

    def get_obstacle_vertex(self, vertex_no: Any) -> Vector2:
        return Vector2._of(*self.obstacle_vertex(vertex_no))

    def get_agent_orca_line(self, agent_no: Any, line_no: Any) -> tuple[Any, ...]:
        """``((direction.x, direction.y), (point.x, point.y))``, as pyrvo."""
        return self.orca_line(agent_no, line_no)
