"""The error of an invalid scenario definition, below the modules that raise it
(``iavoid.scenarios``, ``iavoid.obstacles``); exported as ``iavoid.ScenarioError``."""

from __future__ import annotations

from typing import Any, Tuple

from iavoid._native import InvalidArgumentError

__all__ = ["ScenarioError"]


class ScenarioError(InvalidArgumentError):
    """A scenario definition is invalid; the message names the offending field.

    An :class:`iavoid.InvalidArgumentError` (so a ``ValueError``) like every other
    bad argument: ``.argument`` holds the dotted path of the field (e.g.
    ``agents[1].position[0]``, indices included), ``.index`` is None, and
    ``.field`` is the same path under its older name.

    >>> e = ScenarioError("agents[1].position", "must have 2 numbers", "x.toml")
    >>> e.argument, e.field, e.index
    ('agents[1].position', 'agents[1].position', None)
    >>> str(e)
    'x.toml: agents[1].position: must have 2 numbers'
    """

    def __init__(self, field_path: str, message: str, source: str = "") -> None:
        where = f"{source}: " if source else ""
        super().__init__(f"{where}{field_path}: {message}")
        self.argument = field_path
        self.index = None
        self._parts = (field_path, message, source)

    def __reduce__(self) -> Tuple[Any, Tuple[str, str, str]]:
        # Picklable (e.g. raised in a Monte-Carlo worker process).
        return (type(self), self._parts)

    @property
    def field(self) -> str:
        """The offending field's dotted path (an alias of ``.argument``)."""
        return self.argument


# Documented, pickled and shown where users meet it.
ScenarioError.__module__ = "iavoid.scenarios"
