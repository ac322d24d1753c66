"""The release artefacts ``make wheel`` built (``make wheel-test`` points
IAVOID_WHEEL / IAVOID_SDIST at them; without those the tests are skipped,
so ``pytest`` alone does not build anything).

The wheel is abi3 (one for every CPython >= 3.9) and manylinux (maturin
checks its glibc symbols against the policy in its tag); installed into a
fresh venv with pip, as a user would, it runs the README example verbatim
from outside the source tree, and the pyrvo / Python-RVO2 shims step there
with nothing beyond the base install.
"""

from __future__ import annotations

import os
import pathlib
import re
import shutil
import subprocess
import sys
import tarfile
import zipfile
from typing import Optional

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
WHEEL = os.environ.get("IAVOID_WHEEL")
SDIST = os.environ.get("IAVOID_SDIST")


@pytest.mark.skipif(not WHEEL, reason="run by `make wheel-test` (part of `make test`)")
def test_wheel_installs_and_runs_the_readme_example(tmp_path: pathlib.Path) -> None:
    assert WHEEL is not None
    name = pathlib.Path(WHEEL).name
    tag = r"cp39-abi3-manylinux(2014|_2_[0-9]+)_(x86_64|aarch64)"
    assert re.match(rf"iavoid-[^-]+-{tag}\.whl$", name), name
    with zipfile.ZipFile(WHEEL) as z:
        names = z.namelist()
    assert any(re.fullmatch(r"iavoid/_native\.abi3\.so", n) for n in names), names
    assert "iavoid/compat/pyrvo.py" in names and "iavoid/py.typed" in names
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = venv / "bin" / "python"
    subprocess.run([str(py), "-m", "pip", "install", "-q", WHEEL], check=True, timeout=900)
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)
    where = subprocess.run(
        [str(py), "-c", "import iavoid; print(iavoid.__file__)"],
        capture_output=True, text=True, cwd=tmp_path, check=True,
    )  # fmt: skip
    assert str(venv) in where.stdout
    done = subprocess.run(
        [str(py), "-c", blocks[0]], capture_output=True, text=True, cwd=tmp_path, timeout=600
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("[-2, 6]") and "collisions" in done.stdout
    # The drop-in shims need nothing beyond the base install; the environments
    # say which extra they need.
    shims = subprocess.run(
        [str(py), "-c", SHIMS], capture_output=True, text=True, cwd=tmp_path, timeout=600
    )
    assert shims.returncode == 0, shims.stderr
    assert shims.stdout.split() == ["2", "2", "pip", "install", "'iavoid[env]'"], shims.stdout


def _interpreter(version: str) -> Optional[str]:
    """A CPython ``version`` on this machine (on the PATH, or a pyenv build), or None."""
    pyenv = pathlib.Path(os.environ.get("PYENV_ROOT", pathlib.Path.home() / ".pyenv"))
    candidates = [shutil.which(f"python{version}")]
    candidates += [str(p) for p in sorted(pyenv.glob(f"versions/{version}.*/bin/python{version}"))]
    for exe in candidates:
        if exe is None:
            continue
        found = subprocess.run(
            [exe, "-c", "import sys; print('%d.%d' % sys.version_info[:2])"],
            capture_output=True, text=True,
        )  # fmt: skip
        if found.returncode == 0 and found.stdout.strip() == version:
            return exe
    return None


@pytest.mark.skipif(not WHEEL, reason="run by `make wheel-test` (part of `make test`)")
@pytest.mark.parametrize("version", ["3.9", "3.13"])
def test_one_wheel_for_every_cpython(version: str, tmp_path: pathlib.Path) -> None:
    """abi3: the same wheel installs on the oldest CPython it claims (3.9) and a
    newer one than the build's, and runs the README example and the shims there
    (skipped where the machine has no such interpreter)."""
    assert WHEEL is not None
    exe = _interpreter(version)
    if exe is None:
        pytest.skip(f"no python{version} on this machine")
    venv = tmp_path / "venv"
    subprocess.run([exe, "-m", "venv", str(venv)], check=True)
    py = venv / "bin" / "python"
    subprocess.run([str(py), "-m", "pip", "install", "-q", WHEEL], check=True, timeout=900)
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)
    for code, start in ((blocks[0], "[-2, 6]"), (SHIMS, "2 2")):
        done = subprocess.run(
            [str(py), "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=600
        )
        assert done.returncode == 0, done.stderr
        assert done.stdout.startswith(start), done.stdout


SHIMS = """
import iavoid.compat.pyrvo as pyrvo, iavoid.compat.rvo2 as rvo2
a = pyrvo.RVOSimulator(0.25, 15.0, 10, 10.0, 10.0, 0.5, 2.0)
b = rvo2.PyRVOSimulator(0.25, 15.0, 10, 10.0, 10.0, 0.5, 2.0)
for x in (-5.0, 5.0):
    a.add_agent((x, 0.0))
    b.addAgent((x, 0.0))
a.do_step()
b.doStep()
print(a.get_num_agents(), b.getNumAgents())
try:
    import iavoid.env
except ImportError as e:
    print(str(e).split(": ", 1)[1])
"""


@pytest.mark.skipif(not SDIST, reason="run by `make wheel-test` (part of `make test`)")
def test_sdist_holds_the_whole_build() -> None:
    assert SDIST is not None
    with tarfile.open(SDIST) as t:
        names = {n.split("/", 1)[1] for n in t.getnames() if "/" in n}
    for path in (
        "pyproject.toml", "Cargo.toml", "Cargo.lock", "README.md",
        "crates/avoid/Cargo.toml", "crates/avoid/src/lib.rs", "crates/interval/src/lib.rs",
        "python/iavoid/__init__.py", "python/iavoid/_native.pyi",
    ):  # fmt: skip
        assert path in names, path
