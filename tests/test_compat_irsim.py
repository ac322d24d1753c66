"""IR-SIM (on PyPI; pyrvo's own dependency) runs its ORCA example with
``pyrvo`` replaced by ``iavoid.compat.pyrvo`` (through ``sys.modules``),
otherwise unchanged, and its trajectories agree with real pyrvo's to float32
tolerance over the run (the robots crowd into the centre of the ring, where
ORCA's constraints bind).

The world is IR-SIM's usage/19orca_world/orca_behavior_world.yaml with 30
robots on a 40 m ring instead of 200 on 140 m (the test's run time).
"""

from __future__ import annotations

import pathlib
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("pyrvo", reason="pyrvo is a test extra: pip install '.[test]'")
pytest.importorskip("irsim", reason="ir-sim comes with pyrvo: pip install '.[test]'")

WORLD = """
world:
  height: 90
  width: 90
  step_time: 0.1
  sample_time: 0.1
  offset: [-45, -45]

robot:
  - number: 30
    kinematics: {name: 'omni'}
    shape: {name: 'circle', radius: 1.0}
    distribution: {name: 'circle', radius: 40}
    goal_threshold: 0.1
    vel_max: [3, 3]
    vel_min: [-3, -3]
    group_behavior: {name: 'orca', neighborDist: 15.0, maxNeighbors: 10, timeHorizon: 20.0,
                     timeHorizonObst: 10.0, safe_radius: 0.5, maxSpeed: 2.0}
"""

RUN = """
import sys
import numpy as np
if sys.argv[1] == "shim":
    import iavoid.compat.pyrvo as shim
    steps = [0]
    do_step = shim.RVOSimulator.do_step
    def counted(self):
        steps[0] += 1
        do_step(self)
    shim.RVOSimulator.do_step = counted
    sys.modules["pyrvo"] = shim
import irsim
env = irsim.make("world.yaml", display=False)
traj = []
for _ in range(600):
    env.step()
    traj.append([r.state[:2, 0].tolist() for r in env.robot_list])
np.save(sys.argv[1] + ".npy", np.array(traj))
if sys.argv[1] == "shim":
    assert steps[0] == 600, steps
"""


def test_irsim_orca_example_on_the_shim(tmp_path: pathlib.Path) -> None:
    (tmp_path / "world.yaml").write_text(WORLD)
    (tmp_path / "run.py").write_text(RUN)
    for engine in ("real", "shim"):
        done = subprocess.run(
            [sys.executable, "run.py", engine], cwd=tmp_path, capture_output=True, text=True,
            env={"MPLBACKEND": "Agg", "PATH": "/usr/bin:/bin"}, timeout=600,
        )  # fmt: skip
        assert done.returncode == 0, done.stderr[-2000:]
    real, shim = np.load(tmp_path / "real.npy"), np.load(tmp_path / "shim.npy")
    assert real.shape == shim.shape == (600, 30, 2)
    # The crowd has met at the centre: every robot within 20 m of it, the
    # closest two within 4 m (ORCA's constraints bind there every step).
    assert np.linalg.norm(real[-1], axis=1).max() < 20.0
    d = np.linalg.norm(real[-1][:, None] - real[-1][None], axis=-1) + 1e9 * np.eye(30)
    assert d.min() < 4.0
    gap = float(np.abs(real - shim).max())
    print(f"IR-SIM ORCA world, 30 robots x 600 steps: largest position gap {gap:.3g} m")
    # pyrvo holds positions in float32 (ulp 3.8e-6 at 40 m): a few ulps.
    assert gap <= 8 * float(np.spacing(np.float32(40.0)))
