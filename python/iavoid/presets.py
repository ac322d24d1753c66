"""Named IA configurations: ``iavoid.run(scenario, "ia", params="thesis")``.

A preset is a set of IA keyword parameters (also usable directly:
``iavoid.avoid("ia", obs, ..., **iavoid.IA_THESIS)``) plus how the simulation flies
them: the waypoint guidance and whether agents that are done stay visible.

``"default"``
    iavoid's tested configuration, what ``method="ia"`` runs without parameters:
    the native defaults (IA's regions made robust, then the interval cell guard, which
    bounds every step so that no two agents close below the sum of their radii plus a
    margin for any state in the sensor boxes), flown with guidance ``"fit_turn"`` and
    with finished agents staying visible (they stay where they landed, so the others
    must see them to avoid them).
``"thesis"`` (:data:`IA_THESIS`)
    the thesis's method as printed (Douthwaite 2020, section 6.5, Algorithm 2), flown
    as the thesis does: guidance ``"direct"``, finished agents hidden.
``"robust"`` (:data:`IA_ROBUST`)
    the previous tested configuration: the robust regions without the guard.

What each parameter does, why the default is what it is, and the Monte-Carlo figures:
``docs/ia-options.md``.

>>> sorted(PRESETS)
['default', 'robust', 'thesis']
>>> PRESETS["thesis"].guidance, PRESETS["default"].ignore_idle
('direct', False)
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Dict, Mapping, Optional, Tuple

__all__ = ["IA_ROBUST", "IA_THESIS", "PRESETS", "Preset", "preset"]

#: The thesis's IA parameters, every one spelled out (read-only).
IA_THESIS: Mapping[str, Any] = MappingProxyType(
    {
        "safety_factor": 1.0,
        "share": "thesis",
        "selection": "mid",
        "region": "velocity",
        "side": "selection",
        "tau_max": 10.0,
        "max_accel": "none",
        "clip_resolution": True,
        "hold": True,
        "closing_bound": True,
        "tau_min": "none",
        "keep_speed": False,
        "cap_speed": False,
        "disjoint": "skip",
        "tau_possible": "none",
        "hold_possible": True,
        "hold_at_rest": True,
        "guard": False,
    }
)

#: The robust IA parameters without the guard (read-only; ``dict(IA_ROBUST)`` for a
#: copy to edit).
IA_ROBUST: Mapping[str, Any] = MappingProxyType(
    {
        **IA_THESIS,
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
    """A named configuration: IA keyword parameters, the waypoint guidance and whether
    agents that are done are hidden from the others (``iavoid.run``'s ``ignore_idle``)."""

    params: Mapping[str, Any]
    guidance: str
    ignore_idle: bool

    def resolve(self, guidance: Optional[str]) -> Tuple[Dict[str, Any], str, bool]:
        """The parameters to run (a new dict, free to extend), the guidance to fly (the
        caller's ``guidance`` when given, else the preset's) and ``ignore_idle``.

        >>> params, guidance, hidden = PRESETS["robust"].resolve(None)
        >>> params["tau_max"], guidance, hidden
        (6.0, 'fit_turn', True)
        >>> PRESETS["robust"].resolve("direct")[1]
        'direct'
        """
        return dict(self.params), self.guidance if guidance is None else guidance, self.ignore_idle


#: Presets by name, for ``iavoid.run(..., params=<name>)``.
PRESETS: Mapping[str, Preset] = MappingProxyType(
    {
        "default": Preset(params=MappingProxyType({}), guidance="fit_turn", ignore_idle=False),
        "thesis": Preset(params=IA_THESIS, guidance="direct", ignore_idle=True),
        "robust": Preset(params=IA_ROBUST, guidance="fit_turn", ignore_idle=True),
    }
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
