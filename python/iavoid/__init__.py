"""iavoid: collision avoidance for multi-agent robotics, with a Rust core.

Methods: VO, RVO, HRVO, ORCA, Vector Sharing (VS) and Interval Avoidance (IA),
in 2D and 3D, over batches of independent worlds.

>>> import iavoid
>>> isinstance(iavoid.__version__, str)
True
"""

# _cpu first: a clear ImportError on a CPU the native module cannot run on.
from iavoid import _cpu, scenarios  # noqa: F401
from iavoid._native import InternalError, InvalidArgumentError, __version__
from iavoid.observations import Observations
from iavoid.presets import IA_ROBUST, IA_THESIS
from iavoid.scenarios import Scenario, ScenarioError
from iavoid.sensors import SensorModel
from iavoid.simulate import Result, Simulation, run
from iavoid.solvers import (
    METHODS,
    avoid,
    check_params,
    hrvo,
    ia_explain,
    method_params,
    neighbors,
    orca,
    rvo,
    vo,
)

__all__ = [
    "IA_ROBUST",
    "IA_THESIS",
    "METHODS",
    "InternalError",
    "InvalidArgumentError",
    "Observations",
    "Result",
    "Scenario",
    "ScenarioError",
    "SensorModel",
    "Simulation",
    "__version__",
    "avoid",
    "check_params",
    "hrvo",
    "ia_explain",
    "method_params",
    "neighbors",
    "orca",
    "run",
    "rvo",
    "scenarios",
    "vo",
]
