"""iavoid.interval: the Python face of the rigorous interval crate."""

from __future__ import annotations

import math
import pickle
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import iavoid
from iavoid.interval import Interval, atan2, hull, intersection

INF = math.inf


def test_constructor_and_bounds() -> None:
    x = Interval(1, 2)
    assert (x.inf, x.sup, x.mid, x.rad, x.wid) == (1.0, 2.0, 1.5, 0.5, 1.0)
    p = Interval(0.25)
    assert p.inf == p.sup == 0.25
    assert Interval(-INF, 3).inf == -INF
    assert Interval.entire().is_entire() and Interval.empty().is_empty()


@pytest.mark.parametrize(
    "lo, hi, name",
    [
        (2.0, 1.0, "lo"),
        (math.nan, 1.0, "lo"),
        (0.0, math.nan, "hi"),
        (INF, INF, "lo"),
        (-INF, -INF, "hi"),
        (INF, None, "lo"),
    ],
)
def test_invalid_bounds_raise_value_error(lo: float, hi: float | None, name: str) -> None:
    with pytest.raises(iavoid.InvalidArgumentError) as err:
        Interval(lo, hi)
    assert isinstance(err.value, ValueError)
    assert err.value.argument == name


def test_non_finite_float_operands_raise() -> None:
    for bad in (math.nan, INF, -INF):
        with pytest.raises(ValueError):
            Interval(1, 2) + bad
        with pytest.raises(ValueError):
            bad * Interval(1, 2)


def test_unsupported_operand_types_are_type_errors() -> None:
    with pytest.raises(TypeError):
        Interval(1, 2) + "x"  # type: ignore[operator]
    assert (Interval(1, 2) == "x") is False


def test_operators_with_floats_and_reflected() -> None:
    x = Interval(1, 2)
    assert x + 1 == Interval(2, 3)
    assert 1 + x == Interval(2, 3)
    assert 3 - x == Interval(1, 2)
    assert x - 1 == Interval(0, 1)
    assert 2 * x == x * 2 == Interval(2, 4)
    assert 1 / Interval(2, 4) == Interval(0.25, 0.5)
    assert x / 2 == Interval(0.5, 1)
    assert -x == Interval(-2, -1) and +x == x
    assert abs(Interval(-3, 2)) == Interval(0, 3)
    assert 1.5 in x and 3 not in x


def test_division_hulls_and_empty() -> None:
    assert Interval(1, 2) / Interval(0, 1) == Interval(1, INF)
    assert Interval(1, 2) / Interval(-1, 1) == Interval.entire()
    assert (Interval(1, 2) / Interval(0)).is_empty()
    assert Interval(0) * Interval.entire() == Interval(0)


def test_inexact_operations_are_outward_and_one_ulp() -> None:
    third = Interval(1) / 3
    assert third.inf < 1 / 3 < third.sup or third.inf == 1 / 3 or third.sup == 1 / 3
    assert math.nextafter(third.inf, INF) == third.sup
    s = Interval(2).sqrt()
    assert math.nextafter(s.inf, INF) == s.sup


def test_set_operations() -> None:
    a, b = Interval(1, 3), Interval(2, 5)
    assert hull(a, b) == a.hull(b) == Interval(1, 5)
    assert intersection(a, b) == a.intersection(b) == Interval(2, 3)
    assert intersection(a, Interval(4, 5)).is_empty()
    assert Interval(2, 3).subset(a) and Interval(1.5, 2).interior(a)
    assert not Interval(1, 2).interior(a)
    assert a.disjoint(Interval(4, 5)) and not a.disjoint(b)
    assert a.min(b) == Interval(1, 3) and a.max(b) == Interval(2, 5)
    assert a.min(2) == Interval(1, 2)


def test_numeric_functions_of_unbounded_and_empty() -> None:
    assert Interval.entire().mid == 0.0
    assert Interval(0, INF).mid == 1.7976931348623157e308
    assert Interval(-3, 2).mag == 3 and Interval(-3, 2).mig == 0
    assert math.isnan(Interval.empty().mid)


def test_elementary_functions() -> None:
    assert Interval(0).exp() == Interval(1)
    assert Interval(0, 1).log().inf == -INF
    s = Interval(1, 2).sin()
    assert s.sup == 1.0 and s.contains(math.sin(1.0))
    assert Interval(3, 3.5).cos().inf == -1.0
    assert Interval(1, 2).tan().is_entire()
    assert Interval(-2, 2).asin().contains(math.pi / 2)
    assert Interval(-1, 1).acos().contains(math.pi)
    assert Interval.entire().atan().sup < 1.5708
    assert atan2(Interval(-1, 1), Interval(-1, -0.5)).contains(math.pi)


def test_repr_round_trips_and_str() -> None:
    for x in [
        Interval(0.1, 1 / 3),
        Interval(-INF, 2),
        Interval(5e-324, 1.7976931348623157e308),
        Interval.entire(),
        Interval.empty(),
        Interval(-0.0, 0.0),
    ]:
        y = eval(repr(x))
        assert y == x and repr(y) == repr(x)
    assert str(Interval(1, 2)) == "[1, 2]"
    assert str(Interval.empty()) == "[empty]"


def test_hash_and_pickle() -> None:
    assert hash(Interval(1, 2)) == hash(Interval(1.0, 2.0))
    assert len({Interval(1, 2), Interval(1, 2), Interval(0)}) == 2
    for x in [Interval(0.1, 0.7), Interval.empty(), Interval.entire()]:
        assert pickle.loads(pickle.dumps(x)) == x


def _encloses_exactly(x: Interval, v: Fraction) -> bool:
    lo_ok = x.inf == -INF or Fraction(x.inf) <= v
    hi_ok = x.sup == INF or v <= Fraction(x.sup)
    return lo_ok and hi_ok


@settings(max_examples=300, deadline=None)
@given(
    st.one_of(
        st.integers(-(2**1100), 2**1100),
        st.integers(2**53 - 8, 2**53 + 8),
        st.integers(1, 2**60).map(lambda n: n * 2**64 + 1),
        st.fractions(max_denominator=10**30),
    )
)
def test_exact_inputs_are_enclosed_not_rounded(v: int | Fraction) -> None:
    # Ints, Fractions and numpy integers are not rounded to nearest: the
    # interval holds their exact value, within one ulp on each side.
    exact = Fraction(v)
    for x in (Interval(v), Interval(v, v)):
        assert _encloses_exactly(x, exact), (v, x)
        if math.isfinite(x.inf) and math.isfinite(x.sup):
            assert x.inf == x.sup or math.nextafter(x.inf, INF) == x.sup
    y = Interval(0, 1)
    for r in (y * v, v * y, y + v, v + y, y - v, v - y):
        assert not math.isnan(r.inf) and not math.isnan(r.sup)
    for t in (0, 1):
        assert _encloses_exactly(y * v, exact * t) and _encloses_exactly(v * y, exact * t)
        assert _encloses_exactly(y + v, exact + t) and _encloses_exactly(v - y, exact - t)
    if Fraction(1, 10**300) < abs(exact) < 10**300:
        assert _encloses_exactly(Interval(1) / v, 1 / exact)
    if isinstance(v, int) and -(2**63) <= v < 2**63:
        assert Interval(np.int64(v)) == Interval(v)


def test_reported_integer_and_longdouble_inputs() -> None:
    assert Interval(2**53 + 1) == Interval(2.0**53, 2.0**53 + 2)
    assert Interval(0, 1) * (2**53 + 1) == Interval(0, 2.0**53 + 2)
    assert Interval(np.int64(2**53 + 1)).sup == 2.0**53 + 2
    assert 2**53 + 1 not in Interval(2.0**53) and not Interval(2.0**53).contains(2**53 + 1)
    assert 2**53 + 1 in Interval(2.0**53, 2.0**53 + 2) and 3 in Interval(3)
    assert Interval(10**400) == Interval(1.7976931348623157e308, INF)
    assert Interval(1).max(2**60 + 1).sup == 2.0**60 + 256
    ld = np.longdouble(1) + np.finfo(np.longdouble).eps
    if ld != 1:  # a platform whose longdouble is wider than double
        assert Interval(ld) == Interval(1.0, math.nextafter(1.0, 2.0))
        assert (Interval(0) + ld).sup > 1
