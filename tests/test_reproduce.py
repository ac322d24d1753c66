"""The thesis data file and the reproduction report."""

from __future__ import annotations

import math
import os
import re
from pathlib import Path
from typing import Any, Dict, List, Tuple

import numpy as np
import pandas as pd
import pytest

import iavoid
from iavoid import cli, report, reproduce, scenarios
from iavoid import montecarlo as mc

#: The thesis as text (outside the repository): the path in IAVOID_THESIS_TEXT, if set.
THESIS = Path(os.environ.get("IAVOID_THESIS_TEXT", ""))


def _table(n: str) -> reproduce.ThesisTable:
    return reproduce.thesis_table(n)


def _value(n: str, method: str, col: str, sensing: str = "representative", scen: str = "") -> float:
    for r in _table(n).rows:
        if r.method == method and r.sensing == sensing and (not scen or r.scenario == scen):
            return float(r.values[col])
    raise KeyError((n, method, col, sensing))


def test_data_file_structure() -> None:
    tables = reproduce.thesis_tables()
    assert [t.number for t in tables] == ["6.2", "6.4", "6.6", "6.8", "7.6"]
    assert [len(t.rows) for t in tables] == [8, 6, 6, 5, 3]
    known = set(scenarios.names())
    for t in tables:
        assert len(t.columns) == len(t.labels)
        assert t.caption.startswith(("The ", "A comparison"))
        for r in t.rows:
            assert set(r.values) == set(t.columns)
            assert r.method in iavoid.METHODS
            assert r.scenario in known
            assert (r.condition, r.sensing) in (("A", "ideal"), ("B", "representative"))
    # Table 6.2 has both conditions for the four VO-family methods; the others only B.
    t62 = _table("6.2")
    assert sorted((r.condition, r.method) for r in t62.rows) == sorted(
        (c, m) for c in "AB" for m in ("vo", "rvo", "hrvo", "orca")
    )
    assert {r.condition for t in tables[1:] for r in t.rows} == {"B"}
    assert [r.scenario for r in _table("7.6").rows] == ["overlap3d", "direct3d", "three_agent3d"]


def test_data_file_spot_checks_against_the_prose() -> None:
    """Numbers the thesis's text quotes (section 6.4.2, 6.6.2, 6.6.3, 7.6.5 captions)."""
    # "reduce the mean number of collisions to 3.140 ... mean of 9.203 ... using the VO"
    assert _value("6.2", "rvo", "collisions", "ideal") == 3.140
    assert _value("6.2", "vo", "collisions", "ideal") == 9.203
    # "reduced further to an average of 0.053" (HRVO), "averaging 0.038" (ORCA)
    assert _value("6.2", "hrvo", "collisions", "ideal") == 0.053
    assert _value("6.2", "orca", "collisions", "ideal") == 0.038
    # "a mean increase of 4.003 collisions over the HRVO approach" (ORCA B - HRVO B)
    diff = _value("6.2", "orca", "collisions") - _value("6.2", "hrvo", "collisions")
    assert round(diff, 3) == 4.003
    # "a mean increase in computation time of 0.051ms" (B - A, averaged over methods)
    inc = np.mean(
        [
            _value("6.2", m, "solver_ms_mean") - _value("6.2", m, "solver_ms_mean", "ideal")
            for m in ("vo", "rvo", "hrvo", "orca")
        ]
    )
    assert round(float(inc), 3) == 0.051
    # "the measurement uncertainty induced 1.0880 collisions on average" (ORCA, 6.6)
    assert _value("6.6", "orca", "collisions") == 1.0880
    # "an increased mean collision rate of 39.4%" of ten agents; "0.5683m" (IA, 6.8)
    assert _value("6.8", "ia", "collisions") / 10 == pytest.approx(0.394)
    assert _value("6.8", "ia", "min_separation") == 0.5683
    # Table 7.6's caption: "a minimum of 1.775m separation"
    assert min(r.values["min_separation"] for r in _table("7.6").rows) == 1.775
    assert all(r.values["collisions"] == 0.0 for r in _table("7.6").rows)
    # Tables 6.4-6.8: direct 2D IA 0 collisions, min sep 2.63 m; IA 1.03/2.73/6.26 ms.
    assert _value("6.4", "ia", "collisions") == 0.0
    assert round(_value("6.4", "ia", "min_separation"), 2) == 2.63
    times = [_value(n, "ia", "solver_ms_mean") for n in ("6.4", "6.6", "6.8")]
    assert times == [1.03, 2.73, 6.26]


def _markdown_table_before(lines: List[str], caption: str) -> List[List[str]]:
    """The rows of the last Markdown table above the caption line."""
    idx = next(i for i, ln in enumerate(lines) if ln.lstrip("*").startswith(caption))
    j = idx - 1
    while j >= 0 and not lines[j].startswith("|"):
        j -= 1
    block = []
    while j >= 0 and lines[j].startswith("|"):
        block.append(lines[j])
        j -= 1
    rows = [[c.strip() for c in ln.strip().strip("|").split("|")] for ln in reversed(block)]
    return [r for r in rows[1:] if not set("".join(r)) <= set("-: ")]  # drop header, rule


def _numbers(cells: List[str]) -> List[float]:
    return [float(c) for c in cells if re.fullmatch(r"-?\d+\.\d+", c)]


@pytest.mark.skipif(not THESIS.is_file(), reason="IAVOID_THESIS_TEXT names no thesis text")
def test_data_file_matches_the_thesis_tables_exactly() -> None:
    lines = THESIS.read_text(encoding="utf-8").splitlines()
    for t in reproduce.thesis_tables():
        rows = _markdown_table_before(lines, f"Table {t.number}:")
        if t.number == "7.6":  # transposed: one row per statistic, one column per scenario
            assert len(rows) == len(t.columns)
            for k, row in enumerate(rows):
                assert row[0] == t.labels[k]
                assert _numbers(row[1:]) == [r.values[t.columns[k]] for r in t.rows]
                # the thesis prints exactly `decimals` decimals
                assert all(len(c.split(".")[1]) == t.decimals for c in row[1:])
            continue
        printed: List[Tuple[str, List[float]]] = []
        condition = "B"
        for row in rows:
            if "Condition A" in row[0]:
                condition = "A"
                continue
            if "Condition B" in row[0]:
                condition = "B"
                continue
            printed.append((condition + ":" + row[0], _numbers(row[1:])))
            assert all(len(c.split(".")[1]) == t.decimals for c in row[1:])
        ours = [(r.condition + ":" + r.label, [r.values[c] for c in t.columns]) for r in t.rows]
        assert printed == ours, t.number
        labels = _markdown_table_before(lines, f"Table {t.number}:")
        assert labels  # the table exists right above its caption
        # The caption stored is the thesis's caption.
        cap = next(ln for ln in lines if ln.lstrip("*").startswith(f"Table {t.number}:"))
        cap_text = " ".join(cap.split(":", 1)[1].replace("*", "").split())
        assert cap_text == t.caption


def test_ring3d_scenario_generalises_table_7_5() -> None:
    s3 = scenarios.loads(reproduce.ring3d_toml(3))
    ref = scenarios.get("three_agent3d")
    assert s3.dim == 3 and s3.n_agents == 3
    np.testing.assert_allclose(s3.positions, ref.positions, atol=5e-3)  # table: 2 decimals
    np.testing.assert_allclose(s3.velocities, ref.velocities, atol=5e-3)
    np.testing.assert_allclose(s3.waypoints, ref.waypoints, atol=1e-9)
    for field in ("dt", "neighbor_dist", "turn_rate", "max_steps"):
        assert getattr(s3, field) == getattr(ref, field)
    s7 = scenarios.loads(reproduce.ring3d_toml(7))
    np.testing.assert_allclose(np.linalg.norm(s7.positions, axis=1), 10.0)
    np.testing.assert_allclose(s7.waypoints[:, 0], -1.5 * s7.positions)
    assert s7.max_neighbors == 6


def _table_frame(out: Path, number: str) -> pd.DataFrame:
    # One results file per option set (the thesis IA rows run the "thesis" preset, in
    # options<k>/); the iavoid-default rows are apart.
    where = out / "tables" / number
    files = [where / mc.RESULTS_FILE] + sorted(where.glob(f"options*/{mc.RESULTS_FILE}"))
    return pd.concat([pd.read_parquet(f) for f in files if f.exists()], ignore_index=True)


def _means_from_parquet(out: Path, number: str) -> Dict[Tuple[str, str, str], pd.Series]:
    df = _table_frame(out, number)
    return {k: g for k, g in df.groupby(["scenario", "method", "sensing"])}  # type: ignore[misc]


@pytest.fixture(scope="module")
def small_report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("report")
    sweeps = [
        reproduce.Sweep("ORCA B", "orca", "representative", 2, (2, 3), "6.8"),
        reproduce.Sweep("2D IA B", "ia", "representative", 2, (2, 3), "6.23"),
        reproduce.Sweep("3D IA B", "ia", "representative", 3, (2, 3), "7.13"),
        reproduce.Sweep(
            "2D IA B (iavoid default)", "ia", "representative", 2, (2, 3), "6.23", True
        ),
    ]
    report.reproduce(3, out, seed=5, steps=40, chunk_size=2, sweeps=sweeps, quiet=True)
    return out


def test_report_has_every_table_with_thesis_and_our_numbers(small_report: Path) -> None:
    text = (small_report / "README.md").read_text(encoding="utf-8")
    for t in reproduce.thesis_tables():
        assert f"## Table {t.number} " in text
        section = text.split(f"## Table {t.number} ")[1].split("\n## ")[0]
        groups = _means_from_parquet(small_report, t.number)
        for r in t.rows:
            line = next(
                ln
                for ln in section.splitlines()
                if ln.startswith(f"| {reproduce.row_name(t, r)} | {r.condition} |")
            )
            g = groups[(r.scenario, r.method, r.sensing)]
            assert len(g) == 3
            for col in t.columns:
                theirs = f"{r.values[col]:.{t.decimals}f}"
                if col == "agents":
                    ours = str(scenarios.get(r.scenario).n_agents)
                else:
                    ours = f"{g[col].mean():.{t.decimals}f}"
                assert f"{theirs} / **{ours}" in line, (t.number, r.label, col, line)
        for d in reproduce.DEVIATIONS[t.number]:
            assert d in section
    for d in reproduce.DEVIATIONS["all"]:
        assert d in text
    assert "## Scalability" in text and "## Timing" in text
    # Tables 6.2 (B) and 6.8 share cells: the same runs, so the same numbers.
    a = _means_from_parquet(small_report, "6.2")
    b = _means_from_parquet(small_report, "6.8")
    key = ("ten_agent", "orca", "representative")
    pd.testing.assert_frame_equal(
        mc.deterministic(a[key]).reset_index(drop=True),
        mc.deterministic(b[key]).reset_index(drop=True),
    )


def test_report_figures_exist_and_are_images(small_report: Path) -> None:
    text = (small_report / "README.md").read_text(encoding="utf-8")
    refs = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    for n in ("6.2", "6.4", "6.6", "6.8", "7.6"):
        assert f"figures/table_{n}_collisions.png" in refs
        assert f"figures/table_{n}_min_separation.png" in refs
    for scen in ("direct2d", "four_agent", "ten_agent", "overlap3d", "direct3d", "three_agent3d"):
        assert any(r.startswith(f"figures/trajectory_{scen}__ia__") for r in refs), scen
    assert "figures/scalability_collisions.png" in refs
    for ref in refs:
        data = (small_report / ref).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, ref


def test_default_ia_rows_beside_the_thesis_rows_without_verdicts(small_report: Path) -> None:
    text = (small_report / "README.md").read_text(encoding="utf-8")
    label = reproduce.DEFAULT_IA_LABEL
    for t in reproduce.thesis_tables():
        section = text.split(f"## Table {t.number} ")[1].split("\n## ")[0]
        extra = [ln for ln in section.splitlines() if ln.startswith(f"| {label}")]
        assert len(extra) == len(reproduce.default_ia_cells(t)), t.number
        assert all("| – / **" in ln and ln.endswith("| 3 |") for ln in extra)
    df = mc.load(small_report / "tables" / "6.6" / "iavoid_default")
    assert set(df["method"]) == {"ia"} and set(df["scenario"]) == {"four_agent"}
    # Verdicts only for thesis numbers: one rows.csv line per thesis number.
    from iavoid import verdicts

    rows = verdicts.read_csv(small_report / "rows.csv")
    assert all(label not in r["row"] for r in rows)
    n = sum(
        len([c for c in t.columns if c != "agents"]) * len(t.rows)
        for t in reproduce.thesis_tables()
    )
    assert len(rows) == n
    scal = text.split("## Scalability")[1].split("\n## ")[0]
    assert "| 2D IA B (iavoid default) | Fig. 6.23 |" in scal
    assert "| thesis: 2D IA B (iavoid default)" not in scal
    # The default-IA curve ran with params=None, in its own output directory.
    sweep = mc.load(small_report / "sweeps" / "2d_ia_b_iavoid_default")
    assert set(sweep["method"]) == {"ia"} and len(sweep) == 6


def test_report_trajectory_seed_replays_run_0(small_report: Path) -> None:
    text = (small_report / "README.md").read_text(encoding="utf-8")
    m = re.search(r"`iavoid run four_agent --method ia --sensing representative --seed (\d+)", text)
    assert m is not None
    df = _table_frame(small_report, "6.6")
    row = df[(df["method"] == "ia") & (df["run"] == 0)].iloc[0]
    assert int(m.group(1)) == int(row["seed"])


def test_reproduce_resumes_without_recomputing(small_report: Path) -> None:
    chunks = small_report / "chunks"
    before = {p.name: p.stat().st_mtime_ns for p in chunks.iterdir()}
    calls: List[Any] = []

    def spy(*args: Any, **kwargs: Any) -> Any:
        calls.append(kwargs.get("record"))
        return iavoid.run(*args, **kwargs)

    sweeps = [reproduce.Sweep("ORCA B", "orca", "representative", 2, (2, 3), "6.8")]
    report.reproduce(
        3,
        small_report,
        seed=5,
        steps=40,
        chunk_size=2,
        sweeps=sweeps,
        quiet=True,
        runner=spy,
        figures=False,
    )
    assert calls == []  # every chunk was on disk
    after = {p.name: p.stat().st_mtime_ns for p in chunks.iterdir()}
    assert after == before


def test_reproduce_rejects_bad_arguments(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="unknown table"):
        report.reproduce(2, tmp_path / "r", tables=["6.3"])
    with pytest.raises(ValueError, match="scalability_runs"):
        report.reproduce(2, tmp_path / "r", scalability_runs=0)
    assert not (tmp_path / "r").exists()


def test_cli_reproduce_and_mc(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "rep"
    argv = [
        "reproduce",
        "--runs",
        "2",
        "--steps",
        "20",
        "--tables",
        "6.4",
        "--no-scalability",
        "--no-figures",
        "--quiet",
        "--out",
        str(out),
    ]
    assert cli.main(argv) == 0
    text = (out / "README.md").read_text(encoding="utf-8")
    assert "## Table 6.4 " in text and "## Table 6.2 " not in text
    assert (
        cli.main(
            [
                "mc",
                "direct2d",
                "--methods",
                "vo,orca",
                "--sensing",
                "ideal",
                "--runs",
                "3",
                "--steps",
                "20",
                "--quiet",
                "--out",
                str(tmp_path / "mc"),
            ]
        )
        == 0
    )
    printed = capsys.readouterr().out
    assert "6 runs" in printed
    df = mc.load(tmp_path / "mc")
    assert sorted(set(df["method"])) == ["orca", "vo"] and len(df) == 6
    # Missing extras and bad options are reported as errors, not tracebacks.
    with pytest.raises(SystemExit) as exc:
        cli.main(["mc", "direct2d", "--runs", "0", "--out", str(tmp_path / "bad")])
    assert exc.value.code == 2
    assert "runs must be >= 1" in capsys.readouterr().err


def test_our_numbers_are_finite(small_report: Path) -> None:
    df = _table_frame(small_report, "6.4")
    for col in ("collisions", "waypoints", "min_separation", "solver_ms_mean"):
        assert np.all(np.isfinite(df[col].to_numpy())), col
    assert all(math.isfinite(x) for x in df["seed"].astype(float))


def test_scalability_section_shows_the_thesis_points(small_report: Path) -> None:
    text = (small_report / "README.md").read_text(encoding="utf-8")
    section = text.split("## Scalability")[1].split("\n## ")[0]
    row = next(ln for ln in section.splitlines() if ln.startswith("| thesis: ORCA B |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[2] == "0.484 (Table 6.4)" and cells[3] == "–"  # n = 2 given, n = 3 not
    assert "effective up to six agents" in section
    points = reproduce.thesis_curve_points()
    assert points[("ia", "representative", 3, 2)] == [(0.0, "Table 7.6")]
    assert points[("ia", "representative", 2, 10)] == [(3.94, "Table 6.8")]
    assert ("ia", "representative", 2, 6) not in points  # the thesis gives no number there


def test_thesis_ia_rows_use_the_thesis_parameters() -> None:
    assert reproduce.cell_options("orca") == {}
    from iavoid import presets

    assert reproduce.IA_PARAMS == ("thesis" if "thesis" in presets.PRESETS else None)
    if reproduce.IA_PARAMS is None:
        assert reproduce.cell_options("ia") == {}
    else:
        assert reproduce.cell_options("ia") == {"params": reproduce.IA_PARAMS}
    sweeps = reproduce.default_sweeps()
    assert {s.figure for s in sweeps if s.default_ia} == {"6.8", "6.23", "7.13"}
    assert all(s.method == "ia" for s in sweeps if s.default_ia)


def test_twin_tables_say_which_ten_agent_table_ours_are_closer_to() -> None:
    """Tables 6.2 B and 6.8 disagree on the same cells; the report says, number by
    number, which one our runs are closer to (both when both are inside our interval)."""
    import pandas as pd

    from iavoid import report

    t62, t68 = reproduce.thesis_table("6.2"), reproduce.thesis_table("6.8")
    rows = []
    for m, coll in (("orca", 6.5), ("vo", 3.4), ("rvo", 8.0)):
        for k in range(200):
            rows.append(dict(scenario="ten_agent", method=m, sensing="representative",
                             collisions=coll + (k % 2) * 0.01, min_separation=0.7983))  # fmt: skip
    frame = pd.DataFrame(rows)
    res = [reproduce.TableResult(t, frame, {}, {}, 0.0) for t in (t62, t68)]
    got = {(r[0], r[1]): r[-1] for r in report.twin_tables(res)}
    assert got[("ORCA", "collisions")] == "6.2"  # 6.5 is nearer 6.881 than 1.98
    assert got[("VO", "collisions")] == "6.8"  # 3.4 against 7.749 / 3.409
    assert got[("ORCA", "min_separation")] == "6.8"  # exactly 6.8's 0.7983
    assert got[("RVO", "collisions")] == "6.2"  # 8.0 against 9.38 / 1.996
    assert ("HRVO", "collisions") not in got  # no runs of HRVO: not listed
    assert report.twin_tables(res[:1]) == []
