"""The thesis reproduction's harness: :func:`run_reproduction` and the experiments it runs.

Runs every Monte-Carlo experiment of the thesis (Table 6.2 under both sensing
conditions; Tables 6.4, 6.6, 6.8 under representative sensing; Table 7.6 in 3D) and
the scalability sweeps (Figs 6.8, 6.23, 7.13) through :mod:`iavoid.montecarlo`, reruns
the rows that differ with the reference code's settings (:mod:`iavoid.causes`) and
writes the results as data: ``<out>/tables/<n>/results.parquet``, the sweeps, and the
verdicts ``<out>/rows.csv`` (:mod:`iavoid.verdicts`). It prints nothing but progress:
:mod:`iavoid.report` writes ``<out>/README.md`` from a :class:`Reproduction`, with
figures drawn by :mod:`iavoid.plots` (``iavoid reproduce`` does both).

The thesis's numbers come from one data file, ``iavoid/data/thesis_tables.toml``
(:func:`thesis_tables`); nothing here restates them.

Everything is resumable (the chunk store ``<out>/chunks`` is shared by all tables and
keyed by config hash), so an interrupted ``iavoid reproduce`` continues where it was,
and ``--runs 1000`` after ``--runs 50`` reuses the first 50 runs of every cell.
"""

from __future__ import annotations

import importlib
import math
import os
import time
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from iavoid import causes, verdicts
from iavoid import montecarlo as mc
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

#: The IA parameters of the thesis's IA rows (tables and sweeps): the ``"thesis"`` preset
#: of :mod:`iavoid.presets` (the thesis's method as printed). Verdicts apply to these
#: rows only; the :data:`DEFAULT_IA_LABEL` rows run ``params=None``.
IA_PARAMS: Optional[str] = "thesis"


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
        "Agents at their goal go idle and, in the thesis's rows, are no longer seen by the "
        "others (the thesis's agents go idle); collisions with them still count. The IA "
        "(iavoid default) rows fly as iavoid's default IA configuration does.",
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


@dataclass
class Reproduction:
    """What :func:`run_reproduction` ran: the tables, sweeps, verdicts and experiments,
    with the settings and timings the report states."""

    #: The report directory.
    out: Path
    #: Monte-Carlo runs per cell.
    runs: int
    #: Base seed of every cell.
    seed: int
    #: Cycle limit override (None: each scenario's).
    steps: Optional[int]
    #: Each table run, in the thesis's order.
    tables: List[TableResult]
    #: Each sweep run: the sweep, its per-run frame (with an ``agents`` column), wall seconds.
    sweeps: List[Tuple[Sweep, Any, float]]
    #: The verdict of every thesis number (``rows.csv``).
    rows: List[verdicts.Row]
    #: The reference-code experiments run for the rows that differ.
    experiments: List[causes.ExperimentResult]
    #: Wall seconds of the whole run.
    total: float
    #: ``cpu``: CPU seconds of this process; ``load``: the 1-minute load average at the end.
    timing: Dict[str, float]


def run_reproduction(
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
    experiments: bool = True,
    experiment_runs: Optional[int] = None,
    runner: Optional[mc.Runner] = None,
    scheduler: Optional[str] = None,
    dask: Optional[str] = None,
    client: Any = None,
    workers: int = 2,
    quiet: bool = False,
) -> Reproduction:
    """Run the thesis's Monte-Carlo experiments; their results as data under ``out``.

    Args:
        runs: Monte-Carlo runs per cell (the thesis: 1000; 50 for a quick look).
        out: report directory (``tables/<n>/results.parquet``, ``sweeps/``,
            ``experiments/``, ``rows.csv``, the shared chunk store ``chunks/``).
        seed: base seed of every cell (see :func:`iavoid.montecarlo.run_seed`).
        tables: table numbers to run (default all five).
        scalability: also run the sweeps of collisions against agent count.
        scalability_runs: runs per sweep point (default ``min(runs, 100)``).
        sweeps: the sweeps (default :func:`default_sweeps`).
        steps: cycle limit override (default: each scenario's 1000; for quick checks).
        chunk_size, runner, scheduler, dask, client, workers, quiet: as
            :func:`iavoid.montecarlo.run_cells`.
        experiments: rerun the rows that differ from the thesis with the reference
            code's settings (:data:`iavoid.causes.EXPERIMENTS`) for ``rows.csv``'s verdicts.
        experiment_runs: runs per experiment cell (default ``runs``).

    Returns:
        The results, for :func:`iavoid.report.write_report`.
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
    return Reproduction(
        out=out_path,
        runs=runs,
        seed=seed,
        steps=steps,
        tables=results,
        sweeps=sweep_frames,
        rows=rows,
        experiments=done,
        total=total,
        timing=timing,
    )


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


def row_frame(frame: Any, row: ThesisRow) -> Any:
    """The runs of ``frame`` in ``row``'s cell."""
    return frame[
        (frame["scenario"] == row.scenario)
        & (frame["method"] == row.method)
        & (frame["sensing"] == row.sensing)
    ]


def row_name(table: ThesisTable, row: ThesisRow) -> str:
    """The name of ``row`` in tables and figures (Table 6.2 adds its condition)."""
    if table.number == "6.2":
        return f"{row.label} ({row.condition})"
    return row.label


def record_run(
    cell: Cell, seed: int, steps: Optional[int], runner: Optional[mc.Runner] = None
) -> Tuple[Any, int, str]:
    """Run 0 of ``cell`` (base seed ``seed``) again, recorded: the result (None if the
    runner records no trajectories), its seed and the command that replays it."""
    run = _simulate.run if runner is None else runner
    s = mc.run_seed(seed, cell.scenario, cell.method, cell.sensing, 0)
    result = run(
        cell.scenario, cell.method, sensing=cell.sensing, seed=[s], steps=steps, record=True
    )
    if getattr(result, "trajectories", None) is None:
        result = None
    return result, s, mc.replay_command(cell, s, steps, {})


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
