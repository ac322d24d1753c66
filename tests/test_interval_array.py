"""Interval arrays (iavoid.interval.add ... dot): the scalar Interval bit for bit on
every element, numpy broadcasting, enclosure against mpmath at 300 bits, the ITF1788
vectors through the array API, and bad input naming the argument."""

from __future__ import annotations

import math
import re
from fractions import Fraction
from pathlib import Path
from typing import Callable, Dict, List, Optional, Tuple

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_interval_hypothesis import intervals, member

import iavoid
from iavoid import interval as I
from iavoid.interval import Interval

mpmath.mp.prec = 300
INF = math.inf

maybe_empty = st.one_of(intervals, intervals, intervals, st.just(Interval.empty()))


def as_array(xs: List[Interval]) -> np.ndarray:
    return np.array([[x.inf, x.sup] for x in xs], dtype=np.float64).reshape(len(xs), 2)


def bits(a: np.ndarray) -> np.ndarray:
    """Bit patterns (so -0.0 != 0.0, and NaN == NaN)."""
    return np.ascontiguousarray(a, dtype=np.float64).view(np.int64)


def pair(x: Interval) -> List[float]:
    return [x.inf, x.sup]


BINARY: Dict[str, Callable[[Interval, Interval], Interval]] = {
    "add": lambda x, y: x + y,
    "sub": lambda x, y: x - y,
    "mul": lambda x, y: x * y,
    "div": lambda x, y: x / y,
    "atan2": lambda y, x: I.atan2(y, x),
    "hull": lambda x, y: x.hull(y),
    "intersection": lambda x, y: x.intersection(y),
}
UNARY: Dict[str, Callable[[Interval], Interval]] = {
    "sqr": Interval.sqr,
    "sqrt": Interval.sqrt,
    "sin": Interval.sin,
    "cos": Interval.cos,
}


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(maybe_empty, maybe_empty), min_size=0, max_size=30))
def test_binary_ops_are_the_scalar_ops_bit_for_bit(xy: List[Tuple[Interval, Interval]]) -> None:
    a = as_array([x for x, _ in xy])
    b = as_array([y for _, y in xy])
    for name, scalar in BINARY.items():
        got = getattr(I, name)(a, b)
        want = np.array([pair(scalar(x, y)) for x, y in xy]).reshape(len(xy), 2)
        assert got.shape == (len(xy), 2)
        assert (bits(got) == bits(want)).all(), name


@settings(max_examples=150, deadline=None)
@given(st.lists(maybe_empty, min_size=0, max_size=30))
def test_unary_ops_are_the_scalar_ops_bit_for_bit(xs: List[Interval]) -> None:
    a = as_array(xs)
    for name, scalar in UNARY.items():
        got = getattr(I, name)(a)
        want = np.array([pair(scalar(x)) for x in xs]).reshape(len(xs), 2)
        assert (bits(got) == bits(want)).all(), name
    assert (bits(I.mid(a)) == bits(np.array([x.mid for x in xs]))).all()
    assert (bits(I.width(a)) == bits(np.array([x.wid for x in xs]))).all()


@settings(max_examples=150, deadline=None)
@given(st.integers(1, 4), st.lists(st.tuples(maybe_empty, maybe_empty), min_size=4, max_size=4))
def test_norm_and_dot_are_the_scalar_folds(d: int, xy: List[Tuple[Interval, Interval]]) -> None:
    u, v = [x for x, _ in xy][:d], [y for _, y in xy][:d]
    first_sq, first_prod = u[0].sqr(), u[0] * v[0]
    for k in range(1, d):
        first_sq = first_sq + u[k].sqr()
        first_prod = first_prod + u[k] * v[k]
    a, b = as_array(u)[None], as_array(v)[None]  # (1, D, 2)
    assert (bits(I.norm(a)[0]) == bits(np.array(pair(first_sq.sqrt())))).all()
    assert (bits(I.dot(a, b)[0]) == bits(np.array(pair(first_prod)))).all()


def test_broadcasting_follows_numpy() -> None:
    rng = np.random.default_rng(7)
    lo = rng.normal(size=(3, 1, 4))
    a = np.stack([lo, lo + rng.random(lo.shape)], axis=-1)  # (3, 1, 4, 2)
    lo = rng.normal(size=(5, 4))
    b = np.stack([lo, lo + rng.random(lo.shape)], axis=-1)  # (5, 4, 2)
    got = I.mul(a, b)
    assert got.shape == (3, 5, 4, 2)
    ea, eb = np.broadcast_arrays(a, b)
    for ix in np.ndindex(3, 5, 4):
        want = Interval(*ea[ix]) * Interval(*eb[ix])
        assert got[ix].tolist() == pair(want)
    # Scalars and Interval operands broadcast as 0-d interval arrays.
    assert I.add(a, 1.0).shape == a.shape
    assert I.hull(Interval(0, 1), b).shape == b.shape
    assert I.atan2(Interval(0, 1), Interval(1, 2), out=np.empty(2)).shape == (2,)
    # dot broadcasts the leading axes and the vector axis.
    assert I.dot(b[:, None], b[None]).shape == (5, 5, 2)


def test_out_receives_the_result() -> None:
    a = np.array([[1.0, 2.0], [3.0, 4.0]])
    out = np.empty((2, 2))
    assert I.add(a, a, out=out) is out
    assert out.tolist() == [[2.0, 4.0], [6.0, 8.0]]
    w = np.empty(2)
    assert I.width(a, out=w) is w and w.tolist() == [1.0, 1.0]


# ---- enclosure against mpmath (300 bits) ----------------------------------------

MP: Dict[str, Callable[..., mpmath.mpf]] = {
    "sin": mpmath.sin,
    "cos": mpmath.cos,
    "sqrt": mpmath.sqrt,
    "sqr": lambda x: x * x,
    "add": lambda x, y: x + y,
    "sub": lambda x, y: x - y,
    "mul": lambda x, y: x * y,
    "div": lambda x, y: x / y,
    "atan2": mpmath.atan2,
}


def encloses(box: np.ndarray, v: mpmath.mpf) -> bool:
    lo, hi = float(box[0]), float(box[1])
    return (lo == -INF or mpmath.mpf(lo) <= v) and (hi == INF or v <= mpmath.mpf(hi))


@settings(max_examples=200, deadline=None)
@given(st.data(), st.lists(st.tuples(intervals, intervals), min_size=1, max_size=8))
def test_every_member_result_is_enclosed(
    data: st.DataObject, xy: List[Tuple[Interval, Interval]]
) -> None:
    a = as_array([x for x, _ in xy])
    b = as_array([y for _, y in xy])
    results = {name: getattr(I, name)(a, b) for name in ("add", "sub", "mul", "div", "atan2")}
    results.update({name: getattr(I, name)(a) for name in ("sin", "cos", "sqrt", "sqr")})
    for i, (x, y) in enumerate(xy):
        p, q = mpmath.mpf(data.draw(member(x))), mpmath.mpf(data.draw(member(y)))
        for name in ("sin", "cos", "sqr"):
            assert encloses(results[name][i], MP[name](p)), (name, x)
        if p >= 0:
            assert encloses(results["sqrt"][i], mpmath.sqrt(p)), ("sqrt", x)
        for name in ("add", "sub", "mul"):
            assert encloses(results[name][i], MP[name](p, q)), (name, x, y)
        if q != 0:
            assert encloses(results["div"][i], p / q), ("div", x, y)
        if p != 0 or q != 0:
            assert encloses(results["atan2"][i], mpmath.atan2(p, q)), ("atan2", x, y)


# ---- ITF1788 vectors ---------------------------------------------------------------

DATA = Path(__file__).resolve().parents[1] / "crates" / "interval" / "tests" / "data"
ITF_OPS = {
    "add": ("binary", "add"),
    "sub": ("binary", "sub"),
    "mul": ("binary", "mul"),
    "div": ("binary", "div"),
    "atan2": ("binary", "atan2"),
    "convexHull": ("binary", "hull"),
    "intersection": ("binary", "intersection"),
    "sqr": ("unary", "sqr"),
    "sqrt": ("unary", "sqrt"),
    "sin": ("unary", "sin"),
    "cos": ("unary", "cos"),
    "mid": ("real", "mid"),
    "wid": ("real", "width"),
}
#: Largest excess per bound over the expected (tightest) bound: libm + widening.
MAX_EXCESS_ULPS = 4


def _number(text: str) -> Optional[Fraction]:
    """An ITL literal exactly (None for +-infinity)."""
    t = text.strip().lower()
    if t in ("infinity", "+infinity", "-infinity", "inf", "+inf", "-inf"):
        return None
    m = re.fullmatch(r"([+-]?)0x([0-9a-f]*)\.?([0-9a-f]*)p([+-]?\d+)", t)
    if m:
        sign, whole, frac, exp = m.groups()
        mant = int((whole + frac) or "0", 16)
        v = Fraction(mant) * Fraction(2) ** (int(exp) - 4 * len(frac))
        return -v if sign == "-" else v
    return Fraction(t)


def _bound(text: str) -> float:
    """A bound; an inexact decimal rounds to nearest, as in arguments and expected
    results alike ITF1788's binary64 back-ends write them (crates/interval/tests/itf1788.rs)."""
    q = _number(text)
    if q is None:
        return -INF if text.strip().startswith("-") else INF
    return float(q)


def _interval(text: str) -> Optional[Tuple[float, float]]:
    """``[a, b]``, ``[a]``, ``[empty]``, ``[entire]`` as float bounds."""
    body = text.strip()
    if not (body.startswith("[") and body.endswith("]")):
        return None
    body = body[1:-1].strip()
    if body == "empty":
        return (INF, -INF)
    if body == "entire":
        return (-INF, INF)
    parts = [p for p in body.split(",")]
    if len(parts) == 1:
        parts = parts * 2
    if len(parts) != 2:
        return None
    try:
        return (_bound(parts[0]), _bound(parts[1]))
    except ValueError:  # not a number literal ([nai], ...)
        return None


def _itf_cases() -> List[Tuple[str, List[Tuple[float, float]], str]]:
    cases = []
    line_re = re.compile(r"^\s*(\w+)\s+(.*?)\s*=\s*(.*?)\s*;")
    for path in sorted(DATA.glob("*.itl")):
        for line in path.read_text().splitlines():
            m = line_re.match(line)
            if not m or m.group(1) not in ITF_OPS or "_" in m.group(2) + m.group(3):
                continue  # decorated intervals ([..]_com, [nai]) are out of scope
            args = re.findall(r"\[[^\]]*\]", m.group(2))
            parsed = [_interval(a) for a in args]
            if any(p is None for p in parsed) or (
                ITF_OPS[m.group(1)][0] != "real" and _interval(m.group(3)) is None
            ):
                continue
            cases.append((m.group(1), [p for p in parsed if p is not None], m.group(3)))
    return cases


def _ulps_apart(got: float, want: float) -> int:
    if got == want:
        return 0
    if math.isinf(got) or math.isinf(want):
        return 1 << 62
    a, b = (np.array([x], dtype=np.float64).view(np.int64)[0] for x in (got, want))
    # Map the sign-magnitude bit order onto a monotone integer line.
    fix = [int(v) if v >= 0 else -(int(v) & 0x7FFFFFFFFFFFFFFF) for v in (a, b)]
    return abs(fix[0] - fix[1])


def test_itf1788_vectors_through_the_array_api() -> None:
    cases = _itf_cases()
    counted: Dict[str, int] = {}
    for op, args, expected in cases:
        kind, name = ITF_OPS[op]
        arity = 1 if kind in ("unary", "real") else 2
        if len(args) != arity:
            continue
        arrays = [np.array([a]) for a in args]  # each (1, 2)
        got = getattr(I, name)(*arrays)
        if kind == "real":
            want_text = expected.strip()
            if want_text.lower() == "nan":
                assert math.isnan(float(got[0])), (op, args)
            else:
                q = _number(want_text)
                want = (-INF if want_text.startswith("-") else INF) if q is None else float(q)
                assert float(got[0]) == want, (op, args, expected)
        else:
            want_pair = _interval(expected)
            assert want_pair is not None, expected
            lo, hi = (float(v) for v in got[0])
            if want_pair == (INF, -INF):
                assert (lo, hi) == (INF, -INF), (op, args, expected)
            else:
                assert lo <= want_pair[0] and hi >= want_pair[1], (op, args, expected, lo, hi)
                excess = max(_ulps_apart(lo, want_pair[0]), _ulps_apart(hi, want_pair[1]))
                limit = MAX_EXCESS_ULPS if op in ("sin", "cos", "atan2") else 1
                assert excess <= limit, (op, args, expected, lo, hi)
        counted[op] = counted.get(op, 0) + 1
    # Every operation of the array API met its vectors (the files hold hundreds).
    assert set(counted) == set(ITF_OPS), counted
    assert sum(counted.values()) > 1500, counted


# ---- bad input -------------------------------------------------------------------


@pytest.mark.parametrize(
    "call, argument, index",
    [
        (lambda: I.add(np.array([[2.0, 1.0]]), 0.0), "a", [0]),
        (lambda: I.add(0.0, np.array([[0.0, 1.0], [np.nan, 1.0]])), "b", [1]),
        (lambda: I.sin(np.array([[[0.0, 1.0], [1.0, -INF]]])), "a", [0, 1]),
        (lambda: I.cos(np.array([[INF, INF]])), "a", [0]),
        (lambda: I.mul(np.zeros(3), 1.0), "a", None),
        (lambda: I.mul(np.zeros((3, 2)), np.zeros((4, 2))), "b", None),
        (lambda: I.sqrt(np.array([["a", "b"]])), "a", None),
        (lambda: I.sqrt(np.array([[True, True]])), "a", None),
        (lambda: I.add(np.zeros((2, 2)), INF), "b", None),
        (lambda: I.norm(np.zeros(2)), "a", None),
        (lambda: I.dot(np.zeros((2, 3, 2)), np.zeros((2, 2))), "b", None),
        (lambda: I.add(np.zeros((2, 2)), 1.0, out=np.empty((3, 2))), "out", None),
        (lambda: I.width(np.zeros((2, 2)), out=np.empty((2, 2))), "out", None),
        (lambda: I.sqr(np.zeros((2, 2)), out=np.empty((2, 2), dtype=np.float32)), "out", None),
    ],
)
def test_bad_input_names_the_argument(
    call: Callable[[], object], argument: str, index: Optional[List[int]]
) -> None:
    with pytest.raises(iavoid.InvalidArgumentError) as e:
        call()
    assert e.value.argument == argument
    assert e.value.index == index


def test_empty_set_round_trips() -> None:
    e = I.intersection(np.array([[0.0, 1.0]]), np.array([[2.0, 3.0]]))
    assert e.tolist() == [[INF, -INF]]
    assert I.add(e, 1.0).tolist() == [[INF, -INF]]
    assert math.isnan(float(I.mid(e)[0]))
