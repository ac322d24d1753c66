"""The reproduction report: :func:`reproduce` (``iavoid reproduce``) and its Markdown.

:func:`reproduce` runs the harness (:func:`iavoid.reproduce.run_reproduction`), has
:mod:`iavoid.plots` draw the figures (collision-count histograms, minimum-separation
distributions, one trajectory per scenario, collisions against agent count) and writes
``<out>/README.md``: each table with the thesis's rows beside ours, the deliberate
deviations of our implementation, the verdicts and experiments, and the timings.
:func:`render` is the Markdown alone.
"""

from __future__ import annotations

import math
import os
import platform
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from iavoid import causes, plots, verdicts
from iavoid import montecarlo as mc
from iavoid import scenarios as _scenarios
from iavoid.montecarlo import Cell
from iavoid.reproduce import (
    DEFAULT_IA_LABEL,
    DEVIATIONS,
    IA_PARAMS,
    THESIS_CURVE_TEXT,
    Reproduction,
    Sweep,
    TableResult,
    ThesisRow,
    ThesisTable,
    default_ia_cells,
    record_run,
    row_frame,
    row_name,
    run_reproduction,
    thesis_curve_points,
)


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

    The results stay as data under ``out`` (:func:`iavoid.reproduce.run_reproduction`);
    :func:`write_report` writes the report again from them.
    """
    if figures:
        mc.require("matplotlib", "mc")
    rep = run_reproduction(
        runs,
        out,
        seed=seed,
        tables=tables,
        scalability=scalability,
        scalability_runs=scalability_runs,
        sweeps=sweeps,
        steps=steps,
        chunk_size=chunk_size,
        experiments=experiments,
        experiment_runs=experiment_runs,
        runner=runner,
        scheduler=scheduler,
        dask=dask,
        client=client,
        workers=workers,
        quiet=quiet,
    )
    return write_report(rep, figures=figures, runner=runner)


def write_report(
    rep: Reproduction, *, figures: bool = True, runner: Optional[mc.Runner] = None
) -> Path:
    """Write ``<rep.out>/README.md`` (and with ``figures``, ``<rep.out>/figures/``, which
    needs matplotlib; ``runner`` reruns the trajectories drawn): the path of README.md."""
    out_path = rep.out
    fig_dir = out_path / "figures"
    figs: Dict[str, List[Tuple[str, str]]] = {}
    if figures:
        fig_dir.mkdir(parents=True, exist_ok=True)
        figs = _draw_figures(rep, fig_dir, runner=runner)
    text = render(
        rep.tables,
        rep.sweeps,
        figs,
        runs=rep.runs,
        seed=rep.seed,
        total=rep.total,
        steps=rep.steps,
        timing=rep.timing,
        verdict_rows=rep.rows,
        causes_md=(
            causes.markdown(rep.experiments, verdicts.stats_by_key(rep.rows))
            if rep.experiments
            else ""
        ),
    )
    readme = out_path / "README.md"
    data = text.encode("utf-8")
    mc.atomic_write(readme, lambda f: f.write(data))
    return readme


def _draw_figures(
    rep: Reproduction, fig_dir: Path, *, runner: Optional[mc.Runner]
) -> Dict[str, List[Tuple[str, str]]]:
    """Every figure of the report into ``fig_dir``: (caption, relative path) per section."""
    results, sweep_frames = rep.tables, rep.sweeps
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
        plots.collision_histograms(res, fig_dir / name)
        items.append(("Collisions per run", f"figures/{name}"))
        name = f"table_{n}_min_separation.png"
        plots.separation_distributions(res, fig_dir / name)
        items.append(("Minimum separation per run", f"figures/{name}"))
        for scenario in res.table.scenarios:
            if scenario not in drawn:
                pick = picks[scenario]
                name = f"trajectory_{Cell(scenario, pick.method, pick.sensing).slug}.png"
                cell = Cell(scenario, pick.method, pick.sensing)
                result, s, replay = record_run(cell, rep.seed, rep.steps, runner)
                if result is not None:
                    plots.trajectory_figure(
                        result,
                        run=0,
                        path=fig_dir / name,
                        title=f"{scenario}, {pick.method.upper()}, {pick.sensing} sensing, "
                        f"run 0 (seed {s})",
                    )
                    drawn[scenario] = (
                        f"Trajectory: {scenario}, {pick.method.upper()}, run 0 (`{replay} --plot`)",
                        f"figures/{name}",
                    )
            if scenario in drawn:
                items.append(drawn[scenario])
        figs[n] = items
    if sweep_frames:
        name = "scalability_collisions.png"
        plots.scalability_figure(sweep_frames, fig_dir / name, thesis_curve_points())
        figs["scalability"] = [("Mean collisions against agent count", f"figures/{name}")]
    return figs


def _stats(values: Any) -> Tuple[float, float]:
    v = np.asarray(values, dtype=np.float64)
    v = v[~np.isnan(v)]
    if v.size == 0:
        return float("nan"), float("nan")
    half = 1.96 * float(v.std(ddof=1)) / math.sqrt(v.size) if v.size > 1 else float("nan")
    return float(v.mean()), half


def _fmt(x: float, decimals: int) -> str:
    return "–" if math.isnan(x) else f"{x:.{decimals}f}"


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
        sub = row_frame(res.frame, r)
        cells = [row_name(t, r), r.condition]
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

    >>> from iavoid.reproduce import thesis_tables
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


#: What the thesis says about the setups of its two ten-agent tables.
TWIN_TEXT = (
    "Tables 6.2 (condition B) and 6.8 report different numbers for the same scenario, "
    "method and sensing (ORCA: 6.881 and 1.980 collisions per run). The thesis describes "
    "one setup for both: ten agents on the 10 m ring flying to antipodal waypoints on the "
    "20 m ring with Table 6.1's parameters and noise (section 6.4.1 for Table 6.2; section "
    "6.6.3, for Table 6.8, gives Table 6.7's initial conditions, that ring, and says it is "
    "'similar to Section 6.4.2'). No difference between the two is stated, so iavoid runs "
    "that setup once (`ten_agent`) and compares the same runs with both tables; each "
    "number gets its own verdict, and when one of the twins matches (or an experiment "
    "explains it) the other is explained by the contradiction. Which of the two our runs "
    "are closer to, number by number (thesis 6.2 B / thesis 6.8 / ours):"
)


def twin_tables(results: Sequence[TableResult]) -> List[List[str]]:
    """For every (method, metric) that Tables 6.2 B and 6.8 both give: the row's label,
    the metric, the two thesis values, our mean and 95 % interval, and the table ours is
    closer to (``"6.2"``, ``"6.8"``; ``"both"`` when both lie inside our interval).
    Empty unless both tables were run.

    >>> twin_tables([])
    []
    """
    by = {r.table.number: r for r in results}
    if "6.2" not in by or "6.8" not in by:
        return []
    out: List[List[str]] = []
    a, b = by["6.2"], by["6.8"]
    for ra in a.table.rows:
        for rb in b.table.rows:
            if rb.cell != ra.cell:
                continue
            sub = row_frame(b.frame, rb)
            for col in ("collisions", "min_separation"):
                if col not in ra.values or col not in rb.values or col not in sub:
                    continue
                if not len(sub):
                    continue
                mean, lo, hi = verdicts.interval(sub[col].to_numpy())
                ta, tb = ra.values[col], rb.values[col]
                inside = [lo <= t <= hi for t in (ta, tb)]
                if all(inside):
                    closer = "both"
                else:
                    closer = "6.2" if abs(mean - ta) < abs(mean - tb) else "6.8"
                out.append(
                    [
                        rb.label,
                        col,
                        f"{ta:g}",
                        f"{tb:g}",
                        f"{mean:.3f} [{lo:.3f}, {hi:.3f}]",
                        closer,
                    ]
                )
    return out


def _headline(results: List[TableResult]) -> str:
    rows: List[List[str]] = []
    for res in results:
        t = res.table
        for r in t.rows:
            if r.method != "ia" and not (t.number in ("6.2", "6.8") and r.method == "orca"):
                continue
            sub = row_frame(res.frame, r)
            for col in ("collisions", "min_separation"):
                if col not in r.values:
                    continue
                mean, _ = _stats(sub[col])
                rows.append(
                    [f"{t.number}", row_name(t, r), col, _fmt(r.values[col], 3), _fmt(mean, 3)]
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
    version = mc.package_version()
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
    twins = twin_tables(results)
    if twins:
        closer = [r[-1] for r in twins]
        lines += [
            "## Tables 6.2 B and 6.8: which one our setup is",
            "",
            TWIN_TEXT,
            "",
            _md_table(["Row", "Metric", "Table 6.2 B", "Table 6.8", "Ours", "Closer to"], twins),
            "",
            f"Ours are closer to Table 6.2 B in {closer.count('6.2')} of these {len(twins)} "
            f"numbers and to Table 6.8 in {closer.count('6.8')}.",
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
