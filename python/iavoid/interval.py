"""Rigorous interval arithmetic (IEEE 1788 set-based flavour), from Rust.

Every operation returns an interval that encloses the exact real result for
all members of its arguments; ``+ - * /``, ``sqr`` and ``sqrt`` return the
tightest such interval of floats. Intervals may be empty or unbounded, and
never have NaN bounds. Floats mix freely with intervals in arithmetic.

The elementary functions (``exp log sin cos tan asin acos atan atan2``) widen
the platform libm's values by 2 ulps, which encloses the exact result provided
libm is within 1 ulp, the bound glibc documents (from its tests, not a proof);
the test suite measures that bound over every binary exponent
(``tests/test_libm_error_bound.py``). ``sin cos tan`` of ``|x| >= 2**19`` use
the package's own reduction, with a proven bound.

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

Interval arrays: a numpy array whose trailing axis of 2 holds ``[lo, hi]`` is an
array of intervals. The functions below (``add sub mul div sqr sqrt sin cos atan2
hull intersection mid width norm dot``) apply the scalar operation to every element
in one native call, with numpy broadcasting and the GIL released; each element is
the scalar :class:`Interval` result bit for bit. An operand may also be a single
:class:`Interval` or a finite real number (a point). The empty set is the pair
``[inf, -inf]``; any other pair with a NaN bound or ``lo > hi`` is an
``iavoid.InvalidArgumentError`` naming the argument and the element.

>>> import numpy as np
>>> a = np.array([[1.0, 2.0], [-1.0, 3.0]])          # two intervals
>>> mul(a, Interval(2, 3)).tolist()
[[2.0, 6.0], [-3.0, 9.0]]
>>> cos(points(np.array([0.0, np.pi])))[:, 1].tolist()   # enclosures, rounded outward
[1.0, -0.9999999999999998]
>>> norm(np.array([[[3.0, 3.0], [4.0, 4.0]]])).tolist()  # a box (1, D=2, 2)
[[5.0, 5.0]]
>>> intersection(np.array([[0.0, 1.0]]), np.array([[2.0, 3.0]])).tolist()
[[inf, -inf]]
"""

from __future__ import annotations

from typing import Optional, Union, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from iavoid._native import Interval, interval_binary, interval_unary, interval_vector
from iavoid._native import interval_atan2 as _atan2

__all__ = [
    "Interval",
    "add",
    "atan2",
    "cos",
    "div",
    "dot",
    "hull",
    "intersection",
    "mid",
    "mul",
    "norm",
    "points",
    "sin",
    "sqr",
    "sqrt",
    "sub",
    "width",
]

FloatArray = NDArray[np.float64]
#: An interval array operand: an array-like of shape ``(..., 2)``, an Interval or a real.
IntervalLike = Union[Interval, float, ArrayLike]


def points(x: ArrayLike) -> FloatArray:
    """The degenerate intervals ``[x, x]`` of a real array, shape ``x.shape + (2,)``.

    >>> points([1.0, 2.5]).tolist()
    [[1.0, 1.0], [2.5, 2.5]]
    """
    a = np.asarray(x, dtype=np.float64)
    out = np.empty(a.shape + (2,))
    out[..., 0] = a
    out[..., 1] = a
    return out


def add(a: IntervalLike, b: IntervalLike, out: Optional[FloatArray] = None) -> FloatArray:
    """``[a] + [b]`` element by element (tightest, rounded outward).

    >>> add(np.array([[1.0, 2.0]]), 0.5).tolist()
    [[1.5, 2.5]]
    """
    return interval_binary("add", a, b, out)


def sub(a: IntervalLike, b: IntervalLike, out: Optional[FloatArray] = None) -> FloatArray:
    """``[a] - [b]`` element by element.

    >>> sub(np.array([[1.0, 2.0]]), np.array([[0.0, 1.0]])).tolist()
    [[0.0, 2.0]]
    """
    return interval_binary("sub", a, b, out)


def mul(a: IntervalLike, b: IntervalLike, out: Optional[FloatArray] = None) -> FloatArray:
    """``[a] * [b]`` element by element.

    >>> mul(np.array([[-1.0, 2.0]]), np.array([[3.0, 4.0]])).tolist()
    [[-4.0, 8.0]]
    """
    return interval_binary("mul", a, b, out)


def div(a: IntervalLike, b: IntervalLike, out: Optional[FloatArray] = None) -> FloatArray:
    """``[a] / [b]`` element by element (unbounded when ``[b]`` contains 0).

    >>> div(np.array([[1.0, 2.0]]), np.array([[0.0, 1.0]])).tolist()
    [[1.0, inf]]
    """
    return interval_binary("div", a, b, out)


def sqr(a: IntervalLike, out: Optional[FloatArray] = None) -> FloatArray:
    """``{x² : x ∈ [a]}`` element by element.

    >>> sqr(np.array([[-1.0, 2.0]])).tolist()
    [[0.0, 4.0]]
    """
    return interval_unary("sqr", a, out)


def sqrt(a: IntervalLike, out: Optional[FloatArray] = None) -> FloatArray:
    """``{√x : x ∈ [a], x ≥ 0}`` element by element (empty where ``[a] < 0``).

    >>> sqrt(np.array([[-4.0, 4.0], [-2.0, -1.0]])).tolist()
    [[0.0, 2.0], [inf, -inf]]
    """
    return interval_unary("sqrt", a, out)


def sin(a: IntervalLike, out: Optional[FloatArray] = None) -> FloatArray:
    """``{sin x : x ∈ [a]}`` element by element.

    >>> float(sin(np.array([[1.5, 1.7]]))[0, 1])
    1.0
    """
    return interval_unary("sin", a, out)


def cos(a: IntervalLike, out: Optional[FloatArray] = None) -> FloatArray:
    """``{cos x : x ∈ [a]}`` element by element.

    >>> float(cos(np.array([[3.0, 3.3]]))[0, 0])
    -1.0
    """
    return interval_unary("cos", a, out)


def mid(a: IntervalLike, out: Optional[FloatArray] = None) -> FloatArray:
    """Midpoints (rounded to nearest), shape ``a.shape[:-1]``; NaN for the empty set.

    >>> mid(np.array([[1.0, 2.0], [-np.inf, np.inf]])).tolist()
    [1.5, 0.0]
    """
    return interval_unary("mid", a, out)


def width(a: IntervalLike, out: Optional[FloatArray] = None) -> FloatArray:
    """Widths ``hi - lo`` rounded up, shape ``a.shape[:-1]``; NaN for the empty set.

    >>> width(np.array([[1.0, 2.5]])).tolist()
    [1.5]
    """
    return interval_unary("width", a, out)


def norm(a: IntervalLike, out: Optional[FloatArray] = None) -> FloatArray:
    """The range of the Euclidean norm of boxes ``(..., D, 2)``, shape ``(..., 2)``.

    >>> norm(np.array([[[-3.0, 3.0], [4.0, 4.0]]])).tolist()
    [[4.0, 5.0]]
    """
    return interval_vector("norm", a, None, out)


def dot(a: IntervalLike, b: IntervalLike, out: Optional[FloatArray] = None) -> FloatArray:
    """The range of ``a · b`` over boxes ``(..., D, 2)`` (broadcast), shape ``(..., 2)``.

    >>> dot(np.array([[[1.0, 1.0], [2.0, 2.0]]]), np.array([[3.0, 3.0], [-1.0, 1.0]])).tolist()
    [[1.0, 5.0]]
    """
    return interval_vector("dot", a, b, out)


@overload
def atan2(y: Interval, x: Interval, out: None = None) -> Interval: ...  # type: ignore[overload-overlap]
@overload
def atan2(y: IntervalLike, x: IntervalLike, out: Optional[FloatArray] = None) -> FloatArray: ...
def atan2(
    y: IntervalLike, x: IntervalLike, out: Optional[FloatArray] = None
) -> Union[Interval, FloatArray]:
    """The range of ``atan2(y, x)`` over the box ``y × x``, values in ``(-π, π]``.

    A box that meets the negative x-axis and the lower half-plane gives
    ``[-π, π]``; the single point ``(0, 0)`` gives the empty interval. Two
    :class:`Interval` arguments give an :class:`Interval`; anything else is
    taken as interval arrays.

    >>> t = atan2(Interval(0, 1), Interval(0, 1))
    >>> t.inf, t.sup > 1.5707963267948966
    (0.0, True)
    >>> atan2(Interval(0), Interval(0)).is_empty()
    True
    >>> atan2(np.array([[0.0, 0.0]]), np.array([[1.0, 2.0]])).tolist()
    [[0.0, 0.0]]
    """
    if isinstance(y, Interval) and isinstance(x, Interval) and out is None:
        return _atan2(y, x)
    return interval_binary("atan2", y, x, out)


@overload
def hull(a: Interval, b: Interval, out: None = None) -> Interval: ...  # type: ignore[overload-overlap]
@overload
def hull(a: IntervalLike, b: IntervalLike, out: Optional[FloatArray] = None) -> FloatArray: ...
def hull(
    a: IntervalLike, b: IntervalLike, out: Optional[FloatArray] = None
) -> Union[Interval, FloatArray]:
    """The smallest interval containing both ``a`` and ``b`` (element by element for arrays).

    >>> hull(Interval(1, 2), Interval(4, 5))
    Interval(1.0, 5.0)
    >>> hull(Interval.empty(), Interval(3))
    Interval(3.0, 3.0)
    >>> hull(np.array([[1.0, 2.0]]), 4.0).tolist()
    [[1.0, 4.0]]
    """
    if isinstance(a, Interval) and isinstance(b, Interval) and out is None:
        return a.hull(b)
    return interval_binary("hull", a, b, out)


@overload
def intersection(a: Interval, b: Interval, out: None = None) -> Interval: ...  # type: ignore[overload-overlap]
@overload
def intersection(
    a: IntervalLike, b: IntervalLike, out: Optional[FloatArray] = None
) -> FloatArray: ...
def intersection(
    a: IntervalLike, b: IntervalLike, out: Optional[FloatArray] = None
) -> Union[Interval, FloatArray]:
    """The intersection of ``a`` and ``b``, possibly empty (element by element for arrays).

    >>> intersection(Interval(1, 3), Interval(2, 5))
    Interval(2.0, 3.0)
    >>> intersection(Interval(1, 2), Interval(3, 4))
    Interval.empty()
    """
    if isinstance(a, Interval) and isinstance(b, Interval) and out is None:
        return a.intersection(b)
    return interval_binary("intersection", a, b, out)
