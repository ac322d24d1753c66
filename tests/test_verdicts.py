"""Verdicts of the reproduction (rows.csv) and the reference-code experiments."""

from __future__ import annotations

import csv
import math
from dataclasses import replace
from pathlib import Path
from typing import List

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import iavoid
from iavoid import causes, report, reproduce, scenarios, verdicts
from iavoid.verdicts import Evidence, Row


def _row(table: str, verdict: str, thesis: float, ours: float = 1.0) -> Row:
    return Row(table, "ORCA", "orca", "ten_agent", "representative", "collisions",
               thesis, ours, ours - 0.1, ours + 0.1, verdict, "")  # fmt: skip


def test_csv_has_the_issue_columns_in_order() -> None:
    assert verdicts.COLUMNS == (
        "table", "row", "method", "scenario", "sensing", "metric",
        "thesis", "ours", "ci_low", "ci_high", "verdict", "reason",
    )  # fmt: skip
    text = verdicts.to_csv([_row("6.2", "differs", 6.881)])
    rows = list(csv.reader(text.splitlines()))
    assert tuple(rows[0]) == verdicts.COLUMNS
    assert rows[1][:6] == ["6.2", "ORCA", "orca", "ten_agent", "representative", "collisions"]
    assert float(rows[1][6]) == 6.881 and rows[1][10] == "differs"


@settings(max_examples=200, deadline=None)
@given(
    mean=st.floats(-100, 100),
    half=st.floats(0, 10),
    offset=st.floats(-30, 30),
    decimals=st.integers(0, 4),
)
def test_verdict_is_match_exactly_inside_the_widened_interval(
    mean: float, half: float, offset: float, decimals: int
) -> None:
    thesis = mean + offset
    slack = 0.5 * 10.0**-decimals
    v = verdicts.verdict(thesis, mean, mean - half, mean + half, decimals=decimals)
    if abs(offset) <= half + slack * (1 - 1e-9):
        assert v == "match"
    elif abs(offset) > (half + slack) * (1 + 1e-9) + 1e-12:
        assert v == "differs"


def test_synthetic_results_inside_and_outside_the_interval() -> None:
    rng = np.random.default_rng(3)
    inside = rng.normal(2.0, 1.0, 1000)  # mean ~2, 95 % half-width ~0.06
    r = verdicts.classify("6.4", "VO", "vo", "direct2d", "representative", "collisions",
                          float(inside.mean()) + 0.01, inside, decimals=4)  # fmt: skip
    assert r.verdict == "match" and r.ci_low < r.thesis < r.ci_high
    r = verdicts.classify("6.4", "VO", "vo", "direct2d", "representative", "collisions",
                          float(inside.mean()) + 0.5, inside, decimals=4)  # fmt: skip
    assert r.verdict == "differs"
    # Outside the interval but within the thesis's printed precision: 2 printed as "2".
    const = np.full(50, 2.4)
    r = verdicts.classify("x", "r", "vo", "s", "ideal", "waypoints", 2.0, const, decimals=0)
    assert r.verdict == "match"
    r = verdicts.classify("x", "r", "vo", "s", "ideal", "waypoints", 2.0, const, decimals=1)
    assert r.verdict == "differs"
    # No runs: differs, never a silent match.
    r = verdicts.classify("x", "r", "vo", "s", "ideal", "collisions", 0.0, [], decimals=3)
    assert r.verdict == "differs" and math.isnan(r.ours)


def test_times_are_explained_once_by_machine_and_language() -> None:
    for metric in verdicts.TIME_METRICS:
        r = verdicts.classify("7.6", "x", "ia", "s", "representative", metric, 0.95,
                              [0.01, 0.02], decimals=3)  # fmt: skip
        assert (r.verdict, r.reason) == ("explained", verdicts.TIME_REASON)


def test_evidence_explains_only_when_the_rerun_matches() -> None:
    values = np.r_[np.zeros(500), np.full(500, 2.0)]  # ours 1.0 +- 0.06
    key = ("6.4", "vo", "representative", "direct2d", "collisions")
    near = Evidence(*key, 0.85, 0.80, 0.90, "turn rate (section 'Cause: x')", "turn")
    far = Evidence(*key, 1.2, 1.1, 1.3, "horizon (section 'Cause: y')", "horizon")
    other = Evidence("6.6", *key[1:], 0.85, 0.80, 0.90, "other table", "other")

    def run(ev: List[Evidence]) -> Row:
        return verdicts.classify("6.4", "VO", "vo", "direct2d", "representative",
                                 "collisions", 0.856, values, decimals=4, evidence=ev)  # fmt: skip

    assert run([]).verdict == "differs"
    assert run([other]).verdict == "differs"  # evidence for another table does not count
    r = run([far])
    assert r.verdict == "differs" and "horizon 1.2000" in r.reason
    r = run([far, near])
    assert r.verdict == "explained" and r.reason.startswith("turn rate (section 'Cause: x')")


def test_a_self_contradiction_explains_only_the_unmatched_twin() -> None:
    a, b = _row("6.2", "differs", 6.881, 2.0), _row("6.8", "match", 1.98, 2.0)
    out = verdicts.self_contradictions([a, b])
    assert out[0].verdict == "explained" and "Table 6.8" in out[0].reason
    assert out[1] == b
    # Neither matched: both stay differs.
    c = _row("6.8", "differs", 1.98, 4.0)
    assert [r.verdict for r in verdicts.self_contradictions([a, c])] == ["differs"] * 2
    # The same thesis value is no contradiction.
    d = _row("6.8", "match", 6.881, 6.9)
    assert verdicts.self_contradictions([a, d])[0].verdict == "differs"


def test_counts_and_markdown() -> None:
    rows = [_row("6.2", "match", 1.0), _row("6.8", "differs", 3.0)]
    assert verdicts.counts(rows) == {"match": 1, "explained": 0, "differs": 1}
    md = verdicts.markdown(rows).splitlines()
    assert len(md) == 4 and "**differs**" in md[3]


# --- experiments ------------------------------------------------------------------------


def test_experiment_options_are_never_the_defaults() -> None:
    """Every experiment changes something from what ``iavoid.run`` does by default, and
    the defaults are the thesis's text: turn rate 0.25, horizon 15 m, idle agents hidden
    (but for IA's default configuration, whose guard must see them), VO fallback least
    penetration."""
    import inspect

    sig = inspect.signature(iavoid.run).parameters
    assert sig["turn_rate"].default is None and sig["scenario_params"].default is None
    assert sig["ignore_idle"].default is None
    assert iavoid.presets.PRESETS["thesis"].ignore_idle is True
    for name in ("direct2d", "four_agent", "ten_agent"):
        sc = scenarios.get(name)
        assert (sc.turn_rate, sc.neighbor_dist) == (0.25, 15.0)
    for e in causes.EXPERIMENTS:
        assert e.options or e.method or e.sensing, e.name
        assert e.options.get("turn_rate", 0.5) != 0.25
        assert e.options.get("ignore_idle", False) is False
        kind = "sensitivity" if e.sensitivity else "cause"
        assert e.section.startswith(kind.capitalize() + ": ")
        assert e.anchor.startswith(f"#{kind}-")
    assert len({e.name for e in causes.EXPERIMENTS}) == len(causes.EXPERIMENTS)
    # The reference code's Monte-Carlo spread is not the text's sigma_p.
    assert scenarios.get("ten_agent").perturb_position == 0.5
    assert abs(causes.CODE_MC_SIGMA - 0.2236) < 1e-4


def test_scenario_params_option_changes_a_fixed_seed_run_and_none_changes_nothing() -> None:
    base = iavoid.run("ten_agent", "vo", "ideal", seed=4, runs=3, steps=120, record=False)
    same = iavoid.run("ten_agent", "vo", "ideal", seed=4, runs=3, steps=120, record=False,
                      scenario_params={})  # fmt: skip
    short = iavoid.run("ten_agent", "vo", "ideal", seed=4, runs=3, steps=120, record=False,
                       scenario_params={"neighbor_dist": 3.0})  # fmt: skip
    for k in ("collisions", "min_separation"):
        np.testing.assert_array_equal(base.metrics[k], same.metrics[k])
    assert not np.array_equal(base.metrics["min_separation"], short.metrics["min_separation"])
    with pytest.raises(ValueError, match="unknown scenario parameter"):
        iavoid.run("ten_agent", "vo", "ideal", steps=1, scenario_params={"nope": 1})


@pytest.mark.parametrize(
    "name",
    [
        "code-turn-rate",
        "code-vo-stop",
        "code-neighbour-horizon",
        "code-mc-perturbation",
        "code-unlimited-turn",
    ],
)
def test_each_experiment_option_changes_a_small_fixed_seed_run(name: str) -> None:
    e = causes.experiment(name)
    method = "hrvo" if "vo" in name else "vo"
    kw = dict(seed=11, runs=4, steps=300, record=True)
    base = iavoid.run("ten_agent", method, "ideal", **kw)
    moved = iavoid.run("ten_agent", method, "ideal", **kw, **e.options)
    assert base.trajectories is not None and moved.trajectories is not None
    assert not np.array_equal(base.trajectories, moved.trajectories)


def test_reproduce_writes_rows_csv_for_every_thesis_number(tmp_path: Path) -> None:
    out = tmp_path / "rep"
    report.reproduce(2, out, seed=1, steps=20, tables=["6.4", "7.6"], scalability=False,
                        figures=False, quiet=True)  # fmt: skip
    rows = verdicts.read_csv(out / "rows.csv")
    assert tuple(rows[0]) == verdicts.COLUMNS
    expected = sum(
        len([c for c in t.columns if c != "agents"]) * len(t.rows)
        for t in reproduce.thesis_tables()
        if t.number in ("6.4", "7.6")
    )
    assert len(rows) == expected
    assert {r["verdict"] for r in rows} <= set(verdicts.VERDICTS)
    for r in rows:
        if r["verdict"] == "explained" and r["metric"] not in verdicts.TIME_METRICS:
            assert "section 'Cause: " in r["reason"] or "contradicts" in r["reason"]
        if r["metric"] in verdicts.TIME_METRICS:
            assert r["verdict"] == "explained"
    text = (out / "README.md").read_text(encoding="utf-8")
    assert "## Verdicts (`rows.csv`)" in text
    for r in rows:
        if "section 'Cause: " in r["reason"]:
            section = r["reason"].split("section '")[1].split("'")[0]
            assert f"### {section}" in text


def test_position_lag_moves_with_the_previous_velocity() -> None:
    kw = dict(seed=2, runs=2, steps=30, record=True)
    base = iavoid.run("direct2d", "vo", "ideal", **kw)
    lag = iavoid.run("direct2d", "vo", "ideal", **kw, code_position_lag=True)
    assert base.trajectories is not None and lag.trajectories is not None
    assert lag.velocities is not None
    p, v = lag.trajectories, lag.velocities
    # p[k] = p[k-1] + dt * v[k-1] (the velocity before the new command) ...
    np.testing.assert_allclose(p[:, 2:], p[:, 1:-1] + 0.25 * v[:, 1:-1], atol=1e-12)
    # ... where the default moves with the new one.
    pb, vb = base.trajectories, base.velocities
    assert vb is not None
    np.testing.assert_allclose(pb[:, 1:], pb[:, :-1] + 0.25 * vb[:, 1:], atol=1e-12)
    assert not np.allclose(p, pb)


def test_reference_code_sensing_biases_only_the_own_velocity() -> None:
    from iavoid import sensors

    model = scenarios.get("direct2d").sensor("code")
    assert model is sensors.REFERENCE_CODE and model.noise_model == "reference_code"
    assert sensors.REPRESENTATIVE_2D.noise_model == "gaussian"  # the default is untouched
    rng = np.random.default_rng(0)
    b, n, k = 400, 3, 2
    pos = rng.normal(0, 5, (b, n, 2))
    vel = rng.normal(0, 1, (b, n, 2))
    idx = np.tile(np.array([[1, 2], [0, 2], [0, -1]]), (b, 1, 1))
    noise = rng.standard_normal((b, n, sensors.noise_size(2, k)))
    ob = sensors.observe(model, pos, vel, 0.5, idx, noise, dt=0.25, max_speed=4.0)
    mid = ob.velocity.mean(axis=-1)
    h = vel / np.linalg.norm(vel, axis=-1, keepdims=True)
    left = np.stack([-h[..., 1], h[..., 0]], axis=-1)
    along, across = np.sum((mid - vel) * h, -1), np.sum((mid - vel) * left, -1)
    for c in (along, across):  # sigma_v U[0, 1): in [0, 0.1), mean 0.05
        assert c.min() >= 0.0 and c.max() < 0.1 and abs(c.mean() - 0.05) < 0.005
    # Neighbour readings and the position estimate are exact.
    np.testing.assert_array_equal(ob.position_estimate, pos)
    assert np.all(ob.rel_position[..., 0] == ob.rel_position[..., 1])
    np.testing.assert_allclose(ob.rel_position[:, 0, 0, :, 0], pos[:, 1] - pos[:, 0])
    np.testing.assert_allclose(ob.rel_velocity[:, 0, 1, :, 0], vel[:, 2] - vel[:, 0])
    assert not ob.mask[:, 2, 1].any() and np.all(ob.rel_position[:, 2, 1] == 0)
    with pytest.raises(ValueError, match="noise_model"):
        sensors.SensorModel(noise_model="uniform")


def test_2018_code_sensing_differences_the_fixes_and_changes_a_fixed_seed_run() -> None:
    from iavoid import sensors

    model = scenarios.get("ten_agent").sensor("code-2018")
    assert (model.velocity_model, model.noise_model) == ("differenced", "gaussian")
    code = sensors.REFERENCE_CODE
    assert (model.sigma_range, model.sigma_velocity, model.sigma_position) == (
        code.sigma_range,
        code.sigma_velocity,
        code.sigma_position,
    )
    # The defaults are untouched.
    rep = scenarios.get("ten_agent").sensor("representative")
    assert rep is sensors.REPRESENTATIVE_2D and rep.velocity_model == "measured"
    exact = scenarios.get("ten_agent").sensor("exact-velocity")
    assert exact == sensors.REPRESENTATIVE_2D.replace(sigma_velocity=0.0)
    assert causes.experiment("exact-velocity").sensitivity
    for name in ("code-2018-sensing", "code-2018"):
        assert causes.experiment(name).sensing == "code-2018"
    assert causes.experiment("code-2018").options["turn_rate"] == math.inf
    kw = dict(seed=11, runs=3, steps=200, record=True)
    base = iavoid.run("ten_agent", "hrvo", "representative", **kw)
    moved = iavoid.run("ten_agent", "hrvo", "code-2018", **kw)
    assert base.trajectories is not None and moved.trajectories is not None
    assert not np.array_equal(base.trajectories, moved.trajectories)


def test_hrvo_as_vo_is_refuted_by_the_thesis_tables_and_never_run(tmp_path: Path) -> None:
    """Where a thesis table has both VO and HRVO rows under one condition, their mean
    collisions differ by far more than a 1000-run sampling error (counts of at most the
    agent number: a standard error below 10/sqrt(1000) = 0.32 even at the worst spread),
    so the thesis's HRVO cannot have run as VO; the refuted experiments explain nothing."""
    pairs = 0
    for t in reproduce.thesis_tables():
        for cond in ("A", "B"):
            by = {r.method: r.values["collisions"] for r in t.rows if r.condition == cond}
            if "vo" in by and "hrvo" in by:
                pairs += 1
                assert abs(by["vo"] - by["hrvo"]) > 0.2, (t.number, cond, by)
    assert pairs == 5
    refuted = [e for e in causes.EXPERIMENTS if e.refuted]
    assert {e.name for e in refuted} == {"code-hrvo-as-vo", "code-hrvo"}
    evidence, done = causes.run_experiments(
        [], 2, tmp_path, experiments=refuted, common={"quiet": True}
    )
    assert evidence == [] and done == []
    text = causes.markdown([], {})
    assert "rules out" in text and all(e.name in text for e in refuted)


def test_an_experiment_explains_a_row_only_if_it_reproduces_all_of_it() -> None:
    """A rerun that matches the thesis's collisions but misses its minimum separation on
    the same row explains neither; one that matches both explains both."""
    k = ("6.4", "vo", "representative", "direct2d")
    thesis = {(*k, "collisions"): (0.856, 4), (*k, "min_separation"): (1.01, 4)}
    partial = [
        Evidence(*k, "collisions", 0.86, 0.80, 0.92, "turn (section 'Cause: t')", "turn"),
        Evidence(*k, "min_separation", 0.50, 0.45, 0.55, "turn (section 'Cause: t')", "turn"),
    ]
    whole = [
        Evidence(*k, "collisions", 0.85, 0.80, 0.90, "lag (section 'Cause: l')", "lag"),
        Evidence(*k, "min_separation", 1.00, 0.98, 1.03, "lag (section 'Cause: l')", "lag"),
    ]
    values = np.r_[np.zeros(500), np.full(500, 2.0)]  # ours 1.0 +- 0.06: differs

    def run(ev: List[Evidence]) -> Row:
        marked = verdicts.whole_rows(ev, thesis)
        return verdicts.classify("6.4", "VO", "vo", "direct2d", "representative",
                                 "collisions", 0.856, values, decimals=4,
                                 evidence=marked)  # fmt: skip

    r = run(partial)
    assert r.verdict == "differs" and "misses another metric" in r.reason
    r = run(partial + whole)
    assert r.verdict == "explained" and r.reason.startswith("lag")
    # Evidence of another row does not spoil this one.
    other = Evidence("6.6", "vo", "representative", "four_agent", "min_separation",
                     0.1, 0.0, 0.2, "lag", "lag")  # fmt: skip
    assert run(whole + [other]).verdict == "explained"


def test_a_sensitivity_test_never_explains_a_row() -> None:
    """A rerun under a setting the thesis's text and code contradict (the small time
    step) may match the thesis's number, but the row stays ``differs``."""
    ex = causes.experiment("small-step")
    assert ex.sensitivity and ex.section.startswith("Sensitivity: ")
    assert ex.options["turn_rate"] == math.inf and ex.options["scenario_params"]["dt"] == 0.05
    assert ex.applies("6.2", "orca", "ideal") and not ex.applies("6.2", "orca", "representative")
    key = ("6.2", "orca", "ideal", "ten_agent", "collisions")
    hit = Evidence(*key, 0.04, 0.02, 0.06, f"{ex.title} (section '{ex.section}')", ex.name,
                   explains=False)  # fmt: skip
    r = verdicts.classify("6.2", "ORCA", "orca", "ten_agent", "ideal", "collisions", 0.038,
                          np.full(100, 2.0), decimals=3, evidence=[hit])  # fmt: skip
    assert r.verdict == "differs" and "sensitivity test" in r.reason
    counted = verdicts.classify("6.2", "ORCA", "orca", "ten_agent", "ideal", "collisions",
                                0.038, np.full(100, 2.0), decimals=3,
                                evidence=[replace(hit, explains=True)])  # fmt: skip
    assert counted.verdict == "explained"
    text = causes.markdown([causes.ExperimentResult(ex, [])], {}, experiments=[ex])
    assert "### Sensitivity: " in text and "never an explanation" in text


def _rvo2_run(start: np.ndarray, velocity: np.ndarray, goal: np.ndarray, reach: float,
              dt: float = 0.25) -> np.ndarray:  # fmt: skip
    """The authors' RVO2 (pyrvo) on one start of the ten-agent ring with the scenario's
    parameters (neighbour distance 15 m, 9 neighbours, tau 10 s, r 0.5 m, top speed
    4 m/s, preferred speed 2 m/s toward the waypoint, stopped within ``reach``): the
    pairwise minimum distances."""
    import pyrvo

    sim = pyrvo.RVOSimulator()
    sim.set_time_step(dt)
    sim.set_agent_defaults(15.0, 9, 10.0, 10.0, 0.5, 4.0, (0.0, 0.0))
    for p, v in zip(start, velocity):
        a = sim.add_agent((float(p[0]), float(p[1])))
        sim.set_agent_velocity(a, (float(v[0]), float(v[1])))
    n = len(start)
    low = np.full((n, n), np.inf)
    done = np.zeros(n, dtype=bool)
    for _ in range(1000):
        x = np.array([[sim.get_agent_position(i).x, sim.get_agent_position(i).y]
                      for i in range(n)])  # fmt: skip
        d = np.linalg.norm(x[:, None] - x[None], axis=-1)
        d[range(n), range(n)] = np.inf
        low = np.minimum(low, d)
        for i in range(n):
            g = goal[i] - x[i]
            dist = float(np.linalg.norm(g))
            done[i] |= dist <= reach
            pref = np.zeros(2) if done[i] else 2.0 * g / dist
            sim.set_agent_pref_velocity(i, (float(pref[0]), float(pref[1])))
        if done.all():
            break
        sim.do_step()
    return low


def test_orca_collides_on_the_ten_agent_ring_as_rvo2_itself_does() -> None:
    """Table 6.2 A's ORCA (0.038 collisions per run) differs, and not because ours is not
    RVO2: on the same perturbed starts, without a turn limit, the authors' library gives
    the same minimum separation in every run (to its single precision) and the same
    collisions, about two per run."""
    pytest.importorskip("pyrvo")
    sc = scenarios.get("ten_agent")
    res = iavoid.run("ten_agent", "orca", "ideal", seed=[0, 1, 2, 3], turn_rate=math.inf)
    assert res.trajectories is not None and res.velocities is not None
    goals = np.asarray(res.waypoints)[:, :, -1]
    ours = np.asarray(res.metrics["min_separation"])
    theirs_coll = []
    for b in range(4):
        low = _rvo2_run(res.trajectories[b, 0], res.velocities[b, 0], goals[b],
                        float(sc.reach_distance[0]))  # fmt: skip
        assert abs(low.min() - ours[b]) < 1e-5, (b, low.min(), ours[b])
        theirs_coll.append(int((low < 2 * sc.radius - sc.tolerance).any(axis=1).sum()))
    np.testing.assert_array_equal(theirs_coll, res.metrics["collisions"])
    assert np.mean(theirs_coll) >= 1.0  # the thesis's 0.038 is out of RVO2's reach here
