"""Figures of runs among static obstacles: the obstacles and every agent's path.

2D scenarios are drawn from above (the solid polygons filled, walls as lines); 3D ones
in two views, from above (x-y) and along the x axis (y-z, where a window in a wall
x = const shows as the opening the paths go through), each body as the outline of its
vertices' projection. Needs matplotlib (``pip install 'iavoid[sim]'``).

>>> import iavoid
>>> from iavoid.obstacle_plots import obstacle_figure
>>> r = iavoid.run("doorway", "orca", "ideal", seed=0, runs=1, steps=20)
>>> fig = obstacle_figure(r)
>>> len(fig.axes)
1
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any, List, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

from iavoid.obstacles import Obstacle, Polygon, Polyhedron
from iavoid.simulate import Result

FloatArray = NDArray[np.float64]

__all__ = ["obstacle_figure"]


def _hull2(points: FloatArray) -> FloatArray:
    """The convex hull of 2D points, counter-clockwise (Andrew's monotone chain)."""
    pts = sorted({(float(x), float(y)) for x, y in points})
    if len(pts) < 3:
        return np.array(pts)

    def cross(o: Tuple[float, float], a: Tuple[float, float], b: Tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: List[Tuple[float, float]] = []
    upper: List[Tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def _draw_obstacles(ax: Any, obstacles: Sequence[Obstacle], axes: Tuple[int, int]) -> None:
    patches = importlib.import_module("matplotlib.patches")
    for o in obstacles:
        if isinstance(o, Polygon):
            v = np.asarray(o.vertices)
            if o.closed:
                ax.add_patch(patches.Polygon(v, closed=True, color="0.45", alpha=0.8, lw=0))
            else:
                ax.plot(v[:, 0], v[:, 1], color="0.3", lw=3)
        elif isinstance(o, Polyhedron):
            shape = _hull2(np.asarray(o.vertices)[:, list(axes)])
            ax.add_patch(patches.Polygon(shape, closed=True, color="0.45", alpha=0.35, lw=0.8))


def obstacle_figure(
    result: Result,
    run: int = 0,
    path: Optional[Union[str, Path]] = None,
    title: Optional[str] = None,
) -> Any:
    """A matplotlib ``Figure`` of run ``run`` of ``result`` (recorded with
    ``record=True``) with its scenario's obstacles; saved to ``path`` when given."""
    if result.trajectories is None:
        raise ValueError("obstacle_figure needs a Result recorded with record=True")
    if not 0 <= run < result.trajectories.shape[0]:
        raise ValueError(f"run must be in [0, {result.trajectories.shape[0]}), got {run}")
    try:
        figure = importlib.import_module("matplotlib.figure")
    except ImportError:  # pragma: no cover - depends on the environment
        raise ImportError("obstacle_figure needs matplotlib: pip install 'iavoid[sim]'") from None
    traj = result.trajectories[run]
    sc = result.scenario
    dim = traj.shape[-1]
    views: List[Tuple[int, int]] = [(0, 1)] if dim == 2 else [(0, 1), (1, 2)]
    names = "xyz"
    fig = figure.Figure(figsize=(6.0 * len(views), 5.0), layout="constrained")
    m = result.metrics
    contacts = int(m["obstacle_contacts"][run]) if "obstacle_contacts" in m else 0
    heading = title or (
        f"{sc.name}, {result.method}, {result.sensing_name} sensing: "
        f"{int(m['agents_done'][run])}/{sc.n_agents} arrived, "
        f"{contacts} touched an obstacle"
    )
    for k, (a, b) in enumerate(views):
        ax = fig.add_subplot(1, len(views), k + 1)
        _draw_obstacles(ax, sc.obstacles, (a, b))
        for i in range(traj.shape[1]):
            ax.plot(traj[:, i, a], traj[:, i, b], color=f"C{i % 10}", lw=1.1)
            ax.plot(traj[0, i, a], traj[0, i, b], color=f"C{i % 10}", marker="o", ms=4)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(f"{names[a]} (m)")
        ax.set_ylabel(f"{names[b]} (m)")
    fig.suptitle(heading, fontsize="medium")
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig
