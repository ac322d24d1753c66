"""Named IA configurations: ``iavoid.run(scenario, "ia", params="robust")``.

The thesis's defaults (``params=None`` / ``{}``) reproduce its method; a preset is a
tested alternative picked by name.  A preset is a set of IA keyword parameters (also
usable directly: ``iavoid.avoid("ia", obs, ..., **iavoid.IA_ROBUST)``) plus the
waypoint guidance the simulation should fly with it.

``"robust"`` (:data:`IA_ROBUST`, guidance ``"fit_turn"``): 0 collisions in 1000
Monte-Carlo runs of each of the thesis's 2D direct, four-agent and three 3D scenarios,
under both representative and ideal sensing, every waypoint reached (turn limit
0.25 rad/s; ``tests/ia_ablation.py``, the table in the docs of
``crates/avoid/src/ia/options.rs``); over 10 000 runs too, every waypoint reached.  The
thesis's ten-agent crossing (Table 6.7, where its IA collided 3.94 times per run): 0.55
collisions per run under representative sensing and 0.008 under ideal sensing (1000
runs; the thesis defaults: 8.35 and 9.97).  Each entry fixes a cause found with
``iavoid.ia_explain``:

========================  ===========================================================
``share="span"``          regions are segments, so several threats' regions intersect
``selection="pass_right"`` one passing side for everyone (the 2D roundabout)
``side="altitude"``       3D: separate vertically by the sign of ``[p_z]`` (relative
                          position is measured far better than relative velocity); with
                          ``right`` two converging agents can circle each other
``disjoint="add"``        a disjoint threat's correction is added, not dropped
``tau_max=6``             the horizon of a *certain* threat (exact sensing: ten-agent
                          crossing 0.059 -> 0.008 collisions per run against 4 s); noisy
                          boxes make every neighbour within ~20 m a possible threat at a
                          10 s horizon (two agents whose waypoints lie 11.5 m apart in
                          overlap3d repel each other for ever): ``tau_possible``
``tau_possible=1.5``      a *possible* threat (its box also holds safe misses: every
                          threat under noisy sensing) counts only within 1.5 s; acting
                          on all of them 4 s ahead drives the ten-agent crossing apart
                          into minutes-long loops under the turn limit, and the agents
                          collide on the way back (exact sensing: no effect)
``hold_possible=False``   the hold rule (``hold=True``) keeps only *certain* threats:
                          with wide boxes it would keep two agents on parallel courses
                          away from their waypoints for as long as they see each other;
                          under exact sensing it stops two agents slowed close together
                          in the ten-agent crossing from turning back into each other
``closing_bound=False``   with ``tau_possible`` the 1.5 s reach bound already ends the
                          bubble; keeping a receding noisy neighbour a possible threat
                          a little longer keeps the ten-agent pairs that met near their
                          waypoints apart (1.09 -> 0.55 collisions per run)
``cap_speed=True``        may slow down (what clears a turn-limited four-way crossing)
                          but never speed up on the noisy own-velocity reading
``safety_factor=2``       ``r_safe = r_i + 2 r_j``: under exact sensing a pass at exactly
                          ``r_i + r_j`` grazes the collision distance
guidance ``"fit_turn"``   a waypoint inside the turning circle after the encounter is
                          reached instead of orbited (``iavoid.agents.fit_turn_speed``)
========================  ===========================================================

>>> sorted(PRESETS)
['robust']
>>> IA_ROBUST["side"], PRESETS["robust"].guidance
('altitude', 'fit_turn')
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Dict, Mapping, Optional, Tuple

__all__ = ["IA_ROBUST", "PRESETS", "Preset", "preset"]

#: The robust IA parameters (read-only; ``dict(IA_ROBUST)`` for a copy to edit).
IA_ROBUST: Mapping[str, Any] = MappingProxyType(
    {
        "share": "span",
        "selection": "pass_right",
        "side": "altitude",
        "disjoint": "add",
        "tau_max": 6.0,
        "tau_possible": 1.5,
        "hold": True,
        "hold_possible": False,
        "closing_bound": False,
        "cap_speed": True,
        "safety_factor": 2.0,
    }
)


@dataclass(frozen=True)
class Preset:
    """A named configuration: IA keyword parameters and the waypoint guidance."""

    params: Mapping[str, Any]
    guidance: str

    def resolve(self, guidance: Optional[str]) -> Tuple[Dict[str, Any], str]:
        """The parameters to run (a new dict, free to extend) and the guidance to fly:
        the caller's ``guidance`` when given, else the preset's.

        >>> params, guidance = PRESETS["robust"].resolve(None)
        >>> params["tau_max"], guidance
        (6.0, 'fit_turn')
        >>> PRESETS["robust"].resolve("direct")[1]
        'direct'
        """
        return dict(self.params), self.guidance if guidance is None else guidance


#: Presets by name, for ``iavoid.run(..., params=<name>)``.
PRESETS: Mapping[str, Preset] = MappingProxyType(
    {"robust": Preset(params=IA_ROBUST, guidance="fit_turn")}
)


def preset(name: str) -> Preset:
    """The preset called ``name``; a ``ValueError`` naming the known ones otherwise.

    >>> preset("robust").params["tau_max"]
    6.0
    """
    try:
        return PRESETS[name]
    except (KeyError, TypeError):
        known = ", ".join(sorted(PRESETS))
        raise ValueError(f"params: unknown preset {name!r} (known: {known})") from None
