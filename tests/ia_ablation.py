"""IA ablation through the real simulation (``iavoid.run``), printed as a Markdown table.

Not a test: a script.  Each cell is the mean over ``runs`` Monte-Carlo runs (seeds
0..runs-1, representative sensing unless a config sets ``_sensing``) of collisions per
run, minimum separation (mean, and the worst run's in brackets) and waypoints reached.
A config is a JSON object of IA parameters; ``_turn`` overrides the turn-rate limit,
``_sensing`` the sensing condition (``"ideal"``) and ``_guidance`` the waypoint guidance
(``"fit_turn"``, see ``iavoid.agents.fit_turn_speed``); ``{"_preset": "robust"}`` runs a
preset (``iavoid.presets``) with its guidance.  ``IA_SCENARIOS`` (comma
separated) restricts the scenarios.

    .venv/bin/python tests/ia_ablation.py 1000 '{}' '{"keep_speed": true}'
    .venv/bin/python tests/ia_ablation.py 200 '{"_guidance": "fit_turn", "_sensing": "ideal"}'
"""

from __future__ import annotations

import json
import os
import sys
import time

import iavoid

SCENARIOS = os.environ.get(
    "IA_SCENARIOS", "direct2d,four_agent,overlap3d,direct3d,three_agent3d"
).split(",")


def main(argv: list[str]) -> None:
    runs = int(argv[0])
    print(f"runs per cell: {runs}; cells: collisions/run / min sep m (worst) / waypoints")
    print("| config | " + " | ".join(SCENARIOS) + " |")
    print("|---" * (len(SCENARIOS) + 1) + "|")
    for text in argv[1:]:
        cfg = json.loads(text)
        sensing = cfg.pop("_sensing", "representative")
        turn = cfg.pop("_turn", None)
        guidance = cfg.pop("_guidance", None)
        name_of_preset = cfg.pop("_preset", None)
        label = json.dumps(cfg) + ("" if turn is None else f" turn {turn}")
        if guidance is not None:
            label += f" guidance {guidance}"
        if name_of_preset is not None:
            label = f"preset {name_of_preset} " + label
        if sensing != "representative":
            label += f" {sensing}"
        cells = []
        started = time.perf_counter()
        for name in SCENARIOS:
            res = iavoid.run(
                name,
                "ia",
                sensing=sensing,
                seed=list(range(runs)),
                record=False,
                params=cfg if name_of_preset is None else name_of_preset,
                turn_rate=turn,
                guidance=guidance,
            )
            m = res.metrics
            n = res.scenario.n_agents
            cells.append(
                f"{m['collisions'].mean():.3f} / {m['min_separation'].mean():.2f} "
                f"({m['min_separation'].min():.2f}) / {m['waypoints'].mean():.3f} of {n}"
            )
        print(f"| {label} | " + " | ".join(cells) + " |", flush=True)
        print(f"<!-- {time.perf_counter() - started:.0f} s -->", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:])
