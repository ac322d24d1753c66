"""Static obstacles of a scenario: 2D polygons and walls, 3D convex bodies.

2D (RVO2's convention, ``iavoid.orca(..., obstacles=...)``):

* :func:`polygon` -- a solid polygon, vertices listed counter-clockwise;
* :func:`wall` -- an open polyline (each segment is a two-sided wall).

3D (ORCA 3D's obstacle half-spaces, ``crates/avoid/src/orca/obstacle3.rs``):

* :func:`box` -- an axis-aligned box;
* :func:`hull` -- the convex hull of points (points inside it are dropped);
* :func:`polyhedron` -- a convex polyhedron by vertices and faces, checked to be
  convex and closed (never silently replaced by its hull).

Bad input raises an :class:`ObstacleError` subclass (a :class:`~iavoid.ScenarioError`,
so a ``ValueError``) naming the field: :class:`DegeneratePolygonError`,
:class:`ClockwisePolygonError`, :class:`SelfIntersectingPolygonError`,
:class:`DegeneratePolyhedronError`, :class:`NonConvexPolyhedronError`.

>>> square = polygon([[0, 0], [1, 0], [1, 1], [0, 1]])
>>> round(float(signed_distance([square], [[2.0, 0.5], [0.5, 0.5]])[0]), 6)
1.0
>>> try:
...     polygon([[0, 0], [0, 1], [1, 1], [1, 0]])
... except ClockwisePolygonError as e:
...     print(e.field)
obstacle
>>> cube = box([0, 0, 0], [1, 1, 1])
>>> cube.vertices.shape, cube.triangles.shape
((8, 3), (12, 3))
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, List, Sequence, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

import iavoid._native as _native
from iavoid._errors import ScenarioError

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

__all__ = [
    "ClockwisePolygonError",
    "DegeneratePolygonError",
    "DegeneratePolyhedronError",
    "NonConvexPolyhedronError",
    "Obstacle",
    "ObstacleError",
    "Polygon",
    "Polyhedron",
    "SelfIntersectingPolygonError",
    "box",
    "hull",
    "native_obstacles",
    "polygon",
    "polyhedron",
    "signed_distance",
    "wall",
]


class ObstacleError(ScenarioError):
    """An obstacle is invalid; ``.field`` names it (e.g. ``obstacles[2].vertices``)."""


class DegeneratePolygonError(ObstacleError):
    """Too few vertices, coincident consecutive vertices, or no area."""


class ClockwisePolygonError(ObstacleError):
    """A closed polygon listed clockwise (RVO2 wants counter-clockwise)."""


class SelfIntersectingPolygonError(ObstacleError):
    """Two edges of a polygon or wall cross or overlap."""


class DegeneratePolyhedronError(ObstacleError):
    """Fewer than 4 points, points without a volume, or a degenerate face."""


class NonConvexPolyhedronError(ObstacleError):
    """A polyhedron given by faces that is not convex (or not closed)."""


def _frozen(a: Any, dtype: Any = np.float64) -> Any:
    arr = np.array(a, dtype=dtype)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class Polygon:
    """A 2D obstacle: ``vertices`` ``(M, 2)``; ``closed`` is a solid counter-clockwise
    polygon, otherwise an open polyline whose segments are walls."""

    vertices: FloatArray
    closed: bool = True

    @property
    def dim(self) -> int:
        return 2

    def segments(self) -> FloatArray:
        """``(S, 2, 2)`` the edges, each ``[start, end]``."""
        v = self.vertices
        ends = np.roll(v, -1, axis=0) if self.closed else v[1:]
        return np.asarray(np.stack([v[: len(ends)], ends], axis=1))

    def native(self) -> List[FloatArray]:
        """The RVO2 obstacles: the polygon itself, or one 2-vertex obstacle per segment."""
        if self.closed:
            return [np.array(self.vertices)]
        return [np.array(s) for s in self.segments()]


@dataclass(frozen=True)
class Polyhedron:
    """A 3D convex body: hull ``vertices`` ``(V, 3)`` and its boundary ``triangles``
    ``(T, 3)`` (vertex indices, counter-clockwise seen from outside)."""

    vertices: FloatArray
    triangles: IntArray

    @property
    def dim(self) -> int:
        return 3

    def native(self) -> List[FloatArray]:
        """The body as ORCA 3D takes it: its hull's points."""
        return [np.array(self.vertices)]


Obstacle = Union[Polygon, Polyhedron]


def _points(value: Any, dim: int, field: str, source: str, error: type) -> FloatArray:
    try:
        a = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise error(field, f"expected a list of {dim}-D points, got {value!r}", source) from None
    if a.ndim != 2 or a.shape[1] != dim:
        raise error(field, f"expected a list of {dim}-D points, got shape {a.shape}", source)
    bad = np.flatnonzero(~np.isfinite(a).all(axis=1))
    if bad.size:
        raise error(f"{field}[{bad[0]}]", "coordinates must be finite numbers", source)
    return a


def _orient(a: FloatArray, b: FloatArray, c: FloatArray) -> float:
    return float((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))


def _on_segment(a: FloatArray, b: FloatArray, p: FloatArray) -> bool:
    return bool(
        min(a[0], b[0]) <= p[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= p[1] <= max(a[1], b[1])
    )


def _segments_meet(a: FloatArray, b: FloatArray, c: FloatArray, d: FloatArray) -> bool:
    """Closed segments ab and cd share a point (exact orientation tests)."""
    o1, o2, o3, o4 = _orient(a, b, c), _orient(a, b, d), _orient(c, d, a), _orient(c, d, b)
    if o1 * o2 < 0 and o3 * o4 < 0:
        return True
    return (
        (o1 == 0 and _on_segment(a, b, c))
        or (o2 == 0 and _on_segment(a, b, d))
        or (o3 == 0 and _on_segment(c, d, a))
        or (o4 == 0 and _on_segment(c, d, b))
    )


def _check_simple(v: FloatArray, closed: bool, field: str, source: str) -> None:
    m = len(v)
    edges = [(i, (i + 1) % m) for i in range(m if closed else m - 1)]
    for a, b in edges:
        if np.array_equal(v[a], v[b]):
            raise DegeneratePolygonError(
                f"{field}[{b}]", f"coincides with vertex {a} (a zero-length edge)", source
            )
    n = len(edges)
    for i in range(n):
        a, b = v[edges[i][0]], v[edges[i][1]]
        for j in range(i + 1, n):
            c, d = v[edges[j][0]], v[edges[j][1]]
            adjacent = j == i + 1 or (closed and i == 0 and j == n - 1)
            if adjacent:
                # Sharing one end: they only intersect if they fold back onto each other.
                shared, other_i, other_j = (b, a, d) if j == i + 1 else (a, b, c)
                if _orient(other_i, shared, other_j) == 0 and (
                    np.dot(other_i - shared, other_j - shared) > 0
                ):
                    raise SelfIntersectingPolygonError(
                        field, f"edges {i} and {j} fold back onto each other", source
                    )
                continue
            if _segments_meet(a, b, c, d):
                raise SelfIntersectingPolygonError(field, f"edges {i} and {j} intersect", source)


def polygon(vertices: ArrayLike, *, field: str = "obstacle", source: str = "") -> Polygon:
    """A solid polygon, vertices ``(M >= 3, 2)`` counter-clockwise (RVO2's convention).

    Raises :class:`DegeneratePolygonError`, :class:`SelfIntersectingPolygonError` or
    :class:`ClockwisePolygonError` naming ``field``.
    """
    v = _points(vertices, 2, field, source, DegeneratePolygonError)
    if len(v) < 3:
        raise DegeneratePolygonError(
            field,
            f"a polygon needs at least 3 vertices, got {len(v)} (a wall: type 'wall')",
            source,
        )
    _check_simple(v, True, field, source)
    x, y = v[:, 0], v[:, 1]
    area2 = float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    if area2 == 0.0:
        raise DegeneratePolygonError(field, "the polygon has no area", source)
    if area2 < 0.0:
        raise ClockwisePolygonError(
            field,
            "vertices are clockwise; list them counter-clockwise (RVO2's convention)",
            source,
        )
    return Polygon(_frozen(v), True)


def wall(vertices: ArrayLike, *, field: str = "obstacle", source: str = "") -> Polygon:
    """An open polyline ``(M >= 2, 2)``: each segment is a wall solid from both sides.

    Raises :class:`DegeneratePolygonError` or :class:`SelfIntersectingPolygonError`.
    """
    v = _points(vertices, 2, field, source, DegeneratePolygonError)
    if len(v) < 2:
        raise DegeneratePolygonError(
            field, f"a wall needs at least 2 vertices, got {len(v)}", source
        )
    _check_simple(v, False, field, source)
    return Polygon(_frozen(v), False)


def hull(points: ArrayLike, *, field: str = "obstacle", source: str = "") -> Polyhedron:
    """The convex hull of ``(M, 3)`` points (4 to 64 of them, with a volume).

    Raises :class:`DegeneratePolyhedronError` naming ``field``.
    """
    p = _points(points, 3, field, source, DegeneratePolyhedronError)
    try:
        v, t = _native.convex_hull(p)
    except _native.InvalidArgumentError as e:
        raise DegeneratePolyhedronError(field, str(e).split(": ", 1)[-1], source) from None
    return Polyhedron(_frozen(v), _frozen(t, np.int64))


def box(lo: ArrayLike, hi: ArrayLike, *, field: str = "obstacle", source: str = "") -> Polyhedron:
    """The axis-aligned box ``[lo, hi]`` (``lo < hi`` on every axis)."""
    a = _points([lo], 3, f"{field}.min", source, DegeneratePolyhedronError)[0]
    b = _points([hi], 3, f"{field}.max", source, DegeneratePolyhedronError)[0]
    if not np.all(a < b):
        raise DegeneratePolyhedronError(
            field, f"a box needs min < max on every axis, got {a.tolist()} and {b.tolist()}", source
        )
    corners = np.array([[(a, b)[(c >> k) & 1][k] for k in range(3)] for c in range(8)])
    return hull(corners, field=field, source=source)


def polyhedron(
    vertices: ArrayLike,
    faces: Sequence[Sequence[int]],
    *,
    field: str = "obstacle",
    source: str = "",
) -> Polyhedron:
    """A convex polyhedron from vertices ``(V, 3)`` and faces (vertex index lists,
    counter-clockwise seen from outside).

    Checked, never repaired: every face planar, every vertex used, every edge shared
    by exactly two faces in opposite directions (closed), and every vertex on the
    inner side of every face's plane (convex); otherwise
    :class:`NonConvexPolyhedronError` or :class:`DegeneratePolyhedronError`.
    """
    v = _points(vertices, 3, f"{field}.vertices", source, DegeneratePolyhedronError)
    if not isinstance(faces, (list, tuple)) or len(faces) < 4:
        raise DegeneratePolyhedronError(
            f"{field}.faces", f"expected a list of at least 4 faces, got {faces!r}", source
        )
    scale = float(np.abs(v).max()) if v.size else 0.0
    tol = 1e-9 * max(scale, 1.0)
    edges: dict[Tuple[int, int], int] = {}
    for f, face in enumerate(faces):
        path = f"{field}.faces[{f}]"
        if (
            not isinstance(face, (list, tuple))
            or len(face) < 3
            or not all(isinstance(i, int) and not isinstance(i, bool) for i in face)
            or not all(0 <= i < len(v) for i in face)
            or len(set(face)) != len(face)
        ):
            raise DegeneratePolyhedronError(
                path,
                f"expected >= 3 distinct vertex indices in [0, {len(v)}), got {face!r}",
                source,
            )
        pts = v[list(face)]
        normal = np.zeros(3)
        for k in range(len(face)):  # Newell's normal: robust for any planar polygon
            a, b = pts[k], pts[(k + 1) % len(face)]
            normal += np.cross(a, b)
        length = float(np.linalg.norm(normal))
        if not length > tol * tol:
            raise DegeneratePolyhedronError(path, "the face has no area", source)
        normal /= length
        offsets = pts @ normal
        d = float(offsets.mean())
        if np.abs(offsets - d).max() > tol:
            raise NonConvexPolyhedronError(path, "the face is not planar", source)
        outside = np.flatnonzero(v @ normal - d > tol)
        if outside.size:
            raise NonConvexPolyhedronError(
                path,
                f"vertex {int(outside[0])} lies outside this face's plane: the polyhedron is "
                "not convex (or the face is listed clockwise)",
                source,
            )
        for k in range(len(face)):
            e = (face[k], face[(k + 1) % len(face)])
            if e in edges:
                raise NonConvexPolyhedronError(
                    path, f"edge {e} appears twice in one direction: not a closed surface", source
                )
            edges[e] = f
    for a, b in edges:
        if (b, a) not in edges:
            raise NonConvexPolyhedronError(
                f"{field}.faces", f"edge ({a}, {b}) has no opposite face: not closed", source
            )
    unused = sorted(set(range(len(v))) - {i for face in faces for i in face})
    if unused:
        raise DegeneratePolyhedronError(
            f"{field}.vertices[{unused[0]}]", "the vertex is on no face", source
        )
    body = hull(v, field=field, source=source)
    if len(body.vertices) != len(v):
        raise NonConvexPolyhedronError(
            f"{field}.vertices", "some vertices are not corners of the convex body", source
        )
    return body


def native_obstacles(obstacles: Sequence[Obstacle]) -> List[FloatArray]:
    """The obstacles as the native solvers take them (``obstacles=`` of ``iavoid.avoid``)."""
    out: List[FloatArray] = []
    for o in obstacles:
        out.extend(o.native())
    return out


def _distance_2d(obstacles: Sequence[Polygon], p: FloatArray) -> FloatArray:
    best = np.full(len(p), np.inf)
    for o in obstacles:
        seg = o.segments()
        a, b = seg[:, 0], seg[:, 1]  # (S, 2)
        ab = b - a
        ap = p[:, None, :] - a[None]  # (P, S, 2)
        t = np.clip(np.einsum("psk,sk->ps", ap, ab) / np.einsum("sk,sk->s", ab, ab), 0.0, 1.0)
        near = a[None] + t[..., None] * ab[None]
        d = np.sqrt(((p[:, None, :] - near) ** 2).sum(-1)).min(axis=1)
        if o.closed:
            # Crossing-number test: inside a solid polygon counts as negative distance.
            y0, y1 = a[None, :, 1], b[None, :, 1]
            py = p[:, None, 1]
            crosses = (y0 > py) != (y1 > py)
            with np.errstate(divide="ignore", invalid="ignore"):
                x_at = a[None, :, 0] + (py - y0) * (b[None, :, 0] - a[None, :, 0]) / (y1 - y0)
            inside = (crosses & (p[:, None, 0] < x_at)).sum(axis=1) % 2 == 1
            d = np.where(inside, -d, d)
        best = np.minimum(best, d)
    return best


def signed_distance(obstacles: Sequence[Obstacle], positions: ArrayLike) -> FloatArray:
    """Distance from each point ``(..., D)`` to the nearest obstacle, negative inside
    a solid one (``inf`` with none); shape ``(...)``."""
    p = np.asarray(positions, dtype=np.float64)
    shape = p.shape[:-1]
    flat = p.reshape(-1, p.shape[-1])
    if not obstacles:
        return np.full(shape, np.inf)
    dims = {o.dim for o in obstacles}
    if dims != {flat.shape[1]}:
        raise ValueError(f"positions are {flat.shape[1]}-D, obstacles {sorted(dims)}-D")
    if flat.shape[1] == 2:
        out = _distance_2d([o for o in obstacles if isinstance(o, Polygon)], flat)
    else:
        out = np.asarray(_native.obstacle_distance(flat, native_obstacles(obstacles)))
    return np.asarray(out.reshape(shape))


def from_table(table: Any, dim: int, field: str, source: str) -> Obstacle:
    """One ``[[obstacles]]`` table of a scenario file (see ``iavoid.scenarios``)."""
    if not isinstance(table, dict):
        raise ObstacleError(field, "must be a table with a 'type'", source)
    kinds = {"polygon": 2, "wall": 2, "box": 3, "hull": 3, "polyhedron": 3}
    keys = {
        "polygon": {"vertices"},
        "wall": {"vertices"},
        "box": {"min", "max"},
        "hull": {"points"},
        "polyhedron": {"vertices", "faces"},
    }
    kind = table.get("type")
    if kind not in kinds:
        raise ObstacleError(
            f"{field}.type", f"must be one of {', '.join(kinds)}, got {kind!r}", source
        )
    if kinds[kind] != dim:
        raise ObstacleError(
            f"{field}.type",
            f"a {kind!r} is a {kinds[kind]}D obstacle; this scenario is {dim}D",
            source,
        )
    present = set(table) - {"type"}
    if present != keys[kind]:
        extra = sorted(present - keys[kind])
        what = f"unknown field {extra[0]!r}" if extra else "missing"
        raise ObstacleError(
            f"{field}", f"{what}: a {kind!r} takes {', '.join(sorted(keys[kind]))}", source
        )
    if kind == "polygon":
        return polygon(table["vertices"], field=f"{field}.vertices", source=source)
    if kind == "wall":
        return wall(table["vertices"], field=f"{field}.vertices", source=source)
    if kind == "box":
        return box(table["min"], table["max"], field=field, source=source)
    if kind == "hull":
        return hull(table["points"], field=f"{field}.points", source=source)
    return polyhedron(table["vertices"], table["faces"], field=field, source=source)
