"""iavoid.env against Gymnasium's and PettingZoo's own checkers, plus
seeding and determinism of rollouts over B worlds."""

from __future__ import annotations

from typing import Any, Optional

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium", reason="the env extra: pip install '.[env]'")
pettingzoo = pytest.importorskip("pettingzoo", reason="the env extra: pip install '.[env]'")

from gymnasium.utils.env_checker import check_env  # noqa: E402
from pettingzoo.test import parallel_api_test, parallel_seed_test  # noqa: E402

import iavoid  # noqa: E402
from iavoid import scenarios  # noqa: E402
from iavoid.env import ENV_ID, REWARD, CrowdEnv, CrowdParallelEnv, CrowdVectorEnv  # noqa: E402


def test_gymnasium_check_env() -> None:
    env = CrowdEnv("concentric:6", max_neighbors=3, max_steps=50, render_mode="rgb_array")
    check_env(env, skip_render_check=False)


def test_registered_with_gymnasium() -> None:
    """``gymnasium.make`` (then check_env also tries the other render mode,
    ``"human"``) and ``make_vec`` with the native vector env."""
    pytest.importorskip("matplotlib").use("Agg")
    env = gymnasium.make(
        f"iavoid.env:{ENV_ID}", scenario="concentric:6", max_neighbors=3, max_steps=30,
        render_mode="rgb_array",
    )  # fmt: skip
    check_env(env.unwrapped, skip_render_check=False)
    env.close()
    vec = gymnasium.make_vec(ENV_ID, num_envs=4, vectorization_mode="vector_entry_point",
                             scenario="concentric:6", max_neighbors=3)  # fmt: skip
    assert isinstance(vec.unwrapped, CrowdVectorEnv) and vec.num_envs == 4
    obs, _ = vec.reset(seed=0)
    assert obs.shape == (4, 39)


@pytest.mark.parametrize("sensing", ["ideal", "representative"])
def test_pettingzoo_parallel_api(sensing: str) -> None:
    parallel_api_test(CrowdParallelEnv("concentric:5", sensing=sensing, max_steps=40), 200)


def test_pettingzoo_aec_api_and_render_tests() -> None:
    """PettingZoo's AEC checks on the parallel env turned AEC (its own
    conversion), and its render test over every render mode."""
    from pettingzoo.test import api_test, render_test
    from pettingzoo.utils.conversions import parallel_to_aec

    pytest.importorskip("matplotlib").use("Agg")
    api_test(parallel_to_aec(CrowdParallelEnv("concentric:5", max_steps=40)), num_cycles=100)

    def make(render_mode: Optional[str] = None) -> Any:
        return parallel_to_aec(
            CrowdParallelEnv("concentric:5", max_steps=40, render_mode=render_mode)
        )

    render_test(make)


def test_pettingzoo_seed_test() -> None:
    parallel_seed_test(lambda: CrowdParallelEnv("concentric:5", max_steps=40))


def rollout(env: CrowdVectorEnv, seed: int, steps: int) -> tuple[np.ndarray, np.ndarray]:
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    seen, rewards = [obs], []
    for _ in range(steps):
        obs, r, term, trunc, _ = env.step(env.action_space.sample())
        seen.append(obs)
        rewards.append(r)
    return np.stack(seen), np.stack(rewards)


def test_vector_rollout_deterministic_per_seed() -> None:
    """A random-policy rollout over B = 6 worlds (with autoresets) is the
    same for the same seed, differs for another, and world b of a batch is
    the single world seeded with seed + b."""
    env = CrowdVectorEnv(6, "concentric:6", max_neighbors=3, max_steps=15)
    a_obs, a_rew = rollout(env, 3, 40)
    b_obs, b_rew = rollout(CrowdVectorEnv(6, "concentric:6", max_neighbors=3, max_steps=15), 3, 40)
    assert np.array_equal(a_obs, b_obs) and np.array_equal(a_rew, b_rew)
    c_obs, _ = rollout(env, 4, 40)
    assert not np.array_equal(a_obs, c_obs)
    # Worlds are independent: world 2 reset alone with seed 5 starts the same.
    one = CrowdVectorEnv(1, "concentric:6", max_neighbors=3, max_steps=15)
    first, _ = one.reset(seed=5)
    assert np.array_equal(first[0], a_obs[0, 2])


def test_native_vector_env_is_gymnasiums_sync_vector_env() -> None:
    """CrowdVectorEnv (one batched call per step) gives, bit for bit, what
    Gymnasium's own SyncVectorEnv over B CrowdEnv copies gives (sub-env b
    seeded with seed + b, next-step autoreset): observations, rewards,
    terminations and truncations, through episodes ending both ways."""
    from gymnasium.vector import AutoresetMode, SyncVectorEnv

    kw: dict[str, Any] = dict(scenario="concentric:6", max_neighbors=3, max_steps=20)
    native = CrowdVectorEnv(5, **kw)
    sync = SyncVectorEnv(
        [lambda: CrowdEnv(**kw) for _ in range(5)], autoreset_mode=AutoresetMode.NEXT_STEP
    )
    a, b = native.reset(seed=7)[0], sync.reset(seed=7)[0]
    assert a.dtype == b.dtype == np.float32 and np.array_equal(a, b)
    rng = np.random.default_rng(0)
    ended = {"terminated": 0, "truncated": 0}
    for _ in range(100):
        action = rng.uniform(-2.0, 2.0, (5, 2)).astype(np.float32)
        mine, theirs = native.step(action), sync.step(action)
        for name, x, y in zip(("obs", "reward", "terminated", "truncated"), mine, theirs):
            assert np.array_equal(np.asarray(x), np.asarray(y)), name
        ended["terminated"] += int(mine[2].sum())
        ended["truncated"] += int(mine[3].sum())
    assert ended["terminated"] > 0 and ended["truncated"] > 0, ended
    sync.close()


def test_autoreset_next_step() -> None:
    env = CrowdVectorEnv(3, "concentric:4", max_neighbors=2, max_steps=3)
    env.reset(seed=0)
    zero = np.zeros((3, 2), dtype=np.float32)
    for _ in range(2):
        _, _, term, trunc, _ = env.step(zero)
        assert not (term | trunc).any()
    _, _, term, trunc, _ = env.step(zero)
    assert trunc.all()
    obs, rewards, term, trunc, _ = env.step(zero)  # the reset step
    assert np.all(rewards == 0.0) and not (term | trunc).any()
    assert np.all(env.worlds.t == 0)


def test_reward_and_termination_rules() -> None:
    """Flying straight at the goal earns progress reward and +1 on arrival."""
    env = CrowdEnv("direct2d", sensing="ideal", method="orca", perturb=False, max_steps=400)
    env.reset(seed=0)
    total, info = 0.0, {}
    for _ in range(400):
        w = env.worlds
        to_goal = w.goal()[0, 0] - w.state.position[0, 0]
        obs, reward, term, trunc, info = env.step(to_goal.astype(np.float32))
        total += reward
        if term or trunc:
            break
    assert term and info["reached"] and not info["collision"]
    assert total >= REWARD["goal"]


def test_collision_ends_the_crowdnav_episode() -> None:
    """Two agents head on; the robot ignores the other, which cannot dodge
    alone in time (almost no turn rate): a collision ends the episode."""
    slow_turns = scenarios.get("direct2d").with_params(turn_rate=1e-3)
    env = CrowdEnv(slow_turns, sensing="ideal", method="vo", perturb=False, max_steps=400)
    env.reset(seed=0)
    info: dict[str, bool] = {}
    for _ in range(400):
        w = env.worlds
        to_other = w.state.position[0, 1] - w.state.position[0, 0]
        _, reward, term, trunc, info = env.step((4.0 * to_other / np.linalg.norm(to_other)))
        if term or trunc:
            break
    assert term and info["collision"] and reward < 0


def test_render_rgb_array() -> None:
    env = CrowdParallelEnv("concentric:4", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
    assert frame.std() > 0  # something is drawn


def test_vector_render_rgb_array_gives_every_world() -> None:
    env = CrowdVectorEnv(3, "concentric:4", max_neighbors=2, render_mode="rgb_array")
    env.reset(seed=0)
    frames = env.render()
    assert isinstance(frames, tuple) and len(frames) == 3
    assert all(f.ndim == 3 and f.dtype == np.uint8 for f in frames)
    assert not np.array_equal(frames[0], frames[1])  # worlds perturbed apart


def test_render_human_draws_on_reset_and_step() -> None:
    """``"human"``: a window updated on every reset and step (Gymnasium's rule),
    showing what ``"rgb_array"`` returns; ``close()`` closes it."""
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.close("all")
    makers = [
        lambda mode: CrowdEnv("concentric:4", max_neighbors=2, render_mode=mode),
        lambda mode: CrowdVectorEnv(2, "concentric:4", max_neighbors=2, render_mode=mode),
        lambda mode: CrowdParallelEnv("concentric:4", max_neighbors=2, render_mode=mode),
    ]
    for make in makers:
        human, frames = make("human"), make("rgb_array")
        human.reset(seed=1)
        frames.reset(seed=1)
        assert len(plt.get_fignums()) == 1
        if isinstance(human, CrowdParallelEnv):
            act = {a: np.array([0.5, 0.0]) for a in human.agents}
            human.step(act)
            frames.step(act)
        else:
            act = np.full(human.action_space.shape, 0.5, dtype=np.float32)
            human.step(act)
            frames.step(act)
        assert human.render() is None
        shown = plt.figure(plt.get_fignums()[0]).axes[0].images[0].get_array()
        want = frames.render()
        want = want[0] if isinstance(want, tuple) else want
        assert np.array_equal(np.asarray(shown), want)
        human.close()
        assert plt.get_fignums() == []


def test_bad_actions_raise_named_errors() -> None:
    env = CrowdEnv("concentric:4", max_neighbors=2)
    env.reset(seed=0)
    for bad in ([np.nan, 0.0], [1.0, 2.0, 3.0], "fast"):
        with pytest.raises(iavoid.InvalidArgumentError) as e:
            env.step(bad)
        assert e.value.argument == "action"
    vec = CrowdVectorEnv(3, "concentric:4", max_neighbors=2)
    vec.reset(seed=0)
    with pytest.raises(iavoid.InvalidArgumentError) as e:
        vec.step(np.zeros((2, 2)))
    assert e.value.argument == "actions"
    actions = np.zeros((3, 2))
    actions[2, 1] = np.inf
    with pytest.raises(iavoid.InvalidArgumentError) as e:
        vec.step(actions)
    assert e.value.argument == "actions" and e.value.index == [2]
    par = CrowdParallelEnv("concentric:4", max_neighbors=2)
    par.reset(seed=0)
    with pytest.raises(iavoid.InvalidArgumentError, match="no agent 'robot'"):
        par.step({"robot": [0.0, 0.0]})
    with pytest.raises(iavoid.InvalidArgumentError) as e:
        par.step({"agent_1": [np.nan, 0.0]})
    assert e.value.argument == "actions['agent_1']"
    # The env is unharmed: a good step still works.
    env.step([0.1, 0.0])


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match="2D"):
        CrowdEnv("direct3d")
    with pytest.raises(ValueError, match="render_mode"):
        CrowdEnv(render_mode="svg")
    with pytest.raises(ValueError, match="method"):
        CrowdEnv(method="nope")
    with pytest.raises(iavoid.InvalidArgumentError) as e:
        CrowdVectorEnv(0)
    assert e.value.argument == "batch"
    with pytest.raises(iavoid.InvalidArgumentError) as e:
        CrowdVectorEnv(2).reset(seed=[1, 2, 3])
    assert e.value.argument == "seed"
