"""iavoid.compat.rvo2 (Python-RVO2's API) against real RVO2.

Python-RVO2 is not on PyPI, so its API is put over real pyrvo (same RVO2
2.0 core) by a small adapter here; Python-RVO2's example and RVO2's Blocks,
written against ``rvo2.PyRVOSimulator``, then run on both in lockstep and
must agree step by step to 1e-3 m/s (tests/test_compat_pyrvo.py's rule).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import iavoid
import iavoid.compat.rvo2 as rvo2

pyrvo = pytest.importorskip("pyrvo", reason="pyrvo is a test extra: pip install '.[test]'")

TOL = 1e-3


class RealRVO2:
    """Python-RVO2's API over pyrvo (what Python-RVO2 wraps: RVO2 2.0)."""

    def __init__(self, timeStep: float, neighborDist: float, maxNeighbors: int,
                 timeHorizon: float, timeHorizonObst: float, radius: float, maxSpeed: float,
                 velocity: tuple[float, float] = (0, 0)) -> None:  # fmt: skip
        self.sim = pyrvo.RVOSimulator(
            timeStep, neighborDist, maxNeighbors, timeHorizon, timeHorizonObst, radius,
            maxSpeed, pyrvo.Vector2(*velocity),
        )  # fmt: skip

    def addAgent(self, pos: Any, *params: Any) -> int:
        return int(self.sim.add_agent(list(pos), *params))

    def addObstacle(self, vertices: Any) -> int:
        return int(self.sim.add_obstacle([list(v) for v in vertices]))

    def processObstacles(self) -> None:
        self.sim.process_obstacles()

    def doStep(self) -> None:
        self.sim.do_step()

    def getNumAgents(self) -> int:
        return int(self.sim.get_num_agents())

    def getGlobalTime(self) -> float:
        return float(self.sim.get_global_time())

    def getAgentPosition(self, i: int) -> tuple[float, float]:
        return self.sim.get_agent_position(i).to_tuple()  # type: ignore[no-any-return]

    def getAgentVelocity(self, i: int) -> tuple[float, float]:
        return self.sim.get_agent_velocity(i).to_tuple()  # type: ignore[no-any-return]

    def setAgentPrefVelocity(self, i: int, v: tuple[float, float]) -> None:
        self.sim.set_agent_pref_velocity(i, list(v))

    def getAgentORCALine(self, i: int, j: int) -> tuple[float, float, float, float]:
        (dx, dy), (px, py) = self.sim.get_agent_orca_line(i, j)
        return px, py, dx, dy

    def getAgentNumORCALines(self, i: int) -> int:
        return int(self.sim.get_agent_num_orca_lines(i))

    def getNumObstacleVertices(self) -> int:
        return int(self.sim.get_num_obstacle_vertices())


def example(cls: Any) -> tuple[Any, list[tuple[float, float]]]:
    """Python-RVO2's example.py world (without its collab coefficient)."""
    sim = cls(1 / 60.0, 1.5, 5, 1.5, 2, 0.4, 2)
    sim.addAgent((0, 0))
    sim.addAgent((1, 0))
    sim.addAgent((1, 1))
    sim.addAgent((0, 1), 1.5, 5, 1.5, 2, 0.4, 2, (0, 0))
    sim.addObstacle([(0.1, 0.1), (-0.1, 0.1), (-0.1, -0.1)])
    sim.processObstacles()
    return sim, [(1, 1), (-1, 1), (-1, -1), (1, -1)]


def blocks(cls: Any) -> tuple[Any, np.ndarray]:
    """RVO2's Blocks through Python-RVO2's API."""
    sim = cls(0.25, 15.0, 10, 5.0, 5.0, 2.0, 2.0)
    goals = []
    for i in range(5):
        for j in range(5):
            for sx, sy in ((1, 1), (-1, 1), (1, -1), (-1, -1)):
                sim.addAgent((sx * (55.0 + 10.0 * i), sy * (55.0 + 10.0 * j)))
                goals.append((-sx * 75.0, -sy * 75.0))
    for block in (
        [(-10.0, 40.0), (-40.0, 40.0), (-40.0, 10.0), (-10.0, 10.0)],
        [(10.0, 40.0), (10.0, 10.0), (40.0, 10.0), (40.0, 40.0)],
        [(10.0, -40.0), (40.0, -40.0), (40.0, -10.0), (10.0, -10.0)],
        [(-10.0, -40.0), (-10.0, -10.0), (-40.0, -10.0), (-40.0, -40.0)],
    ):
        sim.addObstacle(block)
    sim.processObstacles()
    return sim, np.array(goals)


def test_python_rvo2_example_agrees() -> None:
    ours, prefs = example(rvo2.PyRVOSimulator)
    theirs, _ = example(RealRVO2)
    assert ours.getNumObstacleVertices() == theirs.getNumObstacleVertices() == 3
    for i, v in enumerate(prefs):
        ours.setAgentPrefVelocity(i, v)
        theirs.setAgentPrefVelocity(i, v)
    for _ in range(20):
        ours.doStep()
        theirs.doStep()
        for i in range(4):
            assert np.allclose(ours.getAgentPosition(i), theirs.getAgentPosition(i), atol=1e-4)
        assert ours.getGlobalTime() == pytest.approx(theirs.getGlobalTime())
    assert isinstance(ours.getAgentPosition(0), tuple)


def test_blocks_agrees_step_by_step() -> None:
    ours, goals = blocks(rvo2.PyRVOSimulator)
    theirs, _ = blocks(RealRVO2)
    n = ours.getNumAgents()
    over = 0
    for step in range(400):
        pos = np.array([theirs.getAgentPosition(i) for i in range(n)])
        g = goals - pos
        d = np.linalg.norm(g, axis=1, keepdims=True)
        pref = np.where(d > 1.0, g / d, g)
        for i in range(n):
            ours.setAgentPosition(i, theirs.getAgentPosition(i))
            ours.setAgentVelocity(i, theirs.getAgentVelocity(i))
            ours.setAgentPrefVelocity(i, tuple(pref[i]))
            theirs.setAgentPrefVelocity(i, tuple(pref[i]))
        ours.doStep()
        theirs.doStep()
        err = np.linalg.norm(
            np.array([ours.getAgentVelocity(i) for i in range(n)])
            - np.array([theirs.getAgentVelocity(i) for i in range(n)]),
            axis=1,
        )
        over += int(np.sum(err > TOL))
        if step == 100:
            for i in range(0, n, 7):
                k = theirs.getAgentNumORCALines(i)
                assert ours.getAgentNumORCALines(i) == k
                # The same lines; tied neighbours may come in another order.
                mine = np.array(sorted(ours.getAgentORCALine(i, j) for j in range(k)))
                real = np.array(sorted(theirs.getAgentORCALine(i, j) for j in range(k)))
                assert np.allclose(mine, real, atol=1e-4)
    assert over <= 0.005 * n * 400


def test_rvo2_api_rules() -> None:
    sim = rvo2.PyRVOSimulator(0.25, 15.0, 10, 10.0, 10.0, 0.5, 2.0)
    a = sim.addAgent((0.0, 0.0))
    with pytest.raises(iavoid.InvalidArgumentError, match="pass all parameters"):
        sim.addAgent((1.0, 0.0), 15.0, 10, 10.0, 10.0, 0.5, 2.0)
    with pytest.raises(iavoid.InvalidArgumentError) as e:
        sim.getAgentPosition(5)
    assert e.value.argument == "agent_no"
    with pytest.raises(iavoid.InvalidArgumentError):
        sim.addObstacle([(0.0, 0.0)])
    assert sim.getAgentCollabCoeff(a) == 0.5
    sim.setAgentCollabCoeff(a, 0.5)
    with pytest.raises(iavoid.InvalidArgumentError, match="reciprocal"):
        sim.setAgentCollabCoeff(a, 0.1)
    first = sim.addObstacle([(5.0, -1.0), (6.0, -1.0), (6.0, 1.0)])
    second = sim.addObstacle([(8.0, -1.0), (9.0, -1.0)])
    sim.processObstacles()
    assert sim.getNumObstacleVertices() == 5
    assert not sim.queryVisibility((0.0, 0.0), (10.0, 0.0))
    sim.removeObstacle(first)
    assert sim.getNumObstacleVertices() == 2
    assert sim.getObstacleVertex(0) == (8.0, -1.0)
    assert sim.getNextObstacleVertexNo(0) == 1 and sim.getPrevObstacleVertexNo(0) == 1
    with pytest.raises(iavoid.InvalidArgumentError):
        sim.removeObstacle(second + 7)
    sim.clearObstacle()
    assert sim.getNumObstacleVertices() == 0 and sim.queryVisibility((0.0, 0.0), (10.0, 0.0))
