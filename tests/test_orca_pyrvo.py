"""ORCA 2D against pyrvo (RVO2 2.0 wrapped, float32 inside).

From identical states (inputs rounded to float32 so both start from the same
numbers) one step's new velocities must agree to 1e-3 m/s: random crowds of
2-60 agents, with and without overlapping agents, with and without static
obstacles (convex, concave, segments, a clockwise boundary). And RVO2's
Circle benchmark, at a moderate size, must finish in both with every agent at
its goal, in about the same number of steps and with comparable overlap.
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import iavoid

pyrvo = pytest.importorskip(
    "pyrvo", reason="pyrvo (RVO2 2.0 bindings) is a test extra: pip install '.[test]'"
)

TOL = 1e-3  # m/s


def f32(a: np.ndarray) -> np.ndarray:
    """Round to float32 and back: the values pyrvo will actually see."""
    return np.asarray(a, dtype=np.float32).astype(np.float64)


def pyrvo_step(
    pos: np.ndarray,
    vel: np.ndarray,
    pref: np.ndarray,
    radius: np.ndarray,
    max_speed: np.ndarray,
    *,
    neighbor_dist: float,
    max_neighbors: int,
    tau: float,
    tau_obst: float,
    dt: float,
    obstacles: Optional[list[np.ndarray]],
) -> tuple[np.ndarray, Any]:
    """One RVO2 step from the given state: the new velocities and the simulator."""
    sim = pyrvo.RVOSimulator()
    sim.set_time_step(dt)
    for i in range(len(pos)):
        sim.add_agent(
            tuple(pos[i]), neighbor_dist, max_neighbors, tau, tau_obst,
            float(radius[i]), float(max_speed[i]), tuple(vel[i]),
        )  # fmt: skip
        sim.set_agent_pref_velocity(i, tuple(pref[i]))
    if obstacles:
        for poly in obstacles:
            sim.add_obstacle([tuple(p) for p in poly])
        sim.process_obstacles()
    sim.do_step()
    return np.array([sim.get_agent_velocity(i).to_tuple() for i in range(len(pos))]), sim


def regular_polygon(rng: np.random.Generator, centre: np.ndarray, k: int) -> np.ndarray:
    """A convex polygon, counter-clockwise."""
    angles = np.sort(rng.uniform(0.0, 2.0 * np.pi, k))
    radii = rng.uniform(1.0, 3.0)
    return centre + radii * np.stack([np.cos(angles), np.sin(angles)], axis=1)


def obstacle_set(rng: np.random.Generator, extent: float) -> list[np.ndarray]:
    """Convex polygons, an L-shaped (concave) one, a segment and, sometimes,
    a clockwise square boundary around everything."""
    polys = [regular_polygon(rng, rng.uniform(-extent, extent, 2), int(rng.integers(3, 7)))
             for _ in range(int(rng.integers(1, 4)))]  # fmt: skip
    c = rng.uniform(-extent, extent, 2)
    polys.append(c + np.array([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]], dtype=float))
    a = rng.uniform(-extent, extent, 2)
    polys.append(np.array([a, a + rng.uniform(-4.0, 4.0, 2)]))
    if rng.random() < 0.3:
        e = extent + 6.0
        polys.append(np.array([[-e, -e], [-e, e], [e, e], [e, -e]], dtype=float))  # clockwise
    return [f32(p) for p in polys]


def random_state(
    rng: np.random.Generator, n: int, overlapping: bool, with_obstacles: bool
) -> dict[str, Any]:
    extent = np.sqrt(n) * (0.8 if overlapping else 2.5)
    pos = rng.uniform(-extent, extent, (n, 2))
    if overlapping:
        # Also put a few agents right on top of others.
        k = max(1, n // 5)
        idx = rng.integers(0, n, k)
        pos[rng.integers(0, n, k)] = pos[idx] + rng.normal(0.0, 0.2, (k, 2))
    radius = rng.uniform(0.3, 1.0, n)
    max_speed = rng.uniform(0.5, 2.5, n)
    angle = rng.uniform(0.0, 2.0 * np.pi, (2, n))
    speed = rng.uniform(0.0, 1.0, (2, n)) * max_speed
    vel = np.stack([np.cos(angle[0]), np.sin(angle[0])], axis=1) * speed[0][:, None]
    pref = np.stack([np.cos(angle[1]), np.sin(angle[1])], axis=1) * (1.2 * speed[1])[:, None]
    return {
        "pos": f32(pos),
        "vel": f32(vel),
        "pref": f32(pref),
        "radius": f32(radius),
        "max_speed": f32(max_speed),
        "neighbor_dist": float(np.float32(rng.uniform(3.0, 15.0))),
        "max_neighbors": int(rng.integers(1, 12)),
        "tau": float(np.float32(rng.uniform(0.5, 10.0))),
        "tau_obst": float(np.float32(rng.uniform(0.5, 10.0))),
        "dt": float(np.float32(rng.choice([0.1, 0.25]))),
        "obstacles": obstacle_set(rng, extent) if with_obstacles else None,
    }


def iavoid_step(s: dict[str, Any]) -> np.ndarray:
    return iavoid.orca(
        s["pos"], s["vel"], s["pref"], radius=s["radius"], max_speed=s["max_speed"],
        neighbor_dist=s["neighbor_dist"], max_neighbors=s["max_neighbors"],
        time_horizon=s["tau"], time_horizon_obst=s["tau_obst"], dt=s["dt"],
        obstacles=s["obstacles"],
    )  # fmt: skip


def pyrvo_state_step(s: dict[str, Any]) -> tuple[np.ndarray, Any]:
    return pyrvo_step(
        s["pos"], s["vel"], s["pref"], s["radius"], s["max_speed"],
        neighbor_dist=s["neighbor_dist"], max_neighbors=s["max_neighbors"],
        tau=s["tau"], tau_obst=s["tau_obst"], dt=s["dt"], obstacles=s["obstacles"],
    )  # fmt: skip


def one_ulp(a: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Move every float32 value by -1, 0 or +1 ulp at random."""
    a32 = a.astype(np.float32)
    k = rng.integers(-1, 2, a.shape)
    out = np.where(k > 0, np.nextafter(a32, np.float32(np.inf)), a32)
    out = np.where(k < 0, np.nextafter(a32, np.float32(-np.inf)), out)
    return out.astype(np.float64)


def line_violations(sim: Any, i: int, v: np.ndarray) -> tuple[float, float]:
    """The largest violation by v of agent i's obstacle lines (hard) and of its
    agent lines (soft), as pyrvo built them; -inf when there are none."""
    n_lines = sim.get_agent_num_orca_lines(i)
    n_obst = n_lines - sim.get_agent_num_agent_neighbors(i)
    worst = [-np.inf, -np.inf]
    for j in range(n_lines):
        (dx, dy), (px, py) = sim.get_agent_orca_line(i, j)
        k = int(j >= n_obst)
        worst[k] = max(worst[k], dx * (py - v[1]) - dy * (px - v[0]))
    return float(worst[0]), float(worst[1])


def at_least_as_good_fallback(
    sim: Any, i: int, ours: np.ndarray, theirs: np.ndarray, max_speed: float
) -> bool:
    """Both answers are RVO2's least-violation fallback (pyrvo's violates its own
    agent lines) and ours is at least as good by that fallback's objective: within
    the speed limit and the obstacle lines, its largest agent-line violation is no
    larger than pyrvo's, up to float32 line precision (1e-5) plus whatever pyrvo
    gained by leaving its speed limit."""
    hard_ours, soft_ours = line_violations(sim, i, ours)
    hard_theirs, soft_theirs = line_violations(sim, i, theirs)
    excess = max(0.0, float(np.linalg.norm(theirs)) - max_speed)
    return bool(
        soft_theirs > 1e-5
        and np.linalg.norm(ours) <= max_speed + 1e-9
        and hard_ours <= max(1e-5, hard_theirs)
        and soft_ours <= soft_theirs + 1e-5 + excess
    )


def compare(state: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """Per-agent |Δv| between iavoid and pyrvo for one step, and which agents
    are excused because pyrvo's float32 arithmetic cannot decide them.

    Where the two differ by more than TOL, the difference must be explained
    by one of two float32 failures of pyrvo, each checked here:

    * unstable: rerun both from twelve copies of the state (agents and
      obstacle vertices) moved by one float32 ulp. pyrvo's own answer moves
      by more than TOL (or by more than half the difference beyond TOL: the
      difference is inside pyrvo's float32 noise band), and ours either stays
      put (≤ TOL/10) or is what pyrvo answers, to TOL, for one of the copies.
      Typically the least-violation fallback between two nearly opposite
      constraints (RVO2 can even leave its speed limit there), or
      intersecting obstacles, whose crossing makes two split vertices that
      coincide up to rounding, so rounding orders their edges and the
      "already covered" test keeps one or the other.
    * hard constraint lost: pyrvo's answer violates one of its own obstacle
      lines by more than 1e-5 while ours satisfies all of them to 1e-6 (the
      float32 precision of a line evaluated at these speeds is ~1e-7). This
      happens when the obstacle lines leave a single feasible point (an agent
      pressed into a corner): float32 rounds that point away, RVO2's programs
      fail and it keeps the preferred velocity or a point outside (seen:
      8.6e-5 beyond a corner, 0.54 m/s from it), while in float64 the point
      is found.
    * worse fallback: both answers are RVO2's least-violation fallback and
      ours is at least as good by its objective, the largest agent-line
      violation (:func:`at_least_as_good_fallback`). Two systematic float32
      failures, which 1-ulp noise does not reveal: between two nearly
      opposite agent lines the violation barely changes along their bisector,
      whose far-away intersection point float32 holds to ~1e-2 m/s, so pyrvo
      stops short of (or beyond) the speed limit; and when one of its
      projected programs fails by rounding, RVO2 keeps the previous result
      ("should not happen" in RVO2's source), up to 0.5 m/s away and with a
      larger violation than ours (seen: 1.40 against 1.15 m/s).

    Any other difference fails.
    """
    ours = iavoid_step(state)
    theirs, sim = pyrvo_state_step(state)
    assert ours.shape == theirs.shape
    assert np.all(np.isfinite(ours))
    speed = np.linalg.norm(ours, axis=1)
    assert np.all(speed <= state["max_speed"] + 1e-9)
    err = np.linalg.norm(ours - theirs, axis=1)
    unstable = np.zeros(len(err), dtype=bool)
    suspect = err > TOL
    if suspect.any():
        rng = np.random.default_rng(7)
        theirs_moves = np.zeros(len(err))
        ours_moves = np.zeros(len(err))
        matched = np.full(len(err), np.inf)
        for _ in range(12):
            moved = dict(
                state,
                pos=one_ulp(state["pos"], rng),
                vel=one_ulp(state["vel"], rng),
                pref=one_ulp(state["pref"], rng),
                obstacles=[one_ulp(q, rng) for q in state["obstacles"] or []] or None,
            )
            theirs_k = pyrvo_state_step(moved)[0]
            ours_k = iavoid_step(moved)
            theirs_moves = np.maximum(theirs_moves, np.linalg.norm(theirs_k - theirs, axis=1))
            ours_moves = np.maximum(ours_moves, np.linalg.norm(ours_k - ours, axis=1))
            matched = np.minimum(matched, np.linalg.norm(ours - theirs_k, axis=1))
            matched = np.minimum(matched, np.linalg.norm(ours_k - theirs_k, axis=1))
        noisy = (theirs_moves > TOL) | (err <= TOL + 2.0 * theirs_moves)
        unstable = suspect & noisy & ((ours_moves <= TOL / 10) | (matched <= TOL))
        for i in np.nonzero(suspect & ~unstable)[0]:
            if (
                line_violations(sim, int(i), theirs[i])[0] > 1e-5
                and line_violations(sim, int(i), ours[i])[0] <= 1e-6
            ):
                unstable[i] = True
                continue
            if at_least_as_good_fallback(
                sim, int(i), ours[i], theirs[i], float(state["max_speed"][i])
            ):
                unstable[i] = True
                continue
            raise AssertionError(
                f"agent {i}: |Δv| = {err[i]:.3g} m/s (ours {ours[i]}, pyrvo {theirs[i]}); "
                f"under 1-ulp input noise pyrvo moves {theirs_moves[i]:.3g}, "
                f"ours {ours_moves[i]:.3g}, closest match {matched[i]:.3g}"
            )
    return err, unstable


@settings(max_examples=150, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(2, 60),
    overlapping=st.booleans(),
    with_obstacles=st.booleans(),
)
def test_one_step_agrees_with_pyrvo(
    seed: int, n: int, overlapping: bool, with_obstacles: bool
) -> None:
    compare(random_state(np.random.default_rng(seed), n, overlapping, with_obstacles))


@pytest.mark.parametrize("overlapping", [False, True])
@pytest.mark.parametrize("with_obstacles", [False, True])
def test_sweep_max_error(overlapping: bool, with_obstacles: bool) -> None:
    """A fixed sweep of 100 states (2-60 agents each); prints the largest
    error over the agents pyrvo decides in float32 and how many it does not
    (see `compare`; allowed: at most 1 % of agents)."""
    rng = np.random.default_rng(1234 + 2 * overlapping + with_obstacles)
    worst, agents, unstable = 0.0, 0, 0
    for _ in range(100):
        n = int(rng.integers(2, 61))
        err, bad = compare(random_state(rng, n, overlapping, with_obstacles))
        worst = max(worst, float(np.max(np.where(bad, 0.0, err))))
        agents += n
        unstable += int(bad.sum())
    print(
        f"overlapping={overlapping} obstacles={with_obstacles}: {agents} agents, "
        f"max |Δv| = {worst:.3g} m/s, excused (pyrvo float32 failures): {unstable}"
    )
    assert worst <= TOL
    assert unstable <= 0.01 * agents


def test_obstacle_lines_are_really_used() -> None:
    """Guard against a vacuous agreement: in these states the obstacles
    change the answer for many agents, and we still agree with pyrvo."""
    rng = np.random.default_rng(99)
    changed = 0
    for _ in range(20):
        s = random_state(rng, 30, False, True)
        moved_by = np.linalg.norm(iavoid_step(s) - iavoid_step(dict(s, obstacles=None)), axis=1)
        changed += int(np.sum(moved_by > 0.01))
        compare(s)
    assert changed >= 20, f"only {changed} agents were affected by obstacles"


# --- RVO2's Circle benchmark ---------------------------------------------------

DT, RADIUS, VMAX, ND, MAXN, TAU = 0.25, 1.5, 2.0, 15.0, 10, 10.0


def circle(n: int, jitter: float = 0.0, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """n agents on a ring of radius 200·sqrt(n/250) (RVO2's Circle at n = 250),
    goals antipodal; start positions moved by a seeded N(0, jitter²) offset
    (goals stay antipodal to the unmoved ring positions)."""
    ring = 200.0 * np.sqrt(n / 250.0)
    a = 2.0 * np.pi * np.arange(n) / n
    pos = ring * np.stack([np.cos(a), np.sin(a)], axis=1)
    noise = np.random.default_rng(seed).normal(0.0, jitter, pos.shape) if jitter else 0.0
    return f32(pos + noise), f32(-pos)


def pref_velocity(pos: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """RVO2's Circle example: towards the goal, normalised when farther than 1 m."""
    g = goal - pos
    d2 = np.einsum("ij,ij->i", g, g)
    scale = np.where(d2 > 1.0, 1.0 / np.sqrt(np.maximum(d2, 1e-300)), 1.0)
    return g * scale[:, None]


def max_overlap(pos: np.ndarray) -> float:
    d = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=-1)
    np.fill_diagonal(d, np.inf)
    return float(max(0.0, 2 * RADIUS - d.min()))


def all_reached(pos: np.ndarray, goal: np.ndarray) -> bool:
    return bool(np.all(np.einsum("ij,ij->i", pos - goal, pos - goal) <= RADIUS * RADIUS))


def run_circle_iavoid(
    n: int, limit: int, jitter: float = 0.0, seed: int = 0
) -> tuple[Optional[int], float]:
    """Steps until every agent is within its radius of its goal (None if
    not within `limit`), and the largest overlap seen."""
    pos, goal = circle(n, jitter, seed)
    vel = np.zeros_like(pos)
    worst = 0.0
    for step in range(1, limit + 1):
        vel = iavoid.orca(
            pos, vel, pref_velocity(pos, goal), radius=RADIUS, max_speed=VMAX,
            neighbor_dist=ND, max_neighbors=MAXN, time_horizon=TAU, time_horizon_obst=TAU, dt=DT,
        )  # fmt: skip
        pos = pos + vel * DT
        worst = max(worst, max_overlap(pos))
        if all_reached(pos, goal):
            return step, worst
    return None, worst


def run_circle_pyrvo(
    n: int, limit: int, jitter: float = 0.0, seed: int = 0
) -> tuple[Optional[int], float]:
    """As :func:`run_circle_iavoid`, in pyrvo."""
    pos, goal = circle(n, jitter, seed)
    sim = pyrvo.RVOSimulator()
    sim.set_time_step(DT)
    sim.set_agent_defaults(ND, MAXN, TAU, TAU, RADIUS, VMAX)
    for p in pos:
        sim.add_agent(tuple(p))
    worst = 0.0
    for step in range(1, limit + 1):
        for i, v in enumerate(pref_velocity(pos, goal)):
            sim.set_agent_pref_velocity(i, tuple(v))
        sim.do_step()
        pos = np.array([sim.get_agent_position(i).to_tuple() for i in range(n)])
        worst = max(worst, max_overlap(pos))
        if all_reached(pos, goal):
            return step, worst
    return None, worst


def test_circle_completes_like_pyrvo() -> None:
    """Circle with 64 agents (ring radius 101 m), start positions jittered by
    1 cm, six seeds: every run finishes in both with every agent at its goal;
    the median finishing step is within 15 % of pyrvo's and the median of
    the largest overlaps at most 1.5 × pyrvo's.

    Why medians: the crowd at the centre is chaotic; one seed's finishing
    step varies by ±15 % and its largest overlap by ±30 % in either
    simulator. Why the jitter: on the exactly symmetric ring the agents close
    up into a tight ring of touching agents around the centre, and in
    float64 that ring is an equilibrium (everyone stops for good); pyrvo's
    float32 rounding noise is what breaks it there. The same 1 cm offsets
    for both simulators break the symmetry explicitly.
    """
    n, limit, jitter = 64, 8000, 0.01
    ours = [run_circle_iavoid(n, limit, jitter, seed) for seed in range(6)]
    theirs = [run_circle_pyrvo(n, limit, jitter, seed) for seed in range(6)]
    print(f"Circle n={n} (steps, max overlap m): iavoid {ours}; pyrvo {theirs}")
    assert all(steps is not None for steps, _ in theirs), "pyrvo did not finish"
    assert all(steps is not None for steps, _ in ours), "iavoid did not finish"
    our_steps = float(np.median([s for s, _ in ours]))
    their_steps = float(np.median([s for s, _ in theirs]))
    assert abs(our_steps - their_steps) <= 0.15 * their_steps
    assert np.median([o for _, o in ours]) <= 1.5 * np.median([o for _, o in theirs])
