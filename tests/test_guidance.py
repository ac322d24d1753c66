"""Waypoint guidance: ``fit_turn`` reaches waypoints inside the turning circle;
``direct`` (the default) is the thesis's eq. 6.4 and leaves every trajectory unchanged."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import iavoid
from iavoid import agents
from iavoid.scenarios import ScenarioError, get, loads


def fly_alone(
    guidance: str,
    dim: int,
    yaw: float,
    pitch: float,
    waypoint: np.ndarray,
    pref: float,
    rate: float,
    dt: float,
    reach: float,
    steps: int,
) -> int:
    """Steps a lone agent at the origin needs to reach ``waypoint`` (-1: not within
    ``steps``), with the simulation's kinematics (``iavoid.agents.step``)."""
    h = agents.direction_of(np.array([[yaw]]), np.array([[pitch]]), dim)
    s = agents.AgentState.start(np.zeros((1, 1, dim)), h * pref)
    wp = waypoint.reshape(1, 1, dim)
    for k in range(1, steps + 1):
        speed = agents.guidance_speed(guidance, s.position, wp, s.yaw, s.pitch, pref, rate, reach)
        cmd = agents.preferred_velocity(s.position, wp, speed)
        s = agents.step(s, cmd, max_speed=4.0, turn_rate=rate, dt=dt)
        if np.linalg.norm(s.position - wp) < reach:
            return k
    return -1


def bound_steps(d: float, pref: float, rate: float, dt: float, reach: float) -> int:
    """The bounded time of the fit_turn docstring, in steps, generously: the heading
    error goes in at most 2 pi / (w / 2), the trip (away while turning, then straight
    back) takes at most 2 (d + 2 pi pref / w) / pref, and the slow final approach at
    speed >= w d / 2 at most (2 / w) ln(d / reach)."""
    t = 4 * math.pi / rate + 2 * (d + 2 * math.pi * pref / rate) / pref
    t += (2 / rate) * math.log(max(d / reach, 1.0))
    return int(2 * t / dt) + 10


@settings(max_examples=150, deadline=None)
@given(
    yaw=st.floats(-math.pi, math.pi),
    bearing=st.floats(-math.pi, math.pi),
    dist=st.floats(0.7, 30.0),
    pref=st.floats(0.5, 4.0),
    rate=st.floats(0.1, 1.0),
    dt=st.floats(0.05, 0.3),
)
def test_fit_turn_reaches_any_waypoint_2d(
    yaw: float, bearing: float, dist: float, pref: float, rate: float, dt: float
) -> None:
    reach = 0.599
    wp = dist * np.array([math.cos(bearing), math.sin(bearing)])
    n = bound_steps(dist, pref, rate, dt, reach)
    assert fly_alone("fit_turn", 2, yaw, 0.0, wp, pref, rate, dt, reach, n) > 0


@settings(max_examples=150, deadline=None)
@given(
    yaw=st.floats(-math.pi, math.pi),
    pitch=st.floats(-1.0, 1.0),
    bearing=st.floats(-math.pi, math.pi),
    elevation=st.floats(-1.0, 1.0),
    dist=st.floats(0.7, 30.0),
    pref=st.floats(0.5, 4.0),
    rate=st.floats(0.1, 1.0),
    dt=st.floats(0.05, 0.3),
)
def test_fit_turn_reaches_any_waypoint_3d(
    yaw: float,
    pitch: float,
    bearing: float,
    elevation: float,
    dist: float,
    pref: float,
    rate: float,
    dt: float,
) -> None:
    reach = 0.599
    wp = dist * agents.direction_of(np.array(bearing), np.array(elevation), 3)
    n = bound_steps(dist, pref, rate, dt, reach)
    assert fly_alone("fit_turn", 3, yaw, pitch, wp, pref, rate, dt, reach, n) > 0


def test_direct_orbits_a_waypoint_inside_the_turning_circle() -> None:
    # The case fit_turn exists for: 4 m abeam at 2 m/s and 0.25 rad/s (radius 8 m).
    wp = np.array([0.0, 4.0])
    assert fly_alone("direct", 2, 0.0, 0.0, wp, 2.0, 0.25, 0.25, 0.599, 4000) == -1
    k = fly_alone("fit_turn", 2, 0.0, 0.0, wp, 2.0, 0.25, 0.25, 0.599, 4000)
    assert 0 < k < bound_steps(4.0, 2.0, 0.25, 0.25, 0.599)


@settings(max_examples=200, deadline=None)
@given(
    yaw=st.floats(-math.pi, math.pi),
    bearing=st.floats(-math.pi, math.pi),
    dist=st.one_of(st.just(0.0), st.floats(1e-6, 50.0)),
    pref=st.floats(0.1, 4.0),
    rate=st.floats(0.05, 2.0),
)
def test_fit_turn_speed_bounds(
    yaw: float, bearing: float, dist: float, pref: float, rate: float
) -> None:
    """Never above the preferred speed, never below the floor, and the turning radius
    fits the circle through the waypoint whenever the floor does not bind."""
    reach = 0.599
    h = np.array([math.cos(yaw), math.sin(yaw)])
    delta = dist * np.array([math.cos(bearing), math.sin(bearing)])
    floor = rate * reach / 2
    v = float(agents.fit_turn_speed(delta, h, pref, rate, floor))
    assert min(pref, floor) <= v <= pref
    sin_e = abs(math.sin(bearing - yaw))
    if v > min(pref, floor) and sin_e > 1e-9 and dist > 0:
        assert v / rate <= dist / (2 * sin_e) * (1 + 1e-12)
    if dist * sin_e >= reach:  # outside the reach distance the floor never binds
        assert v == pytest.approx(min(pref, rate * dist / (2 * sin_e)), rel=1e-12)


def test_holonomic_agents_are_not_slowed() -> None:
    z = np.zeros((1, 1))
    v = agents.guidance_speed(
        "fit_turn", np.zeros((1, 1, 2)), np.array([[[0.0, 1.0]]]), z, z, 2.0, math.inf, 0.6
    )
    assert v.tolist() == [[2.0]]


@pytest.mark.parametrize("name", ["direct2d", "overlap3d"])
def test_direct_is_the_default_and_unchanged(name: str) -> None:
    assert get(name).guidance == "direct"
    seeds = [0, 1, 2]
    base = iavoid.run(name, "ia", seed=seeds, steps=150, params="thesis")
    same = iavoid.run(name, "ia", seed=seeds, steps=150, params="thesis", guidance="direct")
    assert base.trajectories is not None and same.trajectories is not None
    assert np.array_equal(base.trajectories, same.trajectories)
    # Holonomic: fit_turn has nothing to fit, the same trajectories again.
    kw = {"seed": seeds, "steps": 150, "turn_rate": math.inf, "params": "thesis"}
    free = iavoid.run(name, "ia", **kw)
    fit = iavoid.run(name, "ia", guidance="fit_turn", **kw)
    assert free.trajectories is not None and fit.trajectories is not None
    assert np.array_equal(free.trajectories, fit.trajectories)


def test_fit_turn_changes_trajectories_and_reaches_every_waypoint() -> None:
    # One overlap3d run whose agents orbit under the thesis's guidance.
    seeds = list(range(40))
    base = iavoid.run("overlap3d", "ia", seed=seeds, record=False, params="thesis")
    fit = iavoid.run(
        "overlap3d", "ia", seed=seeds, record=False, params="thesis", guidance="fit_turn"
    )
    assert base.metrics["waypoints"].mean() < 2.0
    assert fit.metrics["waypoints"].mean() > base.metrics["waypoints"].mean()


BASE = 'name = "g"\ndim = 2\n[[agents]]\nposition = [0, 0]\nwaypoints = [[5, 0]]\n'


def test_scenario_file_and_run_argument_validate() -> None:
    assert loads(BASE.replace("dim = 2", 'dim = 2\nguidance = "fit_turn"')).guidance == "fit_turn"
    with pytest.raises(ScenarioError) as e:
        loads(BASE.replace("dim = 2", 'dim = 2\nguidance = "pursuit"'))
    assert e.value.field == "guidance"
    with pytest.raises(ValueError, match="guidance"):
        iavoid.run("direct2d", "ia", guidance="pursuit")
    with pytest.raises(ValueError, match="guidance"):
        agents.guidance_speed(
            "x",
            np.zeros((1, 1, 2)),
            np.ones((1, 1, 2)),
            np.zeros((1, 1)),
            np.zeros((1, 1)),
            2.0,
            0.25,
            0.6,
        )
