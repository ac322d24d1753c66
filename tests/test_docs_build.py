"""``make docs`` fails on a broken link: the Makefile's own mkdocs command, run on a
two-page site with the project's link validation (``mkdocs.yml``)."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path
from typing import List

import pytest

pytest.importorskip("mkdocs")
yaml = pytest.importorskip("yaml")

ROOT = Path(__file__).resolve().parent.parent


def _docs_command() -> List[str]:
    """The arguments after ``-m mkdocs`` in the Makefile's ``docs`` recipe."""
    makefile = (ROOT / "Makefile").read_text(encoding="utf-8")
    recipe = re.search(r"^docs:.*\n((?:\t.*\n)+)", makefile, re.MULTILINE)
    assert recipe, "the Makefile has no docs recipe"
    line = next(x for x in recipe.group(1).splitlines() if "mkdocs build" in x)
    args = shlex.split(line)
    return args[args.index("mkdocs") + 1 :]


def _build(tmp_path: Path, link: str) -> subprocess.CompletedProcess[str]:
    project = yaml.safe_load((ROOT / "mkdocs.yml").read_text(encoding="utf-8"))
    config = {"site_name": "t", "validation": project["validation"]}
    if "strict" in project:
        config["strict"] = project["strict"]
    (tmp_path / "mkdocs.yml").write_text(yaml.safe_dump(config), encoding="utf-8")
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "index.md").write_text(f"# Home\n\nSee [the other page]({link}).\n", "utf-8")
    (docs / "other.md").write_text("# Other\n", encoding="utf-8")
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    command = [sys.executable, "-m", "mkdocs", *_docs_command(), "-d", str(tmp_path / "site")]
    return subprocess.run(
        command, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120
    )


def _mkdocstrings(src: Path) -> dict:
    """The project's mkdocstrings configuration (``mkdocs.yml``), reading ``src``."""
    project = yaml.safe_load((ROOT / "mkdocs.yml").read_text(encoding="utf-8"))
    entry = next(p for p in project["plugins"] if isinstance(p, dict) and "mkdocstrings" in p)
    python = entry["mkdocstrings"]["handlers"]["python"]
    python["paths"] = [str(src)]
    options = python.get("options", {})
    options["extensions"] = [str(ROOT / e) for e in options.get("extensions", [])]
    return entry


def _build_api(tmp_path: Path, docstring: str) -> subprocess.CompletedProcess[str]:
    """A one-page site whose page renders ``tmod.f``, documented by ``docstring``."""
    src = tmp_path / "src"
    src.mkdir()
    body = f'def f(x: int) -> int:\n    """{docstring}\n    """\n    return x\n'
    (src / "tmod.py").write_text(body, encoding="utf-8")
    project = yaml.safe_load((ROOT / "mkdocs.yml").read_text(encoding="utf-8"))
    config = {"site_name": "t", "strict": project.get("strict", False)}
    config["plugins"] = [_mkdocstrings(src)]
    (tmp_path / "mkdocs.yml").write_text(yaml.safe_dump(config), encoding="utf-8")
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "index.md").write_text("# API\n\n::: tmod.f\n", encoding="utf-8")
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    command = [sys.executable, "-m", "mkdocs", *_docs_command(), "-d", str(tmp_path / "site")]
    return subprocess.run(
        command, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120
    )


def test_the_docs_command_renders_a_sound_docstring(tmp_path: Path) -> None:
    good = "Twice.\n\n    Args:\n        x: a number.\n\n    >>> f(1)\n    1"
    done = _build_api(tmp_path, good)
    assert done.returncode == 0, done.stderr


def test_the_docs_command_fails_on_a_docstring_it_cannot_render(tmp_path: Path) -> None:
    """A malformed Google section (an argument line without its colon) stops the build."""
    done = _build_api(tmp_path, "Twice.\n\n    Args:\n        x a number without a colon")
    assert done.returncode != 0
    assert "tmod.py" in done.stderr + done.stdout


def test_the_docs_command_builds_a_site_whose_links_hold(tmp_path: Path) -> None:
    done = _build(tmp_path, "other.md")
    assert done.returncode == 0, done.stderr


def test_the_docs_command_fails_on_a_broken_link(tmp_path: Path) -> None:
    """Not only ``--strict``: a ``-q`` beside it hides the warnings that strict counts."""
    done = _build(tmp_path, "missing.md")
    assert done.returncode != 0
    assert "missing.md" in done.stderr + done.stdout


def _public_modules() -> List[str]:
    package = ROOT / "python" / "iavoid"
    names = []
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(package.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        if any(p.startswith("_") for p in parts[1:]):
            continue
        names.append(".".join(parts))
    return names


def test_every_public_module_has_an_api_page() -> None:
    """docs/api documents each public module by name (``::: iavoid.x``; a package's
    entry renders no submodule). The package root only hands names on."""
    documented = set()
    for page in (ROOT / "docs" / "api").glob("*.md"):
        documented |= set(re.findall(r"^::: (iavoid[\w.]*)", page.read_text("utf-8"), re.M))
    missing = [m for m in _public_modules() if m != "iavoid" and m not in documented]
    assert not missing, f"no API page documents {missing} (docs/api/*.md)"
