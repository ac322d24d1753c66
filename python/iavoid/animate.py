"""Animations of simulated runs and environment frames (matplotlib, imported
only when drawing).

:func:`animate` writes one run of a recorded :class:`~iavoid.simulate.Result`
as a GIF (Pillow, which matplotlib ships with) or, with ffmpeg (on the PATH,
or the one the ``imageio-ffmpeg`` package ships), an MP4: agent discs,
headings, trails, waypoints and, optionally, each agent's sensing box of its
neighbours (``boxes``). :func:`draw_frame` draws one frame on an axes;
:func:`render_rgb` returns one as an RGB array (the environments'
``render()``). 3D runs are drawn in plan view (x, y).

>>> import iavoid
>>> r = iavoid.run("direct2d", "orca", sensing="ideal", steps=5)
>>> frame = render_rgb(r.trajectories[0, -1], r.scenario.radius, r.waypoints[0, :, -1])
>>> frame.shape[2], frame.dtype.name
(3, 'uint8')
"""

from __future__ import annotations

import importlib
import shutil
from pathlib import Path
from typing import Any, Optional, Sequence, Union

import numpy as np

from iavoid import sensors
from iavoid._native import InvalidArgumentError
from iavoid.solvers import neighbors

__all__ = ["animate", "draw_frame", "render_rgb"]


def _invalid(argument: str, message: str) -> Exception:
    e = InvalidArgumentError(f"{argument}: {message}")
    e.argument = argument
    return e


def _ffmpeg() -> Optional[str]:
    """An ffmpeg executable: the PATH's, else imageio-ffmpeg's, else None."""
    found = shutil.which("ffmpeg")
    if found is None:
        try:
            found = str(importlib.import_module("imageio_ffmpeg").get_ffmpeg_exe())
        except (ImportError, RuntimeError):
            return None
    return found


def _figure_module() -> Any:
    try:
        return importlib.import_module("matplotlib.figure")
    except ImportError:  # pragma: no cover - depends on the environment
        raise ImportError("animations need matplotlib: pip install 'iavoid[sim]'") from None


def draw_frame(
    ax: Any,
    positions: np.ndarray,
    radius: Any,
    goals: Optional[np.ndarray] = None,
    *,
    velocities: Optional[np.ndarray] = None,
    trails: Optional[np.ndarray] = None,
    boxes: Optional[np.ndarray] = None,
    extent: Optional[Sequence[float]] = None,
    title: str = "",
) -> None:
    """Draw one moment on ``ax``: discs at ``positions`` (N, D), headings
    along ``velocities`` (N, D), ``trails`` (T, N, D), ``goals`` (N, D) as
    triangles, ``boxes`` (N, K, D, 2) relative-position boxes around each
    agent (absent slots all zero), within ``extent`` (x0, x1, y0, y1)."""
    patches = importlib.import_module("matplotlib.patches")
    n = len(positions)
    r = np.broadcast_to(np.asarray(radius, dtype=np.float64), (n,))
    colours = [f"C{i % 10}" for i in range(n)]
    ax.clear()
    ax.set_aspect("equal")
    if extent is not None:
        ax.set_xlim(extent[0], extent[1])
        ax.set_ylim(extent[2], extent[3])
    if trails is not None:
        for i in range(n):
            ax.plot(trails[:, i, 0], trails[:, i, 1], color=colours[i], lw=0.8, alpha=0.6)
    for i in range(n):
        x, y = positions[i, 0], positions[i, 1]
        ax.add_patch(patches.Circle((x, y), r[i], color=colours[i], alpha=0.5))
        if velocities is not None and np.any(velocities[i, :2]):
            v = velocities[i, :2]
            u = v / np.linalg.norm(v) * 2.0 * r[i]
            ax.plot([x, x + u[0]], [y, y + u[1]], color="k", lw=1.0)
        if boxes is not None:
            for box in boxes[i]:
                if not np.any(box):
                    continue
                (x0, x1), (y0, y1) = box[0], box[1]
                ax.add_patch(
                    patches.Rectangle(
                        (x + x0, y + y0),
                        x1 - x0,
                        y1 - y0,
                        fill=False,
                        edgecolor=colours[i],
                        lw=0.6,
                        ls="--",
                    )  # fmt: skip
                )
    if goals is not None:
        ax.scatter(goals[:, 0], goals[:, 1], marker="^", c=colours, s=30)
    if title:
        ax.set_title(title)


def render_rgb(
    positions: np.ndarray,
    radius: Any,
    goals: Optional[np.ndarray] = None,
    *,
    size: int = 400,
    **kw: Any,
) -> np.ndarray:
    """One frame of :func:`draw_frame` as a ``(size, size, 3)`` uint8 array."""
    figure = _figure_module()
    backend = importlib.import_module("matplotlib.backends.backend_agg")
    fig = figure.Figure(figsize=(size / 100.0, size / 100.0), dpi=100)
    canvas = backend.FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    if kw.get("extent") is None:
        pts = positions[:, :2] if goals is None else np.vstack([positions[:, :2], goals[:, :2]])
        pad = 2.0 * float(np.max(radius))
        kw["extent"] = (pts[:, 0].min() - pad, pts[:, 0].max() + pad,
                        pts[:, 1].min() - pad, pts[:, 1].max() + pad)  # fmt: skip
    draw_frame(ax, positions, radius, goals, **kw)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def animate(
    result: Any,
    path: Union[str, Path],
    run: int = 0,
    *,
    fps: int = 20,
    every: int = 1,
    trail: int = 40,
    boxes: bool = False,
    sensing_seed: int = 0,
) -> Path:
    """Write run ``run`` of a recorded ``result`` to ``path`` (``.gif``, or
    ``.mp4`` with ffmpeg); every ``every``-th step, ``trail`` steps of trail.
    ``boxes``: also each agent's sensing boxes of its neighbours, drawn again
    from the run's sensing model with noise seeded by ``sensing_seed`` (the
    run's own noise is not recorded). Returns the path written."""
    if result.trajectories is None:
        raise _invalid("result", "animate needs a Result recorded with record=True")
    if not 0 <= run < result.runs:
        raise _invalid("run", f"must be in [0, {result.runs}), got {run}")
    if every < 1:
        raise _invalid("every", f"must be >= 1, got {every}")
    if fps < 1:
        raise _invalid("fps", f"must be >= 1, got {fps}")
    path = Path(path)
    suffix = path.suffix.lower()
    matplotlib = importlib.import_module("matplotlib")
    animation = importlib.import_module("matplotlib.animation")
    settings: dict[str, Any] = {}
    if suffix == ".gif":
        writer = animation.PillowWriter(fps=fps)
    elif suffix == ".mp4":
        ffmpeg = _ffmpeg()
        if ffmpeg is None:
            raise _invalid(
                "path", "an .mp4 needs ffmpeg (on the PATH or pip install imageio-ffmpeg)"
            )
        settings["animation.ffmpeg_path"] = ffmpeg
        writer = animation.FFMpegWriter(fps=fps)
    else:
        raise _invalid("path", f"must end in .gif or .mp4, got {path.name!r}")
    figure = _figure_module()
    traj = result.trajectories[run]  # (T + 1, N, D)
    vel = result.velocities[run] if result.velocities is not None else None
    sc = result.scenario
    goals = result.waypoints[run][np.arange(sc.n_agents), np.asarray(sc.waypoint_counts) - 1]
    pts = np.vstack([traj.reshape(-1, traj.shape[-1])[:, :2], goals[:, :2]])
    pad = 2.0 * float(np.max(sc.radius))
    extent = (pts[:, 0].min() - pad, pts[:, 0].max() + pad,
              pts[:, 1].min() - pad, pts[:, 1].max() + pad)  # fmt: skip
    box_frames = _sensing_boxes(result, traj, vel, sensing_seed) if boxes else None
    fig = figure.Figure(figsize=(6.0, 6.0), dpi=80)
    ax = fig.add_subplot(1, 1, 1)
    frames = range(0, traj.shape[0], every)
    with matplotlib.rc_context(settings), writer.saving(fig, str(path), dpi=80):
        for t in frames:
            draw_frame(
                ax, traj[t, :, :2], sc.radius, goals[:, :2],
                velocities=None if vel is None else vel[t, :, :2],
                trails=traj[max(0, t - trail) : t + 1, :, :2],
                boxes=None if box_frames is None else box_frames[t],
                extent=extent,
                title=f"{sc.name} / {result.method}  t = {t * result.dt:.2f} s",
            )  # fmt: skip
            writer.grab_frame()
    return path


def _sensing_boxes(
    result: Any, traj: np.ndarray, vel: Optional[np.ndarray], seed: int
) -> np.ndarray:
    """(T + 1, N, K, 2, 2) plan-view relative-position boxes from the run's sensing model."""
    sc = result.scenario
    k = min(sc.max_neighbors, sc.n_agents - 1)
    dim = traj.shape[-1]
    rng = np.random.default_rng(seed)
    v = np.zeros_like(traj) if vel is None else vel
    idx = neighbors(traj, sc.neighbor_dist, k)  # the T axis as a batch of worlds
    noise = rng.standard_normal((traj.shape[0], sc.n_agents, sensors.noise_size(dim, k)))
    ob = sensors.observe(
        result.sensing, traj, v, np.broadcast_to(sc.radius, traj.shape[:2]), idx, noise,
        dt=result.dt, max_speed=np.broadcast_to(sc.max_speed, traj.shape[:2]),
    )  # fmt: skip
    return np.asarray(ob.rel_position[..., :2, :])
