"""Scalar arguments of the world-state solvers (issue 7's per-call cost).

Plain Python floats and ints skip numpy's round trip; every other spelling of
a number still goes through numpy. Both routes must agree bit for bit, and the
same inputs must be rejected the same way (``bool``, strings, non-finite
values, ints too large for a float), naming the argument.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import iavoid

ARGS: dict[str, Any] = dict(
    radius=0.5, max_speed=2.0, neighbor_dist=15.0, max_neighbors=3, time_horizon=10.0, dt=0.25
)


def world() -> list[np.ndarray]:
    rng = np.random.default_rng(3)
    pos = rng.uniform(-4, 4, size=(6, 2))
    return [pos, rng.uniform(-1, 1, size=(6, 2)), -0.3 * pos]


@pytest.mark.parametrize("name", list(ARGS))
@pytest.mark.parametrize(
    "spelling", [np.float64, np.float32, np.array, lambda x: np.array([x])[0]], ids=repr
)
def test_plain_and_numpy_scalars_agree(name: str, spelling: Any) -> None:
    value = ARGS[name]
    if name == "max_neighbors":
        value = int(value)
        spelling = np.int64 if spelling is np.float32 else spelling
    plain = iavoid.orca(*world(), **ARGS)
    other = iavoid.orca(*world(), **{**ARGS, name: spelling(value)})
    assert plain.tobytes() == other.tobytes()


@pytest.mark.parametrize("name", ["radius", "max_speed", "neighbor_dist", "time_horizon", "dt"])
def test_int_equals_float(name: str) -> None:
    a = iavoid.orca(*world(), **{**ARGS, name: 2})
    b = iavoid.orca(*world(), **{**ARGS, name: 2.0})
    assert a.tobytes() == b.tobytes()


BAD = [True, np.bool_(False), "1.0", None, 10**400, float("nan"), -1.0]
# time_horizon=None is the documented default (RVO2's), not an error.
BAD_CASES = [(n, b) for n in ARGS for b in BAD if not (n == "time_horizon" and b is None)]


@pytest.mark.parametrize("name, bad", BAD_CASES, ids=repr)
def test_bad_scalars_named(name: str, bad: Any) -> None:
    with pytest.raises(iavoid.InvalidArgumentError) as info:
        iavoid.orca(*world(), **{**ARGS, name: bad})
    assert info.value.argument == name, str(info.value)
