"""Row-by-row verdicts of the reproduction: ``report/rows.csv``.

Every thesis number of :func:`iavoid.reproduce.thesis_tables` (one line per table, row
and metric) gets our mean, its 95 % interval and a verdict:

``match``
    the thesis's value lies inside our 95 % interval widened by half a unit of the
    thesis's last printed decimal (so "2.0000 waypoints" matches our exact 2.0);
``explained``
    it does not match, but a named experiment (:data:`iavoid.causes.EXPERIMENTS`)
    reran the row with one documented option (a reference-code behaviour) and that
    rerun matches it and every other metric of the row it reran; or the thesis's
    number contradicts its own other tables; or it is a computation time (different
    machine and language, explained once);
``differs``
    not understood.

``reason`` names the cause and the report section that shows the experiment.

>>> v = verdict(0.5, 0.48, 0.46, 0.52, decimals=3)
>>> v
'match'
>>> verdict(0.5, 0.40, 0.38, 0.42, decimals=3)
'differs'
>>> verdict(2.0, 2.0, 2.0, 2.0, decimals=4)
'match'
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from iavoid.montecarlo.chunk_store import atomic_write

#: The three verdicts, in report order.
VERDICTS = ("match", "explained", "differs")

#: The columns of ``rows.csv``, in order.
COLUMNS = (
    "table",
    "row",
    "method",
    "scenario",
    "sensing",
    "metric",
    "thesis",
    "ours",
    "ci_low",
    "ci_high",
    "verdict",
    "reason",
)

#: Metrics that are computation times: explained once (machine and language).
TIME_METRICS = ("solver_ms_mean", "solver_ms_min", "solver_ms_max")

#: The reason every computation-time row carries.
TIME_REASON = (
    "computation time: the thesis's is MATLAB per call on an i7-6600HQ, ours batched "
    "Rust per agent decision (section 'Deviations common to every table')"
)

#: Table columns that are not metrics (Table 7.6's agent count).
NOT_METRICS = ("agents",)


def interval(values: Any) -> Tuple[float, float, float]:
    """Mean and 95 % interval (mean ± 1.96 standard errors) of the non-NaN values.

    One value gives a zero-width interval; none gives NaNs.

    >>> interval([1.0, 1.0, 1.0])
    (1.0, 1.0, 1.0)
    >>> m, lo, hi = interval([0.0, 1.0])
    >>> m, round(lo, 3), round(hi, 3)
    (0.5, -0.48, 1.48)
    """
    v = np.asarray(values, dtype=np.float64)
    v = v[~np.isnan(v)]
    if v.size == 0:
        return float("nan"), float("nan"), float("nan")
    mean = float(v.mean())
    half = 1.96 * float(v.std(ddof=1)) / math.sqrt(v.size) if v.size > 1 else 0.0
    return mean, mean - half, mean + half


def verdict(thesis: float, ours: float, ci_low: float, ci_high: float, *, decimals: int) -> str:
    """``"match"`` if ``thesis`` is inside ``[ci_low, ci_high]`` widened by half a unit
    of the thesis's last printed decimal (``decimals``), else ``"differs"``; NaNs differ.

    >>> verdict(1.02, 1.0, 0.99, 1.01, decimals=1)   # 1.0 printed: +-0.05 of rounding
    'match'
    >>> verdict(1.02, 1.0, 0.99, 1.01, decimals=3)
    'differs'
    """
    if any(math.isnan(x) for x in (thesis, ours, ci_low, ci_high)):
        return "differs"
    slack = 0.5 * 10.0 ** (-decimals)
    return "match" if ci_low - slack <= thesis <= ci_high + slack else "differs"


@dataclass(frozen=True)
class Row:
    """One line of ``rows.csv``."""

    table: str
    row: str
    method: str
    scenario: str
    sensing: str
    metric: str
    thesis: float
    ours: float
    ci_low: float
    ci_high: float
    verdict: str
    reason: str

    def values(self) -> Tuple[Any, ...]:
        """The fields in :data:`COLUMNS` order."""
        return tuple(getattr(self, c) for c in COLUMNS)


@dataclass(frozen=True)
class Evidence:
    """An experiment's result for one (table row, metric): what moved the number.

    ``ours``/``ci_low``/``ci_high`` are the rerun's; ``name`` the experiment's short
    name, ``reason`` the cause and the report section that shows it.
    """

    table: str
    method: str
    sensing: str
    scenario: str
    metric: str
    ours: float
    ci_low: float
    ci_high: float
    reason: str
    name: str = ""
    #: False when the same experiment's rerun of the same thesis row misses another of
    #: the row's metrics: one setting explains a row only if it reproduces all of it
    #: (:func:`whole_rows`).
    whole_row: bool = True
    #: False for a sensitivity experiment (:attr:`iavoid.causes.Experiment.sensitivity`):
    #: a setting the thesis's text and code both contradict, shown but never a cause.
    explains: bool = True


@dataclass(frozen=True)
class Inconsistency:
    """A thesis number contradicted by the thesis itself (its own tables or text)."""

    table: str
    method: str
    sensing: str
    scenario: str
    metric: str
    reason: str


def classify(
    table: str,
    label: str,
    method: str,
    scenario: str,
    sensing: str,
    metric: str,
    thesis: float,
    values: Any,
    *,
    decimals: int,
    evidence: Sequence[Evidence] = (),
    inconsistencies: Sequence[Inconsistency] = (),
) -> Row:
    """The :class:`Row` of one thesis number given our per-run ``values``.

    Computation times are ``explained`` (:data:`TIME_REASON`). Otherwise a match is
    ``match``; a mismatch is ``explained`` by the first piece of ``evidence`` for the
    same (table, method, sensing, scenario, metric) whose rerun matches the thesis,
    reproduces the whole row (``Evidence.whole_row``) and may explain
    (``Evidence.explains``: not a sensitivity test), or by an :class:`Inconsistency`
    of the thesis; else ``differs`` (its reason lists the experiments tried and where
    they moved the number).

    >>> r = classify("6.4", "VO", "vo", "direct2d", "representative", "collisions",
    ...              0.856, [2.0] * 10, decimals=4,
    ...              evidence=[Evidence("6.4", "vo", "representative", "direct2d",
    ...                        "collisions", 0.86, 0.80, 0.92, "turn rate 0.5 (section X)")])
    >>> r.verdict, r.reason
    ('explained', 'turn rate 0.5 (section X): the rerun gives 0.8600 [0.8000, 0.9200]')
    """
    mean, lo, hi = interval(values)
    key = (table, method, sensing, scenario, metric)

    def row(v: str, reason: str) -> Row:
        return Row(table, label, method, scenario, sensing, metric, thesis, mean, lo, hi, v, reason)

    if metric in TIME_METRICS:
        return row("explained", TIME_REASON)
    if verdict(thesis, mean, lo, hi, decimals=decimals) == "match":
        return row("match", "")
    tried: List[str] = []
    for e in evidence:
        if (e.table, e.method, e.sensing, e.scenario, e.metric) != key:
            continue
        moved = f"{e.ours:.{decimals}f} [{e.ci_low:.{decimals}f}, {e.ci_high:.{decimals}f}]"
        hit = verdict(thesis, e.ours, e.ci_low, e.ci_high, decimals=decimals) == "match"
        if hit and e.whole_row and e.explains:
            return row("explained", f"{e.reason}: the rerun gives {moved}")
        note = ""
        if hit:
            note = (
                " (misses another metric of the row)"
                if not e.whole_row
                else " (matches, but a sensitivity test, not the thesis's setting)"
            )
        tried.append(f"{e.name or e.reason} {e.ours:.{decimals}f}{note}")
    for c in inconsistencies:
        if (c.table, c.method, c.sensing, c.scenario, c.metric) == key:
            return row("explained", c.reason)
    return row(
        "differs", "no experiment matches (ours with it: " + ", ".join(tried) + ")" if tried else ""
    )


def whole_rows(
    evidence: Sequence[Evidence], thesis: Mapping[Any, Tuple[float, int]]
) -> List[Evidence]:
    """``evidence`` with ``whole_row`` False for every piece whose experiment (``name``)
    misses, on the same thesis row, any metric it reran: a setting that reproduces a
    row's collisions but not its separations is not the row's setup.

    ``thesis`` maps (table, method, sensing, scenario, metric) to (thesis value,
    decimals).

    >>> k = ("6.4", "vo", "representative", "direct2d")
    >>> ev = [Evidence(*k, "collisions", 0.86, 0.8, 0.9, "x", "turn"),
    ...       Evidence(*k, "min_separation", 0.5, 0.4, 0.6, "x", "turn")]
    >>> th = {(*k, "collisions"): (0.856, 3), (*k, "min_separation"): (1.01, 3)}
    >>> [e.whole_row for e in whole_rows(ev, th)]
    [False, False]
    """

    def hit(e: Evidence) -> bool:
        got = thesis.get((e.table, e.method, e.sensing, e.scenario, e.metric))
        if got is None:
            return True
        value, decimals = got
        return verdict(value, e.ours, e.ci_low, e.ci_high, decimals=decimals) == "match"

    missed = {(e.table, e.method, e.sensing, e.scenario, e.name) for e in evidence if not hit(e)}
    return [
        replace(e, whole_row=(e.table, e.method, e.sensing, e.scenario, e.name) not in missed)
        for e in evidence
    ]


def table_rows(
    results: Iterable[Any],
    evidence: Sequence[Evidence] = (),
    inconsistencies: Sequence[Inconsistency] = (),
) -> List[Row]:
    """Every thesis number of the reproduced tables (``iavoid.reproduce.TableResult``s)
    as :class:`Row` s, in table order.

    Evidence counts only for whole rows (:func:`whole_rows`). Besides
    ``inconsistencies``, :func:`self_contradictions` adds the thesis's own
    contradictions: two tables giving different numbers for the same scenario, method,
    sensing and metric (Tables 6.2 B and 6.8). When we match (or explain) one of them,
    the other is explained by that contradiction.
    """
    results = list(results)
    thesis = {
        (res.table.number, r.method, r.sensing, r.scenario, col): (
            float(r.values[col]),
            res.table.decimals,
        )
        for res in results
        for r in res.table.rows
        for col in res.table.columns
        if col not in NOT_METRICS
    }
    evidence = whole_rows(evidence, thesis)
    out: List[Row] = []
    for res in results:
        t = res.table
        f = res.frame
        for r in t.rows:
            sub = f[
                (f["scenario"] == r.scenario)
                & (f["method"] == r.method)
                & (f["sensing"] == r.sensing)
            ]
            for col in t.columns:
                if col in NOT_METRICS:
                    continue
                values = sub[col].to_numpy() if col in sub else np.array([])
                out.append(
                    classify(
                        t.number,
                        r.label,
                        r.method,
                        r.scenario,
                        r.sensing,
                        col,
                        float(r.values[col]),
                        values,
                        decimals=t.decimals,
                        evidence=evidence,
                        inconsistencies=inconsistencies,
                    )
                )
    return self_contradictions(out)


def self_contradictions(rows: Sequence[Row]) -> List[Row]:
    """``rows`` with each ``differs`` row explained when another table's row of the same
    (scenario, method, sensing, metric) has a different thesis value and is matched or
    explained by an experiment: one setup cannot reproduce both numbers.

    >>> a = Row("6.2", "ORCA (B)", "orca", "ten_agent", "representative", "collisions",
    ...         6.881, 2.0, 1.9, 2.1, "differs", "")
    >>> b = Row("6.8", "ORCA", "orca", "ten_agent", "representative", "collisions",
    ...         1.98, 2.0, 1.9, 2.1, "match", "")
    >>> self_contradictions([a, b])[0].verdict
    'explained'
    """
    out = list(rows)
    for i, r in enumerate(out):
        if r.verdict != "differs":
            continue
        for q in rows:
            same = (q.scenario, q.method, q.sensing, q.metric) == (
                r.scenario,
                r.method,
                r.sensing,
                r.metric,
            )
            solid = q.verdict == "match" or (
                q.verdict == "explained" and "contradicts" not in q.reason
            )
            if same and q.table != r.table and q.thesis != r.thesis and solid:
                out[i] = replace(
                    r,
                    verdict="explained",
                    reason=(
                        f"the thesis contradicts itself: its Table {q.table} gives "
                        f"{q.thesis:g} for the same scenario, method and sensing, which we "
                        f"{'match' if q.verdict == 'match' else 'explain'} (section "
                        f"'Verdicts (rows.csv)')"
                    ),
                )
                break
    return out


def stats_by_key(rows: Sequence[Row]) -> Mapping[Tuple[str, str, str, str, str], Tuple[float, ...]]:
    """Our (mean, low, high) by (table, method, sensing, scenario, metric)."""
    return {
        (r.table, r.method, r.sensing, r.scenario, r.metric): (r.ours, r.ci_low, r.ci_high)
        for r in rows
    }


def _cell(x: Any) -> str:
    if isinstance(x, float):
        return "" if math.isnan(x) else repr(round(x, 6))
    return str(x)


def to_csv(rows: Sequence[Row]) -> str:
    """``rows.csv`` text: a header of :data:`COLUMNS`, then one line per row.

    >>> print(to_csv([Row("6.2", "VO (A)", "vo", "ten_agent", "ideal", "collisions",
    ...                   9.203, 9.1, 9.0, 9.2, "differs", "")]).splitlines()[1])
    6.2,VO (A),vo,ten_agent,ideal,collisions,9.203,9.1,9.0,9.2,differs,
    """
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for r in rows:
        w.writerow([_cell(x) for x in r.values()])
    return buf.getvalue()


def write_csv(rows: Sequence[Row], path: Union[str, Path]) -> Path:
    """Write ``rows.csv`` (atomically) and return its path."""
    p = Path(path)
    data = to_csv(rows).encode("utf-8")
    atomic_write(p, lambda f: f.write(data))
    return p


def read_csv(path: Union[str, Path]) -> List[Mapping[str, str]]:
    """The rows of a ``rows.csv`` as dicts of strings."""
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def counts(rows: Sequence[Row], metrics: Optional[Sequence[str]] = None) -> Mapping[str, int]:
    """How many rows have each verdict (optionally only for some metrics).

    >>> counts([Row("6.2", "VO", "vo", "s", "ideal", "collisions", 1, 1, 1, 1, "match", "")])
    {'match': 1, 'explained': 0, 'differs': 0}
    """
    keep = [r for r in rows if metrics is None or r.metric in metrics]
    return {v: sum(r.verdict == v for r in keep) for v in VERDICTS}


def markdown(rows: Sequence[Row]) -> str:
    """The verdict table as Markdown (the same content as ``rows.csv``)."""

    def num(x: float) -> str:
        return "–" if math.isnan(x) else f"{x:.4g}"

    header = ["Table", "Row", "Metric", "Thesis", "Ours", "95 % interval", "Verdict", "Reason"]
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for r in rows:
        reason = "time: machine and language" if r.metric in TIME_METRICS else r.reason
        ci = f"[{num(r.ci_low)}, {num(r.ci_high)}]"
        cells = [r.table, r.row, r.metric, num(r.thesis), num(r.ours), ci]
        cells += [f"**{r.verdict}**", reason]
        lines.append("| " + " | ".join(c.replace("|", "/") for c in cells) + " |")
    return "\n".join(lines)
