"""Drop-in replacements for other collision-avoidance APIs, on iavoid's core.

- :mod:`iavoid.compat.pyrvo`: pyrvo 0.4.3 (``RVOSimulator``, ``Vector2``).
- :mod:`iavoid.compat.rvo2`: Python-RVO2 (``rvo2.PyRVOSimulator``).

Both are thin facades over one simulator, :class:`iavoid.compat._core.OrcaCore`.

>>> from iavoid.compat import pyrvo, rvo2
>>> issubclass(pyrvo.RVOSimulator, rvo2.PyRVOSimulator.__mro__[1])
True
"""
