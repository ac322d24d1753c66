"""iavoid.env against Gymnasium's and PettingZoo's own checkers, plus
seeding and determinism of rollouts over B worlds."""

from __future__ import annotations

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium", reason="the env extra: pip install '.[env]'")
pettingzoo = pytest.importorskip("pettingzoo", reason="the env extra: pip install '.[env]'")

from gymnasium.utils.env_checker import check_env  # noqa: E402
from pettingzoo.test import parallel_api_test, parallel_seed_test  # noqa: E402

from iavoid import scenarios  # noqa: E402
from iavoid.env import REWARD, CrowdEnv, CrowdParallelEnv, CrowdVectorEnv  # noqa: E402


def test_gymnasium_check_env() -> None:
    env = CrowdEnv("concentric:6", max_neighbors=3, max_steps=50, render_mode="rgb_array")
    check_env(env, skip_render_check=False)


@pytest.mark.parametrize("sensing", ["ideal", "representative"])
def test_pettingzoo_parallel_api(sensing: str) -> None:
    parallel_api_test(CrowdParallelEnv("concentric:5", sensing=sensing, max_steps=40), 200)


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


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match="2D"):
        CrowdEnv("direct3d")
    with pytest.raises(ValueError, match="render_mode"):
        CrowdEnv(render_mode="svg")
    with pytest.raises(ValueError, match="method"):
        CrowdEnv(method="nope")
