"""IA's presets: the default configuration, ``"thesis"`` (the previous defaults, bit
for bit) and ``"robust"``; picked by name, with their guidance and idle rule."""

from __future__ import annotations

import hashlib
from typing import Any, Iterator

import numpy as np
import pytest

import iavoid
from iavoid.presets import IA_ROBUST, IA_THESIS, PRESETS, preset
from iavoid.scenarios import get


def _scenes() -> Iterator[iavoid.Observations]:
    """Seeded random box observations, 2D and 3D (the decisions' fingerprint)."""
    rng = np.random.default_rng(1788)
    for dim in (2, 3):
        for _ in range(40):
            b, n, k = 3, 6, 5
            c = rng.normal(0, 6, (b, n, k, dim))
            w = rng.uniform(0, 1.5, (b, n, k, dim))
            cv = rng.normal(0, 2, (b, n, k, dim))
            wv = rng.uniform(0, 1.5, (b, n, k, dim))
            vi = rng.normal(0, 1.5, (b, n, dim))
            wi = rng.uniform(0, 1.0, (b, n, dim))
            yield iavoid.Observations(
                velocity=np.stack([vi - wi, vi + wi], -1),
                pref_velocity=rng.normal(0, 1.5, (b, n, dim)),
                rel_position=np.stack([c - w, c + w], -1),
                rel_velocity=np.stack([cv - wv, cv + wv], -1),
                neighbor_radius=np.stack([np.full((b, n, k), 0.45), np.full((b, n, k), 0.55)], -1),
                mask=rng.uniform(size=(b, n, k)) < 0.8,
            )


def _fingerprint(**params: Any) -> str:
    h = hashlib.sha256()
    for obs in _scenes():
        v, info = iavoid.avoid("ia", obs, radius=0.5, max_speed=4.0, dt=0.25, **params)
        h.update(np.ascontiguousarray(v).tobytes())
        for key in sorted(info):
            h.update(np.ascontiguousarray(info[key]).tobytes())
    return h.hexdigest()


def test_thesis_and_robust_reproduce_the_previous_decisions_bit_for_bit() -> None:
    # Digests of the same scenes taken with the previous build, whose defaults were
    # the thesis's (commit 90184d0): "thesis" and "robust" still decide exactly so.
    assert _fingerprint(**IA_THESIS) == (
        "4df05657a7f348824ac949cce949970ef8420bb11c37d7723e81762db3105d54"
    )
    assert _fingerprint(**IA_ROBUST) == (
        "c0c5c2e36f3559eb364ad6ef56f04764815f143c283a85a968c9f75731786516"
    )
    assert _fingerprint() != _fingerprint(**IA_THESIS)


def test_the_default_is_the_default_preset() -> None:
    seeds = [3, 4]
    kw: dict[str, Any] = {"seed": seeds, "steps": 120}
    plain = iavoid.run("four_agent", "ia", **kw)
    named = iavoid.run("four_agent", "ia", params="default", **kw)
    spelled = iavoid.run("four_agent", "ia", params={}, **kw)
    for other in (named, spelled):
        assert other.trajectories is not None and plain.trajectories is not None
        assert np.array_equal(plain.trajectories, other.trajectories)
    assert PRESETS["default"].resolve(None) == ({}, "fit_turn", False)
    # The scenario's turn limit reaches the guard.
    assert plain.params["turn_rate"] == get("four_agent").turn_rate


def test_thesis_preset_flies_as_the_thesis() -> None:
    kw: dict[str, Any] = {"seed": [0, 1], "steps": 120}
    named = iavoid.run("direct2d", "ia", params="thesis", **kw)
    spelled = iavoid.run(
        "direct2d", "ia", params=dict(IA_THESIS), guidance="direct", ignore_idle=True, **kw
    )
    assert named.trajectories is not None and spelled.trajectories is not None
    assert np.array_equal(named.trajectories, spelled.trajectories)
    assert get("direct2d").guidance == "direct"


def test_preset_by_name_is_its_params_and_guidance() -> None:
    seeds = [3, 4]
    named = iavoid.run("overlap3d", "ia", seed=seeds, steps=200, params="robust")
    spelled = iavoid.run(
        "overlap3d", "ia", seed=seeds, steps=200, params=dict(IA_ROBUST), ignore_idle=True
    )
    assert named.trajectories is not None and spelled.trajectories is not None
    assert np.array_equal(named.trajectories, spelled.trajectories)
    assert named.params == {**IA_ROBUST, "turn_rate": get("overlap3d").turn_rate}
    # An explicit guidance wins over the preset's.
    direct = iavoid.run(
        "overlap3d", "ia", seed=seeds, steps=200, params="robust", guidance="direct"
    )
    plain = iavoid.run(
        "overlap3d",
        "ia",
        seed=seeds,
        steps=200,
        params=dict(IA_ROBUST),
        guidance="direct",
        ignore_idle=True,
    )
    assert direct.trajectories is not None and plain.trajectories is not None
    assert np.array_equal(direct.trajectories, plain.trajectories)


def test_preset_is_read_only_and_validated() -> None:
    with pytest.raises(TypeError):
        IA_ROBUST["tau_max"] = 10.0  # type: ignore[index]
    assert preset("robust") is PRESETS["robust"]
    with pytest.raises(ValueError, match="unknown preset 'fast'.*robust"):
        iavoid.run("direct2d", "ia", params="fast")
    with pytest.raises(ValueError, match="preset 'robust' is for method 'ia'"):
        iavoid.run("direct2d", "orca", params="robust")


@pytest.mark.parametrize("name", ["four_agent", "overlap3d"])
@pytest.mark.parametrize("sensing", ["representative", "ideal"])
def test_robust_runs_are_collision_free_and_complete(name: str, sensing: str) -> None:
    # A smoke check of the 1000-run result on the first 30 seeds.
    res = iavoid.run(
        name, "ia", sensing=sensing, seed=list(range(30)), record=False, params="robust"
    )
    m = res.metrics
    assert m["collisions"].sum() == 0
    assert np.all(m["waypoints"] == res.scenario.n_agents)
    assert m["min_separation"].min() > 1.0


SMALL_SCENARIOS = ["direct2d", "four_agent", "overlap3d", "direct3d", "three_agent3d"]


@pytest.mark.parametrize("name", SMALL_SCENARIOS)
@pytest.mark.parametrize("sensing", ["representative", "ideal"])
def test_default_ia_is_collision_free_and_complete_over_200_runs(name: str, sensing: str) -> None:
    # Issue 14's evidence: the default configuration, 200 runs per sensing
    # condition on seeds the defaults were not tuned on (benches/ia_scale.py
    # has the 1000-run table).
    res = iavoid.run(name, "ia", sensing=sensing, seed=list(range(5000, 5200)), record=False)
    m = res.metrics
    assert m["collisions"].sum() == 0
    assert np.all(m["agents_done"] == res.scenario.n_agents)
    assert m["min_separation"].min() > 1.0


def test_tau_possible_is_inert_under_exact_sensing() -> None:
    # Exact boxes make every threat certain: the short horizon never applies.
    single = {**IA_ROBUST, "tau_possible": "none"}
    assert IA_ROBUST["hold"] and not IA_ROBUST["hold_possible"]
    assert IA_ROBUST["closing_bound"] is False
    assert IA_ROBUST["tau_possible"] < IA_ROBUST["tau_max"]
    kw = {"sensing": "ideal", "seed": [0, 1, 2], "steps": 160, "guidance": "fit_turn"}
    for name in ("four_agent", "ten_agent"):
        with_it = iavoid.run(name, "ia", params=dict(IA_ROBUST), **kw)
        without = iavoid.run(name, "ia", params=single, **kw)
        assert with_it.trajectories is not None and without.trajectories is not None
        assert np.array_equal(with_it.trajectories, without.trajectories)


def test_tau_possible_thins_the_ten_agent_collisions() -> None:
    # Representative sensing, the first 20 seeds (the 200-run figures in the
    # module docs: 1.04 against 3.53 collisions per run).
    single = {**IA_ROBUST, "tau_possible": "none"}
    kw = {"seed": list(range(20)), "record": False, "guidance": "fit_turn"}
    robust = iavoid.run("ten_agent", "ia", params=dict(IA_ROBUST), **kw).metrics
    before = iavoid.run("ten_agent", "ia", params=single, **kw).metrics
    assert robust["collisions"].sum() < 0.5 * before["collisions"].sum()
    assert np.all(robust["waypoints"] == 10)


def test_certain_hold_is_the_full_rule_exactly_and_none_under_noise() -> None:
    # hold_possible=False: exact sensing holds as hold=True does, representative
    # sensing (wide boxes: no certain threat) flies as hold=False does.
    def params(**kw: object) -> dict[str, object]:
        p = {**IA_ROBUST, "hold_possible": True}
        p.update(kw)
        return p

    kw = {"seed": [0, 1, 2], "steps": 160, "guidance": "fit_turn"}
    for sensing, same_as in (("ideal", {"hold": True}), ("representative", {"hold": False})):
        robust = iavoid.run("ten_agent", "ia", sensing=sensing, params=dict(IA_ROBUST), **kw)
        other = iavoid.run("ten_agent", "ia", sensing=sensing, params=params(**same_as), **kw)
        assert robust.trajectories is not None and other.trajectories is not None
        assert np.array_equal(robust.trajectories, other.trajectories), sensing


def test_closing_bound_off_only_matters_for_boxes() -> None:
    # The closing-speed bound is rigorous: on exact boxes the miss is exact
    # already, so dropping it changes no ideal-sensing run.
    bound = {**IA_ROBUST, "closing_bound": True}
    kw = {"sensing": "ideal", "seed": [0, 1], "steps": 160, "guidance": "fit_turn"}
    for name in ("ten_agent", "three_agent3d"):
        off = iavoid.run(name, "ia", params=dict(IA_ROBUST), **kw)
        on = iavoid.run(name, "ia", params=bound, **kw)
        assert off.trajectories is not None and on.trajectories is not None
        assert np.array_equal(off.trajectories, on.trajectories)
