"""A drop-in for Python-RVO2's ``rvo2`` module (CrowdNav and many RL papers
use it; it is not on PyPI) on iavoid's ORCA.

``import iavoid.compat.rvo2 as rvo2`` switches a program over:
``rvo2.PyRVOSimulator(timeStep, neighborDist, maxNeighbors, timeHorizon,
timeHorizonObst, radius, maxSpeed, velocity=(0, 0))`` with every method of
Python-RVO2's ``rvo2.pyx`` (both published variants: ``clearObstacle`` /
``removeObstacle`` and ``getAgentCollabCoeff`` / ``setAgentCollabCoeff``),
vectors as tuples. Differences: float64 state; bad input raises
:class:`iavoid.InvalidArgumentError` (a ValueError) instead of a crash or
``RuntimeError``; ORCA here is reciprocal with each agent taking half the
avoidance, so a collaboration coefficient other than 0.5 is refused. The
batch extras of :mod:`iavoid.compat.pyrvo` (``set_agent_pref_velocities``,
``positions``, ...) are here too.

>>> import iavoid.compat.rvo2 as rvo2
>>> sim = rvo2.PyRVOSimulator(1 / 60.0, 1.5, 5, 1.5, 2, 0.4, 2)
>>> a0 = sim.addAgent((0, 0)); a1 = sim.addAgent((1, 0))
>>> a3 = sim.addAgent((0, 1), 1.5, 5, 1.5, 2, 0.4, 2, (0, 0))
>>> sim.addObstacle([(0.1, 0.1), (-0.1, 0.1), (-0.1, -0.1)])
0
>>> sim.processObstacles()
>>> sim.setAgentPrefVelocity(a0, (1, 1))
>>> sim.doStep()
>>> sim.getNumAgents(), round(sim.getGlobalTime(), 4), len(sim.getAgentPosition(a0))
(3, 0.0167, 2)
"""

from __future__ import annotations

from typing import Any

from iavoid.compat._core import OrcaCore, _real, invalid

__all__ = ["PyRVOSimulator"]


class PyRVOSimulator(OrcaCore):
    """Python-RVO2's simulator; the seven parameters are the agent defaults.

    >>> sim = PyRVOSimulator(0.25, 15.0, 10, 10.0, 10.0, 0.5, 2.0)
    >>> sim.getAgentVelocity(sim.addAgent((1.0, 2.0)))
    (0.0, 0.0)
    """

    def __init__(
        self, timeStep: Any, neighborDist: Any, maxNeighbors: Any, timeHorizon: Any,
        timeHorizonObst: Any, radius: Any, maxSpeed: Any, velocity: Any = (0, 0),
    ) -> None:  # fmt: skip
        super().__init__(
            timeStep, neighborDist, maxNeighbors, timeHorizon, timeHorizonObst, radius,
            maxSpeed, velocity,
        )  # fmt: skip

    def addAgent(
        self, pos: Any, neighborDist: Any = None, maxNeighbors: Any = None,
        timeHorizon: Any = None, timeHorizonObst: Any = None, radius: Any = None,
        maxSpeed: Any = None, velocity: Any = None,
    ) -> int:  # fmt: skip
        """With ``pos`` only the defaults apply; otherwise pass every parameter."""
        if neighborDist is None:
            return self.add_agent(pos)
        if velocity is None:
            raise invalid("velocity", "either pass only 'pos', or pass all parameters")
        return self.add_agent(
            pos, neighborDist, maxNeighbors, timeHorizon, timeHorizonObst, radius, maxSpeed,
            velocity,
        )  # fmt: skip

    def addObstacle(self, vertices: Any) -> int:
        return self.add_obstacle(vertices)

    def clearObstacle(self) -> None:
        self.clear_obstacles()

    def removeObstacle(self, obstacle_no: Any) -> None:
        self.remove_obstacle(obstacle_no)

    def doStep(self) -> None:
        self.do_step()

    def processObstacles(self) -> None:
        self.process_obstacles()

    def queryVisibility(self, point1: Any, point2: Any, radius: Any = 0.0) -> bool:
        return self.query_visibility(point1, point2, radius)

    def setAgentDefaults(
        self, neighbor_dist: Any, max_neighbors: Any, time_horizon: Any,
        time_horizon_obst: Any, radius: Any, max_speed: Any, velocity: Any = (0, 0),
    ) -> None:  # fmt: skip
        self.set_agent_defaults(
            neighbor_dist, max_neighbors, time_horizon, time_horizon_obst, radius, max_speed,
            velocity,
        )  # fmt: skip

    # Queries about the last step.
    def getAgentAgentNeighbor(self, agent_no: Any, neighbor_no: Any) -> int:
        return self.get_agent_agent_neighbor(agent_no, neighbor_no)

    def getAgentNumAgentNeighbors(self, agent_no: Any) -> int:
        return self.get_agent_num_agent_neighbors(agent_no)

    def getAgentNumObstacleNeighbors(self, agent_no: Any) -> int:
        return self.get_agent_num_obstacle_neighbors(agent_no)

    def getAgentObstacleNeighbor(self, agent_no: Any, obstacle_no: Any) -> int:
        return self.get_agent_obstacle_neighbor(agent_no, obstacle_no)

    def getAgentNumORCALines(self, agent_no: Any) -> int:
        return self.get_agent_num_orca_lines(agent_no)

    def getAgentORCALine(self, agent_no: Any, line_no: Any) -> tuple[float, float, float, float]:
        """``(point.x, point.y, direction.x, direction.y)``, as Python-RVO2."""
        (dx, dy), (px, py) = self.orca_line(agent_no, line_no)
        return px, py, dx, dy

    # Agent getters.
    # The calls programs make for every agent every step: OrcaCore's own
    # (no second call).
    getAgentPosition = OrcaCore.agent_position
    getAgentVelocity = OrcaCore.agent_velocity
    getAgentPrefVelocity = OrcaCore.agent_pref_velocity

    def getAgentMaxNeighbors(self, agent_no: Any) -> int:
        return self.get_agent_max_neighbors(agent_no)

    def getAgentMaxSpeed(self, agent_no: Any) -> float:
        return self.get_agent_max_speed(agent_no)

    def getAgentNeighborDist(self, agent_no: Any) -> float:
        return self.get_agent_neighbor_dist(agent_no)

    def getAgentRadius(self, agent_no: Any) -> float:
        return self.get_agent_radius(agent_no)

    def getAgentTimeHorizon(self, agent_no: Any) -> float:
        return self.get_agent_time_horizon(agent_no)

    def getAgentTimeHorizonObst(self, agent_no: Any) -> float:
        return self.get_agent_time_horizon_obst(agent_no)

    def getAgentCollabCoeff(self, agent_no: Any) -> float:
        self._agent(agent_no)
        return 0.5

    # Simulator getters.
    def getGlobalTime(self) -> float:
        return self.get_global_time()

    def getNumAgents(self) -> int:
        return self.get_num_agents()

    def getNumObstacleVertices(self) -> int:
        return self.get_num_obstacle_vertices()

    def getObstacleVertex(self, vertex_no: Any) -> tuple[float, float]:
        return self.obstacle_vertex(vertex_no)

    def getNextObstacleVertexNo(self, vertex_no: Any) -> int:
        return self.get_next_obstacle_vertex(vertex_no)

    def getPrevObstacleVertexNo(self, vertex_no: Any) -> int:
        return self.get_prev_obstacle_vertex(vertex_no)

    def getTimeStep(self) -> float:
        return self.get_time_step()

    # Setters.
    def setAgentMaxNeighbors(self, agent_no: Any, max_neighbors: Any) -> None:
        self.set_agent_max_neighbors(agent_no, max_neighbors)

    def setAgentMaxSpeed(self, agent_no: Any, max_speed: Any) -> None:
        self.set_agent_max_speed(agent_no, max_speed)

    def setAgentNeighborDist(self, agent_no: Any, neighbor_dist: Any) -> None:
        self.set_agent_neighbor_dist(agent_no, neighbor_dist)

    setAgentPosition = OrcaCore.set_agent_position
    setAgentPrefVelocity = OrcaCore.set_agent_pref_velocity

    def setAgentRadius(self, agent_no: Any, radius: Any) -> None:
        self.set_agent_radius(agent_no, radius)

    def setAgentTimeHorizon(self, agent_no: Any, time_horizon: Any) -> None:
        self.set_agent_time_horizon(agent_no, time_horizon)

    def setAgentTimeHorizonObst(self, agent_no: Any, timeHorizonObst: Any) -> None:
        self.set_agent_time_horizon_obst(agent_no, timeHorizonObst)

    def setAgentCollabCoeff(self, agent_no: Any, collab_coeff: Any) -> None:
        """Only 0.5 (reciprocal ORCA, each agent takes half) is supported."""
        self._agent(agent_no)
        if _real(collab_coeff, "collab_coeff", positive=False) != 0.5:
            raise invalid("collab_coeff", "iavoid's ORCA is reciprocal: only 0.5 is supported")

    setAgentVelocity = OrcaCore.set_agent_velocity

    def setTimeStep(self, time_step: Any) -> None:
        self.set_time_step(time_step)
