"""Single-integrator agents in 2D and 3D: waypoint following and actuator limits.

State arrays are shaped ``(B worlds, N agents, ...)``.  The thesis's agent (sections 6.1.3,
6.3 and 7.5): the preferred velocity points at the current waypoint with the nominal
speed (eq. 6.4); the avoidance method returns a commanded velocity; the agent turns its
heading toward it at most ``turn_rate`` rad/s (yaw, and in 3D pitch too: Table 7.2
limits every Euler rate to the same value), flies at the commanded speed clipped to
``v_max``, and integrates ``p <- p + dt v`` (a single integrator, section 6.3.2).

Turn limit: the thesis text (Tables 6.1, 7.2) says 0.25 rad/s; its reference code
clips at 0.5 rad/s (docs/reproduction.md, "Turn-rate limit").  The limit is a scenario / run
parameter with the text's 0.25 as the default of the thesis scenarios; ``inf`` gives a
holonomic agent (the RVO2 examples).

Guidance (``iavoid.run(..., guidance=...)``, or ``guidance`` in a scenario file): the
thesis's agents steer straight at the waypoint at the nominal speed (``"direct"``, the
default).  A waypoint that ends up inside the agent's turning circle (radius
``v / turn_rate``: 8 m at 2 m/s and 0.25 rad/s, e.g. after an avoidance manoeuvre) is
then never reached: the agent orbits it.  ``"fit_turn"`` slows the agent down until
the turn fits (:func:`fit_turn_speed`).

A waypoint counts as reached when ``||p - w|| < r_i + r_wp - iota`` (section 2.1.2 /
7.6.1); the agent then takes its next waypoint, or, after its last one, is *done*:
the thesis's agents then stop and go idle (``stop=True``); RVO2's keep avoiding others
around their goal (``stop=False``).

>>> import numpy as np
>>> v = preferred_velocity(np.zeros((1, 1, 2)), np.array([[[3.0, 4.0]]]), 2.0)
>>> v.round(6).tolist()
[[[1.2, 1.6]]]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from iavoid._norm import norm as _norm

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]


def wrap_angle(a: ArrayLike) -> FloatArray:
    """Angles mapped into [-pi, pi).

    >>> round(float(wrap_angle(3 * np.pi / 2)), 6)
    -1.570796
    """
    x = np.asarray(a, dtype=np.float64)
    return np.asarray((x + np.pi) % (2.0 * np.pi) - np.pi)


def heading_of(velocity: FloatArray) -> Tuple[FloatArray, FloatArray]:
    """Yaw and pitch (rad) of velocity vectors ``(..., D)``; pitch is 0 in 2D.

    >>> psi, theta = heading_of(np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]]))
    >>> psi.round(6).tolist(), theta.round(6).tolist()
    ([0.0, 3.141593], [1.570796, 0.0])
    """
    yaw = np.arctan2(velocity[..., 1], velocity[..., 0])
    if velocity.shape[-1] == 3:
        pitch = np.arctan2(velocity[..., 2], np.hypot(velocity[..., 0], velocity[..., 1]))
    else:
        pitch = np.zeros(velocity.shape[:-1])
    return yaw, pitch


def direction_of(yaw: FloatArray, pitch: FloatArray, dim: int) -> FloatArray:
    """Unit vectors ``(..., dim)`` of the given yaw and pitch.

    >>> direction_of(np.array([0.0]), np.array([0.0]), 2).tolist()
    [[1.0, 0.0]]
    """
    if dim == 2:
        return np.stack([np.cos(yaw), np.sin(yaw)], axis=-1)
    cp = np.cos(pitch)
    return np.stack([cp * np.cos(yaw), cp * np.sin(yaw), np.sin(pitch)], axis=-1)


#: The guidance laws of :func:`guidance_speed` (the first is the default).
GUIDANCE = ("direct", "fit_turn")


def fit_turn_speed(
    delta: FloatArray,
    heading: FloatArray,
    pref_speed: ArrayLike,
    turn_rate: float,
    min_speed: ArrayLike,
) -> FloatArray:
    """The preferred speed capped so that the waypoint lies outside the turning circle.

    ``delta`` (..., D) is the waypoint relative to the agent (distance ``d``), ``heading``
    (..., D) the agent's unit heading, ``e`` the angle between them.  Flying at speed
    ``v`` and turning at the limit ``w = turn_rate`` the agent describes a circle of
    radius ``v / w`` tangent to its heading.  The circle tangent to the heading that
    passes through the waypoint has radius ``rho = d / (2 sin|e|)`` (the chord ``d``
    subtends ``2|e|`` at its centre), so the waypoint is reachable by turning toward it
    when ``v / w <= rho``, i.e. ::

        v <= w d / (2 sin|e|)

    Above that speed the waypoint lies inside the turning circle and a pursuit at full
    turn rate orbits it for ever.  Under the cap the heading error shrinks at least at
    ``w / 2`` (the line of sight turns at ``v sin|e| / d <= w / 2`` while the heading
    turns at ``w``), whatever the start, so the waypoint is reached in bounded time:
    the error is gone within ``2 pi / w``, then the agent flies straight at it.  The cap
    is inactive far from the waypoint or when heading at it (``sin e = 0``: no cap), and
    ``turn_rate = inf`` disables it.  In 3D yaw and pitch are limited separately to the
    same ``w``; the heading's angular rate toward the waypoint is then at least ``w cos
    pitch`` and the factor 2 of the circle keeps the error shrinking for ``|pitch| <=
    60`` degrees.

    Floor: the speed never falls below ``min(pref_speed, min_speed)``, so the agent never
    stalls.  :func:`guidance_speed` uses ``min_speed = w r_reach / 2`` (``r_reach`` the
    waypoint-reached distance): the cap falls below it only when ``d < r_reach sin|e|``,
    i.e. once the waypoint is already reached, so the floor cannot bring the orbit back.

    >>> v = fit_turn_speed(np.array([[0.0, 4.0]]), np.array([[1.0, 0.0]]), 2.0, 0.25, 0.05)
    >>> v.tolist()  # waypoint 4 m abeam: radius at most 2 m, 0.5 m/s
    [0.5]
    >>> fit_turn_speed(np.array([[10.0, 0.0]]), np.array([[1.0, 0.0]]), 2.0, 0.25, 0.05).tolist()
    [2.0]
    """
    pref = np.asarray(pref_speed, dtype=np.float64)
    d = _norm(delta)
    u = delta / np.where(d > 0.0, d, 1.0)[..., None]
    if delta.shape[-1] == 2:
        sin_e = np.abs(heading[..., 0] * u[..., 1] - heading[..., 1] * u[..., 0])
    else:
        c = np.cross(heading, u)
        sin_e = np.sqrt(np.sum(c * c, axis=-1))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        cap = np.where(sin_e > 0.0, turn_rate * d / (2.0 * sin_e), np.inf)
    cap = np.where(np.isnan(cap), np.inf, cap)
    floor = np.minimum(pref, np.asarray(min_speed, dtype=np.float64))
    return np.asarray(np.maximum(np.minimum(pref, cap), floor))


def guidance_speed(
    guidance: str,
    position: FloatArray,
    waypoint: FloatArray,
    yaw: FloatArray,
    pitch: FloatArray,
    pref_speed: ArrayLike,
    turn_rate: float,
    reach_distance: ArrayLike,
) -> FloatArray:
    """The preferred speed of each agent (B, N) under a guidance law (:data:`GUIDANCE`).

    ``"direct"``: ``pref_speed`` (eq. 6.4).  ``"fit_turn"``: :func:`fit_turn_speed`
    with the heading of ``yaw`` / ``pitch`` and the floor ``turn_rate * reach_distance /
    2``.

    >>> z = np.zeros((1, 1))
    >>> guidance_speed("fit_turn", np.zeros((1, 1, 2)), np.array([[[0.0, 4.0]]]), z, z,
    ...                2.0, 0.25, 0.6).tolist()
    [[0.5]]
    """
    speed = np.asarray(pref_speed, dtype=np.float64)
    if speed.shape != position.shape[:-1]:
        speed = np.broadcast_to(speed, position.shape[:-1])
    if guidance == "direct":
        return speed
    if guidance != "fit_turn":
        raise ValueError(f"guidance must be one of {', '.join(GUIDANCE)}, got {guidance!r}")
    if not np.isfinite(turn_rate):
        return np.asarray(speed)
    heading = direction_of(yaw, pitch, position.shape[-1])
    floor = turn_rate * np.asarray(reach_distance, dtype=np.float64) / 2.0
    return fit_turn_speed(waypoint - position, heading, speed, turn_rate, floor)


def preferred_velocity(
    position: FloatArray,
    waypoint: FloatArray,
    pref_speed: ArrayLike,
    arrival_time: Optional[float] = None,
) -> FloatArray:
    """Eq. 6.4: the unit vector to the waypoint times the preferred speed, ``(B, N, D)``.

    With ``arrival_time`` set the speed is ``min(v_pref, distance / arrival_time)`` (the
    RVO2 examples slow down over the last metre: ``arrival_time = 1``).  At zero
    distance the preferred velocity is zero, never NaN.

    >>> preferred_velocity(np.zeros((1, 1, 2)), np.array([[[0.5, 0.0]]]), 2.0, 1.0).tolist()
    [[[0.5, 0.0]]]
    """
    delta = waypoint - position
    dist = _norm(delta)
    speed = np.asarray(pref_speed, dtype=np.float64)  # (broadcast by the ufuncs)
    if arrival_time is not None:
        speed = np.minimum(speed, dist / arrival_time)
    scale = np.where(dist > 0.0, speed / np.where(dist > 0.0, dist, 1.0), 0.0)
    return np.asarray(delta * scale[..., None])


@dataclass
class AgentState:
    """The true state of every agent in every world.

    Attributes:
        position, velocity: (B, N, D).
        yaw, pitch: (B, N) heading angles (pitch stays 0 in 2D); kept separately from the
            velocity so that a stopped agent keeps its heading.
        waypoint_index: (B, N) index of the current waypoint (== count once done).
        done: (B, N) reached its last waypoint (and, if the scenario says so, stopped).
    """

    position: FloatArray
    velocity: FloatArray
    yaw: FloatArray
    pitch: FloatArray
    waypoint_index: IntArray
    done: BoolArray

    @classmethod
    def start(cls, position: FloatArray, velocity: FloatArray) -> AgentState:
        """Initial state: heading along the initial velocity (along +x when it is zero)."""
        yaw, pitch = heading_of(velocity)
        bn = position.shape[:2]
        return cls(
            position=np.array(position, dtype=np.float64),
            velocity=np.array(velocity, dtype=np.float64),
            yaw=yaw,
            pitch=pitch,
            waypoint_index=np.zeros(bn, dtype=np.int64),
            done=np.zeros(bn, dtype=bool),
        )

    @property
    def dim(self) -> int:
        """Spatial dimension D."""
        return int(self.position.shape[-1])


def limit_command(
    command: FloatArray,
    yaw: FloatArray,
    pitch: FloatArray,
    max_speed: ArrayLike,
    turn_rate: float,
    dt: float,
) -> Tuple[FloatArray, FloatArray, FloatArray]:
    """Apply the actuator limits to commanded velocities ``(B, N, D)``.

    The heading turns toward the command's direction by at most ``turn_rate * dt`` in yaw
    (the shorter way round) and, in 3D, in pitch; the speed is the command's norm
    clipped to ``max_speed``.  A zero command keeps the heading and stops the agent.

    Returns the new (velocity, yaw, pitch).

    >>> v, yaw, _ = limit_command(np.array([[[0.0, 3.0]]]), np.zeros((1, 1)), np.zeros((1, 1)),
    ...                           2.0, 0.25, 1.0)
    >>> round(float(yaw[0, 0]), 6), round(float(np.linalg.norm(v)), 6)
    (0.25, 2.0)
    """
    dim = command.shape[-1]
    speed = _norm(command)
    moving = speed > 0.0
    want_yaw, want_pitch = heading_of(command)
    max_turn = turn_rate * dt
    if np.isfinite(max_turn):
        d_yaw = np.clip(wrap_angle(want_yaw - yaw), -max_turn, max_turn)
        new_yaw = wrap_angle(yaw + d_yaw)
        new_pitch = pitch + np.clip(want_pitch - pitch, -max_turn, max_turn)
    else:
        new_yaw, new_pitch = want_yaw, want_pitch
    if dim == 3:
        # A vertical command leaves the yaw undefined: keep it.
        horizontal = np.hypot(command[..., 0], command[..., 1]) > 0.0
        new_yaw = np.where(horizontal, new_yaw, yaw)
    else:
        new_pitch = np.zeros_like(pitch)
    if not moving.all():  # (else the same values, without the two passes)
        new_yaw = np.where(moving, new_yaw, yaw)
        new_pitch = np.where(moving, new_pitch, pitch)
    new_speed = np.minimum(speed, max_speed)
    velocity = direction_of(new_yaw, new_pitch, dim) * new_speed[..., None]
    return velocity, new_yaw, new_pitch


def step(
    state: AgentState,
    command: FloatArray,
    *,
    max_speed: ArrayLike,
    turn_rate: float,
    dt: float,
    frozen: Optional[BoolArray] = None,
) -> AgentState:
    """Move every agent one step under ``command`` (B, N, D); ``frozen`` agents (B, N)
    stay put (default: the done ones).

    >>> s = AgentState.start(np.zeros((1, 1, 2)), np.array([[[1.0, 0.0]]]))
    >>> s = step(s, np.array([[[1.0, 0.0]]]), max_speed=4.0, turn_rate=0.25, dt=0.5)
    >>> s.position.tolist()
    [[[0.5, 0.0]]]
    """
    velocity, yaw, pitch = limit_command(command, state.yaw, state.pitch, max_speed, turn_rate, dt)
    still = state.done if frozen is None else frozen
    if still.any():  # (else the same values, without the three passes)
        velocity = np.where(still[..., None], 0.0, velocity)
        yaw = np.where(still, state.yaw, yaw)
        pitch = np.where(still, state.pitch, pitch)
    return AgentState(
        position=state.position + dt * velocity,
        velocity=velocity,
        yaw=yaw,
        pitch=pitch,
        waypoint_index=state.waypoint_index,
        done=state.done,
    )


def current_waypoint(waypoints: FloatArray, index: IntArray, counts: IntArray) -> FloatArray:
    """The current waypoint of each agent, (B, N, D); the last one once done.

    ``waypoints`` is (B, N, W, D), ``counts`` (N,) the number of waypoints of each agent.
    The result may be a view of ``waypoints`` (not to be written to).
    """
    if waypoints.shape[2] == 1:
        return waypoints[:, :, 0, :]  # one waypoint each: no gather (a view)
    last = np.broadcast_to(np.asarray(counts) - 1, index.shape)
    i = np.minimum(index, last)
    return np.take_along_axis(waypoints, i[:, :, None, None], axis=2)[:, :, 0, :]


def advance_waypoints(
    state: AgentState,
    waypoints: FloatArray,
    counts: IntArray,
    reach_distance: ArrayLike,
    stop: bool = True,
) -> Tuple[AgentState, BoolArray]:
    """Mark waypoints reached (``||p - w|| < reach_distance``) and move on or finish.

    Returns the new state and the (B, N) mask of agents that reached a waypoint now.
    An agent reaching its last waypoint becomes done, with zero velocity if ``stop``.

    >>> s = AgentState.start(np.zeros((1, 1, 2)), np.zeros((1, 1, 2)))
    >>> s, hit = advance_waypoints(s, np.zeros((1, 1, 1, 2)), np.array([1]), 0.5)
    >>> bool(hit[0, 0]), bool(s.done[0, 0])
    (True, True)
    """
    wp = current_waypoint(waypoints, state.waypoint_index, counts)
    delta = state.position - wp
    dist = _norm(delta)
    hit = (dist < np.asarray(reach_distance, dtype=np.float64)) & ~state.done
    index = state.waypoint_index + hit
    done = state.done | (index >= np.asarray(counts))
    velocity = np.where(done[..., None], 0.0, state.velocity) if stop else state.velocity
    return (
        AgentState(
            position=state.position,
            velocity=velocity,
            yaw=state.yaw,
            pitch=state.pitch,
            waypoint_index=index,
            done=done,
        ),
        hit,
    )
