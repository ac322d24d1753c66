"""MkDocs hook: the figures and tables of the docs, made by running iavoid at build time.

Nothing generated is checked in: each build simulates a few seeded runs (seconds),
draws the figures into a temporary folder that the site serves as ``figures/``, and
replaces each ``<!-- generated: NAME -->`` line of a page with the table ``NAME``.
The same seeds give the same figures and tables on every build.

It also holds the pages to the code: every parameter that a method accepts
(``iavoid.method_params``, from Rust) must be named on that method's page, and every
TOML block of a page must load as a scenario (``iavoid.scenarios.loads``).
"""

from __future__ import annotations

import re
import shutil
import tempfile
from pathlib import Path
from typing import Any, Callable, Dict, List

from mkdocs.exceptions import PluginError
from mkdocs.structure.files import File, Files

import iavoid
from iavoid import obstacle_plots, plots, report, scenarios

_OUT = Path(tempfile.mkdtemp(prefix="iavoid-docs-"))
_TABLES: Dict[str, str] = {}
_MARK = re.compile(r"^<!-- generated: ([a-z0-9_-]+) -->$", re.MULTILINE)
_TOML = re.compile(r"^```toml\n(.*?)^```$", re.MULTILINE | re.DOTALL)

#: The reproduction page's sample report: one thesis table, these runs, no sweeps or reruns.
REPORT_TABLE = "6.4"
REPORT_RUNS = 20

#: The tutorial's comparison: every method, both sensing conditions, these runs.
TUTORIAL_SCENARIO = "four_agent"
TUTORIAL_RUNS = 20
TUTORIAL_SEED = 1


def _table(header: List[str], rows: List[List[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _tutorial() -> None:
    results: Dict[str, Dict[str, Any]] = {"ideal": {}, "representative": {}}
    for sensing, by_method in results.items():
        for method in iavoid.METHODS:
            by_method[method] = iavoid.run(
                TUTORIAL_SCENARIO,
                method,
                sensing=sensing,
                seed=TUTORIAL_SEED,
                runs=TUTORIAL_RUNS,
            )
        plots.comparison_figure(
            by_method,
            path=_OUT / f"tutorial-{sensing}.png",
            title=f"{TUTORIAL_SCENARIO}, {sensing} sensing, {TUTORIAL_RUNS} runs",
        )
    rows = []
    for method in iavoid.METHODS:
        row = [method]
        for sensing in ("ideal", "representative"):
            m = results[sensing][method].mean()
            row += [f"{m['collisions']:.2f}", f"{m['min_separation']:.2f}"]
        row.append(f"{results['representative'][method].mean()['waypoints']:.2f}")
        rows.append(row)
    _TABLES["tutorial"] = _table(
        [
            "method",
            "collisions (A)",
            "min sep. m (A)",
            "collisions (B)",
            "min sep. m (B)",
            "waypoints (B)",
        ],
        rows,
    )
    for method in ("orca", "ia"):
        one = iavoid.run(
            TUTORIAL_SCENARIO,
            method,
            sensing="representative",
            seed=TUTORIAL_SEED,
            runs=1,
            record=True,
        )
        plots.trajectory_figure(one, path=_OUT / f"tutorial-trajectory-{method}.png")


def _first_run() -> None:
    result = iavoid.run("direct2d", "ia", sensing="representative", seed=0, runs=20)
    mean = result.mean()
    _TABLES["first-run"] = _table(
        ["metric", "mean over 20 runs"],
        [[k, f"{mean[k]:.3g}"] for k in ("collisions", "min_separation", "waypoints")],
    )
    one = iavoid.run("direct2d", "ia", sensing="representative", seed=0, runs=1, record=True)
    plots.trajectory_figure(one, path=_OUT / "first-run.png")


def _parameters() -> None:
    for method in iavoid.METHODS:
        names = iavoid.method_params(method)
        _TABLES[f"params-{method}"] = ", ".join(f"`{n}`" for n in names)


def _report() -> None:
    """The report ``iavoid reproduce`` writes, for one table: its Markdown one heading
    level down under the page's own, its figures served as ``figures/report-*.png``."""
    out = Path(tempfile.mkdtemp(prefix="iavoid-docs-report-"))
    readme = report.reproduce(
        REPORT_RUNS,
        out,
        tables=[REPORT_TABLE],
        scalability=False,
        experiments=False,
        quiet=True,
    )
    for png in sorted((out / "figures").glob("*.png")):
        shutil.copyfile(png, _OUT / f"report-{png.name}")
    lines = readme.read_text(encoding="utf-8").splitlines()
    if lines and lines[0].startswith("# "):
        lines = lines[1:]
    text = "\n".join("##" + ln if ln.startswith("#") else ln for ln in lines)
    _TABLES["report"] = text.replace("](figures/", "](figures/report-")
    shutil.rmtree(out, ignore_errors=True)


#: The obstacles page's figures: one ideal-sensing run (seed 0) of each, per method.
OBSTACLE_FIGURES = (
    ("doorway", "orca"),
    ("doorway", "ia"),
    ("window3d", "orca"),
    ("window3d", "ia"),
)


def _obstacles() -> None:
    for name, method in OBSTACLE_FIGURES:
        one = iavoid.run(name, method, sensing="ideal", seed=0, runs=1, record=True)
        obstacle_plots.obstacle_figure(one, path=_OUT / f"obstacles-{name}-{method}.png")


_STEPS: List[Callable[[], None]] = [_first_run, _tutorial, _parameters, _report, _obstacles]


def on_pre_build(config: Any) -> None:
    for step in _STEPS:
        step()


def on_files(files: Files, config: Any) -> Files:
    for path in sorted(_OUT.glob("*.png")):
        files.append(File.generated(config, f"figures/{path.name}", abs_src_path=str(path)))
    return files


def on_page_markdown(markdown: str, page: Any, config: Any, files: Files) -> str:
    def fill(match: "re.Match[str]") -> str:
        name = match.group(1)
        if name not in _TABLES:
            raise PluginError(f"{page.file.src_uri}: no generated table {name!r}")
        return _TABLES[name]

    src = page.file.src_uri
    if src.startswith("methods/") and src != "methods/index.md":
        method = Path(src).stem
        missing = [n for n in iavoid.method_params(method) if f"`{n}`" not in markdown]
        if missing:
            raise PluginError(f"{src}: parameters of {method} not documented: {missing}")
    for block in _TOML.findall(markdown):
        try:
            scenarios.loads(block)
        except ValueError as e:
            raise PluginError(f"{src}: a TOML block is not a valid scenario: {e}") from None
    return _MARK.sub(fill, markdown)
