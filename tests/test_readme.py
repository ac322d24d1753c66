"""The README's Python example runs as written, and on the base install."""

import contextlib
import io
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


def example() -> str:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "README has a Python example"
    return blocks[0]


def test_readme_example_runs() -> None:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(example(), str(README), "exec"), {})
    printed = out.getvalue()
    assert printed.startswith("[-2, 6]")
    assert "collisions" in printed


# Distributions only the extras bring (pyproject.toml [project.optional-dependencies]).
EXTRAS_ONLY = [
    "matplotlib", "pyarrow", "tqdm", "dask", "distributed", "pytest", "hypothesis",
    "mpmath", "pyrvo", "irsim", "gymnasium", "pettingzoo", "imageio",
]  # fmt: skip

BLOCKER = """
import importlib.abc, sys
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in {blocked!r}:
            raise ImportError(f"{{name}} is not in the base install")
        return None
sys.meta_path.insert(0, Block())
"""


def test_readme_example_needs_only_the_base_install() -> None:
    """The example, verbatim, in a fresh interpreter where every package that
    only an extra installs fails to import (the wheel-install test in
    tests/test_wheel.py does the same in a real fresh venv)."""
    code = BLOCKER.format(blocked=EXTRAS_ONLY) + example()
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=600, cwd=ROOT
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("[-2, 6]") and "collisions" in done.stdout


def test_the_blocker_blocks() -> None:
    """Guard against a vacuous check: an extras-only import does fail there."""
    code = BLOCKER.format(blocked=EXTRAS_ONLY) + "import matplotlib.pyplot\n"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode != 0 and "not in the base install" in done.stderr
