"""The thesis reproduction: ``iavoid reproduce`` and :func:`reproduce`.

Runs every Monte-Carlo experiment of the thesis (Table 6.2 under both sensing
conditions; Tables 6.4, 6.6, 6.8 under representative sensing; Table 7.6 in 3D) and
the scalability sweeps (Figs 6.8, 6.23, 7.13) through :mod:`iavoid.montecarlo`, then
writes ``<out>/README.md``: each table with the thesis's rows beside ours, the
deliberate deviations of our implementation, and figures (collision-count
histograms, minimum-separation distributions, one trajectory per scenario,
collisions against agent count).

The thesis's numbers come from one data file, ``iavoid/data/thesis_tables.toml``
(:func:`thesis_tables`); nothing here restates them.

Everything is resumable (the chunk store ``<out>/chunks`` is shared by all tables and
keyed by config hash), so an interrupted ``iavoid reproduce`` continues where it was,
and ``--runs 1000`` after ``--runs 50`` reuses the first 50 runs of every cell.
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import platform
import time
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from iavoid import causes, plots, verdicts
from iavoid import montecarlo as mc
from iavoid import scenarios as _scenarios
from iavoid import simulate as _simulate
from iavoid.montecarlo import Cell

#: Where the thesis's numbers live, inside the package.
TABLES_RESOURCE = ("data", "thesis_tables.toml")

#: Metric columns of our results shown beside the thesis's (label, metric).
OUR_COLUMNS = (
    ("Collisions", "collisions"),
    ("Waypoints", "waypoints"),
    ("Min separation (m)", "min_separation"),
    ("Time per call (ms)", "solver_ms_mean"),
)

#: The collision boundary r_i + r_j of every thesis scenario (r = 0.5 m), for the figures.
COLLISION_DISTANCE = 1.0

#: The IA parameters of the thesis's IA rows (tables and sweeps): None runs iavoid's IA
#: defaults; a preset name of ``iavoid.presets`` (e.g. ``"thesis"``) runs that preset.
IA_PARAMS: Optional[str] = None


#: The label of the extra rows and curves run with iavoid's default IA (``params=None``):
#: shown beside the thesis rows, with no thesis value and no verdict in ``rows.csv``.
DEFAULT_IA_LABEL = "IA (iavoid default)"


def cell_options(method: str) -> Dict[str, Any]:
    """The ``iavoid.run`` options every reproduction run of ``method`` uses (IA:
    :data:`IA_PARAMS`)."""
    return {"params": IA_PARAMS} if method == "ia" and IA_PARAMS is not None else {}


def default_ia_cells(table: "ThesisTable") -> List[Cell]:
    """The cells of a table's :data:`DEFAULT_IA_LABEL` rows: IA with iavoid's defaults in
    each (scenario, sensing) of the table's rows, in order.

    >>> [(c.scenario, c.sensing) for c in default_ia_cells(thesis_table("6.2"))]
    [('ten_agent', 'ideal'), ('ten_agent', 'representative')]
    """
    return list(dict.fromkeys(Cell(r.scenario, "ia", r.sensing) for r in table.rows))


@dataclass(frozen=True)
class ThesisRow:
    """One row of a thesis table: a method (or, in Table 7.6, a scenario) under one
    sensing condition, and its values by metric name."""

    method: str
    scenario: str
    sensing: str
    condition: str
    label: str
    values: Mapping[str, float]

    @property
    def cell(self) -> Cell:
        """The Monte-Carlo cell that reproduces this row."""
        return Cell(self.scenario, self.method, self.sensing)


@dataclass(frozen=True)
class ThesisTable:
    """One thesis table: number, section, caption, its columns and rows."""

    number: str
    section: str
    caption: str
    decimals: int
    columns: Tuple[str, ...]
    labels: Tuple[str, ...]
    rows: Tuple[ThesisRow, ...]

    @property
    def cells(self) -> List[Cell]:
        """The cells of its rows, in order, without repeats."""
        return list(dict.fromkeys(r.cell for r in self.rows))

    @property
    def scenarios(self) -> List[str]:
        """Its scenarios, in order."""
        return list(dict.fromkeys(r.scenario for r in self.rows))


def _toml() -> Any:
    try:
        return importlib.import_module("tomllib")
    except ImportError:  # pragma: no cover - Python < 3.11
        return mc.require("tomli", "mc")


def thesis_tables() -> List[ThesisTable]:
    """The thesis's Monte-Carlo tables, parsed and validated from the package data file.

    >>> [t.number for t in thesis_tables()]
    ['6.2', '6.4', '6.6', '6.8', '7.6']
    >>> t = thesis_table("6.8")
    >>> t.rows[-1].method, t.rows[-1].values["collisions"]
    ('ia', 3.94)
    """
    text = resources.files("iavoid").joinpath(*TABLES_RESOURCE).read_text(encoding="utf-8")
    data = _toml().loads(text)
    out: List[ThesisTable] = []
    for t in data["tables"]:
        columns = tuple(t["columns"])
        if len(t["labels"]) != len(columns):
            raise ValueError(
                f"table {t['number']}: {len(t['labels'])} labels, {len(columns)} columns"
            )
        rows = []
        for r in t["rows"]:
            if len(r["values"]) != len(columns):
                raise ValueError(f"table {t['number']}, row {r['label']}: wrong number of values")
            if r["condition"] not in ("A", "B") or r["sensing"] != (
                "ideal" if r["condition"] == "A" else "representative"
            ):
                raise ValueError(f"table {t['number']}, row {r['label']}: condition/sensing")
            rows.append(
                ThesisRow(
                    method=r["method"],
                    scenario=r.get("scenario", t.get("scenario", "")),
                    sensing=r["sensing"],
                    condition=r["condition"],
                    label=r["label"],
                    values={c: float(v) for c, v in zip(columns, r["values"])},
                )
            )
        out.append(
            ThesisTable(
                number=str(t["number"]),
                section=str(t["section"]),
                caption=" ".join(str(t["caption"]).split()),
                decimals=int(t["decimals"]),
                columns=columns,
                labels=tuple(t["labels"]),
                rows=tuple(rows),
            )
        )
    return out


def thesis_table(number: str) -> ThesisTable:
    """One table by number (``"6.2"``)."""
    for t in thesis_tables():
        if t.number == number:
            return t
    raise ValueError(f"no thesis table {number!r} (known: 6.2, 6.4, 6.6, 6.8, 7.6)")


#: Where our implementation deliberately differs from the thesis's, per table
#: (docs/reproduction.md, "Where iavoid differs from the thesis").
DEVIATIONS: Dict[str, List[str]] = {
    "all": [
        "Computation time: ours is the wall time of one batched Rust call divided by the "
        "agents in it (all runs of a chunk at once), per agent decision; the thesis's is "
        "MATLAB per call on an i7-6600HQ. Compare orderings, not values.",
        "Collisions count distinct agents that ever came closer than r_i + r_j - iota "
        "(iota = 1e-3 m), centre to centre, as the thesis does (3.94 of ten agents = its "
        "39.4 %).",
        "Agents at their goal go idle and are no longer seen by the others (the thesis's "
        "agents go idle); collisions with them still count.",
    ],
    "6.2": [
        "Condition B for VO/RVO/HRVO: the thesis's code (OpenMAS) gives the VO family "
        "perfect sensing, so its condition-B rows cannot come from noisy sensing; ours "
        "run the VO family on the representative sensor model (box mid-points).",
        "HRVO is Snape et al.'s HRVO (apex per 2011 paper); in the thesis's code 2D HRVO "
        "had been identical to VO since March 2019 (v_j passed where v_i belongs).",
        "ORCA is a faithful RVO2 port with tau = 10 s, as the thesis's.",
    ],
    "6.4": [
        "IA follows the thesis's equations (r_res threat test, proximity ordering, "
        "intersection with skip on empty), not the reference MATLAB code's shortcuts "
        "(no r_res test, candidates sorted by mid |U|, r_vsi snapped to pass right).",
        "Turn-rate limit 0.25 rad/s (the thesis's text; its code used 0.5 rad/s).",
    ],
    "6.6": [
        "IA as in Table 6.4's notes; Vector Sharing is the point-estimate form of IA.",
    ],
    "6.8": [
        "Table 6.7's printed initial conditions are used (MAV 8's vy 1.18 corrected to "
        "1.90, a typo: every other agent flies at 2 m/s toward the centre).",
    ],
    "7.6": [
        "Waypoints are not given in chapter 7: antipodal at 15 m, inferred from the "
        "table's maximum separations. 3D RVO/HRVO are not in the thesis's code (they ran "
        "as VO), so only IA is tabulated.",
        "Initial positions perturbed with sigma_p and velocities with sigma_v (section "
        "7.6.5); dt = 0.2 s as section 7.6.1 says.",
    ],
}


# --- scalability -----------------------------------------------------------------------

#: Agent counts of the scalability sweeps (Fig. 6.8: 2, 5, 10 and 20 agents for the VO
#: family; Figs 6.23 and 7.13: IA from 2 agents upward).
VO_FAMILY_COUNTS = (2, 5, 10, 20)
IA_COUNTS = (2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12)


@dataclass(frozen=True)
class Sweep:
    """One scalability curve: a method under one sensing condition against agent count."""

    name: str
    method: str
    sensing: str
    dim: int
    counts: Tuple[int, ...]
    figure: str
    #: Run IA with iavoid's defaults (``params=None``) instead of :data:`IA_PARAMS`: the
    #: :data:`DEFAULT_IA_LABEL` curve of a figure, which the thesis has no numbers for.
    default_ia: bool = False


def default_sweeps(
    vo_counts: Sequence[int] = VO_FAMILY_COUNTS, ia_counts: Sequence[int] = IA_COUNTS
) -> List[Sweep]:
    """The thesis's scalability sweeps: Fig. 6.8 (VO, RVO, HRVO, ORCA under A and B),
    Fig. 6.23 (2D IA, B) and Fig. 7.13 (3D IA, B); each figure also gets a
    :data:`DEFAULT_IA_LABEL` curve (IA with iavoid's defaults).

    >>> [s.name for s in default_sweeps() if s.default_ia]  # doctest: +NORMALIZE_WHITESPACE
    ['IA A (iavoid default)', 'IA B (iavoid default)', '2D IA B (iavoid default)',
     '3D IA B (iavoid default)']
    """
    out = [
        Sweep(f"{m.upper()} {cond}", m, s, 2, tuple(vo_counts), "6.8")
        for cond, s in (("A", "ideal"), ("B", "representative"))
        for m in ("vo", "rvo", "hrvo", "orca")
    ]
    out += [
        Sweep(f"IA {cond} (iavoid default)", "ia", s, 2, tuple(vo_counts), "6.8", True)
        for cond, s in (("A", "ideal"), ("B", "representative"))
    ]
    out.append(Sweep("2D IA B", "ia", "representative", 2, tuple(ia_counts), "6.23"))
    out.append(Sweep("3D IA B", "ia", "representative", 3, tuple(ia_counts), "7.13"))
    for dim, fig in ((2, "6.23"), (3, "7.13")):
        out.append(
            Sweep(
                f"{dim}D IA B (iavoid default)",
                "ia",
                "representative",
                dim,
                tuple(ia_counts),
                fig,
                True,
            )
        )
    return out


def ring3d_toml(n: int) -> str:
    """A 3D concentric conflict of ``n`` agents at one altitude (Table 7.5 generalised:
    10 m ring, 2 m/s toward the centre, antipodal waypoints at 15 m, Table 7.2
    parameters) as scenario TOML text, for the Fig. 7.13 sweep."""
    if n < 2:
        raise ValueError(f"ring3d needs n >= 2, got {n}")
    lines = [
        f"# A 3D ring of {n} agents (Table 7.5 generalised, parameters Table 7.2);",
        "# written by iavoid.reproduce for the Fig. 7.13 sweep.",
        f'name = "ring3d_{n}"',
        f'description = "3D concentric conflict: {n} agents on a 10 m ring at one altitude"',
        'source = "Douthwaite 2020, Table 7.5 generalised (parameters Table 7.2)"',
        "dim = 3",
        "dt = 0.2",
        "max_steps = 1000",
        "neighbor_dist = 15.0",
        f"max_neighbors = {n - 1}",
        "turn_rate = 0.25",
        "radius = 0.5",
        "max_speed = 4.0",
        "pref_speed = 2.0",
        "waypoint_radius = 0.1",
        "tolerance = 1e-3",
        "",
        "[perturbation]",
        "position = 0.5",
        "velocity = 0.5",
    ]
    for k in range(n):
        t = 2.0 * math.pi * k / n
        u = (-math.cos(t), math.sin(t))
        lines += [
            "",
            "[[agents]]",
            f"position = [{10.0 * u[0]!r}, {10.0 * u[1]!r}, 0.0]",
            f"velocity = [{-2.0 * u[0]!r}, {-2.0 * u[1]!r}, 0.0]",
            f"waypoints = [[{-15.0 * u[0]!r}, {-15.0 * u[1]!r}, 0.0]]",
        ]
    lines += ["", "[solver.orca]", "time_horizon = 10.0", ""]
    return "\n".join(lines)


def sweep_scenario(sweep: Sweep, n: int, scenario_dir: Path) -> str:
    """The scenario name (2D: ``concentric:N``) or file (3D ring) of one sweep point."""
    if sweep.dim == 2:
        return f"concentric:{n}"
    path = scenario_dir / f"ring3d_{n}.toml"
    text = ring3d_toml(n)
    if not path.exists() or path.read_text(encoding="utf-8") != text:
        data = text.encode("utf-8")
        mc.atomic_write(path, lambda f: f.write(data))
    return str(path)


# --- running ---------------------------------------------------------------------------


@dataclass
class TableResult:
    """A thesis table with our results: the per-run frame of its cells, timings."""

    table: ThesisTable
    frame: Any
    seconds: Dict[Cell, float]
    cpu: Dict[Cell, float]
    wall: float
    computed: List[Cell] = field(default_factory=list)
    #: The per-run frame of :func:`default_ia_cells` (IA with ``params=None``), if run.
    default_ia: Any = None


def _stats(values: Any) -> Tuple[float, float]:
    v = np.asarray(values, dtype=np.float64)
    v = v[~np.isnan(v)]
    if v.size == 0:
        return float("nan"), float("nan")
    half = 1.96 * float(v.std(ddof=1)) / math.sqrt(v.size) if v.size > 1 else float("nan")
    return float(v.mean()), half


def _fmt(x: float, decimals: int) -> str:
    return "–" if math.isnan(x) else f"{x:.{decimals}f}"


def reproduce(
    runs: int = 1000,
    out: Union[str, Path] = "report",
    *,
    seed: int = 0,
    tables: Optional[Sequence[str]] = None,
    scalability: bool = True,
    scalability_runs: Optional[int] = None,
    sweeps: Optional[Sequence[Sweep]] = None,
    steps: Optional[int] = None,
    chunk_size: int = mc.DEFAULT_CHUNK_SIZE,
    figures: bool = True,
    experiments: bool = True,
    experiment_runs: Optional[int] = None,
    runner: Optional[mc.Runner] = None,
    scheduler: Optional[str] = None,
    dask: Optional[str] = None,
    client: Any = None,
    workers: int = 2,
    quiet: bool = False,
) -> Path:
    """Run the thesis's Monte-Carlo experiments and write ``<out>/README.md``.

    Args:
        runs: Monte-Carlo runs per cell (the thesis: 1000; 50 for a quick look).
        out: report directory (``README.md``, ``figures/``, ``tables/<n>/results.parquet``,
            the shared chunk store ``chunks/``).
        seed: base seed of every cell (see :func:`iavoid.montecarlo.run_seed`).
        tables: table numbers to run (default all five).
        scalability: also run the sweeps of collisions against agent count.
        scalability_runs: runs per sweep point (default ``min(runs, 100)``).
        sweeps: the sweeps (default :func:`default_sweeps`).
        steps: cycle limit override (default: each scenario's 1000; for quick checks).
        chunk_size, runner, scheduler, dask, client, workers, quiet: as
            :func:`iavoid.montecarlo.run_cells`.
        figures: draw the figures (needs matplotlib).
        experiments: rerun the rows that differ from the thesis with the reference
            code's settings (:data:`iavoid.causes.EXPERIMENTS`) for ``rows.csv``'s verdicts.
        experiment_runs: runs per experiment cell (default ``runs``).

    Returns:
        The path of ``README.md``.
    """
    all_tables = thesis_tables()
    known = [t.number for t in all_tables]
    wanted = known if tables is None else [str(t) for t in tables]
    for t in wanted:
        if t not in known:
            raise ValueError(f"unknown table {t!r} (known: {', '.join(known)})")
    if scalability_runs is not None and scalability_runs < 1:
        raise ValueError(f"scalability_runs must be >= 1, got {scalability_runs}")
    mc.require("pyarrow", "mc")
    if figures:
        mc.require("matplotlib", "mc")
    out_path = Path(out)
    chunk_dir = out_path / "chunks"
    common: Dict[str, Any] = dict(
        seed=seed,
        chunk_size=chunk_size,
        steps=steps,
        runner=runner,
        scheduler=scheduler,
        dask=dask,
        client=client,
        workers=workers,
        quiet=quiet,
        chunk_dir=chunk_dir,
    )
    started = time.perf_counter()
    cpu_started = time.process_time()
    results: List[TableResult] = []
    for table in all_tables:
        if table.number not in wanted:
            continue
        t0 = time.perf_counter()
        if not quiet:
            print(f"Table {table.number}: {len(table.cells)} cells x {runs} runs", flush=True)
        frame, secs, cpu, computed = run_grouped(
            table.cells, runs, out_path / "tables" / table.number, common
        )
        extra = mc.run_cells(
            default_ia_cells(table),
            runs,
            out_path / "tables" / table.number / "iavoid_default",
            options={},
            **common,
        )
        results.append(
            TableResult(
                table,
                frame,
                secs,
                cpu,
                time.perf_counter() - t0,
                computed,
                default_ia=mc.load(extra.out),
            )
        )

    evidence: List[verdicts.Evidence] = []
    done: List[causes.ExperimentResult] = []
    if experiments and results:
        first = verdicts.table_rows(results)
        todo = {(r.table, r.method, r.sensing, r.scenario) for r in first if r.verdict == "differs"}
        evidence, done = causes.run_experiments(
            results,
            runs if experiment_runs is None else experiment_runs,
            out_path / "experiments",
            common=common,
            options_of=cell_options,
            only=todo,
        )
    rows = verdicts.table_rows(results, evidence)
    verdicts.write_csv(rows, out_path / "rows.csv")

    sweep_frames: List[Tuple[Sweep, Any, float]] = []
    if scalability:
        s_runs = min(runs, 100) if scalability_runs is None else scalability_runs
        scen_dir = out_path / "scenarios"
        scen_dir.mkdir(parents=True, exist_ok=True)
        for sw in default_sweeps() if sweeps is None else sweeps:
            t0 = time.perf_counter()
            cells = [
                Cell(sweep_scenario(sw, n, scen_dir), sw.method, sw.sensing) for n in sw.counts
            ]
            if not quiet:
                print(f"Sweep {sw.name}: agents {list(sw.counts)} x {s_runs} runs", flush=True)
            slug = sw.name.replace(" ", "_").replace("(", "").replace(")", "").lower()
            opts = {} if sw.default_ia else cell_options(sw.method)
            p = mc.run_cells(cells, s_runs, out_path / "sweeps" / slug, options=opts, **common)
            frame = mc.load(p.out)
            frame["agents"] = frame["scenario"].map(
                {c.scenario: n for c, n in zip(cells, sw.counts)}
            )
            frame.attrs["compute_seconds"] = sum(p.seconds().values())
            frame.attrs["cpu_seconds"] = sum(p.seconds(cpu=True).values())
            sweep_frames.append((sw, frame, time.perf_counter() - t0))

    total = time.perf_counter() - started
    timing = {"cpu": time.process_time() - cpu_started}
    if hasattr(os, "getloadavg"):
        timing["load"] = os.getloadavg()[0]
    fig_dir = out_path / "figures"
    figs: Dict[str, List[Tuple[str, str]]] = {}
    if figures:
        fig_dir.mkdir(parents=True, exist_ok=True)
        figs = _draw_figures(results, sweep_frames, fig_dir, seed=seed, steps=steps, runner=runner)
    text = render(
        results,
        sweep_frames,
        figs,
        runs=runs,
        seed=seed,
        total=total,
        steps=steps,
        timing=timing,
        verdict_rows=rows,
        causes_md=causes.markdown(done, verdicts.stats_by_key(rows)) if done else "",
    )
    readme = out_path / "README.md"
    data = text.encode("utf-8")
    mc.atomic_write(readme, lambda f: f.write(data))
    return readme


def run_grouped(
    cells: Sequence[Cell], runs: int, out: Path, common: Mapping[str, Any]
) -> Tuple[Any, Dict[Cell, float], Dict[Cell, float], List[Cell]]:
    """Run ``cells`` with their :func:`cell_options` (cells of one option set per
    ``run_cells`` call; the first set writes ``out``, others ``out/<k>``): the merged
    frame, seconds and CPU seconds per cell, and the cells that had chunks to compute."""
    groups: Dict[str, Tuple[List[Cell], Dict[str, Any]]] = {}
    for c in cells:
        opts = cell_options(c.method)
        groups.setdefault(repr(sorted(opts.items())), ([], opts))[0].append(c)
    pd = mc.require("pandas", "mc")
    frames, secs, cpu, computed = [], {}, {}, []
    for k, (group, opts) in enumerate(groups.values()):
        where = out if k == 0 else out / f"options{k}"
        keys = ("seed", "chunk_size", "steps", "chunk_dir")
        before = mc.plan(group, runs, where, options=opts, **{x: common[x] for x in keys})
        computed += list(dict.fromkeys(t.cell for t in before.pending))
        p = mc.run_cells(group, runs, where, options=opts, **common)
        frames.append(mc.load(p.out))
        secs.update(p.seconds())
        cpu.update(p.seconds(cpu=True))
    frame = frames[0] if len(frames) == 1 else pd.concat(frames, ignore_index=True)
    return frame, secs, cpu, computed


# --- figures ---------------------------------------------------------------------------


def _figure_module() -> Any:
    return mc.require("matplotlib.figure", "mc")


def _row_frame(frame: Any, row: ThesisRow) -> Any:
    return frame[
        (frame["scenario"] == row.scenario)
        & (frame["method"] == row.method)
        & (frame["sensing"] == row.sensing)
    ]


def _row_name(table: ThesisTable, row: ThesisRow) -> str:
    if table.number == "6.2":
        return f"{row.label} ({row.condition})"
    return row.label


def _collision_histograms(res: TableResult, path: Path) -> None:
    """Share of runs with k collisions, one line per row (one axes: cheap to lay out)."""
    figure = _figure_module()
    rows = res.table.rows
    fig = figure.Figure(figsize=(7.5, 4.2))
    fig.subplots_adjust(left=0.09, right=0.62, bottom=0.12, top=0.9)
    ax = fig.add_subplot(1, 1, 1)
    for i, row in enumerate(rows):
        v = _row_frame(res.frame, row)["collisions"].to_numpy()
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
            label=f"{_row_name(res.table, row)}: thesis {row.values.get('collisions', np.nan):.3g}"
            f", ours {v.mean():.3g}",
        )
    ax.xaxis.set_major_locator(mc.require("matplotlib.ticker", "mc").MaxNLocator(integer=True))
    ax.set_xlabel("collisions per run (agents that collided)")
    ax.set_ylabel("share of runs")
    ax.set_title(f"Table {res.table.number}: collisions per run (legend: means)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    fig.savefig(path, dpi=100)


def _separation_distributions(res: TableResult, path: Path) -> None:
    figure = _figure_module()
    rows = res.table.rows
    fig = figure.Figure(figsize=(max(5.0, 1.2 * len(rows) + 2), 3.8))
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.2, top=0.9)
    ax = fig.add_subplot(1, 1, 1)
    data = [_row_frame(res.frame, r)["min_separation"].dropna().to_numpy() for r in rows]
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
    ax.set_xticklabels([_row_name(res.table, r) for r in rows], rotation=20, fontsize=8)
    ax.set_ylabel("minimum separation per run (m)")
    ax.set_title(f"Table {res.table.number}: minimum separation")
    ax.legend(fontsize=7)
    fig.savefig(path, dpi=110)


def _trajectory(
    scenario: str,
    method: str,
    sensing: str,
    seed: int,
    steps: Optional[int],
    runner: Optional[mc.Runner],
    path: Path,
) -> Optional[str]:
    """Run 0 of a cell, recorded and drawn; None if the runner records no trajectories."""
    run = _simulate.run if runner is None else runner
    s = mc.run_seed(seed, scenario, method, sensing, 0)
    result = run(scenario, method, sensing=sensing, seed=[s], steps=steps, record=True)
    if getattr(result, "trajectories", None) is None:
        return None
    plots.trajectory_figure(
        result,
        run=0,
        path=path,
        title=f"{scenario}, {method.upper()}, {sensing} sensing, run 0 (seed {s})",
    )
    return mc.replay_command(Cell(scenario, method, sensing), s, steps, {})


def _sweep_figure(
    sweep_frames: List[Tuple[Sweep, Any, float]],
    path: Path,
    thesis: Mapping[Tuple[str, str, int, int], List[Tuple[float, str]]],
) -> None:
    figure = _figure_module()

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


#: What the thesis's text says about the IA curves where it gives no numbers:
#: (dim, largest n it calls effective, the claim).
THESIS_CURVE_TEXT = (
    (2, 6, "section 6.6.4: effective up to six agents, worse beyond (no numbers)"),
    (3, 9, "section 7.6.5: effective up to nine agents, collisions at ten (no numbers)"),
)


def thesis_curve_points() -> Dict[Tuple[str, str, int, int], List[Tuple[float, str]]]:
    """The thesis's mean collisions on the scalability curves, where its tables give them:
    (method, sensing, dim, n) -> [(value, source)]. Ten agents: Tables 6.2 and 6.8 (which
    disagree); two agents: Table 6.4's head-on pair (the 2-agent ring) and Table 7.6's
    direct3d; three agents in 3D: Table 7.6's concentric conflict. Elsewhere the thesis
    gives only its figures (see :data:`THESIS_CURVE_TEXT`).

    >>> p = thesis_curve_points()
    >>> p[("orca", "representative", 2, 10)]
    [(6.881, 'Table 6.2'), (1.98, 'Table 6.8')]
    >>> p[("ia", "representative", 3, 3)]
    [(0.0, 'Table 7.6')]
    """
    where = {"ten_agent": (2, 10), "direct2d": (2, 2), "direct3d": (3, 2), "three_agent3d": (3, 3)}
    out: Dict[Tuple[str, str, int, int], List[Tuple[float, str]]] = {}
    for t in thesis_tables():
        for r in t.rows:
            if r.scenario in where:
                dim, n = where[r.scenario]
                key = (r.method, r.sensing, dim, n)
                out.setdefault(key, []).append((r.values["collisions"], f"Table {t.number}"))
    return out


def _draw_figures(
    results: List[TableResult],
    sweep_frames: List[Tuple[Sweep, Any, float]],
    fig_dir: Path,
    *,
    seed: int,
    steps: Optional[int],
    runner: Optional[mc.Runner],
) -> Dict[str, List[Tuple[str, str]]]:
    figs: Dict[str, List[Tuple[str, str]]] = {}
    drawn: Dict[str, Tuple[str, str]] = {}
    picks: Dict[str, ThesisRow] = {}
    for res in results:  # one trajectory per scenario: IA if any table runs it there
        for r in res.table.rows:
            if r.scenario not in picks or (r.method == "ia" and picks[r.scenario].method != "ia"):
                picks[r.scenario] = r
    for res in results:
        n = res.table.number
        items: List[Tuple[str, str]] = []
        name = f"table_{n}_collisions.png"
        _collision_histograms(res, fig_dir / name)
        items.append(("Collisions per run", f"figures/{name}"))
        name = f"table_{n}_min_separation.png"
        _separation_distributions(res, fig_dir / name)
        items.append(("Minimum separation per run", f"figures/{name}"))
        for scenario in res.table.scenarios:
            if scenario not in drawn:
                pick = picks[scenario]
                name = f"trajectory_{Cell(scenario, pick.method, pick.sensing).slug}.png"
                replay = _trajectory(
                    scenario, pick.method, pick.sensing, seed, steps, runner, fig_dir / name
                )
                if replay is not None:
                    drawn[scenario] = (
                        f"Trajectory: {scenario}, {pick.method.upper()}, run 0 (`{replay} --plot`)",
                        f"figures/{name}",
                    )
            if scenario in drawn:
                items.append(drawn[scenario])
        figs[n] = items
    if sweep_frames:
        name = "scalability_collisions.png"
        _sweep_figure(sweep_frames, fig_dir / name, thesis_curve_points())
        figs["scalability"] = [("Mean collisions against agent count", f"figures/{name}")]
    return figs


# --- the report ------------------------------------------------------------------------


def _md_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def table_markdown(res: TableResult) -> str:
    """The thesis's rows and ours side by side (ours: mean ± 95 % half-width), then the
    :data:`DEFAULT_IA_LABEL` rows (no thesis value)."""
    t = res.table
    d = t.decimals
    shown = [(lab, col) for lab, col in zip(t.labels, t.columns)]
    header = ["Row", "Cond."] + [f"{lab} thesis / ours" for lab, _ in shown] + ["Runs"]
    rows: List[List[str]] = []
    for r in t.rows:
        sub = _row_frame(res.frame, r)
        cells = [_row_name(t, r), r.condition]
        for _, col in shown:
            theirs = _fmt(r.values[col], d)
            if col == "agents":
                ours = str(_agents_of(sub))
            else:
                mean, half = _stats(sub[col]) if col in sub else (float("nan"), float("nan"))
                ours = _fmt(mean, d) if math.isnan(half) else f"{_fmt(mean, d)} ±{half:.{d}f}"
            cells.append(f"{theirs} / **{ours}**")
        cells.append(str(len(sub)))
        rows.append(cells)
    if res.default_ia is not None:
        for c in default_ia_cells(t):
            sub = res.default_ia[
                (res.default_ia["scenario"] == c.scenario)
                & (res.default_ia["method"] == c.method)
                & (res.default_ia["sensing"] == c.sensing)
            ]
            name = DEFAULT_IA_LABEL + (f", {c.scenario}" if len(t.scenarios) > 1 else "")
            cells = [name, "A" if c.sensing == "ideal" else "B"]
            for _, col in shown:
                if col == "agents":
                    ours = str(_agents_of(sub))
                else:
                    mean, half = _stats(sub[col]) if col in sub else (float("nan"), float("nan"))
                    ours = _fmt(mean, d) if math.isnan(half) else f"{_fmt(mean, d)} ±{half:.{d}f}"
                cells.append(f"– / **{ours}**")
            cells.append(str(len(sub)))
            rows.append(cells)
    return _md_table(header, rows)


def _agents_of(sub: Any) -> str:
    if not len(sub):
        return "–"
    try:
        return str(_scenarios.get(str(sub["scenario"].iloc[0])).n_agents)
    except Exception:  # noqa: BLE001 - only a label
        return "?"


def thesis_inconsistencies(table: ThesisTable, others: Sequence[ThesisTable]) -> List[str]:
    """Notes where another thesis table reports the same (scenario, method, sensing) with
    different numbers (Tables 6.2 B and 6.8 both run the ten-agent scenario); ours come
    from the same cells, so they agree.

    >>> t = thesis_tables()
    >>> print(thesis_inconsistencies(t[3], t)[0][:68])
    The thesis's Table 6.2 reports other mean collisions for the same sc
    """
    notes = []
    for other in others:
        if other.number == table.number:
            continue
        diffs = []
        for r in table.rows:
            for q in other.rows:
                if q.cell == r.cell:
                    a, b = q.values.get("collisions"), r.values.get("collisions")
                    if a is not None and b is not None and a != b:
                        diffs.append(f"{r.label} {a:g} there, {b:g} here")
        if diffs:
            notes.append(
                f"The thesis's Table {other.number} reports other mean collisions for the same "
                f"scenario, method and sensing ({'; '.join(diffs)}); ours come from the same "
                "runs in both tables."
            )
    return notes


def _headline(results: List[TableResult]) -> str:
    rows: List[List[str]] = []
    for res in results:
        t = res.table
        for r in t.rows:
            if r.method != "ia" and not (t.number in ("6.2", "6.8") and r.method == "orca"):
                continue
            sub = _row_frame(res.frame, r)
            for col in ("collisions", "min_separation"):
                if col not in r.values:
                    continue
                mean, _ = _stats(sub[col])
                rows.append(
                    [f"{t.number}", _row_name(t, r), col, _fmt(r.values[col], 3), _fmt(mean, 3)]
                )
    return _md_table(["Table", "Row", "Metric", "Thesis", "Ours"], rows)


def render(
    results: List[TableResult],
    sweep_frames: List[Tuple[Sweep, Any, float]],
    figs: Mapping[str, List[Tuple[str, str]]],
    *,
    runs: int,
    seed: int,
    total: float,
    steps: Optional[int],
    timing: Optional[Mapping[str, float]] = None,
    verdict_rows: Sequence[verdicts.Row] = (),
    causes_md: str = "",
) -> str:
    """The Markdown of the report (``verdict_rows``: the verdicts of ``rows.csv``; ``causes_md``:
    the experiments' sections)."""
    version = mc._package_version()
    timing = dict(timing or {})
    limit = f"cycle limit {steps}" if steps is not None else "each scenario's cycle limit (1000)"
    lines = [
        "# Reproduction of the thesis's Monte-Carlo tables",
        "",
        f"iavoid {version}; {runs} Monte-Carlo runs per cell (the thesis: 1000); base seed "
        f"{seed}; {limit}.",
        f"Machine: {platform.platform()}, {os.cpu_count()} CPUs, Python "
        f"{platform.python_version()}. Total time {total:.1f} s.",
        "",
        "Thesis: J. A. Douthwaite, *Multi-agent Collision Avoidance Using Interval Analysis "
        "and Symbolic Modelling with its Application to the Novel Polycopter*, PhD thesis, "
        "University of Sheffield, 2020. Its numbers are in `iavoid/data/thesis_tables.toml`.",
        "",
        "Each cell is `thesis / **ours**`; ours is the mean over our runs ± the 95 % "
        "half-width (1.96 standard errors). Condition A = ideal sensing, B = representative "
        "(Table 6.1 / 7.2 noise). Every run's seed is in the Parquet tables "
        "(`tables/<n>/results.parquet`); `iavoid run <scenario> --method <m> --sensing <s> "
        "--seed <seed>` replays it.",
        "",
        f"The thesis's IA rows run IA with "
        f"{'the `' + IA_PARAMS + '` preset' if IA_PARAMS else 'iavoid defaults'} "
        f"(`params={IA_PARAMS!r}`). Each table and scalability figure also shows "
        f"*{DEFAULT_IA_LABEL}*: IA with iavoid's default configuration (`params=None`) in "
        "the same scenarios, seeds and sensing; the thesis has no numbers for it, so it "
        "has no verdict in `rows.csv`.",
        "",
        "## Headline: IA (and ORCA in the ten-agent tables)",
        "",
        _headline(results),
        "",
    ]
    if verdict_rows:
        n = verdicts.counts(verdict_rows)
        lines += [
            "## Verdicts (`rows.csv`)",
            "",
            f"{n['match']} match, {n['explained']} explained, {n['differs']} differ "
            "(one line per thesis number; rules in `iavoid.verdicts`): *match* = the "
            "thesis's value is inside our 95 % interval (widened by its printed precision); "
            "*explained* = an experiment below with the reference code's setting matches it "
            "and every other number of its row, "
            "or the thesis contradicts itself, or a computation time (machine and language); "
            "*differs* = not understood.",
            "",
            verdicts.markdown(verdict_rows),
            "",
        ]
    for res in results:
        t = res.table
        lines += [
            f"## Table {t.number} (section {t.section}): {', '.join(t.scenarios)}",
            "",
            f"> {t.caption}",
            "",
            table_markdown(res),
            "",
            "Deviations from the thesis:",
            "",
        ]
        lines += [f"- {d}" for d in DEVIATIONS.get(t.number, [])]
        lines += [f"- {d}" for d in thesis_inconsistencies(t, [r.table for r in results])]
        lines.append("")
        for caption, rel in figs.get(t.number, []):
            lines += [f"![{caption}]({rel})", "", f"*{caption}*", ""]
    if causes_md:
        lines += [causes_md, ""]
    if sweep_frames:
        lines += [
            "## Scalability: collisions against agent count",
            "",
            "Concentric scenario (`concentric:N`, ring 10 m, antipodal waypoints at 20 m) for "
            "the 2D methods; 3D IA on a ring of N agents at one altitude (Table 7.5 "
            "generalised). The thesis gives these curves only as figures (6.8, 6.23, 7.13), "
            "without their numbers; its tables give some points (ten agents: Tables 6.2 and "
            "6.8, which disagree; two agents: Table 6.4's head-on pair and Table 7.6's "
            "direct3d; three agents in 3D: Table 7.6), shown in the figure and in the "
            "*thesis* rows below (– where it gives none). Its text on the IA curves: "
            + "; ".join(f"{dim}D IA, {claim}" for dim, _, claim in THESIS_CURVE_TEXT)
            + ".",
            "",
        ]
        counts = sorted({n for sw, _, _ in sweep_frames for n in sw.counts})
        points = thesis_curve_points()
        rows = []
        for sw, frame, _ in sweep_frames:
            means = frame.groupby("agents")["collisions"].mean()
            rows.append(
                [sw.name, f"Fig. {sw.figure}"]
                + [_fmt(float(means[n]), 2) if n in means.index else "" for n in counts]
            )
            if sw.default_ia:
                continue
            given = [points.get((sw.method, sw.sensing, sw.dim, n), []) for n in counts]
            rows.append(
                [f"thesis: {sw.name}", "tables"]
                + [" / ".join(f"{v:g} ({src})" for v, src in g) if g else "–" for g in given]
            )
        lines += [_md_table(["Curve", "Thesis figure"] + [str(n) for n in counts], rows), ""]
        for caption, rel in figs.get("scalability", []):
            lines += [f"![{caption}]({rel})", "", f"*{caption}*", ""]
    lines += [
        "## Deviations common to every table",
        "",
        *[f"- {d}" for d in DEVIATIONS["all"]],
        "",
        "## Timing",
        "",
        "Compute and CPU seconds are summed from the chunk files (a cell shared by two "
        "tables counts in both; chunks of an earlier, interrupted or shorter run count too); "
        "CPU seconds include the Rust threads. Wall seconds are this invocation's. On a "
        "shared machine the CPU seconds are the better measure of the work.",
        "",
    ]
    trows = []
    for res in results:
        trows.append(
            [
                f"Table {res.table.number}",
                str(len(res.table.cells)),
                str(len(res.computed)),
                f"{sum(res.seconds.values()):.1f}",
                f"{sum(res.cpu.values()):.1f}",
                f"{res.wall:.1f}",
            ]
        )
    for sw, frame, wall in sweep_frames:
        secs = float(frame.attrs.get("compute_seconds", float("nan")))
        cpu = float(frame.attrs.get("cpu_seconds", float("nan")))
        trows.append(
            [
                f"Sweep {sw.name}",
                str(len(sw.counts)),
                "",
                f"{secs:.1f}",
                f"{cpu:.1f}",
                f"{wall:.1f}",
            ]
        )
    trows.append(["Total", "", "", "", f"{timing.get('cpu', float('nan')):.1f}", f"{total:.1f}"])
    header = ["Part", "Cells", "Cells computed now", "Compute s", "CPU s", "Wall s"]
    lines += [_md_table(header, trows), ""]
    if "load" in timing:
        lines += [
            f"Load average (1 min) at the end: {timing['load']:.1f} on {os.cpu_count()} CPUs.",
            "",
        ]
    lines += [
        "Per cell:",
        "",
        _md_table(
            ["Table", "Scenario", "Method", "Sensing", "Compute s", "CPU s"],
            [
                [
                    res.table.number,
                    c.scenario,
                    c.method,
                    c.sensing,
                    f"{s:.1f}",
                    f"{res.cpu.get(c, float('nan')):.1f}",
                ]
                for res in results
                for c, s in res.seconds.items()
            ],
        ),
        "",
        "Reproduce with `iavoid reproduce --runs 1000 --out report/` (`--runs 50` for a "
        "quick look; reruns resume).",
        "",
    ]
    return "\n".join(lines)


# --- command line ----------------------------------------------------------------------


def add_cli(sub: Any) -> None:
    """Register ``iavoid reproduce`` on an ``argparse`` subparsers object."""
    p = sub.add_parser(
        "reproduce",
        help="run the thesis's Monte-Carlo tables and write a side-by-side report",
        description="Run Tables 6.2, 6.4, 6.6, 6.8 and 7.6 (and the scalability sweeps) "
        "and write <out>/README.md with the thesis's numbers beside ours.",
    )
    p.add_argument("--out", default="report", help="report directory (default report/)")
    p.add_argument("--tables", default=None, help="comma-separated table numbers (default all)")
    p.add_argument("--no-scalability", action="store_true", help="skip the agent-count sweeps")
    p.add_argument(
        "--scalability-runs", type=int, default=None, help="runs per sweep point (min(runs, 100))"
    )
    p.add_argument("--steps", type=int, default=None, help="cycle limit (quick checks only)")
    p.add_argument("--no-figures", action="store_true", help="no matplotlib figures")
    p.add_argument(
        "--no-experiments", action="store_true", help="skip the reference-code experiments"
    )
    p.add_argument(
        "--experiment-runs", type=int, default=None, help="runs per experiment cell (--runs)"
    )
    mc.add_execution_arguments(p)
    p.set_defaults(func=_cli_reproduce)


def _cli_reproduce(args: argparse.Namespace) -> int:
    readme = reproduce(
        args.runs,
        args.out,
        seed=args.seed,
        tables=None if args.tables is None else [t.strip() for t in args.tables.split(",")],
        scalability=not args.no_scalability,
        scalability_runs=args.scalability_runs,
        steps=args.steps,
        chunk_size=args.chunk_size,
        figures=not args.no_figures,
        experiments=not args.no_experiments,
        experiment_runs=args.experiment_runs,
        scheduler=args.scheduler,
        dask=args.dask,
        workers=args.workers,
        quiet=args.quiet,
    )
    print(f"report written to {readme}")
    return 0
