"""Figures of simulated runs (matplotlib, imported only when a figure is drawn).

:func:`trajectory_figure` draws one run of a :class:`~iavoid.simulate.Result`: the
paths (2D plan view, or a 3D view), start markers (circles) and waypoints
(triangles) as the thesis's figures do, every agent's disc at the moment of closest
approach, and a second panel with the separations over time and the collision line
``r_i + r_j - iota``. :func:`comparison_figure` sets several methods' (or sensing
conditions') runs side by side: collisions per run and the closest approach.

The reproduction report's figures (:mod:`iavoid.report`) are here too:
:func:`collision_histograms` and :func:`separation_distributions` of a reproduced
table, and :func:`scalability_figure` of the sweeps.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from iavoid.reproduce import (
    COLLISION_DISTANCE,
    THESIS_CURVE_TEXT,
    Sweep,
    TableResult,
    row_frame,
    row_name,
)
from iavoid.simulate import Result


def _matplotlib(module: str = "figure") -> Any:
    """``matplotlib.<module>``, or an ImportError naming the extra to install."""
    try:
        return importlib.import_module(f"matplotlib.{module}")
    except ImportError:  # pragma: no cover - depends on the environment
        raise ImportError("plots need matplotlib: pip install 'iavoid[sim]'") from None


def trajectory_figure(
    result: Result,
    run: int = 0,
    path: Optional[Union[str, Path]] = None,
    title: Optional[str] = None,
) -> Any:
    """A matplotlib ``Figure`` of run ``run``; saved to ``path`` when given.

    Needs a result recorded with ``record=True``.
    """
    if result.trajectories is None or result.separation is None:
        raise ValueError("trajectory_figure needs a Result recorded with record=True")
    if not 0 <= run < result.runs:
        raise ValueError(f"run must be in [0, {result.runs}), got {run}")
    figure = _matplotlib()
    traj = result.trajectories[run]  # (T + 1, N, D)
    steps, n, dim = traj.shape
    sc = result.scenario
    radius = np.asarray(sc.radius)
    times = result.times
    fig = figure.Figure(figsize=(12.0, 5.5), layout="constrained")
    if dim == 3:
        ax = fig.add_subplot(1, 2, 1, projection="3d")
    else:
        ax = fig.add_subplot(1, 2, 1)
    colours = [f"C{i % 10}" for i in range(n)]
    wps = result.waypoints[run]
    counts = np.asarray(sc.waypoint_counts)

    # Closest approach: the step and pair of the smallest separation.
    diff = traj[:, :, None, :] - traj[:, None, :, :]
    dist = np.sqrt(np.sum(diff * diff, axis=-1))
    dist[:, np.arange(n), np.arange(n)] = np.inf
    t_min = int(np.argmin(dist.min(axis=(1, 2)))) if n > 1 else 0
    i_min, j_min = np.unravel_index(int(np.argmin(dist[t_min])), (n, n)) if n > 1 else (0, 0)

    for i in range(n):
        p = traj[:, i]
        w = wps[i, : counts[i]]
        if dim == 3:
            ax.plot(p[:, 0], p[:, 1], p[:, 2], color=colours[i], lw=1.2)
            ax.scatter(*p[0], color=colours[i], marker="o", s=30)
            ax.scatter(w[:, 0], w[:, 1], w[:, 2], color=colours[i], marker="^", s=40)
            ax.scatter(*traj[t_min, i], color=colours[i], s=60, alpha=0.5)
        else:
            ax.plot(p[:, 0], p[:, 1], color=colours[i], lw=1.2, label=sc.agent_names[i])
            ax.plot(*p[0], color=colours[i], marker="o", ms=6, ls="none")
            ax.plot(w[:, 0], w[:, 1], color=colours[i], marker="^", ms=7, ls="none")
            patches = importlib.import_module("matplotlib.patches")
            disc = patches.Circle(
                tuple(traj[t_min, i]), radius[i], color=colours[i], alpha=0.35, lw=0
            )
            ax.add_patch(disc)
    if dim == 2:
        ax.set_aspect("equal", adjustable="datalim")
        if n <= 12:
            ax.legend(fontsize="small", loc="best")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    else:
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_zlabel("z (m)")
        # Equal scales on the three axes, so climbs and turns look as they are.
        pts = np.concatenate([traj.reshape(-1, 3), wps.reshape(-1, 3)])
        centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
        half = 0.5 * float(np.max(pts.max(axis=0) - pts.min(axis=0))) + 1.0
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_zlim(centre[2] - half, centre[2] + half)
        ax.set_box_aspect((1.0, 1.0, 1.0))
    m = result.metrics
    ax.set_title(
        title
        or (
            f"{sc.name}, {result.method}, {result.sensing_name} sensing, seed {result.seeds[run]}"
            f"\ncollisions {m['collisions'][run]:g}, waypoints {m['waypoints'][run]:g}, "
            f"closest {m['min_separation'][run]:.2f} m at t = {times[t_min]:.2f} s"
        ),
        fontsize="medium",
    )

    ax2 = fig.add_subplot(1, 2, 2)
    if n > 1:
        iu, ju = np.triu_indices(n, 1)
        pair_sep = dist[:, iu, ju]  # (T + 1, P)
        if pair_sep.shape[1] <= 45:
            for k in range(pair_sep.shape[1]):
                ax2.plot(times, pair_sep[:, k], color="0.7", lw=0.7)
        ax2.plot(times, result.separation[run], color="k", lw=1.6, label="closest pair")
        threshold = float(np.min(radius[iu] + radius[ju])) - sc.tolerance
        ax2.axhline(
            threshold, color="r", ls="--", label=f"collision: r_i + r_j - iota = {threshold:g} m"
        )
        ax2.plot(
            times[t_min],
            dist[t_min, i_min, j_min],
            "o",
            color="r",
            ms=5,
            label=f"agents {i_min + 1} and {j_min + 1}",
        )
        ax2.set_ylim(bottom=0.0)
    ax2.set_xlabel("time (s)")
    ax2.set_ylabel("separation (m)")
    ax2.set_title("separation between agents (centre to centre)", fontsize="medium")
    ax2.legend(fontsize="small", loc="upper right")
    if path is not None:
        fig.savefig(str(path), dpi=110)
    return fig


def comparison_figure(
    results: Mapping[str, Result],
    path: Optional[Union[str, Path]] = None,
    title: Optional[str] = None,
) -> Any:
    """Runs of several configurations side by side, one labelled :class:`Result` each.

    Left: the mean number of agents in a collision per run, with the spread over runs
    (one standard error). Right: each run's minimum separation (centre to centre) as a
    dot, the mean as a bar, and the collision line ``r_i + r_j - iota`` of the first
    result's scenario. Saved to ``path`` when given.

    >>> import iavoid
    >>> from iavoid.plots import comparison_figure
    >>> results = {m: iavoid.run("direct2d", m, seed=0, runs=2) for m in ("orca", "ia")}
    >>> fig = comparison_figure(results)
    >>> [ax.get_ylabel() for ax in fig.axes]
    ['agents in a collision per run', 'minimum separation (m)']
    """
    if not results:
        raise ValueError("comparison_figure needs at least one result")
    figure = _matplotlib()
    labels = list(results)
    fig = figure.Figure(figsize=(10.0, 4.0), layout="constrained")
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    x = np.arange(len(labels))
    for k, label in enumerate(labels):
        r = results[label]
        hits = r.metrics["collisions"]
        sep = r.metrics["min_separation"]
        err = float(np.std(hits) / np.sqrt(hits.size)) if hits.size > 1 else 0.0
        ax1.bar(k, float(np.mean(hits)), yerr=err, color=f"C{k % 10}", capsize=3)
        ax2.bar(k, float(np.mean(sep)), color=f"C{k % 10}", alpha=0.35)
        jitter = np.linspace(-0.25, 0.25, sep.size) if sep.size > 1 else np.zeros(1)
        ax2.plot(k + jitter, sep, "o", color=f"C{k % 10}", ms=3)
    sc = next(iter(results.values())).scenario
    radius = np.asarray(sc.radius)
    line = float(2.0 * np.min(radius)) - sc.tolerance
    ax2.axhline(line, color="r", ls="--", lw=1.0, label=f"collision line {line:g} m")
    ax2.legend(fontsize="small", loc="upper right")
    for ax in (ax1, ax2):
        ax.set_xticks(x, labels, rotation=30 if len(labels) > 4 else 0)
    ax1.set_ylabel("agents in a collision per run")
    ax2.set_ylabel("minimum separation (m)")
    ax2.set_ylim(bottom=0.0)
    if title:
        fig.suptitle(title, fontsize="medium")
    if path is not None:
        fig.savefig(str(path), dpi=110)
    return fig


# --- the reproduction report's figures ------------------------------------------------


def collision_histograms(res: TableResult, path: Union[str, Path]) -> None:
    """A reproduced table's share of runs with k collisions, one line per thesis row (legend:
    the thesis's mean and ours), saved to ``path``."""
    figure = _matplotlib()
    rows = res.table.rows
    fig = figure.Figure(figsize=(7.5, 4.2))
    fig.subplots_adjust(left=0.09, right=0.62, bottom=0.12, top=0.9)
    ax = fig.add_subplot(1, 1, 1)
    for i, row in enumerate(rows):
        v = row_frame(res.frame, row)["collisions"].to_numpy()
        v = v[~np.isnan(v)].astype(np.int64)
        if not v.size:
            continue
        share = np.bincount(v) / v.size
        style = "-" if row.condition == "B" else ":"
        ax.plot(
            np.arange(share.size),
            share,
            style,
            marker="o",
            ms=4,
            color=f"C{i % 10}",
            label=f"{row_name(res.table, row)}: thesis {row.values.get('collisions', np.nan):.3g}"
            f", ours {v.mean():.3g}",
        )
    ax.xaxis.set_major_locator(_matplotlib("ticker").MaxNLocator(integer=True))
    ax.set_xlabel("collisions per run (agents that collided)")
    ax.set_ylabel("share of runs")
    ax.set_title(f"Table {res.table.number}: collisions per run (legend: means)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    fig.savefig(path, dpi=100)


def separation_distributions(res: TableResult, path: Union[str, Path]) -> None:
    """A reproduced table's minimum separation per run, one violin per thesis row with the
    thesis's mean and ours, and the collision distance; saved to ``path``."""
    figure = _matplotlib()
    rows = res.table.rows
    fig = figure.Figure(figsize=(max(5.0, 1.2 * len(rows) + 2), 3.8))
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.2, top=0.9)
    ax = fig.add_subplot(1, 1, 1)
    data = [row_frame(res.frame, r)["min_separation"].dropna().to_numpy() for r in rows]
    positions = np.arange(1, len(rows) + 1)
    keep = [i for i, d in enumerate(data) if d.size]
    if keep:
        ax.violinplot([data[i] for i in keep], positions=positions[keep], showmedians=True)
    ax.scatter(
        positions,
        [r.values.get("min_separation", np.nan) for r in rows],
        color="C3",
        marker="D",
        zorder=3,
        label="thesis mean",
    )
    ax.scatter(
        positions,
        [float(np.mean(d)) if d.size else np.nan for d in data],
        color="k",
        marker="_",
        s=200,
        zorder=3,
        label="our mean",
    )
    ax.axhline(COLLISION_DISTANCE, color="grey", ls="--", lw=1, label="collision (r_i + r_j)")
    ax.set_xticks(positions)
    ax.set_xticklabels([row_name(res.table, r) for r in rows], rotation=20, fontsize=8)
    ax.set_ylabel("minimum separation per run (m)")
    ax.set_title(f"Table {res.table.number}: minimum separation")
    ax.legend(fontsize=7)
    fig.savefig(path, dpi=110)


def scalability_figure(
    sweep_frames: Sequence[Tuple[Sweep, Any, float]],
    path: Union[str, Path],
    thesis: Mapping[Tuple[str, str, int, int], List[Tuple[float, str]]],
) -> None:
    """Mean collisions against agent count, one panel per thesis figure, with the thesis's
    points (``thesis``: :func:`iavoid.reproduce.thesis_curve_points`) and the ranges its
    text calls effective; saved to ``path``."""
    figure = _matplotlib()

    def panels(sw: Sweep) -> List[str]:
        if sw.figure == "6.8":
            return [f"6.8 {'A' if sw.sensing == 'ideal' else 'B'}"]
        if sw.method == "ia" and sw.dim == 2:
            return [sw.figure, "7.13"]  # Fig. 7.13 compares 2D and 3D IA
        return [sw.figure]

    groups = list(dict.fromkeys(g for sw, _, _ in sweep_frames for g in panels(sw)))
    fig = figure.Figure(figsize=(5.0 * len(groups), 4.0), layout="constrained")
    axes = fig.subplots(1, len(groups), squeeze=False)[0]
    for ax, g in zip(axes, groups):
        for i, (sw, frame, _) in enumerate(x for x in sweep_frames if g in panels(x[0])):
            means = frame.groupby("agents")["collisions"].mean()
            style = "-" if sw.sensing == "ideal" else "--"
            colour = f"C{i % 4}" if g.startswith("6.8") else ("C2" if sw.dim == 2 else "C0")
            if sw.default_ia:
                style, colour = (
                    ("-." if sw.sensing == "ideal" else ":"),
                    ("C4" if sw.dim == 2 else "C5"),
                )
            ax.plot(
                means.index,
                means.to_numpy(),
                style,
                marker="o",
                color=colour,
                label=f"ours: {sw.name}",
            )
            for n in [] if sw.default_ia else sw.counts:
                for value, source in thesis.get((sw.method, sw.sensing, sw.dim, n), []):
                    marker = "*" if source != "Table 6.8" else "P"
                    ax.plot([n], [value], marker=marker, ms=11, color=colour, ls="none")
            for dim, upto, _ in THESIS_CURVE_TEXT:
                if sw.method == "ia" and sw.dim == dim and not sw.default_ia:
                    ax.plot([2, upto], [0, 0], ":", lw=3, color=colour, alpha=0.6)
        ax.set_xlabel("agents")
        ax.set_ylabel("mean collisions per run")
        ax.set_title(f"as thesis Fig. {g}", fontsize=9)
        ax.text(
            0.01,
            0.99,
            "thesis: * Tables 6.2/6.4/7.6, P Table 6.8; dotted: its text's 'effective' range",
            transform=ax.transAxes,
            fontsize=6,
            va="top",
        )
        ax.legend(fontsize=7)
    fig.savefig(path, dpi=110)
