"""The one assumption under the interval elementary functions, tested (issue 18).

Outside the trigonometric functions' own reduction (``|x| >= 2^19``), the endpoint
values of ``exp log sin cos tan asin acos atan atan2`` are the platform libm's, moved
outward by ``LIBM_ULPS`` = 2 ulps (``crates/interval/src/elementary.rs``, "Error
argument"). That encloses the exact value if libm's error is at most 1 ulp, the bound
the glibc manual lists for these functions on x86_64 ("Known Maximum Errors in Math
Functions"; maxima found by glibc's test suite, not a proof). This measures that error
against mpmath wherever the crate calls libm: every binary exponent of the argument
(subnormals included), seeded mantissas and both ends of each binade, both signs; for
sin, cos and tan also the doubles below 2^19 nearest a multiple of pi/2 (the hardest to
reduce) and the reduced arguments' range; atan2 over pairs of exponents. Python's
``math`` functions call the same libm symbols as the crate's ``f64`` methods; the test
checks that too, from the interval bounds.
"""

from __future__ import annotations

import math
import os
import random
from typing import Callable, Iterator

import mpmath
import pytest

from iavoid.interval import Interval, atan2

#: The assumed bound (ulps of the exact value) and the crate's widening.
ASSUMED_ULPS = 1.0
LIBM_ULPS = 2
#: Where the crate evaluates libm's trigonometric functions on the argument itself.
TRIG_LIMIT = 2.0**19
#: Seeded mantissas per binade (and sign); IAVOID_LIBM_SAMPLES for a longer run.
SAMPLES = int(os.environ.get("IAVOID_LIBM_SAMPLES", "4"))


def _ulp(v: mpmath.mpf) -> mpmath.mpf:
    """The spacing of doubles at the exact value ``v`` (its binade's; subnormal: 2^-1074)."""
    if v == 0:
        return mpmath.ldexp(1, -1074)
    _, e = mpmath.frexp(v)  # |v| = m·2^e, 1/2 <= m < 1
    return mpmath.ldexp(1, max(int(e) - 53, -1074))


def _error_ulps(got: float, exact: mpmath.mpf) -> float:
    return float(abs(mpmath.mpf(got) - exact) / _ulp(exact))


def _binade(e: int, rng: random.Random) -> Iterator[float]:
    """Doubles with exponent ``e``: both ends and ``SAMPLES`` seeded mantissas."""
    if e < -1022:
        n = e + 1074
        lo, hi = 1 << n, (2 << n) - 1
        ms = [lo, hi] + [rng.randrange(lo, hi + 1) for _ in range(SAMPLES)]
        yield from (math.ldexp(m, -1074) for m in ms)
    else:
        ms = [0, 2**52 - 1] + [rng.getrandbits(52) for _ in range(SAMPLES)]
        yield from (math.ldexp(1.0 + m * 2.0**-52, e) for m in ms)


def _arguments(lo: int, hi: int, seed: int) -> list[float]:
    rng = random.Random(seed)
    out = []
    for e in range(lo, hi):
        for x in _binade(e, rng):
            if math.isfinite(x):
                out += [x, -x]
    return out


def _near_multiples_of_half_pi() -> list[float]:
    """Below 2^19: for each k < 2^20, the doubles nearest k·pi/2 of a few binades."""
    rng = random.Random(7)
    ks = list(range(1, 64)) + [rng.randrange(64, 2**20) for _ in range(400)]
    out = []
    with mpmath.workprec(200):
        for k in ks:
            x = float(k * mpmath.pi / 2)
            if abs(x) < TRIG_LIMIT:
                out += [x, math.nextafter(x, 0.0), math.nextafter(x, math.inf), -x]
    return out


def _reduced_range() -> list[float]:
    """The reduced arguments' range [-pi/4·(1 + 2^-50), pi/4·(1 + 2^-50)], sampled."""
    rng = random.Random(8)
    top = math.pi / 4 * (1 + 2.0**-50)
    return [rng.uniform(-top, top) for _ in range(3000)] + [top, -top, math.pi / 4]


FUNCTIONS: list[tuple[str, Callable[[float], float], Callable[[mpmath.mpf], mpmath.mpf]]] = [
    ("exp", math.exp, mpmath.exp),
    ("log", math.log, mpmath.log),
    ("sin", math.sin, mpmath.sin),
    ("cos", math.cos, mpmath.cos),
    ("tan", math.tan, mpmath.tan),
    ("asin", math.asin, mpmath.asin),
    ("acos", math.acos, mpmath.acos),
    ("atan", math.atan, mpmath.atan),
]


def _domain(name: str) -> list[float]:
    if name == "exp":  # finite, nonzero results: |x| < ~745
        return [x for x in _arguments(-1074, 10, 1) if -745.1 < x < 709.78]
    if name == "log":
        return [x for x in _arguments(-1074, 1024, 2) if x > 0]
    if name in ("asin", "acos"):
        return _arguments(-1074, 0, 3) + [1.0, -1.0]
    if name == "atan":
        return _arguments(-1074, 1024, 4)
    # sin, cos, tan: where libm sees the argument itself, and the reduced range.
    return _arguments(-1074, 19, 5) + _near_multiples_of_half_pi() + _reduced_range()


def _widened_from(got: float, r: Interval) -> bool:
    """Whether an end of ``r`` is libm's ``got`` moved out by LIBM_ULPS (the other
    may be clamped to the function's range), or ``r`` is ``got`` (an exact case)."""
    lo = hi = got
    for _ in range(LIBM_ULPS):
        lo, hi = math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf)
    return r.inf == lo or r.sup == hi or r.inf == r.sup == got


@pytest.mark.parametrize("name,f,exact", FUNCTIONS, ids=[f[0] for f in FUNCTIONS])
def test_libm_is_within_the_assumed_bound_across_every_exponent(
    name: str, f: Callable[[float], float], exact: Callable[[mpmath.mpf], mpmath.mpf]
) -> None:
    worst, at, same = 0.0, 0.0, 0
    xs = _domain(name)
    with mpmath.workprec(320):  # |x| < 2^19: no reduction needs more
        for x in xs:
            got = f(x)
            err = _error_ulps(got, exact(mpmath.mpf(x)))
            if err > worst:
                worst, at = err, x
            r = getattr(Interval(x), name)()
            # The crate's value is the same libm's: its interval is `got` widened
            # (unless clamped to the function's range, e.g. cos near 0 to 1).
            same += _widened_from(got, r)
    assert worst <= ASSUMED_ULPS, (name, at.hex(), worst)
    assert same >= 0.99 * len(xs), (name, same, len(xs))


def test_libm_atan2_is_within_the_assumed_bound_across_exponent_pairs() -> None:
    rng = random.Random(9)
    xs = _arguments(-1074, 1024, 6)
    worst, at = 0.0, (0.0, 0.0)
    with mpmath.workprec(320):
        for _ in range(6000):
            y, x = rng.choice(xs), rng.choice(xs)
            err = _error_ulps(math.atan2(y, x), mpmath.atan2(mpmath.mpf(y), mpmath.mpf(x)))
            if err > worst:
                worst, at = err, (y, x)
            r = atan2(Interval(y), Interval(x))
            assert r.inf <= math.atan2(y, x) <= r.sup
    assert worst <= ASSUMED_ULPS, (at, worst)
