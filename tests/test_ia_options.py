"""IA's named options through the Python API: accepted, validated, and doing what
their documentation says on a small case."""

from __future__ import annotations

import numpy as np
import pytest

import iavoid

#: The thesis's options: the cases below are derived for them.
THESIS = dict(iavoid.IA_THESIS)


def head_on(rel_y: float = 0.3) -> iavoid.Observations:
    """Two agents 15 m apart, closing at 4 m/s, exact sensing."""
    return iavoid.Observations.exact(
        velocity=[[2.0, 0.0], [-2.0, 0.0]],
        pref_velocity=[[2.0, 0.0], [-2.0, 0.0]],
        rel_position=[[[15.0, rel_y]], [[-15.0, -rel_y]]],
        rel_velocity=[[[-4.0, 0.0]], [[4.0, 0.0]]],
        neighbor_radius=[[0.5], [0.5]],
        mask=[[True], [True]],
    )


def test_keep_speed_flies_the_selected_heading_at_the_preferred_speed() -> None:
    obs = head_on()
    plain, info = iavoid.avoid("ia", obs, radius=0.5, max_speed=4.0, dt=0.25)
    kept, _ = iavoid.avoid("ia", obs, radius=0.5, max_speed=4.0, dt=0.25, keep_speed=True)
    assert info["threats"].tolist() == [1, 1]
    np.testing.assert_allclose(np.linalg.norm(kept, axis=-1), [2.0, 2.0], rtol=1e-12)
    cos = np.sum(kept * plain, axis=-1) / (
        np.linalg.norm(kept, axis=-1) * np.linalg.norm(plain, axis=-1)
    )
    np.testing.assert_allclose(cos, 1.0, atol=1e-12)


def test_closing_bound_releases_a_receding_box() -> None:
    # 12 m apart, moving off at about 1 m/s with +-1.5 m/s velocity boxes.
    lo_p, hi_p = np.array([11.9, -0.1, -0.1]), np.array([12.1, 0.1, 0.1])
    lo_v, hi_v = np.array([-0.5, -1.5, -1.5]), np.array([2.5, 1.5, 1.5])
    obs = iavoid.Observations(
        velocity=np.array([[[[2.0, 2.0], [0.0, 0.0], [0.0, 0.0]]]]),
        pref_velocity=np.array([[[2.0, 0.0, 0.0]]]),
        rel_position=np.stack([lo_p, hi_p], axis=-1)[None, None, None],
        rel_velocity=np.stack([lo_v, hi_v], axis=-1)[None, None, None],
        neighbor_radius=np.array([[[[0.5, 0.5]]]]),
        mask=np.array([[[True]]]),
    )
    kw = {**THESIS, "radius": 0.5, "max_speed": 4.0, "dt": 0.2}
    _, on = iavoid.avoid("ia", obs, **kw)
    _, off = iavoid.avoid("ia", obs, **{**kw, "closing_bound": False})
    assert on["threats"].tolist() == [[0]]
    assert off["threats"].tolist() == [[1]]
    explained = iavoid.ia_explain(obs, **{**kw, "closing_bound": False})
    assert bool(explained["threat"][0, 0, 0])


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("keep_speed", 1.5),
        ("closing_bound", "yes"),
        ("tau_min", -1.0),
        ("tau_min", 0.0),
        ("tau_possible", 0.0),
        ("tau_possible", "soon"),
        ("hold_possible", 1.0),
        ("hold_at_rest", "no"),
        ("disjoint", "sum"),
        ("disjoint", True),
    ],
)
def test_bad_option_values_name_the_argument(name: str, value: object) -> None:
    with pytest.raises(ValueError, match=name):
        iavoid.avoid("ia", head_on(), radius=0.5, max_speed=4.0, dt=0.25, **{name: value})


def test_tau_min_accepts_none_and_a_positive_floor() -> None:
    obs = head_on()
    a, _ = iavoid.avoid("ia", obs, radius=0.5, max_speed=4.0, dt=0.25, tau_min="none")
    b, _ = iavoid.avoid("ia", obs, radius=0.5, max_speed=4.0, dt=0.25)
    np.testing.assert_array_equal(a, b)
    c, _ = iavoid.avoid("ia", obs, radius=0.5, max_speed=4.0, dt=0.25, tau_min=1.0)
    assert np.all(np.isfinite(c))


def test_disjoint_add_flies_both_corrections() -> None:
    # One agent flying (2, 0), two oncoming neighbours (exact, so point regions
    # that never intersect): A at (10, 0.5) asks (2, -0.2), B at (20, +-0.75)
    # shifts by (0, -+0.05) (tests/ia_cases.rs derives the numbers).
    for y, want in [(0.75, -0.25), (-0.75, -0.15)]:
        obs = iavoid.Observations.exact(
            velocity=[[2.0, 0.0]],
            pref_velocity=[[2.0, 0.0]],
            rel_position=[[[10.0, 0.5], [20.0, y]]],
            rel_velocity=[[[-4.0, 0.0], [-4.0, 0.0]]],
            neighbor_radius=[[0.5, 0.5]],
            mask=[[True, True]],
        )
        kw = {**THESIS, "radius": 0.5, "max_speed": 4.0, "dt": 0.25, "share": "full"}
        skip, info = iavoid.avoid("ia", obs, **kw)
        add, info_add = iavoid.avoid("ia", obs, **{**kw, "disjoint": "add"})
        default, _ = iavoid.avoid("ia", obs, **{**kw, "disjoint": "skip"})
        np.testing.assert_array_equal(skip, default)
        np.testing.assert_allclose(skip, [[2.0, -0.2]], atol=1e-9)
        np.testing.assert_allclose(add, [[2.0, want]], atol=1e-9)
        assert info["threats_skipped"].tolist() == info_add["threats_skipped"].tolist() == [1]
