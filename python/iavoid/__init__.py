"""iavoid: collision avoidance for multi-agent robotics, with a Rust core.

Methods: VO, RVO, HRVO, ORCA, Vector Sharing (VS) and Interval Avoidance (IA),
in 2D and 3D, over batches of independent worlds.

>>> import iavoid
>>> isinstance(iavoid.__version__, str)
True
"""

from iavoid._native import InternalError, InvalidArgumentError, __version__

__all__ = ["InternalError", "InvalidArgumentError", "__version__"]
