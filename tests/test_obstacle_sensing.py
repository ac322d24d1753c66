"""The obstacle part of an observation (iavoid.obstacle_sensing): the sensed position
box holds the true position whenever every deviate is within the confidence, the point
methods fly its midpoint, and its deviates come from a stream of their own."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import iavoid
from iavoid import obstacle_sensing as osn
from iavoid.obstacles import box, polygon, wall
from iavoid.sensors import IDEAL, REPRESENTATIVE_2D, REPRESENTATIVE_3D

WALLS = (wall([[2.0, -5.0], [2.0, 5.0]]), polygon([[-3.0, -1.0], [-2.0, -1.0], [-2.0, 1.0]]))
BODIES = (box([2.0, -1.0, -1.0], [3.0, 1.0, 1.0]), box([-4.0, 2.0, 0.0], [-3.0, 3.0, 4.0]))

coord = st.floats(-1.5, 1.5)
dev = st.floats(-5.0, 5.0)  # within the obstacle confidence k = 5


@settings(max_examples=200, deadline=None)
@given(p=st.tuples(coord, coord), e=st.tuples(coord, coord), z=st.tuples(dev, dev))
def test_box_holds_the_true_position_2d(p, e, z) -> None:  # type: ignore[no-untyped-def]
    true = np.array([[p]])
    # The own estimate off by at most 3 sigma_p per axis.
    estimate = true + np.array(e) * REPRESENTATIVE_2D.sigma_position * 2.0
    b = osn.position_box(REPRESENTATIVE_2D, WALLS, true, estimate, np.array([[z]]))
    assert b.shape == (1, 1, 2, 2)
    assert np.all(b[..., 0] <= true) and np.all(true <= b[..., 1])


@settings(max_examples=200, deadline=None)
@given(
    p=st.tuples(coord, coord, coord), e=st.tuples(coord, coord, coord), z=st.tuples(dev, dev, dev)
)
def test_box_holds_the_true_position_3d(p, e, z) -> None:  # type: ignore[no-untyped-def]
    true = np.array([[p]])
    estimate = true + np.array(e) * REPRESENTATIVE_3D.sigma_position * 2.0
    b = osn.position_box(REPRESENTATIVE_3D, BODIES, true, estimate, np.array([[z]]))
    assert np.all(b[..., 0] <= true) and np.all(true <= b[..., 1])


def test_a_deviate_beyond_the_confidence_can_leave_the_box() -> None:
    # Not a box that holds everything: a 12-sigma range error (6 m, more than the
    # 2.5 m own-position and 2.5 m range margins at k = 5 together) puts the truth outside.
    assert osn.OBSTACLE_CONFIDENCE == 5.0
    true = np.zeros((1, 1, 2))
    b = osn.position_box(REPRESENTATIVE_2D, WALLS, true, true, np.array([[[12.0, 0.0]]]))
    assert not (np.all(b[..., 0] <= true) and np.all(true <= b[..., 1]))


def test_ideal_is_the_true_position() -> None:
    true = np.array([[[0.3, -0.2]]])
    b = osn.position_box(IDEAL, WALLS, true, true + 1.0, np.ones((1, 1, 2)))
    assert b.tolist() == [[[[0.3, 0.3], [-0.2, -0.2]]]]


def test_streams_are_per_run_and_seeded() -> None:
    g1 = [np.random.default_rng(np.random.SeedSequence([5, r])) for r in range(3)]
    g2 = [np.random.default_rng(np.random.SeedSequence([5, r])) for r in range(3)]
    a, b = osn.ObstacleNoise(g1, 4, 2), osn.ObstacleNoise(g2, 4, 2)
    first = a.next(np.arange(3))
    # Run 1 alone draws what it drew among all three; the run generators are untouched.
    assert np.array_equal(b.next(np.array([1]))[0], first[1])
    assert np.array_equal(
        g1[0].standard_normal(2),
        np.random.default_rng(np.random.SeedSequence([5, 0])).standard_normal(2),
    )


@pytest.mark.parametrize("name", ["doorway", "window3d"])
def test_representative_runs_are_reproducible(name: str) -> None:
    a = iavoid.run(name, "orca", "representative", seed=2, runs=2, steps=30, record=False)
    b = iavoid.run(name, "orca", "representative", seed=2, runs=2, steps=30, record=False)
    for k in ("min_obstacle_distance", "min_separation"):
        assert np.array_equal(a.metrics[k], b.metrics[k])


def test_point_methods_fly_the_midpoint_grown_by_the_box() -> None:
    # A box given as the position decides as its midpoint does with the radius grown
    # by the box's half-diagonal against obstacles (neighbours unchanged): the ball
    # that holds the agent's disc at every position in the box.
    w = [np.array([[1.0, -2.0], [1.0, 2.0]])]
    base = dict(
        velocity=[[1.0, 0.0]],
        pref_velocity=[[1.0, 0.0]],
        rel_position=np.zeros((1, 0, 2)),
        rel_velocity=np.zeros((1, 0, 2)),
        neighbor_radius=np.zeros((1, 0)),
        mask=np.zeros((1, 0), bool),
    )
    boxed = iavoid.Observations.exact(**base)  # type: ignore[arg-type]
    boxed = iavoid.Observations(
        **{**boxed.__dict__, "position": np.array([[[-0.5, 0.1], [-0.2, 0.2]]])}
    )
    point = iavoid.Observations.exact(**base, position=[[-0.2, 0.0]])  # type: ignore[arg-type]
    h = float(np.hypot(0.3, 0.2))
    for method in ("orca", "vo", "vs"):
        kw = dict(max_speed=2.0, dt=0.25, obstacles=w)
        v_box, _ = iavoid.avoid(method, boxed, radius=0.5, **kw)  # type: ignore[arg-type]
        v_grown, _ = iavoid.avoid(method, point, radius=0.5 + h, **kw)  # type: ignore[arg-type]
        v_pt, _ = iavoid.avoid(method, point, radius=0.5, **kw)  # type: ignore[arg-type]
        np.testing.assert_allclose(v_box, v_grown, atol=1e-9, err_msg=method)
        assert v_box[0, 0] < v_pt[0, 0], method  # slower toward the wall
    bad = iavoid.Observations(
        **{**boxed.__dict__, "position": np.array([[[0.5, 0.1], [0.2, 0.2]]])}
    )
    with pytest.raises(iavoid.InvalidArgumentError, match="position"):
        iavoid.avoid("orca", bad, radius=0.5, max_speed=2.0, dt=0.25, obstacles=w)


@pytest.mark.parametrize("method", ["orca", "vo", "rvo", "hrvo", "vs"])
def test_a_position_box_leaves_neighbour_avoidance_as_it_is(method: str) -> None:
    # Far from every obstacle, a position box changes nothing: the radius moves from
    # the neighbours to the agent only for the obstacles (grow_for_statics).
    w = [np.array([[50.0, -2.0], [50.0, 2.0]])]
    base = dict(
        velocity=[[1.0, 0.0]],
        pref_velocity=[[1.0, 0.0]],
        rel_position=[[[3.0, 0.4]]],
        rel_velocity=[[[-2.0, 0.0]]],
        neighbor_radius=[[0.5]],
        mask=[[True]],
    )
    point = iavoid.Observations.exact(**base, position=[[-0.2, 0.0]])  # type: ignore[arg-type]
    boxed = iavoid.Observations(
        **{**point.__dict__, "position": np.array([[[-0.5, 0.1], [-0.2, 0.2]]])}
    )
    kw = dict(radius=0.5, max_speed=2.0, dt=0.25, obstacles=w)
    v_box, _ = iavoid.avoid(method, boxed, **kw)  # type: ignore[arg-type]
    v_pt, _ = iavoid.avoid(method, point, **kw)  # type: ignore[arg-type]
    assert not np.allclose(v_pt, [[1.0, 0.0]])  # the neighbour is avoided
    np.testing.assert_allclose(v_box, v_pt, atol=1e-9)
