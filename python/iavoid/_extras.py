"""Optional dependencies: :func:`require` imports one or names the extra that installs it."""

from __future__ import annotations

import importlib
from typing import Any


class MissingExtraError(ImportError):
    """An optional dependency is missing; the message names the extra to install."""


def require(module: str, extra: str) -> Any:
    """Import ``module`` or raise :class:`MissingExtraError` naming ``pip install 'iavoid[extra]'``.

    >>> require("json", "mc").__name__
    'json'
    >>> require("no_such_module_xyz", "mc")
    Traceback (most recent call last):
    ...
    iavoid._extras.MissingExtraError: no_such_module_xyz is needed here: pip install 'iavoid[mc]'
    """
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingExtraError(f"{module} is needed here: pip install 'iavoid[{extra}]'") from None
