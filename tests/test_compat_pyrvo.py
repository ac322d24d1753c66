"""iavoid.compat.pyrvo against real pyrvo 0.4.3: RVO2's Circle and Blocks
examples, written once against pyrvo's API, run on both.

"Step by step": every step starts both simulators from the same state (the
shim is set to pyrvo's float32 positions and velocities through the API's
own setters), and the new velocities must agree to 1e-3 m/s, the tolerance
of tests/test_orca_pyrvo.py. As there, a few agents per run may differ
where pyrvo's float32 arithmetic cannot decide (its least-violation
fallback between nearly opposite constraints): at most 0.5 % of the
agent-steps, and never on the first step. The introspection queries (agent
and obstacle neighbours, ORCA lines, obstacle vertices, visibility) must
agree too.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
import pytest

import iavoid
import iavoid.compat.pyrvo as shim

pyrvo = pytest.importorskip("pyrvo", reason="pyrvo is a test extra: pip install '.[test]'")

TOL = 1e-3


def setup_circle(m: Any, n: int = 250) -> tuple[Any, np.ndarray]:
    """RVO2's Circle example: n agents on a ring of radius 200, goals antipodal."""
    sim = m.RVOSimulator()
    sim.set_time_step(0.25)
    sim.set_agent_defaults(15.0, 10, 10.0, 10.0, 1.5, 2.0)
    goals = []
    for i in range(n):
        a = 2.0 * np.pi * i / n
        sim.add_agent((200.0 * np.cos(a), 200.0 * np.sin(a)))
        goals.append((-200.0 * np.cos(a), -200.0 * np.sin(a)))
    return sim, np.array(goals)


BLOCKS = [
    [(-10.0, 40.0), (-40.0, 40.0), (-40.0, 10.0), (-10.0, 10.0)],
    [(10.0, 40.0), (10.0, 10.0), (40.0, 10.0), (40.0, 40.0)],
    [(10.0, -40.0), (40.0, -40.0), (40.0, -10.0), (10.0, -10.0)],
    [(-10.0, -40.0), (-10.0, -10.0), (-40.0, -10.0), (-40.0, -40.0)],
]


def setup_blocks(m: Any) -> tuple[Any, np.ndarray]:
    """RVO2's Blocks example: four 5 × 5 groups cross between four blocks."""
    sim = m.RVOSimulator()
    sim.set_time_step(0.25)
    sim.set_agent_defaults(15.0, 10, 5.0, 5.0, 2.0, 2.0)
    goals = []
    for i in range(5):
        for j in range(5):
            for sx, sy in ((1, 1), (-1, 1), (1, -1), (-1, -1)):
                sim.add_agent((sx * (55.0 + 10.0 * i), sy * (55.0 + 10.0 * j)))
                goals.append((-sx * 75.0, -sy * 75.0))
    for block in BLOCKS:
        sim.add_obstacle(block)
    sim.process_obstacles()
    return sim, np.array(goals)


def pref(sim: Any, goals: np.ndarray) -> np.ndarray:
    """Towards the goal at unit speed, slower within 1 m (the examples' rule)."""
    pos = np.array([sim.get_agent_position(i).to_tuple() for i in range(sim.get_num_agents())])
    g = goals - pos
    d = np.linalg.norm(g, axis=1, keepdims=True)
    return np.where(d > 1.0, g / np.maximum(d, 1e-300), g)


def lockstep(setup: Callable[[Any], tuple[Any, np.ndarray]], steps: int) -> tuple[float, int, int]:
    """Run both from the same state every step; (largest agreed |Δv|, agent-steps
    over TOL, agent-steps)."""
    theirs, goals = setup(pyrvo)
    ours, _ = setup(shim)
    n = theirs.get_num_agents()
    worst, over = 0.0, 0
    for step in range(steps):
        p = pref(theirs, goals)
        for i in range(n):
            theirs.set_agent_pref_velocity(i, tuple(p[i]))
            ours.set_agent_pref_velocity(i, tuple(p[i]))
            ours.set_agent_position(i, theirs.get_agent_position(i).to_tuple())
            ours.set_agent_velocity(i, theirs.get_agent_velocity(i).to_tuple())
        theirs.do_step()
        ours.do_step()
        v_theirs = np.array([theirs.get_agent_velocity(i).to_tuple() for i in range(n)])
        err = np.linalg.norm(ours.velocities - v_theirs, axis=1)
        bad = err > TOL
        assert not (step == 0 and bad.any()), f"first step differs: {err.max()}"
        over += int(bad.sum())
        worst = max(worst, float(err[~bad].max(initial=0.0)))
        assert ours.get_global_time() == pytest.approx(theirs.get_global_time())
    return worst, over, n * steps


@pytest.mark.parametrize(
    "name, setup, steps", [("circle", setup_circle, 500), ("blocks", setup_blocks, 600)]
)
def test_examples_agree_step_by_step(name: str, setup: Any, steps: int) -> None:
    worst, over, total = lockstep(setup, steps)
    print(f"{name}: {total} agent-steps, max |Δv| {worst:.3g} m/s, over {TOL}: {over}")
    assert worst <= TOL
    assert over <= 0.005 * total


def test_free_running_circle_tracks_pyrvo() -> None:
    """Without re-synchronising, Circle's trajectories stay within float32
    noise of pyrvo's for the first 200 steps (before the crowd meets): pyrvo
    rounds each position to float32 every step, so the gap may grow by up to
    two float32 ulps of a 200 m coordinate a step."""
    theirs, goals = setup_circle(pyrvo)
    ours, _ = setup_circle(shim)
    n = theirs.get_num_agents()
    for _ in range(200):
        theirs_p = pref(theirs, goals)
        ours.set_agent_pref_velocities(pref(ours, goals))
        for i in range(n):
            theirs.set_agent_pref_velocity(i, tuple(theirs_p[i]))
        theirs.do_step()
        ours.do_step()
    pos = np.array([theirs.get_agent_position(i).to_tuple() for i in range(n)])
    gap = float(np.max(np.abs(ours.positions - pos)))
    print(f"free-running Circle, 200 steps: largest position gap {gap:.3g} m")
    assert gap <= 200 * 2 * float(np.spacing(np.float32(200.0)))


def test_queries_agree_with_pyrvo() -> None:
    """Neighbours, ORCA lines, obstacle neighbours, the processed obstacle
    outline (with RVO2's split vertices) and visibility, in the Blocks world
    after 150 steps and on a world whose obstacles RVO2 splits."""
    theirs, goals = setup_blocks(pyrvo)
    ours, _ = setup_blocks(shim)
    n = theirs.get_num_agents()
    for _ in range(150):
        p = pref(theirs, goals)
        for i in range(n):
            theirs.set_agent_pref_velocity(i, tuple(p[i]))
            ours.set_agent_pref_velocity(i, tuple(p[i]))
            ours.set_agent_position(i, theirs.get_agent_position(i).to_tuple())
            ours.set_agent_velocity(i, theirs.get_agent_velocity(i).to_tuple())
        before = ours.positions  # what the step's neighbour search saw
        theirs.do_step()
        ours.do_step()
    lines_seen = obstacle_seen = 0
    for i in range(n):
        k = theirs.get_agent_num_agent_neighbors(i)
        assert ours.get_agent_num_agent_neighbors(i) == k
        mine = [ours.get_agent_agent_neighbor(i, j) for j in range(k)]
        # The same agents, nearest first (RVO2's k-d tree orders ties its own way).
        assert sorted(mine) == sorted(theirs.get_agent_agent_neighbor(i, j) for j in range(k))
        d = np.linalg.norm(before[mine] - before[i], axis=1)
        assert np.all(np.diff(d) >= 0.0)
        k = theirs.get_agent_num_obstacle_neighbors(i)
        obstacle_seen += k
        assert ours.get_agent_num_obstacle_neighbors(i) == k
        assert [ours.get_agent_obstacle_neighbor(i, j) for j in range(k)] == [
            theirs.get_agent_obstacle_neighbor(i, j) for j in range(k)
        ]
        k = theirs.get_agent_num_orca_lines(i)
        assert ours.get_agent_num_orca_lines(i) == k
        if mine != [theirs.get_agent_agent_neighbor(i, j) for j in range(len(mine))]:
            continue  # tied neighbours: the same lines in another order
        for j in range(k):
            lines_seen += 1
            np.testing.assert_allclose(
                np.array(ours.get_agent_orca_line(i, j)),
                np.array(theirs.get_agent_orca_line(i, j)),
                atol=1e-4,
            )
    assert lines_seen > n and obstacle_seen > 0
    # A long segment across both squares' lines: RVO2 splits edges.
    worlds = []
    for m in (pyrvo, shim):
        sim = m.RVOSimulator()
        for poly in (
            [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)],
            [(3.0, 0.0), (4.0, 0.0), (4.0, 1.0), (3.0, 1.0)],
            [(-1.0, 0.5), (5.0, 0.5)],
            [(2.0, -3.0), (2.5, 3.0)],
        ):
            sim.add_obstacle(poly)
        sim.process_obstacles()
        worlds.append(sim)
    a, b = worlds
    m = a.get_num_obstacle_vertices()
    assert b.get_num_obstacle_vertices() == m > 12
    for v in range(m):
        np.testing.assert_allclose(
            b.get_obstacle_vertex(v).to_tuple(), a.get_obstacle_vertex(v).to_tuple(), atol=1e-6
        )
        assert b.get_next_obstacle_vertex(v) == a.get_next_obstacle_vertex(v)
        assert b.get_prev_obstacle_vertex(v) == a.get_prev_obstacle_vertex(v)
    rng = np.random.default_rng(5)
    agree = 0
    for _ in range(300):
        p, q = tuple(rng.uniform(-2, 6, 2)), tuple(rng.uniform(-2, 6, 2))
        r = float(np.float32(rng.choice([0.0, 0.1, 0.5])))
        agree += a.query_visibility(p, q, r) == b.query_visibility(p, q, r)
    assert agree >= 299


def test_batch_extras_and_defaults() -> None:
    sim = shim.RVOSimulator(0.1, 10.0, 5, 2.0, 2.0, 0.3, 1.5, shim.Vector2(0.5, 0.0))
    for x in range(4):
        sim.add_agent((float(x), 0.0))
    sim.add_agent((9.0, 9.0), 3.0, 2, 1.0, 1.0, 0.4, 1.0)
    assert sim.get_agent_velocity(0) == shim.Vector2(0.5, 0.0)
    assert sim.get_agent_velocity(4).to_tuple() == (0.0, 0.0)
    assert sim.get_agent_max_neighbors(4) == 2 and sim.get_agent_radius(4) == 0.4
    sim.set_agent_pref_velocities(np.ones((5, 2)))
    assert sim.get_agent_pref_velocity(3).to_tuple() == (1.0, 1.0)
    sim.do_step()
    assert sim.positions.shape == sim.velocities.shape == (5, 2)
    # Per-agent parameters: each agent is decided with its own (RVO2's rule).
    alone = shim.RVOSimulator(0.1, 3.0, 2, 1.0, 1.0, 0.4, 1.0)
    alone.add_agent((9.0, 9.0))
    alone.set_agent_velocity(0, (0.0, 0.0))
    alone.set_agent_pref_velocity(0, (1.0, 1.0))
    alone.do_step()
    np.testing.assert_allclose(sim.velocities[4], alone.velocities[0])
    sim.clear_agents()
    assert sim.get_num_agents() == 0 and sim.get_global_time() == pytest.approx(0.1)


def test_parameters_set_between_steps_agree_with_pyrvo() -> None:
    """Per-agent parameters changed between steps (radius, speed, neighbour
    range and count, horizons) take effect at the next step, in lockstep with
    pyrvo; the queries about a step answer with the parameters it ran with,
    whatever is set after it (the shim caches parameters between changes)."""
    rng = np.random.default_rng(11)
    theirs, goals = setup_circle(pyrvo, 40)
    ours, _ = setup_circle(shim, 40)
    for sim in (theirs, ours):
        for i in range(40):  # a 30 m ring: the crowd meets within the run
            sim.set_agent_position(i, tuple(0.15 * np.array(sim.get_agent_position(i).to_tuple())))
    goals = 0.15 * goals
    setters = [
        ("set_agent_radius", lambda: float(rng.uniform(0.5, 2.0))),
        ("set_agent_max_speed", lambda: float(rng.uniform(0.5, 3.0))),
        ("set_agent_neighbor_dist", lambda: float(rng.uniform(2.0, 20.0))),
        ("set_agent_max_neighbors", lambda: int(rng.integers(0, 12))),
        ("set_agent_time_horizon", lambda: float(rng.uniform(1.0, 10.0))),
    ]
    over = changed = 0
    for step in range(120):
        if step % 10 == 5:
            for name, draw in setters:
                for i in rng.choice(40, 6, replace=False).tolist():
                    x = draw()
                    getattr(theirs, name)(i, x)
                    getattr(ours, name)(i, x)
                    changed += 1
        p = pref(theirs, goals)
        for i in range(40):
            theirs.set_agent_pref_velocity(i, tuple(p[i]))
            ours.set_agent_pref_velocity(i, [float(p[i, 0]), float(p[i, 1])])
            ours.set_agent_position(i, theirs.get_agent_position(i).to_tuple())
            ours.set_agent_velocity(i, theirs.get_agent_velocity(i).to_tuple())
        theirs.do_step()
        ours.do_step()
        v_theirs = np.array([theirs.get_agent_velocity(i).to_tuple() for i in range(40)])
        over += int((np.linalg.norm(ours.velocities - v_theirs, axis=1) > TOL).sum())
        if step % 10 == 9:
            counts = [theirs.get_agent_num_agent_neighbors(i) for i in range(40)]
            for i in range(40):
                theirs.set_agent_max_neighbors(i, 0)
                ours.set_agent_max_neighbors(i, 0)
            assert [ours.get_agent_num_agent_neighbors(i) for i in range(40)] == counts
            assert [theirs.get_agent_num_agent_neighbors(i) for i in range(40)] == counts
            assert sum(counts) > 0
            for i in range(40):
                theirs.set_agent_max_neighbors(i, 10)
                ours.set_agent_max_neighbors(i, 10)
    assert changed == 12 * 5 * 6
    assert over <= 0.005 * 40 * 120


@pytest.mark.parametrize(
    "call, argument",
    [
        (lambda s: s.get_agent_position(7), "agent_no"),
        (lambda s: s.set_agent_pref_velocity(-1, (0.0, 0.0)), "agent_no"),
        (lambda s: s.set_agent_pref_velocity(0, (1.0,)), "pref_velocity"),
        (lambda s: s.set_agent_position(0, (float("nan"), 0.0)), "position"),
        (lambda s: s.set_agent_velocity(1, [0.0, float("inf")]), "velocity"),
        (lambda s: s.set_agent_pref_velocity(1, [0.0, 1.0, 2.0]), "pref_velocity"),
        (lambda s: s.set_agent_pref_velocity(2, (0.0, 1.0)), "agent_no"),
        (lambda s: s.get_agent_velocity(np.int64(2)), "agent_no"),
        (lambda s: s.add_agent((1.0, 2.0, 3.0)), "position"),
        (lambda s: s.add_agent((0.0, 0.0), 1.0, 2, 1.0, 1.0, -1.0, 1.0), "radius"),
        (lambda s: s.add_obstacle([(0.0, 0.0)]), "vertices"),
        (lambda s: s.add_obstacle([]), "vertices"),
        (lambda s: s.add_obstacle([(0.0, 0.0), (0.0, 0.0)]), "obstacles"),
        (lambda s: s.set_agent_pref_velocities(np.zeros((3, 2))), "pref_velocities"),
        (lambda s: s.set_agent_pref_velocities([[0.0, 0.0], [np.inf, 0.0]]), "pref_velocities"),
        (lambda s: s.get_agent_agent_neighbor(0, 0), "neighbor_no"),
        (lambda s: s.get_obstacle_vertex(0), "vertex_no"),
        (lambda s: s.set_time_step(0.0), "time_step"),
        (lambda s: s.set_agent_max_neighbors(0, 1.5), "max_neighbors"),
    ],
)
def test_bad_input_raises_named_errors(call: Callable[[Any], Any], argument: str) -> None:
    sim = shim.RVOSimulator(0.25, 15.0, 10, 10.0, 10.0, 0.5, 2.0)
    sim.add_agent((0.0, 0.0))
    sim.add_agent((3.0, 0.0))
    with pytest.raises(iavoid.InvalidArgumentError) as e:
        call(sim)
    assert e.value.argument == argument


def test_step_without_time_step_or_defaults() -> None:
    sim = shim.RVOSimulator()
    with pytest.raises(iavoid.InvalidArgumentError, match="set_agent_defaults"):
        sim.add_agent((0.0, 0.0))
    sim.add_agent((0.0, 0.0), 1.0, 1, 1.0, 1.0, 0.5, 1.0)
    with pytest.raises(iavoid.InvalidArgumentError, match="set_time_step"):
        sim.do_step()


def public(cls: type) -> set[str]:
    return {k for k in dir(cls) if not k.startswith("_")}


def test_every_pyrvo_name_is_there() -> None:
    """Every public method and property of the installed pyrvo's
    ``RVOSimulator`` and ``Vector2`` exists on the shim's."""
    assert public(pyrvo.RVOSimulator) - public(shim.RVOSimulator) == set()
    assert public(pyrvo.Vector2) - public(shim.Vector2) == set()
    assert len(public(pyrvo.RVOSimulator)) >= 39


def build(m: Any) -> Any:
    """One world through every constructor, ``add_agent`` and
    ``set_agent_defaults`` form and every per-agent setter."""
    sim = m.RVOSimulator(0.25, 15.0, 10, 10.0, 10.0, 0.5, 2.0, m.Vector2(0.5, 0.25))
    sim.add_agent((0.0, 0.0))
    sim.add_agent([3.0, 0.0], 12.0, 4, 3.0, 2.0, 0.75, 1.5)
    sim.add_agent((3.0, 3.0), 12.0, 4, 3.0, 2.0, 0.75, 1.5, (0.125, 0.25))
    sim.set_agent_defaults(5.0, 3, 1.0, 1.5, 0.25, 1.0)
    sim.add_agent((-3.0, 3.0))
    sim.set_agent_defaults(5.0, 3, 1.0, 1.5, 0.25, 1.0, (1.0, -1.0))
    sim.add_agent((-3.0, -3.0))
    sim.set_agent_radius(0, 0.625)
    sim.set_agent_max_speed(0, 2.5)
    sim.set_agent_neighbor_dist(0, 9.0)
    sim.set_agent_max_neighbors(0, 6)
    sim.set_agent_time_horizon(0, 4.0)
    sim.set_agent_time_horizon_obst(0, 3.0)
    sim.set_agent_position(1, (2.5, 0.5))
    sim.set_agent_velocity(1, (-0.5, 0.0))
    sim.set_agent_pref_velocity(1, (-1.0, 0.0))
    sim.set_time_step(0.125)
    return sim


GETTERS = (
    "get_agent_position", "get_agent_velocity", "get_agent_pref_velocity",
    "get_agent_radius", "get_agent_max_speed", "get_agent_neighbor_dist",
    "get_agent_max_neighbors", "get_agent_time_horizon", "get_agent_time_horizon_obst",
)  # fmt: skip


def value(x: Any) -> Any:
    return x.to_tuple() if hasattr(x, "to_tuple") else x


def test_setters_and_getters_agree_with_pyrvo() -> None:
    """Every getter, after every setter, as pyrvo answers it (to float32)."""
    theirs, ours = build(pyrvo), build(shim)
    assert ours.get_num_agents() == theirs.get_num_agents() == 5
    assert ours.get_time_step() == theirs.get_time_step() == 0.125
    for name in GETTERS:
        for i in range(5):
            mine, real = value(getattr(ours, name)(i)), value(getattr(theirs, name)(i))
            np.testing.assert_allclose(mine, real, rtol=1e-6, err_msg=f"{name}({i})")
            kind = type(getattr(theirs, name)(i))
            assert type(getattr(ours, name)(i)).__name__ == kind.__name__, name
    for _ in range(3):
        theirs.do_step()
        ours.do_step()
    assert ours.get_global_time() == theirs.get_global_time() == 0.375
    for i in range(5):
        np.testing.assert_allclose(
            ours.get_agent_position(i).to_tuple(), theirs.get_agent_position(i).to_tuple(),
            atol=1e-5,
        )  # fmt: skip
    # Obstacle numbering before and after processing, visibility both ways.
    seen = []
    for sim in (theirs, ours):
        first = [sim.add_obstacle([(1.0, 1.0), (2.0, 1.0), (2.0, 2.0)]),
                 sim.add_obstacle([(5.0, -5.0), (5.0, 5.0)])]  # fmt: skip
        before = sim.get_num_obstacle_vertices()
        unprocessed = [sim.query_visibility((0.0, 1.5), (3.0, 1.5)),
                       sim.query_visibility((0.0, 0.0), (10.0, 0.0), 0.5)]  # fmt: skip
        sim.process_obstacles()
        processed = [sim.query_visibility((0.0, 1.5), (3.0, 1.5)),
                     sim.query_visibility((0.0, 0.0), (0.0, 3.0), 0.5),
                     sim.query_visibility((0.0, 0.0), (10.0, 0.0), 0.5)]  # fmt: skip
        walk = [sim.get_next_obstacle_vertex(v) for v in range(sim.get_num_obstacle_vertices())]
        seen.append((first, before, unprocessed, processed, walk))
    assert seen[1] == seen[0]
    # clear_agents: numbering starts again; time and obstacles stay.
    theirs.clear_agents()
    ours.clear_agents()
    assert ours.get_num_agents() == theirs.get_num_agents() == 0
    assert ours.add_agent((0.0, 0.0)) == theirs.add_agent((0.0, 0.0)) == 0
    assert ours.get_global_time() == theirs.get_global_time()
    assert ours.get_num_obstacle_vertices() == theirs.get_num_obstacle_vertices()


def test_vector2_as_pyrvo_has_it() -> None:
    """pyrvo 0.4.3's Vector2 has ``x``, ``y``, ``to_tuple``, ``from_list``,
    ``from_tuple``, a default constructor and its repr, and no operators;
    the shim's has those (same results) plus RVO2's C++ operators."""
    for x, y in ((0.0, 0.0), (3.0, -4.5), (0.125, 123456.0)):
        real, mine = pyrvo.Vector2(x, y), shim.Vector2(x, y)
        assert repr(mine) == repr(real) and str(mine) == str(real)
        assert mine.to_tuple() == real.to_tuple() and (mine.x, mine.y) == (real.x, real.y)
        assert (
            shim.Vector2.from_list([x, y]).to_tuple() == pyrvo.Vector2.from_list([x, y]).to_tuple()
        )
        assert shim.Vector2.from_tuple((x, y)).to_tuple() == real.to_tuple()
    assert shim.Vector2().to_tuple() == pyrvo.Vector2().to_tuple() == (0.0, 0.0)
    for v in (pyrvo.Vector2(1.0, 2.0), shim.Vector2(1.0, 2.0)):
        with pytest.raises(AttributeError):
            v.x = 3.0  # type: ignore[misc]
    a, b = shim.Vector2(3.0, 4.0), shim.Vector2(-1.0, 0.5)
    assert (a + b).to_tuple() == (2.0, 4.5) and (a - b).to_tuple() == (4.0, 3.5)
    assert a * b == -1.0 and (a * 2).to_tuple() == (2 * a).to_tuple() == (6.0, 8.0)
    assert (a / 2).to_tuple() == (1.5, 2.0) and (-a).to_tuple() == (-3.0, -4.0)
    assert abs(a) == 5.0 and tuple(a) == (3.0, 4.0) and a == shim.Vector2(3.0, 4.0)
