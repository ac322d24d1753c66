"""Scenarios: the thesis tables' numbers exactly, generators, TOML validation."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from iavoid import scenarios
from iavoid.scenarios import (
    ScenarioError,
    concentric,
    from_dict,
    get,
    load,
    loads,
    rvo_circle,
    rvo_sphere,
    sphere,
)

# Table 6.3 (MAV 2's "-20.0" read as -2.0), 6.5, 6.7 (MAV 8's vy "1.18" read as 1.90),
# 7.3, 7.4, 7.5: position, velocity as printed.
TABLE_6_3 = [([-10.00, 0.00], [2.00, 0.00]), ([10.00, 0.00], [-2.00, 0.00])]
TABLE_6_5 = [
    ([-10.00, 0.00], [2.00, 0.00]),
    ([0.00, 10.00], [0.00, -2.00]),
    ([10.00, 0.00], [-2.00, 0.00]),
    ([0.00, -10.00], [0.00, 2.00]),
]
TABLE_6_7 = [
    ([-10.00, 0.00], [2.00, 0.00]),
    ([-8.09, 5.88], [1.61, -1.18]),
    ([-3.09, 9.51], [0.62, -1.90]),
    ([3.09, 9.51], [-0.62, -1.90]),
    ([8.09, 5.88], [-1.62, -1.18]),
    ([10.00, 0.00], [-2.00, 0.00]),
    ([8.09, -5.88], [-1.62, 1.18]),
    ([3.09, -9.51], [-0.62, 1.90]),
    ([-3.09, -9.51], [0.62, 1.90]),
    ([-8.09, -5.88], [1.62, 1.18]),
]
TABLE_7_3 = [([-10.00, 0.00, 0.00], [2.00, 0.00, 0.00]), ([-7.07, 7.07, 0.00], [1.41, -1.41, 0.00])]
TABLE_7_4 = [([-10.00, 0.00, 0.00], [2.00, 0.00, 0.00]), ([10.00, 0.00, 0.00], [-2.00, 0.00, 0.00])]
TABLE_7_5 = [
    ([-10.00, 0.00, 0.00], [2.00, 0.00, 0.00]),
    ([5.00, 8.66, 0.00], [-1.00, -1.73, 0.00]),
    ([5.00, -8.66, 0.00], [-1.00, 1.73, 0.00]),
]


@pytest.mark.parametrize(
    "name, table",
    [
        ("direct2d", TABLE_6_3),
        ("four_agent", TABLE_6_5),
        ("ten_agent", TABLE_6_7),
        ("overlap3d", TABLE_7_3),
        ("direct3d", TABLE_7_4),
        ("three_agent3d", TABLE_7_5),
    ],
)
def test_initial_conditions_are_the_tables(name: str, table: list) -> None:
    s = get(name)
    assert s.positions.tolist() == [p for p, _ in table]
    assert s.velocities.tolist() == [v for _, v in table]
    assert s.waypoint_counts.tolist() == [1] * len(table)
    # Every waypoint is antipodal: on the line through the origin, on the far side.
    for p, w in zip(s.positions, s.waypoints[:, 0]):
        assert np.linalg.norm(
            np.cross(np.append(p, 0)[:3], np.append(w, 0)[:3])
        ) < 0.05 * np.linalg.norm(w)
        assert float(np.dot(p, w)) < 0


def test_2d_parameters_are_table_6_1() -> None:
    for name in ("direct2d", "four_agent", "ten_agent", "concentric:5"):
        s = get(name)
        assert (s.dim, s.dt, s.max_steps, s.neighbor_dist, s.turn_rate) == (
            2,
            0.25,
            1000,
            15.0,
            0.25,
        )
        assert (
            np.all(s.radius == 0.5) and np.all(s.max_speed == 4.0) and np.all(s.pref_speed == 2.0)
        )
        assert s.tolerance == 1e-3 and s.perturb_position == 0.5 and s.perturb_velocity == 0.0
        rep = s.sensor("representative")
        assert (rep.sigma_angle, rep.sigma_range, rep.sigma_velocity, rep.sigma_position) == (
            5.208e-5,
            0.5,
            0.5,
            0.5,
        )
        assert rep.confidence == 3.0 and s.sensor("ideal").is_ideal
        # Waypoints on the 20 m ring.
        assert np.allclose(np.linalg.norm(s.waypoints[:, 0], axis=-1), 20.0)


def test_3d_parameters_are_table_7_2() -> None:
    for name in ("overlap3d", "direct3d", "three_agent3d", "sphere:7"):
        s = get(name)
        assert (s.dim, s.dt, s.neighbor_dist, s.turn_rate) == (3, 0.2, 15.0, 0.25)
        assert (
            np.all(s.radius == 0.5) and np.all(s.max_speed == 4.0) and np.all(s.pref_speed == 2.0)
        )
        assert s.perturb_position == 0.5 and s.perturb_velocity == 0.5
        rep = s.sensor("representative")
        assert (rep.sigma_angle, rep.sigma_range, rep.sigma_velocity, rep.sigma_position) == (
            5.208e-5,
            0.1,
            0.5,
            0.5,
        )


def test_concentric_ten_rounds_to_table_6_7() -> None:
    """The ring generator reproduces Table 6.7 to its two printed decimals, except the
    two printing slips: MAV 2 vx (1.618 printed 1.61) and MAV 8 vy (1.90 printed 1.18)."""
    s = concentric(10)
    for i, (p, v) in enumerate(TABLE_6_7):
        assert np.round(s.positions[i], 2).tolist() == p
        expected_v = list(v)
        if i == 1:
            expected_v[0] = 1.62
        if i == 7:
            expected_v[1] = 1.90  # the table's typo
        assert np.round(s.velocities[i], 2).tolist() == pytest.approx(expected_v)
    assert np.allclose(s.waypoints[:, 0], -2.0 * s.positions)
    assert np.allclose(get("ten_agent").waypoints, s.waypoints)


def test_concentric_convention_matches_direct_and_four_agent() -> None:
    assert np.allclose(concentric(2).positions, get("direct2d").positions)
    assert np.allclose(concentric(2).waypoints, get("direct2d").waypoints)
    assert np.allclose(concentric(4).positions, get("four_agent").positions)
    assert np.allclose(concentric(4).velocities, get("four_agent").velocities)
    assert np.allclose(concentric(3).positions, [[-10, 0], [5, 8.660254], [5, -8.660254]])


def test_sphere_is_even_and_antipodal() -> None:
    s = sphere(40)
    assert np.allclose(np.linalg.norm(s.positions, axis=1), 10.0)
    assert np.allclose(s.waypoints[:, 0], -1.5 * s.positions)
    d = np.linalg.norm(s.positions[:, None] - s.positions[None], axis=-1) + np.eye(40) * 1e9
    nearest = d.min(axis=1)
    assert nearest.max() / nearest.min() < 2.0  # evenly spread
    assert np.allclose(s.velocities, -0.2 * s.positions)


def test_rvo_examples() -> None:
    c = rvo_circle()
    assert c.n_agents == 250 and c.dt == 0.25 and c.max_neighbors == 10 and c.neighbor_dist == 15.0
    assert np.all(c.radius == 1.5) and np.all(c.max_speed == 2.0) and math.isinf(c.turn_rate)
    assert np.allclose(np.linalg.norm(c.positions, axis=1), 200.0)
    assert np.allclose(c.waypoints[:, 0], -c.positions)
    assert c.reach_distance[0] == pytest.approx(1.5)
    assert c.solver_params["orca"]
    s = rvo_sphere()
    assert s.dim == 3 and s.dt == 0.125 and s.n_agents == 812
    assert np.allclose(np.linalg.norm(s.positions, axis=1), 100.0, atol=1e-3)
    assert s.reach_distance[0] == pytest.approx(3.0)


def test_builtin_toml_files_round_trip() -> None:
    root = Path(scenarios.__file__).parent
    files = sorted(root.glob("*.toml"))
    assert {f.stem for f in files} == {
        "direct2d",
        "four_agent",
        "ten_agent",
        "overlap3d",
        "direct3d",
        "three_agent3d",
    }
    for f in files:
        a, b = load(f), get(f.stem)
        assert np.array_equal(a.positions, b.positions) and a.name == b.name


def test_get_errors() -> None:
    with pytest.raises(ValueError, match="unknown scenario"):
        get("nope")
    with pytest.raises(ValueError, match="integer"):
        get("concentric:x")
    with pytest.raises(ScenarioError, match="n"):
        get("concentric:1")


def test_perturbation_moves_agents_and_waypoints() -> None:
    s = get("direct2d")
    z = np.ones((1, 2, 2))
    p, w, v = s.perturbed(z, np.ones((1, 2, 1, 2)), z)
    assert np.allclose(p - s.positions, 0.5) and np.allclose(w - s.waypoints, 0.5)
    assert np.array_equal(v[0], s.velocities)  # 2D: no velocity perturbation
    p3, _, v3 = get("direct3d").perturbed(
        np.ones((1, 2, 3)), np.ones((1, 2, 1, 3)), np.ones((1, 2, 3))
    )
    assert np.allclose(v3 - get("direct3d").velocities, 0.5)


def test_with_params_validates() -> None:
    s = get("direct2d").with_params(turn_rate=0.5, max_steps=10)
    assert s.turn_rate == 0.5 and s.max_steps == 10
    with pytest.raises(ScenarioError, match="dt"):
        get("direct2d").with_params(dt=0.0)
    with pytest.raises(ValueError, match="unknown"):
        get("direct2d").with_params(colour=1)


BASE = """
name = "t"
dim = 2
[[agents]]
position = [0.0, 0.0]
waypoints = [[1.0, 0.0], [2.0, 0.0]]
[[agents]]
position = [5.0, 0.0]
waypoints = [[0.0, 0.0]]
radius = 0.7
"""


def test_toml_minimal_defaults_and_padding() -> None:
    s = loads(BASE)
    assert s.waypoint_counts.tolist() == [2, 1]
    assert s.waypoints.shape == (2, 2, 2) and s.waypoints[1, 1].tolist() == [0.0, 0.0]
    assert s.radius.tolist() == [0.5, 0.7] and s.agent_names == ("agent1", "agent2")
    assert s.sensing["representative"].sigma_range == 0.5
    assert (
        s.idle_at_goal
        and not loads(BASE.replace("dim = 2", "dim = 2\nidle_at_goal = false")).idle_at_goal
    )


@pytest.mark.parametrize(
    "text, field",
    [
        ('name = "t"\ndim = 4\n', "dim"),
        ("dim = 2\n", "name"),
        ('name = "t"\ndim = 2\ncolour = 1\n', "colour"),
        ('name = "t"\ndim = 2\n', "agents"),
        (BASE.replace("position = [5.0, 0.0]", 'position = [5.0, "x"]'), "agents[1].position[1]"),
        (BASE.replace("position = [5.0, 0.0]", "position = [5.0]"), "agents[1].position"),
        (BASE.replace("waypoints = [[0.0, 0.0]]", "waypoints = []"), "agents[1].waypoints"),
        (BASE.replace("radius = 0.7", "radius = -0.7"), "agents[1].radius"),
        (BASE.replace("radius = 0.7", "speed = 1"), "agents[1].speed"),
        (BASE.replace("dim = 2", "dim = 2\ndt = 0.0"), "dt"),
        (BASE.replace("dim = 2", "dim = 2\nmax_steps = 2.5"), "max_steps"),
        (BASE.replace("dim = 2", "dim = 2\nturn_rate = -1.0"), "turn_rate"),
        (BASE.replace("dim = 2", "dim = 2\nidle_at_goal = 1"), "idle_at_goal"),
        (BASE + "[sensing.representative]\nrange = -0.1\n", "sensing.representative.range"),
        (BASE + "[sensing.representative]\nwobble = 1\n", "sensing.representative.wobble"),
        (BASE + '[sensing.ideal]\nvelocity_model = "x"\n', "sensing.ideal.velocity_model"),
        (BASE + "[perturbation]\nposition = -1.0\n", "perturbation.position"),
        (BASE + "[solver.orca]\ntime_horizon = [1]\n", "solver.orca.time_horizon"),
        ("name = \n", "<toml>"),
    ],
)
def test_toml_errors_name_the_field(text: str, field: str) -> None:
    with pytest.raises(ScenarioError) as info:
        loads(text, source="x.toml")
    assert info.value.field == field
    assert field in str(info.value) and "x.toml" in str(info.value)


def test_toml_sensing_override_and_solver_params() -> None:
    s = loads(
        BASE
        + '[sensing.representative]\nrange = 0.2\nvelocity_model = "differenced"\n'
        + "[solver.orca]\ntime_horizon = 5.0\n"
    )
    rep = s.sensor("representative")
    assert (
        rep.sigma_range == 0.2
        and rep.sigma_angle == 5.208e-5
        and rep.velocity_model == "differenced"
    )
    assert s.solver_params == {"orca": {"time_horizon": 5.0}}


def test_from_dict_rejects_non_tables() -> None:
    with pytest.raises(ScenarioError, match="agents\\[0\\]"):
        from_dict({"name": "t", "dim": 2, "agents": [3]})


@pytest.mark.parametrize("name", ["sphere", "concentric"])
def test_large_generated_scenarios_cost_arrays_not_python_objects(name: str) -> None:
    # Issue 18, item 4's sibling: sphere:N built N per-agent waypoint lists of Python
    # floats (~590 B an agent at its peak; sphere:10000000 ran out of 8 GB).
    import tracemalloc

    n = 50_000
    tracemalloc.start()
    s = scenarios.get(f"{name}:{n}")
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert s.n_agents == n and s.waypoints.shape == (n, 1, s.dim)
    assert peak < 400 * n, peak / n
    reach = 20.0 if name == "concentric" else 15.0  # antipodal, on the waypoint radius
    np.testing.assert_allclose(s.waypoints[:, 0], -reach / 10.0 * s.positions, atol=1e-12)
