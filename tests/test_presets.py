"""The ``robust`` IA preset: picked by name, the thesis defaults untouched."""

from __future__ import annotations

import numpy as np
import pytest

import iavoid
from iavoid.presets import IA_ROBUST, PRESETS, preset
from iavoid.scenarios import get


def test_preset_by_name_is_its_params_and_guidance() -> None:
    seeds = [3, 4]
    named = iavoid.run("overlap3d", "ia", seed=seeds, steps=200, params="robust")
    spelled = iavoid.run(
        "overlap3d", "ia", seed=seeds, steps=200, params=dict(IA_ROBUST), guidance="fit_turn"
    )
    assert named.trajectories is not None and spelled.trajectories is not None
    assert np.array_equal(named.trajectories, spelled.trajectories)
    assert named.params == dict(IA_ROBUST)
    # An explicit guidance wins over the preset's.
    direct = iavoid.run(
        "overlap3d", "ia", seed=seeds, steps=200, params="robust", guidance="direct"
    )
    plain = iavoid.run("overlap3d", "ia", seed=seeds, steps=200, params=dict(IA_ROBUST))
    assert direct.trajectories is not None and plain.trajectories is not None
    assert np.array_equal(direct.trajectories, plain.trajectories)


def test_thesis_defaults_are_not_the_preset() -> None:
    # The defaults stay the thesis's: no preset parameter is a default value.
    obs = iavoid.Observations.exact(
        velocity=[[2.0, 0.0, 0.0]],
        pref_velocity=[[2.0, 0.0, 0.0]],
        rel_position=[[[9.0, 0.2, 0.4]]],
        rel_velocity=[[[-4.0, 0.0, 0.0]]],
        neighbor_radius=[[0.5]],
        mask=[[True]],
    )
    kw = {"radius": 0.5, "max_speed": 4.0, "dt": 0.2}
    default, _ = iavoid.avoid("ia", obs, **kw)
    robust, _ = iavoid.avoid("ia", obs, **kw, **IA_ROBUST)
    assert not np.allclose(default, robust)
    assert get("overlap3d").guidance == "direct"
    base = iavoid.run("direct2d", "ia", seed=[0], steps=120)
    empty = iavoid.run("direct2d", "ia", seed=[0], steps=120, params={})
    assert base.trajectories is not None and empty.trajectories is not None
    assert np.array_equal(base.trajectories, empty.trajectories)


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


def test_tau_possible_is_inert_under_exact_sensing() -> None:
    # Exact boxes make every threat certain: the short horizon never applies.
    single = {k: v for k, v in IA_ROBUST.items() if k != "tau_possible"}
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
    single = {k: v for k, v in IA_ROBUST.items() if k != "tau_possible"}
    kw = {"seed": list(range(20)), "record": False, "guidance": "fit_turn"}
    robust = iavoid.run("ten_agent", "ia", params=dict(IA_ROBUST), **kw).metrics
    before = iavoid.run("ten_agent", "ia", params=single, **kw).metrics
    assert robust["collisions"].sum() < 0.5 * before["collisions"].sum()
    assert np.all(robust["waypoints"] == 10)


def test_certain_hold_is_the_full_rule_exactly_and_none_under_noise() -> None:
    # hold_possible=False: exact sensing holds as hold=True does, representative
    # sensing (wide boxes: no certain threat) flies as hold=False does.
    def params(**kw: object) -> dict[str, object]:
        p = {k: v for k, v in IA_ROBUST.items() if k != "hold_possible"}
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
