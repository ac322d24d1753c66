"""The interval elementary functions against mpmath across the whole double range.

Every binary exponent from the subnormals to the largest finite doubles is
sampled (seeded mantissas, both signs), and for the trigonometric functions
also the doubles of each binade nearest a multiple of π/2 (from the continued
fraction of 2^e·2/π: the hardest arguments to reduce, among them glibc's
8-ulp cos at 6381956970095103·2^797). References are computed at 1400 bits,
enough for the exact reduction of any double.
"""

from __future__ import annotations

import math
import random
from typing import Callable

import mpmath
import pytest

from iavoid.interval import Interval, atan2

PREC = 1400
# Widths allowed on point arguments: libm's 1 ulp, the 2-ulp widening, the
# reduced argument's enclosure, and for tan = −1/tan r the division.
MAX_ULPS = {"tan": 12}


def _exponent_samples(seed: int) -> list[float]:
    rng = random.Random(seed)
    out = []
    for e in range(-1074, 1024):
        if e < -1022:
            n = e + 1074  # a subnormal of n + 1 significant bits
            x = math.ldexp((1 << n) | rng.getrandbits(n), -1074)
        else:
            x = math.ldexp(1.0 + rng.random(), e)
        if math.isfinite(x):
            out += [x, -x]
    return out


def _near_multiples_of_half_pi(e: int) -> list[float]:
    """Doubles m·2^(e−52), 2^52 ≤ m < 2^53, with m·c nearest an integer, c = 2^(e−52)·2/π."""
    with mpmath.workprec(PREC):
        c = mpmath.frac(mpmath.ldexp(2 / mpmath.pi, e - 52))
        # Convergent denominators of c below 2^53, by the continued fraction.
        q_prev, q = 0, 1
        t = c
        dens = []
        for _ in range(80):
            if t == 0:
                break
            t = 1 / t
            a = int(mpmath.floor(t))
            t -= a
            q_prev, q = q, a * q + q_prev
            if q >= 2**53:
                break
            dens.append(q)
    out = []
    for d in dens[-3:]:
        m = d * ((2**52 + d - 1) // d)  # the first multiple in the binade
        if m < 2**53:
            out.append(math.ldexp(float(m), e - 52))
    return out


def _ulps(a: float, b: float) -> int:
    n = 0
    while a < b and n <= 20:
        a = math.nextafter(a, math.inf)
        n += 1
    return n


def _check(name: str, r: Interval, v: mpmath.mpf, x: float) -> None:
    assert mpmath.mpf(r.inf) <= v <= mpmath.mpf(r.sup), (name, x.hex(), r, mpmath.nstr(v, 20))
    if math.isfinite(r.inf) and math.isfinite(r.sup) and abs(r.inf) != 1.0 and abs(r.sup) != 1.0:
        assert _ulps(r.inf, r.sup) <= MAX_ULPS.get(name, 8), (name, x.hex(), r)


TRIG: list[tuple[str, Callable[[mpmath.mpf], mpmath.mpf]]] = [
    ("sin", mpmath.sin),
    ("cos", mpmath.cos),
    ("tan", mpmath.tan),
]


def test_reported_cos_and_tan_at_the_hardest_double_enclose() -> None:
    x = 6381956970095103 * 2.0**797
    c = Interval(x).cos()
    assert c.inf <= -4.6871659242546276e-19 <= c.sup
    with mpmath.workprec(PREC):
        _check("cos", c, mpmath.cos(mpmath.mpf(x)), x)
        _check("tan", Interval(x).tan(), mpmath.tan(mpmath.mpf(x)), x)
        _check("sin", Interval(x).sin(), mpmath.sin(mpmath.mpf(x)), x)


@pytest.mark.parametrize("lo,hi", [(-1074, -200), (-200, 0), (0, 60), (60, 400), (400, 1024)])
def test_trig_encloses_near_multiples_of_half_pi(lo: int, hi: int) -> None:
    count = 0
    for e in range(max(lo, 0), hi):
        for x in _near_multiples_of_half_pi(e):
            for xs in (x, -x):
                with mpmath.workprec(PREC):
                    for name, f in TRIG:
                        _check(name, getattr(Interval(xs), name)(), f(mpmath.mpf(xs)), xs)
                count += 1
    assert count >= 2 * (max(hi, 0) - max(lo, 0)) or hi <= 0


def test_trig_encloses_across_every_exponent() -> None:
    xs = _exponent_samples(18)
    assert len(xs) == 2 * 2098
    for x in xs:
        with mpmath.workprec(PREC):
            for name, f in TRIG:
                _check(name, getattr(Interval(x), name)(), f(mpmath.mpf(x)), x)
        # A two-point interval holds both ends' values.
        y = math.nextafter(x, math.inf)
        if math.isfinite(y):
            r = Interval(x, y).sin()
            with mpmath.workprec(PREC):
                for z in (x, y):
                    assert mpmath.mpf(r.inf) <= mpmath.sin(mpmath.mpf(z)) <= mpmath.mpf(r.sup)


OTHER: list[tuple[str, Callable[[mpmath.mpf], mpmath.mpf], float, float]] = [
    ("exp", mpmath.exp, -math.inf, math.inf),
    ("log", mpmath.log, 0.0, math.inf),
    ("asin", mpmath.asin, -1.0, 1.0),
    ("acos", mpmath.acos, -1.0, 1.0),
    ("atan", mpmath.atan, -math.inf, math.inf),
]


def test_other_functions_enclose_across_every_exponent() -> None:
    xs = _exponent_samples(19)
    with mpmath.workprec(300):
        for x in xs:
            for name, f, dlo, dhi in OTHER:
                if not dlo <= x <= dhi or (name == "log" and x == 0):
                    continue
                r = getattr(Interval(x), name)()
                v = f(mpmath.mpf(x))
                if name == "exp" and v > 1.8e308:
                    assert r.sup == math.inf
                    continue
                _check(name, r, v, x)
        rng = random.Random(20)
        for _ in range(2000):
            y, x = rng.choice(xs), rng.choice(xs)
            r = atan2(Interval(y), Interval(x))
            assert mpmath.mpf(r.inf) <= mpmath.atan2(y, x) <= mpmath.mpf(r.sup), (y, x, r)
