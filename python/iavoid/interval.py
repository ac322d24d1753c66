"""Rigorous interval arithmetic (IEEE 1788 set-based flavour), from Rust.

Every operation returns an interval that encloses the exact real result for
all members of its arguments; ``+ - * /``, ``sqr`` and ``sqrt`` return the
tightest such interval of floats. Intervals may be empty or unbounded, and
never have NaN bounds. Floats mix freely with intervals in arithmetic.

>>> from iavoid.interval import Interval, atan2
>>> Interval(1, 2) * Interval(-1, 3)
Interval(-2.0, 6.0)
>>> x = Interval(0.1) + 0.2          # the point 0.1 (as a float) plus 0.2
>>> x.contains(0.1 + 0.2), x.wid > 0
(True, True)
>>> Interval(1, 2) / Interval(0, 1)
Interval(1.0, float('inf'))
>>> Interval(1, 2) / Interval(-1, 1) == Interval.entire()
True
>>> print(Interval(-1, 1).sqr(), Interval(-4, 4).sqrt())
[0, 1] [0, 2]
>>> r = atan2(Interval(1.0), Interval(1.0))
>>> r.inf < 0.7853981633974483 < r.sup
True
>>> eval(repr(Interval(1 / 3, 2)))  == Interval(1 / 3, 2)
True
>>> Interval(2, 1)
Traceback (most recent call last):
    ...
iavoid.InvalidArgumentError: lo: must be <= hi, got [2, 1]
"""

from __future__ import annotations

from iavoid._native import Interval
from iavoid._native import interval_atan2 as _atan2

__all__ = ["Interval", "atan2", "hull", "intersection"]


def atan2(y: Interval, x: Interval) -> Interval:
    """The range of ``atan2(y, x)`` over the box ``y × x``, values in ``(-π, π]``.

    A box that meets the negative x-axis and the lower half-plane gives
    ``[-π, π]``; the single point ``(0, 0)`` gives the empty interval.

    >>> t = atan2(Interval(0, 1), Interval(0, 1))
    >>> t.inf, t.sup > 1.5707963267948966
    (0.0, True)
    >>> atan2(Interval(0), Interval(0)).is_empty()
    True
    """
    return _atan2(y, x)


def hull(a: Interval, b: Interval) -> Interval:
    """The smallest interval containing both ``a`` and ``b``.

    >>> hull(Interval(1, 2), Interval(4, 5))
    Interval(1.0, 5.0)
    >>> hull(Interval.empty(), Interval(3))
    Interval(3.0, 3.0)
    """
    return a.hull(b)


def intersection(a: Interval, b: Interval) -> Interval:
    """The intersection of ``a`` and ``b`` (possibly empty).

    >>> intersection(Interval(1, 3), Interval(2, 5))
    Interval(2.0, 3.0)
    >>> intersection(Interval(1, 2), Interval(3, 4))
    Interval.empty()
    """
    return a.intersection(b)
