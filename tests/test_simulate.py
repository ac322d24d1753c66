"""The simulation loop: determinism, batching, limits, idle agents, the native solvers."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any, Dict, List, Optional

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import iavoid
from iavoid import simulate
from iavoid.agents import wrap_angle
from iavoid.metrics import METRICS
from iavoid.scenarios import from_dict, get
from iavoid.sensors import SensorModel
from iavoid.simulate import run


def go_to_goal(obs: Dict[str, np.ndarray], **_: Any) -> tuple:
    """A stand-in solver: the preferred velocity, no avoidance."""
    return obs["pref_velocity"], {"threats": obs["mask"].sum(axis=-1)}


def swerve(obs: Dict[str, np.ndarray], **_: Any) -> tuple:
    """A stand-in with some reaction to neighbours: turn left when someone is ahead."""
    v = obs["pref_velocity"].copy()
    near = obs["mask"].any(axis=-1)
    left = np.stack([-v[..., 1], v[..., 0]], axis=-1) if v.shape[-1] == 2 else v
    return np.where(near[..., None], 0.7 * v + 0.7 * left, v), {}


def test_same_seed_same_numbers_different_seed_different() -> None:
    a = run("four_agent", swerve, seed=11, runs=3)
    b = run("four_agent", swerve, seed=11, runs=3)
    c = run("four_agent", swerve, seed=12, runs=3)
    assert a.trajectories is not None and b.trajectories is not None and c.trajectories is not None
    assert np.array_equal(a.trajectories, b.trajectories)
    for k in METRICS:
        if not k.startswith("solver_ms"):
            assert np.array_equal(a.metrics[k], b.metrics[k], equal_nan=True), k
    assert not np.array_equal(a.trajectories[:, 0], c.trajectories[:, 0])
    # Runs of one batch differ from each other (independent generators).
    assert not np.array_equal(a.trajectories[0, 0], a.trajectories[1, 0])


def test_a_batched_run_equals_the_run_alone() -> None:
    batch = run("ten_agent", swerve, seed=[3, 4, 5], steps=80)
    alone = run("ten_agent", swerve, seed=[4], steps=80)
    assert batch.trajectories is not None and alone.trajectories is not None
    t = alone.trajectories.shape[1]
    assert np.array_equal(batch.trajectories[1, :t], alone.trajectories[0])
    for k in METRICS:
        if not k.startswith("solver_ms"):
            assert np.array_equal(batch.metrics[k][1:2], alone.metrics[k], equal_nan=True), k
    # seed=s, runs=R: run r is SeedSequence([s, r]); seed=[s] is SeedSequence([s, 0]).
    first = run("direct2d", swerve, seed=9, runs=2, steps=30)
    single = run("direct2d", swerve, seed=[9], steps=30)
    assert first.trajectories is not None and single.trajectories is not None
    assert np.array_equal(first.trajectories[0], single.trajectories[0])


def test_noise_chunk_size_does_not_change_numbers(monkeypatch: pytest.MonkeyPatch) -> None:
    ref = run("direct2d", swerve, seed=2, runs=2)
    monkeypatch.setattr(simulate, "_NOISE_MAX_CHUNK", 3)
    other = run("direct2d", swerve, seed=2, runs=2)
    assert ref.trajectories is not None and other.trajectories is not None
    assert np.array_equal(ref.trajectories, other.trajectories)


@pytest.mark.parametrize("chunk", [1, 3, 64])
def test_noise_drawn_ahead_in_a_thread_gives_the_same_numbers(
    monkeypatch: pytest.MonkeyPatch, chunk: int
) -> None:
    """Chunks drawn ahead by the background thread (runs finishing at different steps
    in between) replay the numbers drawn in place, chunk by chunk."""
    monkeypatch.setattr(simulate, "_NOISE_MAX_CHUNK", chunk)
    results = []
    for threads in ("1", "2"):
        monkeypatch.setenv("RAYON_NUM_THREADS", threads)
        sim = iavoid.Simulation("four_agent", "ia", "representative", seed=[4, 1, 7, 2])
        assert sim._noise.prefetch == (threads == "2" and chunk > 1)
        sim.step(sim.limit)
        results.append(sim.result())
    a, b = results
    assert a.trajectories is not None and b.trajectories is not None
    assert len(set(a.metrics["time_to_goal"].tolist())) > 1  # runs ended apart
    assert a.trajectories.tobytes() == b.trajectories.tobytes()
    assert a.velocities is not None and b.velocities is not None
    assert a.velocities.tobytes() == b.velocities.tobytes()


@pytest.mark.parametrize("name", ["four_agent", "three_agent3d"])
def test_kinematic_limits_hold_along_trajectories(name: str) -> None:
    sc = get(name)
    res = run(name, swerve, seed=1, runs=4)
    assert res.velocities is not None and res.trajectories is not None and res.done is not None
    v = res.velocities
    speed = np.linalg.norm(v, axis=-1)
    assert np.all(speed <= sc.max_speed[None, None, :] * (1 + 1e-12))
    # p_{k+1} = p_k + dt v_{k+1}.
    assert np.allclose(res.trajectories[:, 1:], res.trajectories[:, :-1] + sc.dt * v[:, 1:])
    moving = (speed[:, 1:] > 1e-9) & (speed[:, :-1] > 1e-9)
    yaw = np.arctan2(v[..., 1], v[..., 0])
    d_yaw = np.abs(wrap_angle(yaw[:, 1:] - yaw[:, :-1]))
    assert np.all(d_yaw[moving] <= sc.turn_rate * sc.dt + 1e-9)
    if v.shape[-1] == 3:
        pitch = np.arctan2(v[..., 2], np.hypot(v[..., 0], v[..., 1]))
        assert np.all(np.abs(pitch[:, 1:] - pitch[:, :-1])[moving] <= sc.turn_rate * sc.dt + 1e-9)
    # Done agents never move again.
    assert np.all(speed[:, 1:][res.done[:, :-1]] == 0.0)


def test_stops_when_all_done_or_at_the_cycle_limit() -> None:
    res = run("direct2d", go_to_goal, seed=0, runs=2, sensing="ideal")
    assert res.steps < 1000
    assert np.all(res.metrics["agents_done"] == 2) and np.all(res.metrics["waypoints"] == 2)
    assert np.all(np.isfinite(res.metrics["time_to_goal"]))
    assert res.trajectories is not None and res.trajectories.shape == (2, res.steps + 1, 2, 2)
    short = run("direct2d", go_to_goal, seed=0, steps=5)
    assert short.steps == 5 and np.isnan(short.metrics["time_to_goal"][0])
    zero = run("direct2d", go_to_goal, seed=0, steps=0)
    assert zero.steps == 0 and zero.trajectories is not None and zero.trajectories.shape[1] == 1


def test_no_avoidance_collides_head_on_and_exact_start_without_perturbation() -> None:
    res = run("direct2d", go_to_goal, sensing="ideal", perturb=False)
    assert res.trajectories is not None
    assert np.array_equal(res.trajectories[0, 0], get("direct2d").positions)
    assert res.metrics["collisions"][0] == 2 and res.metrics["min_separation"][0] < 0.5


def _two_agents(first_goal: List[float]) -> Any:
    return from_dict(
        {
            "name": "idle",
            "dim": 2,
            "turn_rate": 10.0,
            "max_neighbors": 1,
            "agents": [
                {"position": [0.0, 0.0], "waypoints": [first_goal]},
                {"position": [-6.0, 0.2], "velocity": [2.0, 0.0], "waypoints": [[12.0, 0.2]]},
            ],
        }
    )


def test_idle_agents_are_hidden_unless_asked() -> None:
    seen: List[np.ndarray] = []

    def spy(obs: Dict[str, np.ndarray], **kw: Any) -> tuple:
        seen.append(obs["mask"].copy())
        return go_to_goal(obs, **kw)

    sc = _two_agents([0.0, 0.0])  # agent 0 starts on its goal: done after step 1
    run(sc, spy, sensing="ideal", perturb=False, steps=10)
    assert seen[0][0, 1, 0]  # step 1: agent 1 sees agent 0
    assert not any(m[0, 1, 0] for m in seen[1:])  # then agent 0 is idle and hidden
    assert not any(m[0, 0].any() for m in seen[1:])  # and the idle agent observes nothing
    seen.clear()
    run(sc, spy, sensing="ideal", perturb=False, steps=10, ignore_idle=False)
    assert all(m[0, 1, 0] for m in seen)


def neighbors_numpy(
    positions: np.ndarray,
    neighbor_dist: float,
    max_neighbors: int,
    hidden: Optional[np.ndarray] = None,
) -> np.ndarray:
    """The O(N^2) definition: (B, N, K) indices strictly closer than ``neighbor_dist``,
    nearest first (ties to the smaller index), -1 padded; ``hidden`` (B, N) never listed."""
    bsz, n, _ = positions.shape
    diff = positions[:, :, None, :] - positions[:, None, :, :]
    d2 = np.sum(diff * diff, axis=-1)
    d2[:, np.arange(n), np.arange(n)] = np.inf
    d2 = np.where(d2 < neighbor_dist * neighbor_dist, d2, np.inf)
    if hidden is not None:
        d2 = np.where(hidden[:, None, :], np.inf, d2)
    k = min(max_neighbors, max(n - 1, 0))
    order = np.argsort(d2, axis=-1, kind="stable")[:, :, :k]
    ok = np.isfinite(np.take_along_axis(d2, order, axis=-1))
    idx = np.where(ok, order, -1).astype(np.int64)
    pad = np.full((bsz, n, max_neighbors - k), -1, dtype=np.int64)
    return np.concatenate([idx, pad], axis=-1)


@settings(max_examples=80, deadline=None)
@given(
    st.integers(1, 3),
    st.integers(0, 60),
    st.sampled_from([2, 3]),
    st.integers(0, 12),
    st.floats(0.5, 8.0),
    st.integers(0, 2**32 - 1),
)
def test_masked_native_neighbors_match_the_definition(
    bsz: int, n: int, dim: int, k: int, dist: float, seed: int
) -> None:
    """Native search with a mask of hidden (idle) agents against the O(N^2) definition,
    on coarse lattices (coincident agents, exact distance ties)."""
    rng = np.random.default_rng(seed)
    p = rng.integers(-4, 4, (bsz, n, dim)).astype(np.float64)
    hidden = rng.random((bsz, n)) < 0.3
    want = neighbors_numpy(p, dist, k, hidden)
    assert np.array_equal(iavoid.neighbors(p, dist, k, mask=~hidden), want)
    assert np.array_equal(iavoid.neighbors(p, dist, k), neighbors_numpy(p, dist, k))


def test_neighbor_mask_is_validated() -> None:
    p = np.zeros((2, 3, 2))
    for bad, why in ((np.ones((2, 2), bool), "shape"), (np.full((2, 3), 0.5), "boolean")):
        with pytest.raises(iavoid.InvalidArgumentError, match=why) as e:
            iavoid.neighbors(p, 1.0, 2, mask=bad)
        assert e.value.argument == "mask"


def test_summary_dataframe_and_means() -> None:
    res = run("four_agent", swerve, seed=4, runs=3, record=False)
    assert res.trajectories is None
    df = res.summary()
    assert list(df.columns[:5]) == ["scenario", "method", "sensing", "run", "seed"]
    assert len(df) == 3 and set(METRICS) <= set(df.columns)
    assert df["collisions"].tolist() == res.metrics["collisions"].tolist()
    assert res.mean()["waypoints"] == pytest.approx(float(np.mean(res.metrics["waypoints"])))


def test_custom_sensing_and_differenced_model() -> None:
    model = SensorModel(sigma_range=0.3, sigma_angle=1e-3, velocity_model="differenced")
    res = run("four_agent", swerve, sensing=model, seed=0, runs=2)
    assert res.sensing_name == "custom" and np.all(np.isfinite(res.metrics["min_separation"]))
    with pytest.raises(ValueError, match="sensing condition"):
        run("four_agent", swerve, sensing="foggy")


def test_argument_errors() -> None:
    with pytest.raises(ValueError, match="unknown method"):
        run("direct2d", "teleport")
    with pytest.raises(ValueError, match="seed"):
        run("direct2d", swerve, seed=-1)
    with pytest.raises(ValueError, match="runs"):
        run("direct2d", swerve, seed=[1, 2], runs=3)

    def broken(obs: Dict[str, np.ndarray], **_: Any) -> tuple:
        return np.full_like(obs["pref_velocity"], np.nan), {}

    with pytest.raises(RuntimeError, match="non-finite"):
        run("direct2d", broken)


def test_turn_rate_override() -> None:
    fast = run("four_agent", swerve, seed=0, turn_rate=math.inf, steps=20)
    slow = run("four_agent", swerve, seed=0, steps=20)
    assert fast.scenario.turn_rate == math.inf and slow.scenario.turn_rate == 0.25
    assert fast.trajectories is not None and slow.trajectories is not None
    assert not np.array_equal(fast.trajectories, slow.trajectories)


@pytest.mark.parametrize("method", iavoid.METHODS)
@pytest.mark.parametrize("sensing", ["ideal", "representative"])
def test_every_native_method_runs_2d(method: str, sensing: str) -> None:
    res = run("four_agent", method, sensing=sensing, seed=1, runs=2, steps=120)
    assert res.trajectories is not None and np.all(np.isfinite(res.trajectories))
    assert res.method == method and np.all(res.metrics["solver_ms_mean"] > 0)
    assert np.all(np.linalg.norm(res.velocities, axis=-1) <= 4.0 * (1 + 1e-12))


@pytest.mark.parametrize("method", ["vo", "orca", "vs", "ia"])
def test_native_methods_run_3d(method: str) -> None:
    res = run("three_agent3d", method, seed=1, runs=2, steps=60)
    assert res.trajectories is not None and np.all(np.isfinite(res.trajectories))


def test_native_run_is_deterministic() -> None:
    a = run("four_agent", "ia", seed=5, runs=2, steps=100)
    b = run("four_agent", "ia", seed=5, runs=2, steps=100)
    assert a.trajectories is not None and b.trajectories is not None
    assert np.array_equal(a.trajectories, b.trajectories)


def test_stop_when_stuck_ends_an_orbiting_run() -> None:
    # The waypoint sits inside the agent's 8 m turning circle (2 m/s at 0.25 rad/s):
    # the agent can only orbit it.
    sc = from_dict(
        {
            "name": "orbit",
            "dim": 2,
            "max_neighbors": 1,
            "agents": [
                {"position": [0.0, 0.0], "velocity": [2.0, 0.0], "waypoints": [[0.0, 3.0]]},
                {"position": [100.0, 100.0], "waypoints": [[100.0, 100.0]]},
            ],
        }
    )
    full = run(sc, go_to_goal, sensing="ideal", perturb=False, steps=400)
    assert full.steps == 400 and full.metrics["deadlocked"][0] == 1
    early = run(sc, go_to_goal, sensing="ideal", perturb=False, steps=400, stop_when_stuck=True)
    assert early.steps < 200 and early.metrics["deadlocked"][0] == 1
    assert early.metrics["waypoints"][0] == full.metrics["waypoints"][0] == 1


def test_agents_that_keep_avoiding_at_the_goal() -> None:
    """RVO2's convention (idle_at_goal = False): a done agent still steers and is seen."""
    seen: List[np.ndarray] = []

    def spy(obs: Dict[str, np.ndarray], **kw: Any) -> tuple:
        seen.append(obs["mask"].copy())
        v = obs["pref_velocity"].copy()
        v[:, 0] += np.array([0.0, 1.0])  # agent 0 is nudged off its goal along y
        return v, {}

    sc = replace(_two_agents([0.0, 0.0]), idle_at_goal=False, arrival_time=1.0)
    res = run(sc, spy, sensing="ideal", perturb=False, steps=6)
    assert res.metrics["waypoints"][0] >= 1 and res.done is not None and res.done[0, -1, 0]
    assert all(m[0, 1, 0] for m in seen)  # never hidden
    assert res.trajectories is not None and res.trajectories[0, -1, 0, 1] > 0.5  # it moved


# ---- iavoid.Simulation -----------------------------------------------------------

#: sha256 (first 16 hex digits) of the recorded trajectories + velocities of ideal-sensing
#: runs on seed 11, computed with the pre-Simulation loop (main at ad2c7c7: numpy neighbour
#: search, (B, N, N) metrics, numpy sensor helpers): the new path gives the same bits.
#: numpy's sin, cos and arctan2 (scenario geometry, headings) can differ in their last bits
#: between CPUs and numpy builds, so each case lists the (steps, digest) of every machine
#: the old loop was run on: the first machine's, then an x86-64-v3 one without AVX-512
#: (numpy 2.4).
OLD_PATH_FINGERPRINTS = {
    ("four_agent", "orca", 3, None): [(61, "3fa1ed3141251637"), (61, "7bd61b83fadb1d82")],
    ("ten_agent", "ia", 2, None): [(65, "5c078688cf453a87"), (63, "545f672da4b64f46")],
    ("direct3d", "vo", 2, None): [(64, "d537957855470f35"), (64, "df9db39638cdd326")],
    ("rvo_circle", "orca", 1, 200): [(200, "b72768ba2b230c0d"), (200, "7027bb6edecbc304")],
}


@pytest.mark.parametrize("case", sorted(OLD_PATH_FINGERPRINTS, key=str))
def test_new_path_replays_the_old_loop_bit_for_bit(case: tuple) -> None:
    import hashlib

    sc, method, runs, steps = case
    # IA's defaults then were the thesis's.
    params = "thesis" if method == "ia" else None
    r = run(sc, method, sensing="ideal", seed=11, runs=runs, steps=steps, params=params)
    assert r.trajectories is not None and r.velocities is not None
    digest = hashlib.sha256(
        np.ascontiguousarray(r.trajectories).tobytes()
        + np.ascontiguousarray(r.velocities).tobytes()
    ).hexdigest()[:16]
    assert (r.steps, digest) in OLD_PATH_FINGERPRINTS[case]


@pytest.mark.parametrize("sensing", ["ideal", "representative"])
def test_simulation_in_chunks_equals_run(sensing: str) -> None:
    whole = run("four_agent", "ia", sensing=sensing, seed=[3, 8, 5])
    sim = iavoid.Simulation("four_agent", "ia", sensing, seed=[3, 8, 5])
    taken = [sim.step(k) for k in (1, 0, 7, 13)]
    assert taken == [1, 0, 7, 13] and sim.steps == 21 and not sim.finished
    mid = sim.result()
    assert mid.steps == 21 and mid.trajectories is not None
    assert mid.trajectories.shape[1] == 22
    while sim.step(50):
        pass
    assert sim.finished and sim.step() == 0
    end = sim.result()
    assert end.steps == whole.steps
    assert whole.trajectories is not None and end.trajectories is not None
    assert np.array_equal(end.trajectories, whole.trajectories)
    for key in METRICS:
        if not key.startswith("solver_ms"):
            assert np.array_equal(end.metrics[key], whole.metrics[key], equal_nan=True), key
    # Unrecorded: state updated in place, the same metrics and final state.
    bare = iavoid.Simulation("four_agent", "ia", sensing, seed=[3, 8, 5], record=False)
    bare.step(bare.limit)
    assert np.array_equal(bare.positions, end.trajectories[:, -1])
    assert bare.result().trajectories is None
    assert np.array_equal(bare.result().metrics["path_ratio"], end.metrics["path_ratio"], True)


def test_simulation_views_are_read_only_and_current() -> None:
    sim = iavoid.Simulation("direct3d", "vo", "ideal", seed=0, runs=2)
    p0 = np.array(sim.positions)
    sim.step(5)
    assert not np.array_equal(sim.positions, p0)
    for view in (sim.positions, sim.velocities, sim.headings):
        assert not view.flags.writeable
    assert sim.headings.shape == (2, sim.positions.shape[1], 2)


@pytest.mark.parametrize("k", [-1, 1.5, "2", True])
def test_simulation_step_rejects_bad_counts(k: object) -> None:
    sim = iavoid.Simulation("four_agent", "orca", "ideal")
    with pytest.raises(ValueError, match="k"):
        sim.step(k)  # type: ignore[arg-type]
    assert sim.steps == 0


def test_simulation_rejects_bad_arguments_before_any_work() -> None:
    with pytest.raises(ValueError, match="unknown method"):
        iavoid.Simulation("four_agent", "nope")
    with pytest.raises(ValueError, match="runs"):
        iavoid.Simulation("four_agent", "orca", runs=0)
    with pytest.raises(ValueError, match="steps"):
        iavoid.Simulation("four_agent", "orca", steps=-2)
    with pytest.raises(iavoid.InvalidArgumentError):
        iavoid.Simulation("four_agent", "orca", params={"time_horizon": -1.0})


@pytest.mark.parametrize(
    "scenario, method, velocity_model",
    [
        ("crowd:60", "orca", "measured"),
        ("crowd:60", "ia", "measured"),
        ("crowd3d:40", "vo", "differenced"),
        ("ten_agent", "ia", "differenced"),  # idle agents, hidden
    ],
)
def test_observation_blocks_change_nothing(
    monkeypatch: pytest.MonkeyPatch, scenario: str, method: str, velocity_model: str
) -> None:
    """Observing and deciding a block of agents at a time gives the same bits."""
    model = get(scenario).sensor("representative").replace(velocity_model=velocity_model)

    def go() -> simulate.Result:
        return run(scenario, method, sensing=model, seed=4, runs=2, steps=40)

    whole = go()
    monkeypatch.setattr(simulate, "_BLOCK_ROWS", 6)
    monkeypatch.setattr(simulate, "_MIN_BLOCK", 3)  # blocks of 3 agents (the last shorter)
    parts = go()
    assert whole.trajectories is not None and parts.trajectories is not None
    assert np.array_equal(whole.trajectories, parts.trajectories)
    assert np.array_equal(whole.velocities, parts.velocities)
    for key in METRICS:
        if not key.startswith("solver_ms"):
            np.testing.assert_array_equal(whole.metrics[key], parts.metrics[key], err_msg=key)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"seed": -1}, "seed"),
        ({"seed": [3, 2**63]}, "seed"),
        ({"seed": "7"}, "seed"),
        ({"runs": 2, "seed": [1, 2, 3]}, "runs"),
        ({"runs": 1.0}, "runs"),
        ({"steps": 2.5}, "steps"),
        ({"deadlock_time": 0.0}, "deadlock_time"),
        ({"turn_rate": float("nan")}, "turn_rate"),
        ({"sensing": "telepathy"}, "telepathy"),
        ({"params": "robust"}, "preset"),  # a preset is for IA only
        ({"guidance": "teleport"}, "guidance"),
    ],
)
def test_simulation_bad_arguments_are_named_value_errors(kwargs: Dict[str, Any], name: str) -> None:
    args: Dict[str, Any] = {"scenario": "four_agent", "method": "orca", **kwargs}
    with pytest.raises(ValueError, match=name):
        iavoid.Simulation(**args)


def test_simulation_custom_solver_with_bad_output_is_named() -> None:
    def wrong_shape(obs: Dict[str, np.ndarray], **kw: Any) -> tuple:
        return obs["pref_velocity"][:, :1], {}

    def not_finite(obs: Dict[str, np.ndarray], **kw: Any) -> tuple:
        return np.full_like(obs["pref_velocity"], np.nan), {}

    for solver in (wrong_shape, not_finite):
        sim = iavoid.Simulation("four_agent", solver, "ideal")
        with pytest.raises(RuntimeError, match="returned velocities"):
            sim.step()


@settings(max_examples=12, deadline=None)
@given(
    st.sampled_from(["four_agent", "ten_agent", "three_agent3d", "crowd:30"]),
    st.sampled_from(["vo", "orca", "ia"]),
    st.sampled_from(["ideal", "representative"]),
    st.sampled_from([0.25, 0.5, math.inf]),
    st.integers(0, 2**16),
)
def test_simulated_kinematics_never_exceed_speed_or_turn_limits(
    scenario: str, method: str, sensing: str, turn_rate: float, seed: int
) -> None:
    """Along whole runs: every move at most v_max, and the heading between two moves
    turned by at most turn_rate * dt (yaw and, in 3D, pitch)."""
    sim = iavoid.Simulation(
        scenario, method, sensing, seed=seed, runs=2, steps=40, turn_rate=turn_rate
    )
    sc = sim._sc
    vmax = np.broadcast_to(sc.max_speed, sim.positions.shape[:2])
    headings = [np.array(sim.headings)]
    while sim.step():
        headings.append(np.array(sim.headings))
    r = sim.result()
    assert r.velocities is not None
    speed = np.linalg.norm(r.velocities[:, 1:], axis=-1)
    assert np.all(speed <= vmax[:, None, :] * (1 + 1e-12))
    if math.isfinite(turn_rate):
        h = np.stack(headings, axis=1)  # (B, T + 1, N, 2)
        turn = np.abs(wrap_angle(np.diff(h[..., 0], axis=1)))
        pitch = np.abs(np.diff(h[..., 1], axis=1))
        limit = turn_rate * sc.dt * (1 + 1e-9) + 1e-12
        assert np.all(turn <= limit) and np.all(pitch <= limit)


@pytest.mark.parametrize(
    "scenario, method, sensing",
    [
        ("ten_agent", "ia", "representative"),
        ("ten_agent", "orca", "ideal"),  # hidden idle agents: the observation path
        ("four_agent", "vs", "representative"),
        ("three_agent3d", "vo", "representative"),
    ],
)
def test_idle_agents_skipped_change_nothing(
    monkeypatch: pytest.MonkeyPatch, scenario: str, method: str, sensing: str
) -> None:
    """Idle agents left out of the observations and decisions: the same bits as when
    they observe and decide (and are frozen after), differenced velocities too."""
    model = get(scenario).sensor(sensing)
    if sensing != "ideal":
        model = model.replace(velocity_model="differenced")

    def go() -> simulate.Result:
        return run(scenario, method, sensing=model, seed=9, runs=3, steps=120)

    skipped = go()
    monkeypatch.setattr(simulate, "_SKIP_IDLE", False)
    everyone = go()
    assert skipped.trajectories is not None and everyone.trajectories is not None
    assert skipped.done is not None and skipped.done[:, -1].any()  # some agents went idle
    assert np.array_equal(skipped.trajectories, everyone.trajectories)
    assert np.array_equal(skipped.velocities, everyone.velocities)
    for key in METRICS:
        if not key.startswith("solver_ms"):
            np.testing.assert_array_equal(skipped.metrics[key], everyone.metrics[key], err_msg=key)
