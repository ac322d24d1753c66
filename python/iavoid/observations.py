"""Per-agent observations: what each agent believes about itself and its neighbours.

Interval arrays carry a trailing axis of length 2: ``[..., 0]`` is the lower and
``[..., 1]`` the upper bound (equal under ideal sensing). The leading ``B`` axis
(independent worlds) is optional: every array may drop it consistently.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["Observations"]


@dataclass(frozen=True)
class Observations:
    """The observation API's inputs for ``iavoid.avoid`` and ``iavoid.ia_explain``.

    Attributes:
        velocity: ``(B, N, D, 2)`` box enclosing each agent's own velocity.
        pref_velocity: ``(B, N, D)`` preferred velocity (waypoint direction × v_pref).
        rel_position: ``(B, N, K, D, 2)`` neighbour position relative to the agent.
        rel_velocity: ``(B, N, K, D, 2)`` neighbour velocity relative to the agent.
        neighbor_radius: ``(B, N, K, 2)`` neighbour radius interval.
        mask: ``(B, N, K)`` bool, which of the K slots hold a neighbour; the
            contents of unmasked slots are never read (they may be NaN).
        position: optional ``(B, N, D)`` absolute positions, needed only by ORCA
            with static obstacles.
        heading: optional ``(B, N, D)`` own heading (any nonzero length; zero:
            unknown). With IA's ``turn_rate`` parameter its guard then flies only
            the directions reachable within ``turn_rate * dt`` of it (the agent
            knows its attitude; see ``docs/ia-options.md``).

    Validation (shapes against each other, finiteness, ``lower <= upper``)
    happens in ``avoid``, which names the argument and the first bad index.

    >>> import numpy as np
    >>> obs = Observations.exact(
    ...     velocity=np.zeros((1, 2)), pref_velocity=np.ones((1, 2)),
    ...     rel_position=np.zeros((1, 0, 2)), rel_velocity=np.zeros((1, 0, 2)),
    ...     neighbor_radius=np.zeros((1, 0)), mask=np.zeros((1, 0), bool))
    >>> obs.velocity.shape
    (1, 2, 2)
    """

    velocity: ArrayLike
    pref_velocity: ArrayLike
    rel_position: ArrayLike
    rel_velocity: ArrayLike
    neighbor_radius: ArrayLike
    mask: ArrayLike
    position: Optional[ArrayLike] = None
    heading: Optional[ArrayLike] = None

    @classmethod
    def exact(
        cls,
        *,
        velocity: ArrayLike,
        pref_velocity: ArrayLike,
        rel_position: ArrayLike,
        rel_velocity: ArrayLike,
        neighbor_radius: ArrayLike,
        mask: ArrayLike,
        position: Optional[ArrayLike] = None,
        heading: Optional[ArrayLike] = None,
    ) -> Observations:
        """Observations from point values: degenerate boxes (lower = upper)."""

        def box(a: ArrayLike) -> np.ndarray:
            x = np.asarray(a)
            return np.stack([x, x], axis=-1)

        return cls(
            velocity=box(velocity),
            pref_velocity=pref_velocity,
            rel_position=box(rel_position),
            rel_velocity=box(rel_velocity),
            neighbor_radius=box(neighbor_radius),
            mask=mask,
            position=position,
            heading=heading,
        )
