"""HRVO's ``hrvo_variant`` and the ``"snape"`` fallback: what each changes.

The like-for-like comparison with snape/HRVO itself is ``benches/compare_hrvo.py``
(it needs the library's source and a C++ compiler).
"""

from __future__ import annotations

import numpy as np
import pytest

import iavoid

KW = dict(radius=0.5, max_speed=2.0, neighbor_dist=50.0, max_neighbors=30, dt=0.25)


def _scene(seed: int, n: int = 12) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    pos = np.stack([np.arange(n) * 1.7 - n, rng.uniform(-3.0, 3.0, n)], axis=1)
    ang = rng.uniform(0.0, 2 * np.pi, (2, n))
    vel = 1.5 * np.stack([np.cos(ang[0]), np.sin(ang[0])], axis=1)
    pref = 1.5 * np.stack([np.cos(ang[1]), np.sin(ang[1])], axis=1)
    return pos, vel, pref


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_defaults_are_the_paper_variant_and_least_penetration(seed: int) -> None:
    p, v, g = _scene(seed)
    default = iavoid.hrvo(p, v, g, **KW)
    explicit = iavoid.hrvo(p, v, g, **KW, hrvo_variant="paper", fallback="least_penetration")
    assert np.array_equal(default, explicit)


def test_snape_variant_changes_decisions_on_random_states() -> None:
    changed = 0
    for seed in range(5):
        p, v, g = _scene(seed)
        a = iavoid.hrvo(p, v, g, **KW)
        b = iavoid.hrvo(p, v, g, **KW, hrvo_variant="snape")
        changed += int((np.linalg.norm(a - b, axis=1) > 1e-6).sum())
    assert changed > 0


def test_vo_and_rvo_ignore_the_variant() -> None:
    p, v, g = _scene(3)
    for method in (iavoid.vo, iavoid.rvo):
        assert np.array_equal(method(p, v, g, **KW), method(p, v, g, **KW, hrvo_variant="snape"))


def test_snape_side_reads_the_neighbours_preferred_velocity() -> None:
    # Agent 0 sees agent 1 ahead; only agent 1's preferred velocity changes.
    p = np.array([[0.0, 0.0], [4.0, 0.0]])
    v = np.array([[1.0, 0.2], [-1.0, -0.2]])
    g1 = np.array([[1.0, -0.2], [-1.0, 0.2]])
    g2 = np.array([[1.0, -0.2], [-1.0, -0.9]])
    snape = dict(hrvo_variant="snape")
    paper = [iavoid.hrvo(p, v, g, **KW)[0] for g in (g1, g2)]
    lib = [iavoid.hrvo(p, v, g, **KW, **snape)[0] for g in (g1, g2)]
    assert np.array_equal(paper[0], paper[1])
    assert np.linalg.norm(lib[0] - lib[1]) > 1e-3


def test_observations_stand_in_the_neighbours_velocity_for_its_preferred() -> None:
    # From observations the neighbours' preferred velocities are unknown and
    # their velocities stand in: the world step agrees when they are equal.
    p, v, g = _scene(4, n=6)
    world = g.copy()
    world_v = iavoid.hrvo(p, v, g, **KW, hrvo_variant="snape")
    n = len(p)
    others = [[j for j in range(n) if j != i] for i in range(n)]
    obs = iavoid.Observations.exact(
        velocity=v,
        pref_velocity=g,
        rel_position=np.stack([p[o] - p[i] for i, o in enumerate(others)]),
        rel_velocity=np.stack([v[o] - v[i] for i, o in enumerate(others)]),
        neighbor_radius=np.full((n, n - 1), 0.5),
        mask=np.ones((n, n - 1), dtype=bool),
    )
    from_obs, _ = iavoid.avoid(
        "hrvo", obs, radius=0.5, max_speed=2.0, dt=0.25, hrvo_variant="snape"
    )

    # Same as a world step in which every neighbour's preferred velocity is
    # its velocity (its own preferred velocity still its own).
    def with_neighbour_prefs_as_velocities(i: int) -> np.ndarray:
        prefs = v.copy()
        prefs[i] = world[i]
        return iavoid.hrvo(p, v, prefs, **KW, hrvo_variant="snape")[i]

    for i in range(n):
        assert np.allclose(from_obs[i], with_neighbour_prefs_as_velocities(i), atol=1e-12)
    assert not np.allclose(from_obs, world_v)


def test_unknown_variant_and_fallback_are_named_errors() -> None:
    p, v, g = _scene(0, n=3)
    with pytest.raises(ValueError, match="hrvo_variant"):
        iavoid.hrvo(p, v, g, **KW, hrvo_variant="thesis")
    with pytest.raises(ValueError, match="fallback"):
        iavoid.hrvo(p, v, g, **KW, fallback="library")
