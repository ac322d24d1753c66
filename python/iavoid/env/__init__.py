"""Gymnasium and PettingZoo environments on iavoid's models (extra ``env``:
``pip install 'iavoid[env]'``).

- :class:`CrowdEnv` (Gymnasium ``Env``, CrowdNav style): agent 0 of a 2D
  scenario is the robot and learns; the others fly an iavoid method
  (``"orca"``, ``"ia"``, ...) on their own sensed observations.
- :class:`CrowdVectorEnv` (Gymnasium ``VectorEnv``): B such worlds stepped by
  one batched call per step (next-step autoreset).
- :class:`CrowdParallelEnv` (PettingZoo ``ParallelEnv``): every agent learns.

Observation (float32, :func:`~iavoid.env._worlds.obs_size` long): the goal
relative to the agent's own position estimate, its own velocity box, and the
interval boxes the scenario's sensing condition gives it of its K nearest
neighbours (relative position, relative velocity, radius, a present flag):
the inputs IA decides from. Action: a velocity command (m/s), clipped to
the agent's speed limit; the turn-rate limit then applies. Reward per step
(:data:`~iavoid.env._worlds.REWARD`): 0.1 per metre gained towards the goal,
+1 on reaching it, -0.25 for each step overlapping another agent.
Termination: reaching the last waypoint; ``CrowdEnv`` also ends on a
collision (CrowdNav's rule). Truncation: after ``max_steps`` steps (default:
the scenario's cycle limit). Seeding follows Gymnasium: ``reset(seed=s)``
reseeds, ``reset()`` goes on from the current generator; world b of the
vector env is seeded with ``s + b``. Rendering: ``render_mode="rgb_array"``
(the vector env: a tuple of every world's frame) or ``"human"`` (a
matplotlib window redrawn on every reset and step). An action of the wrong
size, not real or not finite raises :class:`iavoid.InvalidArgumentError`
(a ValueError) naming it. ``gymnasium.make(ENV_ID)`` / ``gymnasium.make_vec``
build them too.

>>> from iavoid.env import CrowdEnv
>>> env = CrowdEnv("concentric:6", max_neighbors=3)
>>> obs, info = env.reset(seed=0)
>>> obs.shape, env.action_space.shape
((39,), (2,))
>>> obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
>>> isinstance(reward, float)
True
"""

from __future__ import annotations

import importlib
from typing import Any, Optional, Union

import numpy as np

from iavoid.animate import render_rgb
from iavoid.env._worlds import REWARD, Worlds, commands, invalid, obs_size
from iavoid.scenarios import Scenario
from iavoid.sensors import SensorModel

try:
    import gymnasium
    from gymnasium import spaces
    from gymnasium.vector import AutoresetMode, VectorEnv
    from gymnasium.vector.utils import batch_space
    from pettingzoo import ParallelEnv  # type: ignore[import-untyped]
except ImportError as exc:  # pragma: no cover - depends on the environment
    raise ImportError(
        "iavoid.env needs gymnasium and pettingzoo: pip install 'iavoid[env]'"
    ) from exc

__all__ = ["ENV_ID", "REWARD", "CrowdEnv", "CrowdParallelEnv", "CrowdVectorEnv", "obs_size"]

#: Gymnasium id of :class:`CrowdEnv` (``gymnasium.make("iavoid.env:" + ENV_ID)``;
#: ``gymnasium.make_vec(ENV_ID, num_envs=B, vectorization_mode="vector_entry_point")``
#: gives :class:`CrowdVectorEnv`).
ENV_ID = "iavoid/Crowd-v0"

_RENDER_MODES = ["human", "rgb_array"]


def _render(worlds: Worlds, b: int, mode: Optional[str], state: dict[str, Any]) -> Any:
    """World b as an RGB array, or shown in a matplotlib window (``"human"``:
    one figure per environment, updated in place, closed by ``close()``)."""
    if mode is None:
        return None
    ob = worlds.ob
    extents = state.setdefault("extent", {})
    if b not in extents:
        extents[b] = _extent(worlds, b)
    frame = render_rgb(
        worlds.state.position[b], worlds.radius[b], worlds.goal()[b],
        velocities=worlds.state.velocity[b],
        boxes=None if ob is None else ob.rel_position[b],
        extent=extents[b],
    )  # fmt: skip
    if mode == "rgb_array":
        return frame
    plt = importlib.import_module("matplotlib.pyplot")
    if "image" not in state:
        fig, ax = plt.subplots()
        ax.set_axis_off()
        state["figure"], state["image"] = fig, ax.imshow(frame)
    else:
        state["image"].set_data(frame)
    plt.pause(1.0 / 30.0)
    return None


def _close(state: dict[str, Any]) -> None:
    """Close the ``"human"`` window, if any."""
    fig = state.pop("figure", None)
    if fig is not None:
        importlib.import_module("matplotlib.pyplot").close(fig)
    state.clear()


def _extent(worlds: Worlds, b: int) -> tuple[float, float, float, float]:
    pts = np.vstack([worlds.state.position[b], worlds.waypoints[b].reshape(-1, 2)])
    pad = 3.0 * float(worlds.radius[b].max())
    lo, hi = pts.min(axis=0) - pad, pts.max(axis=0) + pad
    return float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1])


def _spaces(worlds: Worlds, agent: int) -> tuple[Any, Any]:
    vmax = float(worlds.scenario.max_speed[agent])
    obs = spaces.Box(-np.inf, np.inf, (obs_size(worlds.k),), dtype=np.float32)
    act = spaces.Box(-vmax, vmax, (2,), dtype=np.float32)
    return obs, act


class CrowdEnv(gymnasium.Env):
    """One robot (agent 0) learns among agents flying ``method`` (see the module doc).

    Args:
        scenario: a 2D scenario or its name (default ``"concentric:10"``, a ring
            crossing); perturbed per episode unless ``perturb=False``.
        method: the others' iavoid method; ``sensing`` the condition everyone
            senses under (a scenario condition name or a ``SensorModel``).
        max_neighbors: K observation slots (default: the scenario's).
        max_steps: truncation (default: the scenario's cycle limit).
    """

    metadata = {"render_modes": _RENDER_MODES, "render_fps": 4}

    def __init__(
        self,
        scenario: Union[str, Scenario] = "concentric:10",
        *,
        method: str = "orca",
        sensing: Union[str, SensorModel] = "representative",
        max_neighbors: Optional[int] = None,
        max_steps: Optional[int] = None,
        perturb: bool = True,
        render_mode: Optional[str] = None,
    ) -> None:
        if render_mode is not None and render_mode not in _RENDER_MODES:
            raise invalid("render_mode", f"one of {_RENDER_MODES} or None, got {render_mode!r}")
        self.worlds = Worlds(
            scenario, batch=1, learners=[0], sensing=sensing, method=method,
            max_neighbors=max_neighbors, perturb=perturb,
        )  # fmt: skip
        self.max_steps = self.worlds.scenario.max_steps if max_steps is None else int(max_steps)
        self.observation_space, self.action_space = _spaces(self.worlds, 0)
        self.render_mode = render_mode
        self._render_state: dict[str, Any] = {}

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.worlds.reset([self.np_random])
        self._render_state.pop("extent", None)
        if self.render_mode == "human":
            self.render()
        return self.worlds.observations()[0, 0], {}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        rewards, reached, collided = self.worlds.step(action, name="action")
        terminated = bool(reached[0, 0] or collided[0, 0])
        truncated = bool(self.worlds.t[0] >= self.max_steps) and not terminated
        info = {"reached": bool(reached[0, 0]), "collision": bool(collided[0, 0])}
        if self.render_mode == "human":
            self.render()
        return self.worlds.observations()[0, 0], float(rewards[0, 0]), terminated, truncated, info

    def render(self) -> Any:
        """An RGB frame (``"rgb_array"``); ``"human"`` draws in a window on
        every ``reset`` and ``step`` (Gymnasium's rule) and returns None."""
        return _render(self.worlds, 0, self.render_mode, self._render_state)

    def close(self) -> None:
        _close(self._render_state)


class CrowdVectorEnv(VectorEnv):
    """``num_envs`` :class:`CrowdEnv` worlds stepped together (one batched
    sensing and solver call per step); next-step autoreset (Gymnasium's default).
    Same arguments as :class:`CrowdEnv`.

    >>> env = CrowdVectorEnv(4, "concentric:6", max_neighbors=2)
    >>> obs, info = env.reset(seed=1)
    >>> obs.shape
    (4, 28)
    >>> obs, rewards, terminated, truncated, info = env.step(env.action_space.sample())
    >>> rewards.shape, terminated.dtype.name
    ((4,), 'bool')
    """

    metadata = {
        "render_modes": _RENDER_MODES,
        "render_fps": 4,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int,
        scenario: Union[str, Scenario] = "concentric:10",
        *,
        method: str = "orca",
        sensing: Union[str, SensorModel] = "representative",
        max_neighbors: Optional[int] = None,
        max_steps: Optional[int] = None,
        perturb: bool = True,
        render_mode: Optional[str] = None,
    ) -> None:
        if render_mode is not None and render_mode not in _RENDER_MODES:
            raise invalid("render_mode", f"one of {_RENDER_MODES} or None, got {render_mode!r}")
        self.num_envs = int(num_envs)
        self.worlds = Worlds(
            scenario, batch=self.num_envs, learners=[0], sensing=sensing, method=method,
            max_neighbors=max_neighbors, perturb=perturb,
        )  # fmt: skip
        self.max_steps = self.worlds.scenario.max_steps if max_steps is None else int(max_steps)
        self.single_observation_space, self.single_action_space = _spaces(self.worlds, 0)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = render_mode
        self._render_state: dict[str, Any] = {}
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._rngs: list[np.random.Generator] = []

    def reset(
        self,
        *,
        seed: Union[None, int, list[Optional[int]]] = None,
        options: Optional[dict[str, Any]] = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is None and not self._rngs:
            seeds: list[Optional[int]] = [None] * self.num_envs
        elif seed is None:
            seeds = []
        elif isinstance(seed, int):
            seeds = [seed + b for b in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise invalid("seed", f"{self.num_envs} seeds needed, got {len(seeds)}")
        if seeds:
            self._rngs = [np.random.default_rng(s) for s in seeds]
            self._np_random = np.random.default_rng(seeds[0])
        self.worlds.reset(self._rngs)
        self._autoreset[:] = False
        self._render_state.pop("extent", None)
        if self.render_mode == "human":
            self.render()
        return self.worlds.observations()[:, 0], {}

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        b = self.num_envs
        again = np.flatnonzero(self._autoreset)
        live = np.flatnonzero(~self._autoreset)
        rewards = np.zeros(b)
        terminated = np.zeros(b, dtype=bool)
        truncated = np.zeros(b, dtype=bool)
        reached = np.zeros(b, dtype=bool)
        collided = np.zeros(b, dtype=bool)
        if live.size:
            r, hit, bump = self.worlds.step(actions, rows=live)
            rewards[live] = r[live, 0]
            reached[live], collided[live] = hit[live, 0], bump[live, 0]
            terminated[live] = reached[live] | collided[live]
            truncated[live] = (self.worlds.t[live] >= self.max_steps) & ~terminated[live]
        if again.size:
            self.worlds.reset(rows=again)
            for b in again.tolist():
                self._render_state.get("extent", {}).pop(b, None)
        self._autoreset = terminated | truncated
        info = {"reached": reached, "collision": collided}
        if self.render_mode == "human":
            self.render()
        return self.worlds.observations()[:, 0], rewards, terminated, truncated, info

    def render(self) -> Any:
        """``"rgb_array"``: a tuple of every world's frame (Gymnasium's vector
        rule); ``"human"``: world 0 in a window, on every ``reset`` and ``step``."""
        if self.render_mode == "rgb_array":
            return tuple(
                _render(self.worlds, b, "rgb_array", self._render_state)
                for b in range(self.num_envs)
            )
        return _render(self.worlds, 0, self.render_mode, self._render_state)

    def close_extras(self, **kwargs: Any) -> None:
        _close(self._render_state)


class CrowdParallelEnv(ParallelEnv):  # type: ignore[misc]
    """Every agent of a 2D scenario learns (PettingZoo's parallel API).

    Agents are named ``agent_0`` ... ``agent_{N-1}``; one that reaches its goal
    terminates, stops there (still seen by the others) and leaves ``agents``.

    >>> env = CrowdParallelEnv("concentric:4", max_neighbors=2)
    >>> obs, infos = env.reset(seed=0)
    >>> sorted(obs) == env.possible_agents, obs["agent_0"].shape
    (True, (28,))
    """

    metadata = {"render_modes": _RENDER_MODES, "name": "iavoid_crowd_v0", "render_fps": 4}

    def __init__(
        self,
        scenario: Union[str, Scenario] = "concentric:10",
        *,
        sensing: Union[str, SensorModel] = "representative",
        max_neighbors: Optional[int] = None,
        max_steps: Optional[int] = None,
        perturb: bool = True,
        render_mode: Optional[str] = None,
    ) -> None:
        if render_mode is not None and render_mode not in _RENDER_MODES:
            raise invalid("render_mode", f"one of {_RENDER_MODES} or None, got {render_mode!r}")
        self.worlds = Worlds(
            scenario, batch=1, learners=None, sensing=sensing, max_neighbors=max_neighbors,
            perturb=perturb,
        )  # fmt: skip
        n = self.worlds.n
        self.max_steps = self.worlds.scenario.max_steps if max_steps is None else int(max_steps)
        self.possible_agents = [f"agent_{i}" for i in range(n)]
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self.agents: list[str] = []
        pairs = [_spaces(self.worlds, i) for i in range(n)]
        self.observation_spaces = {a: p[0] for a, p in zip(self.possible_agents, pairs)}
        self.action_spaces = {a: p[1] for a, p in zip(self.possible_agents, pairs)}
        self.render_mode = render_mode
        self._render_state: dict[str, Any] = {}
        self._rng: Optional[np.random.Generator] = None

    def observation_space(self, agent: str) -> Any:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> Any:
        return self.action_spaces[agent]

    def reset(
        self, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        if seed is not None or self._rng is None:
            self._rng = np.random.default_rng(seed)
        self.worlds.reset([self._rng])
        self.agents = list(self.possible_agents)
        self._render_state.pop("extent", None)
        if self.render_mode == "human":
            self.render()
        obs = self.worlds.observations()[0]
        return {a: obs[i] for i, a in enumerate(self.agents)}, {a: {} for a in self.agents}

    def step(self, actions: dict[str, Any]) -> tuple[dict[str, Any], ...]:
        n = self.worlds.n
        command = np.zeros((1, n, 2))
        if not isinstance(actions, dict):
            raise invalid("actions", f"must be a dict agent name -> (x, y), got {actions!r}")
        for a, v in actions.items():
            if a not in self._index:
                raise invalid("actions", f"no agent {a!r} (agents: agent_0 ... agent_{n - 1})")
            command[0, self._index[a]] = commands(v, 1, f"actions[{a!r}]")[0]
        rewards, reached, collided = self.worlds.step(command)
        obs = self.worlds.observations()[0]
        out_truncated = bool(self.worlds.t[0] >= self.max_steps)
        live = list(self.agents)
        index = {a: self.possible_agents.index(a) for a in live}
        observations = {a: obs[index[a]] for a in live}
        rew = {a: float(rewards[0, index[a]]) for a in live}
        term = {a: bool(self.worlds.state.done[0, index[a]]) for a in live}
        trunc = {a: out_truncated and not term[a] for a in live}
        infos = {a: {"collision": bool(collided[0, index[a]])} for a in live}
        self.agents = [a for a in live if not (term[a] or trunc[a])]
        if self.render_mode == "human":
            self.render()
        return observations, rew, term, trunc, infos

    def render(self) -> Any:
        return _render(self.worlds, 0, self.render_mode, self._render_state)

    def close(self) -> None:
        _close(self._render_state)


if ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID,
        entry_point="iavoid.env:CrowdEnv",
        vector_entry_point="iavoid.env:CrowdVectorEnv",
    )
