"""Containment of every iavoid.interval operation against exact references.

Arithmetic is checked against `fractions.Fraction` (exact): on bounded
intervals each bound must be the exact hull rounded outward (tightest); on any
intervals every exact pointwise result must be enclosed. The elementary
functions are checked against mpmath at 300 bits: pointwise containment on
random intervals with huge, tiny, subnormal, zero-straddling and infinite
bounds, and a few-ulp width bound on point intervals.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Callable

import mpmath
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from iavoid.interval import Interval, atan2

mpmath.mp.prec = 300
INF = math.inf
MAX = 1.7976931348623157e308

finite = st.one_of(
    st.floats(-1e3, 1e3),
    st.integers(-1000, 1000).map(lambda k: k / 8),
    st.floats(1e290, MAX).flatmap(lambda m: st.sampled_from([m, -m])),
    st.floats(1e-310, 1e-290).flatmap(lambda m: st.sampled_from([m, -m])),
    st.integers(1, 2**52 - 1).map(lambda b: float.fromhex(f"0x0.{b:013x}p-1022")),
    st.sampled_from([0.0, -0.0, MAX, -MAX, 5e-324, 2.2250738585072014e-308]),
    st.floats(allow_nan=False, allow_infinity=False),
)


@st.composite
def bounded(draw: st.DrawFn) -> Interval:
    a, b = draw(finite), draw(finite)
    return Interval(min(a, b), max(a, b))


intervals = st.one_of(
    bounded(),
    bounded(),
    bounded(),
    finite.map(lambda a: Interval(a, INF)),
    finite.map(lambda a: Interval(-INF, a)),
    st.just(Interval.entire()),
)


@st.composite
def member(draw: st.DrawFn, x: Interval) -> float:
    """A finite member: a bound, zero, or an interior point."""
    lo = x.inf if math.isfinite(x.inf) else -MAX
    hi = x.sup if math.isfinite(x.sup) else MAX
    t = draw(st.floats(0, 1))
    picks = [lo, hi, lo + t * (hi - lo), lo * (1 - t) + hi * t, lo + (hi - lo) / 2]
    if x.contains(0.0):
        picks.append(0.0)
    v = draw(st.sampled_from(picks))
    if math.isnan(v) or math.isinf(v):
        v = lo
    return min(max(v, lo), hi)


def down(q: Fraction) -> float:
    """The largest float <= q."""
    if q > Fraction(MAX):
        return MAX
    if q < -Fraction(MAX):
        return -INF
    f = float(q)
    if Fraction(f) > q:
        f = math.nextafter(f, -INF)
    return f


def up(q: Fraction) -> float:
    """The smallest float >= q."""
    return -down(-q)


def tightest(values: list[Fraction]) -> Interval:
    return Interval(down(min(values)), up(max(values)))


def encloses(x: Interval, v: Fraction) -> bool:
    return (x.inf == -INF or Fraction(x.inf) <= v) and (x.sup == INF or v <= Fraction(x.sup))


Op = Callable[[Fraction, Fraction], Fraction]


def corners(x: Interval, y: Interval, f: Op) -> list[Fraction]:
    return [f(Fraction(a), Fraction(b)) for a in (x.inf, x.sup) for b in (y.inf, y.sup)]


@settings(max_examples=400, deadline=None)
@given(bounded(), bounded())
def test_add_sub_mul_are_tightest(x: Interval, y: Interval) -> None:
    assert x + y == tightest(corners(x, y, lambda a, b: a + b))
    assert x - y == tightest(corners(x, y, lambda a, b: a - b))
    assert x * y == tightest(corners(x, y, lambda a, b: a * b))


@settings(max_examples=400, deadline=None)
@given(bounded(), bounded())
def test_div_is_tightest_off_zero(x: Interval, y: Interval) -> None:
    assume(not y.contains(0.0))
    assert x / y == tightest(corners(x, y, lambda a, b: a / b))


@settings(max_examples=300, deadline=None)
@given(bounded())
def test_sqr_sqrt_are_tightest(x: Interval) -> None:
    sq = [Fraction(x.inf) ** 2, Fraction(x.sup) ** 2] + ([Fraction(0)] if x.contains(0.0) else [])
    assert x.sqr() == tightest(sq)
    r = x.sqrt()
    if x.sup < 0:
        assert r.is_empty()
        return
    a, b = Fraction(max(x.inf, 0.0)), Fraction(x.sup)
    assert Fraction(r.inf) ** 2 <= a < Fraction(math.nextafter(r.inf, INF)) ** 2
    assert Fraction(r.sup) ** 2 >= b
    assert r.sup == 0 or Fraction(math.nextafter(r.sup, -INF)) ** 2 < b


@settings(max_examples=400, deadline=None)
@given(st.data(), intervals, intervals)
def test_arithmetic_encloses_pointwise(data: st.DataObject, x: Interval, y: Interval) -> None:
    a, b = data.draw(member(x)), data.draw(member(y))
    fa, fb = Fraction(a), Fraction(b)
    assert encloses(x + y, fa + fb)
    assert encloses(x - y, fa - fb)
    assert encloses(x * y, fa * fb)
    if b != 0:
        assert encloses(x / y, fa / fb)
    assert encloses(x * b, fa * fb) and encloses(a + y, fa + fb)
    assert encloses(x.sqr(), fa * fa)
    for r in (x + y, x - y, x * y, x / y, x.sqr(), x.sqrt()):
        assert not math.isnan(r.inf) and not math.isnan(r.sup)


def mp_encloses(x: Interval, v: mpmath.mpf) -> bool:
    return (x.inf == -INF or mpmath.mpf(x.inf) <= v) and (x.sup == INF or v <= mpmath.mpf(x.sup))


# (method, mpmath reference, domain)
UNARY: list[tuple[str, Callable[[mpmath.mpf], mpmath.mpf], tuple[float, float]]] = [
    ("exp", mpmath.exp, (-INF, INF)),
    ("log", mpmath.log, (0, INF)),
    ("sin", mpmath.sin, (-INF, INF)),
    ("cos", mpmath.cos, (-INF, INF)),
    ("tan", mpmath.tan, (-INF, INF)),
    ("asin", mpmath.asin, (-1, 1)),
    ("acos", mpmath.acos, (-1, 1)),
    ("atan", mpmath.atan, (-INF, INF)),
    ("sqrt", mpmath.sqrt, (0, INF)),
]

trig_like = st.one_of(
    intervals,
    st.tuples(st.floats(-20, 20), st.floats(0, 8)).map(lambda t: Interval(t[0], t[0] + t[1])),
    st.tuples(st.floats(-1e17, 1e17), st.floats(0, 10)).map(lambda t: Interval(t[0], t[0] + t[1])),
    st.integers(-12, 12).map(lambda k: Interval(k * math.pi / 2)),
)


@settings(max_examples=300, deadline=None)
@given(st.data(), trig_like)
def test_elementary_functions_enclose_pointwise(data: st.DataObject, x: Interval) -> None:
    for name, f, (dlo, dhi) in UNARY:
        dom = x.intersection(Interval(dlo, dhi))
        r = getattr(x, name)()
        assert not math.isnan(r.inf) and not math.isnan(r.sup)
        if dom.is_empty() or (name == "log" and dom.sup == 0):
            assert r.is_empty(), (name, x, r)
            continue
        a = data.draw(member(dom))
        if name == "log" and a == 0:
            continue
        if name == "tan" and abs(math.cos(a)) < 1e-300:
            continue
        v = f(mpmath.mpf(a))
        assert mp_encloses(r, v), (name, x, a, r)


@settings(max_examples=300, deadline=None)
@given(st.data(), intervals, intervals)
def test_atan2_encloses_pointwise(data: st.DataObject, y: Interval, x: Interval) -> None:
    r = atan2(y, x)
    b, a = data.draw(member(y)), data.draw(member(x))
    if a == 0 and b == 0:
        return
    # IEEE 1788 takes the value on the negative x-axis as +π.
    v = mpmath.atan2(mpmath.mpf(b + 0.0), mpmath.mpf(a + 0.0))
    assert mp_encloses(r, v), (y, x, b, a, r)


def ulps_between(a: float, b: float) -> int:
    n = 0
    while a < b and n < 100:
        a = math.nextafter(a, INF)
        n += 1
    return n


@settings(max_examples=200, deadline=None)
@given(st.floats(-1e6, 1e6))
def test_point_results_are_a_few_ulps_wide(a: float) -> None:
    x = Interval(a)
    for name, f, (dlo, dhi) in UNARY:
        if not (dlo <= a <= dhi) or (name == "log" and a == 0):
            continue
        r = getattr(x, name)()
        v = f(mpmath.mpf(a))
        assert mp_encloses(r, v)
        if math.isfinite(r.inf) and math.isfinite(r.sup) and r.sup != 1.0 and r.inf != -1.0:
            # The exact value lies in r; r spans at most 2·LIBM_ULPS + 1 ulps,
            # plus the reduced argument's enclosure for trig at |a| ≥ 2^19.
            big = name in ("sin", "cos", "tan") and abs(a) >= 2**19
            limit = (12 if name == "tan" else 8) if big else 5
            assert ulps_between(r.inf, r.sup) <= limit, (name, a, r)
