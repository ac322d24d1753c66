"""Experiments that test why a reproduced number differs from the thesis's.

Each :class:`Experiment` is one hypothesis about what the thesis's setup did
differently from ours (most come from reading its reference code, OpenMAS, whose
files each hypothesis names), expressed as options of :func:`iavoid.run` that are never
defaults. :func:`run_experiments` reruns the thesis rows the hypothesis concerns with
those options (same seeds, the shared chunk store) and returns, per row and metric,
the rerun's mean and 95 % interval as :class:`iavoid.verdicts.Evidence`: a row whose
rerun matches the thesis becomes ``explained`` (:func:`iavoid.verdicts.classify`).

>>> [e.name for e in EXPERIMENTS][:3]
['code-turn-rate', 'code-position-lag', 'code-neighbour-horizon']
>>> e = experiment("code-turn-rate")
>>> e.options["turn_rate"], e.applies("6.4", "vo", "representative")
(0.5, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Set, Tuple

from iavoid import montecarlo as mc
from iavoid.montecarlo import Cell
from iavoid.verdicts import Evidence, interval, verdict

#: The VO family of the thesis's chapter 6 (OpenMAS classes agent_2D_VO and subclasses).
VO_FAMILY = ("vo", "rvo", "hrvo", "orca")

#: Metrics an experiment can explain (computation times are explained once elsewhere).
EXPLAINABLE = ("collisions", "waypoints", "min_separation", "max_separation")


def _rows(
    tables: Optional[Sequence[str]] = None,
    methods: Optional[Sequence[str]] = None,
    sensing: Optional[Sequence[str]] = None,
) -> Callable[[str, str, str], bool]:
    def pick(table: str, method: str, sens: str) -> bool:
        return (
            (tables is None or table in tables)
            and (methods is None or method in methods)
            and (sensing is None or sens in sensing)
        )

    return pick


@dataclass(frozen=True)
class Experiment:
    """One hypothesis, tested by rerunning some thesis rows with named options.

    Attributes:
        name: a slug (the report's section anchor is ``cause-<name>``).
        title: a short label used in ``rows.csv``'s reason.
        hypothesis: what the thesis's setup did differently, and where that is seen.
        options: keyword options of :func:`iavoid.run` for the rerun.
        applies: ``(table, method, sensing) -> bool``: the thesis rows it concerns.
        method: run the rows with this method instead (e.g. HRVO as VO), if set.
        sensing: run the rows under this sensing condition instead, if set.
        refuted: why the thesis itself rules the hypothesis out, if it does: a refuted
            experiment is not run and explains nothing; the report lists it.
        sensitivity: if set, why the setting cannot be the thesis's (its text and code
            both say otherwise): the experiment is run and reported, as a measure of
            what the row is sensitive to, but its reruns never explain a row.
    """

    name: str
    title: str
    hypothesis: str
    options: Mapping[str, Any] = field(default_factory=dict)
    applies: Callable[[str, str, str], bool] = field(default=_rows())
    method: Optional[str] = None
    sensing: Optional[str] = None
    refuted: str = ""
    sensitivity: str = ""

    @property
    def section(self) -> str:
        """The report's section heading of this experiment."""
        return f"{'Sensitivity' if self.sensitivity else 'Cause'}: {self.title}"

    @property
    def anchor(self) -> str:
        """The Markdown anchor of :attr:`section` (GitHub's rule)."""
        keep = "".join(c for c in self.section.lower() if c.isalnum() or c in " -_")
        return "#" + keep.replace(" ", "-")

    def cell(self, scenario: str, method: str, sensing: str) -> Cell:
        """The cell that reruns one thesis row under this experiment."""
        return Cell(scenario, self.method or method, self.sensing or sensing)


_TURN = {"turn_rate": 0.5}
_UNLIMITED = {"turn_rate": math.inf}
#: Why running HRVO as VO is ruled out (tested against the thesis's tables).
HRVO_AS_VO_REFUTED = (
    "Refuted by the thesis's own tables: with HRVO running as VO its HRVO rows would "
    "reproduce its VO rows (same code path, settings and scenario), but in every table "
    "that has both (6.2 A and B, 6.4, 6.6, 6.8) the thesis's HRVO collisions differ from "
    "its VO collisions by far more than their sampling error, so its HRVO runs predate the "
    "swap (OpenMAS 21be0e7, 2019-03-27)."
)
_LAG = {"code_position_lag": True}
_HORIZON = {"scenario_params": {"neighbor_dist": 10.0}}
#: The reference code's Monte-Carlo spread of initial positions in its concentric
#: scenario: the scenario's noiseFactor 0.1 plus the Monte-Carlo positionSigma 0.2, both
#: Gaussian on every agent and waypoint: sigma = sqrt(0.1^2 + 0.2^2).
CODE_MC_SIGMA = (0.1**2 + 0.2**2) ** 0.5
_MC = {"scenario_params": {"perturb_position": CODE_MC_SIGMA}}
#: The ten-agent tables (the concentric scenario).
TEN_AGENT_TABLES = ("6.2", "6.8")

#: The time step of the small-step sensitivity test (s) and its cycle limit, which keeps
#: the scenarios' 250 s of simulated time.
SMALL_DT = 0.05
_SMALL_STEP = {
    **_UNLIMITED,
    "scenario_params": {"dt": SMALL_DT, "max_steps": round(1000 * 0.25 / SMALL_DT)},
}
#: Why the small time step is not the thesis's setting.
SMALL_STEP_NOT_THESIS = (
    "Table 6.1 gives a sampling rate of 0.25 s and every Monte-Carlo script of the "
    "reference code (setup_monteCarlo_example.m of March 2019, example_setup_montecarlo.m "
    "of October 2019 to 2020) runs OpenMAS with dt = 0.25 s, so this shows what the row "
    "is sensitive to, not the thesis's setup."
)

#: Why exact velocities are not the thesis's condition B.
EXACT_VELOCITY_NOT_THESIS = (
    "Table 6.1 gives condition B a velocity noise of 0.5 m/s and section 6.4.1 applies it to "
    "the agent's and the obstacles' trajectories alike, so this shows how much of the "
    "condition-B numbers the velocity noise causes, not the thesis's setup."
)

#: The hypotheses tested, in report order.
EXPERIMENTS: Tuple[Experiment, ...] = (
    Experiment(
        "code-turn-rate",
        "turn rate 0.5 rad/s (reference code)",
        "The thesis's Tables 6.1 and 7.2 give a maximum turn rate of 0.25 rad/s, but its "
        "reference code's agents default to w_max = 0.5 rad/s (OpenMAS objects/agent.m) and "
        "no scenario overrides it. Rerun with turn_rate = 0.5.",
        _TURN,
    ),
    Experiment(
        "code-position-lag",
        "position moved with the previous velocity (reference code)",
        "The reference code's 2D state update moves an agent with the velocity it had "
        "before the new command (objects/agent_2D.m, GlobalUpdate_2DVelocities: "
        "p_k+1 = p_k + dt v_k, then v_k+1 from the command): a one-step actuation delay. "
        "Rerun with code_position_lag = True.",
        _LAG,
    ),
    Experiment(
        "code-neighbour-horizon",
        "neighbour horizon 10 m (reference code)",
        "Table 6.1 gives a 15 m neighbour horizon, but the reference code's 2D VO agent "
        "sets neighbourDist = 10 in its constructor (objects/agent_2D_VO.m), which its RVO, "
        "HRVO and ORCA agents inherit. Rerun the VO family with neighbor_dist = 10.",
        _HORIZON,
        _rows(methods=VO_FAMILY),
    ),
    Experiment(
        "code-vo-noise",
        "VO family with the reference code's sensing",
        "From October 2019 to the thesis's submission (OpenMAS 8f5f91c to b985084) the "
        "reference code's VO-family agents used its 'custom' sensor parameters "
        "(objects/agent_2D_VO.m, GetCustomSensorParameters: sigma_v = 0.1 m/s, not "
        "Table 6.1's 0.5), and those only reach the agent's own velocity reading, as a "
        "biased uniform sigma_v U[0, 1) per body axis (objects/agent.m, "
        "GetAgentMeasurements: `rand`, not `randn`); the neighbours' positions and "
        "velocities it reads are exact. Rerun the condition-B rows under the scenarios' "
        "`code` sensing condition (iavoid.sensors.REFERENCE_CODE).",
        {},
        _rows(methods=VO_FAMILY, sensing=("representative",)),
        sensing="code",
    ),
    Experiment(
        "code-vo-ideal",
        "VO family with perfect sensing in condition B (later reference code)",
        "The reference code's current version builds every VO-family agent with perfect "
        "sensor parameters (GetDefaultSensorParameters in objects/agent_2D_VO.m), so "
        "condition-B runs of VO, RVO, HRVO and ORCA made with it are noise-free. Rerun "
        "those rows with ideal sensing.",
        {},
        _rows(methods=VO_FAMILY, sensing=("representative",)),
        sensing="ideal",
    ),
    Experiment(
        "code-vo-stop",
        "VO family stops when no velocity is free (reference code)",
        "The reference code's clear-path strategy commands zero velocity when every "
        "candidate lies inside a cone (objects/agent_2D_VO.m, strategy_clearPath); ours "
        "takes the least-penetrating candidate. Rerun VO, RVO and HRVO with fallback = stop.",
        {"params": {"fallback": "stop"}},
        _rows(methods=("vo", "rvo", "hrvo")),
    ),
    Experiment(
        "code-2018-sensing",
        "VO family with the 2018 reference code's sensing",
        "The one version of the reference code whose 2D VO-family agents ran its "
        "'realistic information update' is OpenMAS c69b497 (May 2018, objects/agent_2D_VO.m "
        "calls getSensorUpdate, later versions getAgentUpdate), from before the HRVO swap the "
        "thesis's tables rule out. There each neighbour's relative position comes from a "
        "range-finder (sigma 0.1 m) and camera fix, its relative velocity from differencing two "
        "consecutive fixes over dt (objects/agent_2D.m, getSensorUpdate and "
        "linearStateEstimation; a neighbour is skipped until it has two), and the agent's own "
        "velocity reading has sigma 0.1 m/s (objects/agent_VO.m, getSensorParameters: "
        "sigma_p 0.5, sigma_v 0.1, sigma_r 0.1). Rerun the condition-B rows under the "
        "scenarios' `code-2018` sensing: those sigmas with the relative velocity differenced "
        "(velocity_model 'differenced'; Gaussian own-state noise where the code adds a biased "
        "uniform, and a first sighting seen as co-moving for one step, not skipped).",
        {},
        _rows(methods=VO_FAMILY, sensing=("representative",)),
        sensing="code-2018",
    ),
    Experiment(
        "code-2018",
        "the 2018 reference code: its sensing, no turn-rate limit",
        "The 2018 reference code's VO-family sensing (above) with that code's dynamics: no "
        "turn-rate limit (objects/agent.m had angularVelocityLimits = [inf; inf; inf] until "
        "October 2019).",
        _UNLIMITED,
        _rows(methods=VO_FAMILY, sensing=("representative",)),
        sensing="code-2018",
    ),
    Experiment(
        "code-hrvo-as-vo",
        "2D HRVO ran as VO (reference code)",
        "In the reference code's 2D HRVO agent v_j is passed where v_i belongs "
        "(objects/agent_2D_HRVO.m: define2DHybridReciprocalVelocityObstacle(p_i, v_j, ...)), "
        "which makes the hybrid apex the VO's. Rerun the HRVO rows as VO.",
        {},
        _rows(methods=("hrvo",)),
        method="vo",
        refuted=HRVO_AS_VO_REFUTED,
    ),
    Experiment(
        "code-mc-perturbation",
        "initial spread 0.22 m (reference code's Monte-Carlo script)",
        "The thesis's text perturbs initial positions with sigma_p = 0.5 m (section 6.4.3, "
        "Table 6.1), but the reference code's Monte-Carlo script for the concentric "
        "scenario (example_setup_montecarlo.m, 'OpenMAS THESIS TEST', 2019-2020) adds "
        "noiseFactor 0.1 m in GetScenario_concentricRing and positionSigma 0.2 m in "
        "OMAS_monteCarlo.SingleCycle to every agent and waypoint: sigma = "
        "sqrt(0.1^2 + 0.2^2) = 0.224 m. A smaller spread keeps the ring more symmetric. "
        "Rerun the ten-agent rows with perturb_position = 0.224.",
        _MC,
        _rows(tables=TEN_AGENT_TABLES),
    ),
    Experiment(
        "code-vo-setup-mc",
        "VO-family setup and Monte-Carlo spread (reference code)",
        "The reference code's VO-family setup (turn rate 0.5 rad/s, position lag, 10 m "
        "horizon) with its Monte-Carlo spread of 0.224 m, for the ten-agent rows.",
        {**_TURN, **_LAG, "scenario_params": {"neighbor_dist": 10.0, **_MC["scenario_params"]}},
        _rows(tables=TEN_AGENT_TABLES, methods=VO_FAMILY),
    ),
    Experiment(
        "code-unlimited-turn",
        "no turn-rate limit (reference code before October 2019)",
        "Until October 2019 (OpenMAS 516235f, a5d7d7c, 21be0e7) the reference code's agents "
        "had angularVelocityLimits = [inf; inf; inf] (objects/agent.m) and agent_2D.controller "
        "turned to the commanded heading in one step (omega = -dHeading/dt, no bound): the "
        "0.25 rad/s of Table 6.1 was not enforced. The thesis's HRVO rows, which differ from "
        "its VO rows, can only come from code of that time (HRVO ran as VO from 2019-03-27). "
        "Rerun with turn_rate = inf.",
        _UNLIMITED,
    ),
    Experiment(
        "code-early-dynamics",
        "no turn-rate limit and position lag (reference code before October 2019)",
        "The reference code's agent dynamics before October 2019: no turn-rate limit and "
        "the position moved with the previous velocity (agent_2D."
        "updateGlobalProperties_2DVelocities: p_k+1 = p_k + dt v_k).",
        {**_UNLIMITED, **_LAG},
    ),
    Experiment(
        "code-dynamics",
        "turn rate 0.5 rad/s and position lag (reference code)",
        "The reference code's agent dynamics: both settings above together.",
        {**_TURN, **_LAG},
    ),
    Experiment(
        "code-vo-setup",
        "turn rate, position lag and 10 m horizon (reference code)",
        "The reference code's VO-family agents: turn rate 0.5 rad/s, position lag and the "
        "10 m neighbour horizon together.",
        {**_TURN, **_LAG, **_HORIZON},
        _rows(methods=VO_FAMILY),
    ),
    Experiment(
        "code-vo-setup-noise",
        "VO-family setup and sensing (reference code)",
        "The reference code's VO-family setup above under its sensing (condition B).",
        {**_TURN, **_LAG, **_HORIZON},
        _rows(methods=VO_FAMILY, sensing=("representative",)),
        sensing="code",
    ),
    Experiment(
        "code-hrvo",
        "the reference code's HRVO: VO with its setup and sensing",
        "The reference code's 2D HRVO ran as VO (above), with its VO-family setup and, in "
        "condition B, its sensing. Rerun the HRVO rows as VO with turn rate 0.5 rad/s, "
        "position lag, the 10 m horizon and (condition B) the `code` sensing.",
        {**_TURN, **_LAG, **_HORIZON},
        _rows(methods=("hrvo",), sensing=("representative",)),
        method="vo",
        sensing="code",
        refuted=HRVO_AS_VO_REFUTED,
    ),
    Experiment(
        "exact-velocity",
        "condition B without velocity noise",
        "Under representative sensing nine or ten of our ten agents collide in every "
        "VO-family run. Condition B reads the velocities with sigma_v = 0.5 m/s (Table 6.1's "
        "airspeed sigma, applied by eq. 2.9 to the neighbours' relative velocity too), which "
        "moves a VO apex by about as much as the agents' speed difference. Rerun the VO "
        "family's condition-B rows with every other noise of Table 6.1 but exact velocities "
        "(the scenarios' `exact-velocity` sensing).",
        {},
        _rows(methods=VO_FAMILY, sensing=("representative",)),
        sensing="exact-velocity",
        sensitivity=EXACT_VELOCITY_NOT_THESIS,
    ),
    Experiment(
        "small-step",
        "time step 0.05 s without a turn-rate limit",
        "Under ideal sensing ORCA collides about twice per ten-agent run where the thesis "
        "has 0.038, and so does RVO2 itself: the authors' library (pyrvo), run on the same "
        "perturbed starts with the same parameters and no turn limit, gives the same "
        "minimum separation in every run to 1e-6 m (tests/test_verdicts.py). Its pairs "
        "close to within a few millimetres of r_i + r_j, less the smaller the time step "
        "(RVO2's no-collision guarantee holds only while every agent's linear program is "
        "feasible, and the penetration where it is not shrinks with the step). Rerun the "
        "VO family's condition-A rows with dt = 0.05 s (250 s of simulated time, as by "
        "default) and no turn-rate limit.",
        _SMALL_STEP,
        _rows(methods=VO_FAMILY, sensing=("ideal",)),
        sensitivity=SMALL_STEP_NOT_THESIS,
    ),
)


def experiment(name: str) -> Experiment:
    """The experiment called ``name``."""
    for e in EXPERIMENTS:
        if e.name == name:
            return e
    raise ValueError(f"no experiment {name!r} (known: {', '.join(e.name for e in EXPERIMENTS)})")


@dataclass
class ExperimentResult:
    """An experiment's reruns: per thesis row (table, label, method, scenario, sensing),
    our default cell's metrics and the rerun's, as (mean, low, high) by metric."""

    experiment: Experiment
    rows: List[Tuple[Any, Any, Dict[str, Tuple[float, float, float]]]]
    seconds: float = 0.0


def _frame_of(frame: Any, cell: Cell) -> Any:
    return frame[
        (frame["scenario"] == cell.scenario)
        & (frame["method"] == cell.method)
        & (frame["sensing"] == cell.sensing)
    ]


def run_experiments(
    results: Sequence[Any],
    runs: int,
    out: Path,
    *,
    experiments: Sequence[Experiment] = EXPERIMENTS,
    common: Mapping[str, Any],
    options_of: Callable[[str], Mapping[str, Any]] = lambda method: {},
    only: Optional[Set[Tuple[str, str, str, str]]] = None,
) -> Tuple[List[Evidence], List[ExperimentResult]]:
    """Rerun every thesis row of ``results`` (``iavoid.reproduce.TableResult``) that each
    experiment concerns; ``common`` are :func:`iavoid.montecarlo.run_cells` keywords
    (seed, chunk_dir, quiet, ...); ``options_of(method)`` the options every run of a
    method carries (the experiment's options go over them); ``only``, if given, the
    (table, method, sensing, scenario) rows to rerun (those that differ). Returns the evidence for
    :func:`iavoid.verdicts.classify` and the per-experiment results for the report."""
    evidence: List[Evidence] = []
    done: List[ExperimentResult] = []
    for ex in experiments:
        if ex.refuted:
            continue
        picked = [
            (res.table, r)
            for res in results
            for r in res.table.rows
            if ex.applies(res.table.number, r.method, r.sensing)
            and (only is None or (res.table.number, r.method, r.sensing, r.scenario) in only)
        ]
        if not picked:
            continue
        cells = list(dict.fromkeys(ex.cell(r.scenario, r.method, r.sensing) for _, r in picked))
        if not common.get("quiet"):
            print(f"Experiment {ex.name}: {len(cells)} cells x {runs} runs", flush=True)
        frames, seconds = [], 0.0
        for method in dict.fromkeys(c.method for c in cells):
            opts = {**options_of(method), **ex.options}
            group = [c for c in cells if c.method == method]
            p = mc.run_cells(group, runs, out / ex.name / method, options=opts, **common)
            frames.append(mc.load(p.out))
            seconds += sum(p.seconds().values())
        frame = mc.require("pandas", "mc").concat(frames, ignore_index=True)
        rows = []
        for t, r in picked:
            sub = _frame_of(frame, ex.cell(r.scenario, r.method, r.sensing))
            stats: Dict[str, Tuple[float, float, float]] = {}
            for col in t.columns:
                if col in EXPLAINABLE and col in sub:
                    mean, lo, hi = interval(sub[col].to_numpy())
                    stats[col] = (mean, lo, hi)
                    evidence.append(
                        Evidence(
                            t.number,
                            r.method,
                            r.sensing,
                            r.scenario,
                            col,
                            mean,
                            lo,
                            hi,
                            f"{ex.title} (section '{ex.section}')",
                            ex.name,
                            explains=not ex.sensitivity,
                        )
                    )
            rows.append((t, r, stats))
        done.append(ExperimentResult(ex, rows, seconds))
    return evidence, done


def markdown(
    done: Sequence[ExperimentResult],
    default_stats: Mapping[Tuple[str, str, str, str, str], Any],
    experiments: Sequence[Experiment] = EXPERIMENTS,
) -> str:
    """The report's "Causes" sections: per experiment its hypothesis and a table of the
    rows it reran (thesis, ours by default, ours with the option, matched or not), then
    the refuted hypotheses of ``experiments``.

    ``default_stats`` maps (table, method, sensing, scenario, metric) to our default
    (mean, low, high)."""
    lines = [
        "## Causes: experiments with the reference code's settings",
        "",
        "Each experiment reruns the thesis rows it concerns with one option of "
        "`iavoid.run` (never a default) and the same seeds. A row is *explained* when the "
        "rerun's 95 % interval holds the thesis's value (within its printed precision). "
        "Cells: thesis / ours by default / ours with the option (mean [95 % interval]). "
        "Only the rows that differ by default are rerun. Several hypotheses are tried per "
        "row, so a match by one of them is evidence, not proof: the count of matches per "
        "experiment shows which reference-code setting explains the tables consistently.",
        "",
    ]
    for d in done:
        ex = d.experiment
        lines += [f"### {ex.section}", "", ex.hypothesis, ""]
        if ex.sensitivity:
            lines += [f"**A sensitivity test, never an explanation:** {ex.sensitivity}", ""]
        opts = ", ".join(f"{k}={v!r}" for k, v in ex.options.items())
        extra = [f"method {ex.method}"] if ex.method else []
        extra += [f"sensing {ex.sensing}"] if ex.sensing else []
        lines += [f"Options: `{opts or '-'}`" + (f"; run as {', '.join(extra)}" if extra else "")]
        lines += [f"({d.seconds:.1f} s of compute).", ""]
        header = ["Table", "Row", "Metric", "Thesis", "Ours (default)", "Ours (option)", "Match"]
        out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
        hits = total = 0
        for t, r, stats in d.rows:
            for col, (mean, lo, hi) in stats.items():
                dm = default_stats.get((t.number, r.method, r.sensing, r.scenario, col))
                dtext = "–" if dm is None else f"{dm[0]:.3f} [{dm[1]:.3f}, {dm[2]:.3f}]"
                ok = verdict(r.values[col], mean, lo, hi, decimals=t.decimals) == "match"
                hits, total = hits + ok, total + 1
                out.append(
                    f"| {t.number} | {r.label} ({r.condition}) | {col} | {r.values[col]:g} | "
                    f"{dtext} | {mean:.3f} [{lo:.3f}, {hi:.3f}] | {'yes' if ok else 'no'} |"
                )
        lines += out + ["", f"The rerun matches {hits} of the {total} numbers it reran.", ""]
    refuted = [e for e in experiments if e.refuted]
    if refuted:
        lines += ["### Hypotheses the thesis rules out (not run, explain nothing)", ""]
        lines += [f"- **{e.title}** (`{e.name}`): {e.hypothesis} {e.refuted}" for e in refuted]
        lines.append("")
    return "\n".join(lines)
