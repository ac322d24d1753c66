"""Agents: eq. 6.4, actuator limits never exceeded, waypoint sequencing."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from iavoid.agents import (
    AgentState,
    advance_waypoints,
    current_waypoint,
    heading_of,
    preferred_velocity,
    step,
    wrap_angle,
)

vec = st.floats(-10.0, 10.0, allow_nan=False, width=64)


@settings(max_examples=200, deadline=None)
@given(
    hnp.arrays(np.float64, (3, 4, 2), elements=vec),
    hnp.arrays(np.float64, (3, 4, 2), elements=vec),
    st.floats(0.1, 5.0),
    st.floats(0.01, 2.0),
    st.floats(0.05, 1.0),
)
def test_2d_limits_never_exceeded(
    command: np.ndarray, initial: np.ndarray, vmax: float, rate: float, dt: float
) -> None:
    state = AgentState.start(np.zeros((3, 4, 2)), initial)
    for _ in range(3):
        new = step(state, command, max_speed=vmax, turn_rate=rate, dt=dt)
        speed = np.linalg.norm(new.velocity, axis=-1)
        assert np.all(speed <= vmax * (1 + 1e-12))
        assert np.all(np.abs(wrap_angle(new.yaw - state.yaw)) <= rate * dt * (1 + 1e-9) + 1e-12)
        # Single integrator: p <- p + dt v.
        assert np.allclose(new.position, state.position + dt * new.velocity, atol=0.0, rtol=0.0)
        # The speed is the command's, clipped.
        assert np.allclose(speed, np.minimum(np.linalg.norm(command, axis=-1), vmax))
        state = new


@settings(max_examples=200, deadline=None)
@given(
    hnp.arrays(np.float64, (2, 3, 3), elements=vec),
    hnp.arrays(np.float64, (2, 3, 3), elements=vec),
    st.floats(0.1, 5.0),
    st.floats(0.01, 2.0),
    st.floats(0.05, 1.0),
)
def test_3d_yaw_and_pitch_rates_never_exceeded(
    command: np.ndarray, initial: np.ndarray, vmax: float, rate: float, dt: float
) -> None:
    state = AgentState.start(np.zeros((2, 3, 3)), initial)
    for _ in range(3):
        new = step(state, command, max_speed=vmax, turn_rate=rate, dt=dt)
        assert np.all(np.linalg.norm(new.velocity, axis=-1) <= vmax * (1 + 1e-12))
        assert np.all(np.abs(wrap_angle(new.yaw - state.yaw)) <= rate * dt * (1 + 1e-9) + 1e-12)
        assert np.all(np.abs(new.pitch - state.pitch) <= rate * dt * (1 + 1e-9) + 1e-12)
        assert np.all(np.abs(new.pitch) <= math.pi / 2 + 1e-12)
        moving = np.linalg.norm(new.velocity, axis=-1) > 1e-9
        yaw, pitch = heading_of(new.velocity)
        assert np.allclose(np.cos(yaw[moving] - new.yaw[moving]), 1.0)
        assert np.allclose(pitch[moving], new.pitch[moving])
        state = new


def test_turn_takes_the_short_way_and_reaches_the_command() -> None:
    s = AgentState.start(np.zeros((1, 1, 2)), np.array([[[1.0, 0.0]]]))
    target = np.array([[[math.cos(-0.5), math.sin(-0.5)]]]) * 2.0
    yaws = []
    for _ in range(10):
        s = step(s, target, max_speed=4.0, turn_rate=0.25, dt=0.25)
        yaws.append(float(s.yaw[0, 0]))
    assert yaws[0] == pytest.approx(-0.0625)
    assert yaws[-1] == pytest.approx(-0.5)  # 8 steps of 0.0625 reach it, then it holds
    assert np.allclose(s.velocity, target)
    # Across the +-pi seam: from 3.1 to -3.1 is a 0.083 rad turn, not 6.2.
    s = AgentState.start(np.zeros((1, 1, 2)), np.array([[[math.cos(3.1), math.sin(3.1)]]]))
    s = step(
        s, np.array([[[math.cos(-3.1), math.sin(-3.1)]]]), max_speed=4.0, turn_rate=1.0, dt=1.0
    )
    assert float(s.yaw[0, 0]) == pytest.approx(-3.1)


def test_unlimited_turn_rate_is_holonomic() -> None:
    s = AgentState.start(np.zeros((1, 1, 2)), np.array([[[1.0, 0.0]]]))
    s = step(s, np.array([[[-1.0, 0.5]]]), max_speed=4.0, turn_rate=math.inf, dt=0.5)
    assert np.allclose(s.velocity, [[[-1.0, 0.5]]])


def test_zero_command_stops_and_keeps_heading() -> None:
    s = AgentState.start(np.zeros((1, 1, 3)), np.array([[[0.0, 2.0, 0.0]]]))
    s = step(s, np.zeros((1, 1, 3)), max_speed=4.0, turn_rate=0.25, dt=0.25)
    assert np.all(s.velocity == 0.0)
    assert float(s.yaw[0, 0]) == pytest.approx(math.pi / 2)


def test_preferred_velocity_eq_6_4() -> None:
    p = np.array([[[1.0, 1.0], [0.0, 0.0]]])
    w = np.array([[[4.0, 5.0], [0.0, 0.0]]])
    v = preferred_velocity(p, w, np.array([2.0, 2.0]))
    assert np.allclose(v[0, 0], [1.2, 1.6])
    assert np.all(v[0, 1] == 0.0)  # at the waypoint: zero, not NaN
    slow = preferred_velocity(p, w, 2.0, arrival_time=10.0)
    assert np.allclose(np.linalg.norm(slow[0, 0]), 0.5)


def test_waypoint_sequence_then_done() -> None:
    wps = np.array([[[[1.0, 0.0], [1.0, 1.0]], [[5.0, 0.0], [5.0, 0.0]]]])  # (B, N, W, D)
    counts = np.array([2, 1])
    s = AgentState.start(np.array([[[0.0, 0.0], [0.0, 0.0]]]), np.array([[[1.0, 0.0], [1.0, 0.0]]]))
    assert np.array_equal(
        current_waypoint(wps, s.waypoint_index, counts), [[[1.0, 0.0], [5.0, 0.0]]]
    )
    s.position = np.array([[[0.95, 0.0], [0.0, 0.0]]])
    s, hit = advance_waypoints(s, wps, counts, 0.1)
    assert hit.tolist() == [[True, False]] and s.waypoint_index.tolist() == [[1, 0]]
    assert not s.done.any()
    assert np.array_equal(current_waypoint(wps, s.waypoint_index, counts)[0, 0], [1.0, 1.0])
    s.position = np.array([[[1.0, 0.95], [0.0, 0.0]]])
    s, hit = advance_waypoints(s, wps, counts, 0.1)
    assert s.done.tolist() == [[True, False]] and np.all(s.velocity[0, 0] == 0.0)
    # A done agent does not move and is not counted again.
    moved = step(s, np.ones((1, 2, 2)), max_speed=4.0, turn_rate=1.0, dt=1.0)
    assert np.array_equal(moved.position[0, 0], s.position[0, 0])
    _, hit = advance_waypoints(moved, wps, counts, 0.1)
    assert not hit[0, 0]


def _numpy_move(
    s: AgentState,
    cmd: np.ndarray,
    vmax: np.ndarray,
    wps: np.ndarray,
    counts: np.ndarray,
    reach: np.ndarray,
    turn_rate: float,
    dt: float,
    idle_at_goal: bool,
) -> tuple:
    """The numpy agent model: step, advance_waypoints, the distance to the waypoint."""
    frozen = s.done if idle_at_goal else np.zeros_like(s.done)
    moved = step(s, cmd, max_speed=vmax, turn_rate=turn_rate, dt=dt, frozen=frozen)
    new, _ = advance_waypoints(moved, wps, counts, reach, stop=idle_at_goal)
    goal = current_waypoint(wps, new.waypoint_index, counts)
    gap = np.sqrt(np.sum((new.position - goal) ** 2, axis=-1))
    return new, moved.velocity, gap


@settings(max_examples=150, deadline=None)
@given(
    st.sampled_from([2, 3]),
    st.integers(1, 3),
    st.sampled_from([0.25, 0.5, 3.0, math.inf]),
    st.booleans(),
    st.integers(0, 2**32 - 1),
)
def test_native_move_is_the_numpy_model_bit_for_bit(
    dim: int, w: int, turn_rate: float, idle_at_goal: bool, seed: int
) -> None:
    """``_native.agents_step`` (the simulation's move) gives the numpy model's bits:
    headings, speeds, positions, waypoints and done flags, and the waypoint distance."""
    from iavoid._native import agents_step

    rng = np.random.default_rng(seed)
    b, n, dt = 3, 7, 0.25
    p = rng.normal(0, 3, (b, n, dim))
    # Zero, vertical and tiny commands beside ordinary ones.
    cmd = rng.normal(0, 2, (b, n, dim)) * (rng.uniform(size=(b, n, 1)) < 0.85)
    if dim == 3:
        cmd[0, 1, :2] = 0.0
    cmd[1, 2] *= 1e-170
    v = rng.normal(0, 1, (b, n, dim))
    yaw, pitch = heading_of(v)
    if dim == 2:
        pitch = np.zeros((b, n))
    s = AgentState(
        position=p,
        velocity=v,
        yaw=yaw + rng.choice([0.0, 2 * np.pi, -2 * np.pi], (b, n)),
        pitch=pitch,
        waypoint_index=rng.integers(0, w + 1, (b, n)),
        done=np.zeros((b, n), dtype=bool),
    )
    counts = rng.integers(1, w + 1, n)
    s.waypoint_index = np.minimum(s.waypoint_index, counts)
    s.done = s.waypoint_index >= counts
    wps = p[:, :, None, :] + rng.normal(0, 1.5, (b, n, w, dim))
    reach = rng.uniform(0.2, 2.0, (b, n))
    vmax = rng.uniform(0.5, 3.0, (b, n))
    want, want_moved, want_gap = _numpy_move(
        s, cmd, vmax, wps, counts, reach, turn_rate, dt, idle_at_goal
    )
    # Only some worlds active: the others stay as they are.
    for runs in (None, [0, 2]):
        got = AgentState(*(np.array(getattr(s, f)) for f in AgentState.__dataclass_fields__))
        rows = slice(None) if runs is None else runs
        a = b if runs is None else len(runs)
        gap, moved = np.empty((a, n)), np.empty((a, n, dim))
        agents_step(
            got.position, got.velocity, got.yaw, got.pitch, got.waypoint_index, got.done,
            np.ascontiguousarray(cmd[rows]), runs, vmax, wps, counts.astype(np.int64),
            reach, turn_rate, dt, idle_at_goal, gap, moved,
        )  # fmt: skip
        for f in AgentState.__dataclass_fields__:
            g, e = getattr(got, f), getattr(want, f)
            assert np.array_equal(g[rows], e[rows]), f
            if runs is not None:
                assert np.array_equal(g[1], getattr(s, f)[1]), f
        assert np.array_equal(moved, want_moved[rows])
        assert np.array_equal(gap, want_gap[rows])


@settings(max_examples=100, deadline=None)
@given(
    st.sampled_from([2, 3]),
    st.sampled_from([None, 1.0, 0.3]),
    st.integers(0, 2**32 - 1),
)
def test_native_preferred_velocity_is_eq_6_4_bit_for_bit(
    dim: int, arrival: float | None, seed: int
) -> None:
    """``_native.preferred_velocity`` (the simulation's) gives preferred_velocity's bits,
    zero for idle agents and at zero distance."""
    from iavoid._native import preferred_velocity as native

    rng = np.random.default_rng(seed)
    p = rng.normal(0, 5, (2, 9, dim))
    goal = p + rng.normal(0, 2, p.shape) * (rng.uniform(size=(2, 9, 1)) < 0.8)
    speed = rng.uniform(0.0, 3.0, (2, 9))
    idle = rng.uniform(size=(2, 9)) < 0.3
    want = preferred_velocity(p, goal, speed, arrival)
    assert np.array_equal(native(p, goal, speed, arrival), want)
    assert np.array_equal(
        native(p, goal[:, ::-1][:, ::-1], speed, arrival, idle),
        np.where(idle[..., None], 0.0, want),
    )
