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


# Python-RVO2's methods (sybrenstuvel/Python-RVO2, src/rvo2.pyx, and the
# fork with collaboration coefficients CrowdNav uses).
PYTHON_RVO2 = """
addAgent addObstacle clearObstacle removeObstacle doStep getAgentAgentNeighbor
getAgentMaxNeighbors getAgentMaxSpeed getAgentNeighborDist getAgentNumAgentNeighbors
getAgentNumObstacleNeighbors getAgentNumORCALines getAgentObstacleNeighbor getAgentORCALine
getAgentPosition getAgentPrefVelocity getAgentRadius getAgentTimeHorizon
getAgentTimeHorizonObst getAgentVelocity getGlobalTime getNumAgents getNumObstacleVertices
getObstacleVertex getNextObstacleVertexNo getPrevObstacleVertexNo getTimeStep
processObstacles queryVisibility setAgentDefaults setAgentMaxNeighbors setAgentMaxSpeed
setAgentNeighborDist setAgentPosition setAgentPrefVelocity setAgentRadius
setAgentTimeHorizon setAgentTimeHorizonObst setAgentVelocity setTimeStep
getAgentCollabCoeff setAgentCollabCoeff
""".split()

# Python-RVO2 getter -> the pyrvo method real RVO2 answers it with.
GETTERS = {
    "getAgentPosition": "get_agent_position", "getAgentVelocity": "get_agent_velocity",
    "getAgentPrefVelocity": "get_agent_pref_velocity", "getAgentRadius": "get_agent_radius",
    "getAgentMaxSpeed": "get_agent_max_speed", "getAgentNeighborDist": "get_agent_neighbor_dist",
    "getAgentMaxNeighbors": "get_agent_max_neighbors",
    "getAgentTimeHorizon": "get_agent_time_horizon",
    "getAgentTimeHorizonObst": "get_agent_time_horizon_obst",
    "getAgentNumAgentNeighbors": "get_agent_num_agent_neighbors",
    "getAgentNumORCALines": "get_agent_num_orca_lines",
}  # fmt: skip


def test_every_python_rvo2_method_is_there() -> None:
    missing = [m for m in PYTHON_RVO2 if not callable(getattr(rvo2.PyRVOSimulator, m, None))]
    assert missing == []


def test_setters_and_getters_agree_with_rvo2() -> None:
    """Every Python-RVO2 setter, then every getter, against real RVO2 (pyrvo),
    with Python-RVO2's return types (tuples for vectors)."""
    ours = rvo2.PyRVOSimulator(0.25, 15.0, 10, 10.0, 10.0, 0.5, 2.0, (0.5, 0.25))
    theirs = pyrvo.RVOSimulator(0.25, 15.0, 10, 10.0, 10.0, 0.5, 2.0, pyrvo.Vector2(0.5, 0.25))
    ours.addAgent((0.0, 0.0))
    ours.addAgent((3.0, 0.0), 12.0, 4, 3.0, 2.0, 0.75, 1.5, (0.125, 0.25))
    ours.setAgentDefaults(5.0, 3, 1.0, 1.5, 0.25, 1.0, (1.0, -1.0))
    ours.addAgent((-3.0, 3.0))
    theirs.add_agent((0.0, 0.0))
    theirs.add_agent((3.0, 0.0), 12.0, 4, 3.0, 2.0, 0.75, 1.5, (0.125, 0.25))
    theirs.set_agent_defaults(5.0, 3, 1.0, 1.5, 0.25, 1.0, (1.0, -1.0))
    theirs.add_agent((-3.0, 3.0))
    for sim, camel in ((ours, True), (theirs, False)):
        calls = [
            ("setAgentRadius", "set_agent_radius", 0, 0.625),
            ("setAgentMaxSpeed", "set_agent_max_speed", 0, 2.5),
            ("setAgentNeighborDist", "set_agent_neighbor_dist", 0, 9.0),
            ("setAgentMaxNeighbors", "set_agent_max_neighbors", 0, 6),
            ("setAgentTimeHorizon", "set_agent_time_horizon", 0, 4.0),
            ("setAgentTimeHorizonObst", "set_agent_time_horizon_obst", 0, 3.0),
            ("setAgentPosition", "set_agent_position", 1, (2.5, 0.5)),
            ("setAgentVelocity", "set_agent_velocity", 1, (-0.5, 0.0)),
            ("setAgentPrefVelocity", "set_agent_pref_velocity", 1, (-1.0, 0.0)),
        ]
        for c, s, i, v in calls:
            getattr(sim, c if camel else s)(i, v)
        (sim.setTimeStep if camel else sim.set_time_step)(0.125)
    assert ours.getTimeStep() == theirs.get_time_step() and ours.getNumAgents() == 3
    for _ in range(2):
        ours.doStep()
        theirs.do_step()
    assert ours.getGlobalTime() == theirs.get_global_time() == 0.25
    for camel, snake in GETTERS.items():
        for i in range(3):
            mine, real = getattr(ours, camel)(i), getattr(theirs, snake)(i)
            if hasattr(real, "to_tuple"):
                assert isinstance(mine, tuple)
                real = real.to_tuple()
            np.testing.assert_allclose(mine, real, rtol=1e-5, atol=1e-6, err_msg=f"{camel}({i})")


@pytest.mark.parametrize(
    "call, argument",
    [
        (lambda s: s.getAgentPosition(2), "agent_no"),
        (lambda s: s.setAgentPrefVelocity(-1, (0.0, 0.0)), "agent_no"),
        (lambda s: s.getAgentORCALine(9, 0), "agent_no"),
        (lambda s: s.setAgentPrefVelocity(0, (1.0,)), "pref_velocity"),
        (lambda s: s.setAgentVelocity(0, (1.0, 2.0, 3.0)), "velocity"),
        (lambda s: s.setAgentPosition(1, (0.0, float("nan"))), "position"),
        (lambda s: s.addAgent((float("inf"), 0.0)), "position"),
        (
            lambda s: s.addAgent((0.0, 0.0), 1.0, 2, 1.0, 1.0, 0.5, float("nan"), (0, 0)),
            "max_speed",
        ),
        (lambda s: s.setAgentRadius(0, float("nan")), "radius"),
        (lambda s: s.setTimeStep(float("nan")), "time_step"),
        (lambda s: s.addObstacle([(0.0, 0.0)]), "vertices"),
        (lambda s: s.addObstacle([]), "vertices"),
        (lambda s: s.addObstacle([(0.0, 0.0), (1.0, float("nan"))]), "vertices"),
        (lambda s: s.queryVisibility((0.0, 0.0), (1.0,)), "point2"),
        (lambda s: s.getObstacleVertex(0), "vertex_no"),
        (lambda s: s.getAgentAgentNeighbor(0, 5), "neighbor_no"),
        (lambda s: s.set_agent_positions(np.zeros((2, 3))), "positions"),
    ],
)
def test_bad_input_raises_named_errors(call: Any, argument: str) -> None:
    """Where Python-RVO2 crashes (an index past the end) or silently takes
    garbage: iavoid's named ValueError."""
    sim = rvo2.PyRVOSimulator(0.25, 15.0, 10, 10.0, 10.0, 0.5, 2.0)
    sim.addAgent((0.0, 0.0))
    sim.addAgent((3.0, 0.0))
    with pytest.raises(iavoid.InvalidArgumentError) as e:
        call(sim)
    assert isinstance(e.value, ValueError) and e.value.argument == argument
