"""docs/compat.md's code blocks run as written, in order, in one namespace
(the page says so), and print what the page's prose says they show."""

from __future__ import annotations

import contextlib
import io
import pathlib
import re
import sys

import pytest

pytest.importorskip("gymnasium", reason="the page's environments need the env extra")
pytest.importorskip("matplotlib", reason="the page's animation needs the sim extra")

PAGE = pathlib.Path(__file__).resolve().parents[1] / "docs" / "compat.md"


def test_every_block_runs(tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> None:
    blocks = re.findall(r"```python\n(.*?)```", PAGE.read_text(), flags=re.S)
    assert len(blocks) == 6
    monkeypatch.chdir(tmp_path)
    had_pyrvo = sys.modules.get("pyrvo")
    namespace: dict[str, object] = {}
    printed = []
    try:
        for k, block in enumerate(blocks):
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                exec(compile(block, f"{PAGE}:block{k}", "exec"), namespace)
            printed.append(out.getvalue().split())
    finally:
        if had_pyrvo is not None:
            sys.modules["pyrvo"] = had_pyrvo
    # pyrvo program: 100 steps of 0.25 s; agent 0 left its start (40, 0).
    assert float(printed[0][0]) == pytest.approx(25.0)
    assert not printed[0][1].startswith("Vector2(40.000000")
    assert printed[1] == ["(50,", "2)", "(50,", "2)"]
    assert printed[3][0] == "4"  # Python-RVO2: four agents, positions as tuples
    assert printed[4] == ["(8,", "39)", "5"]  # the vector env's batch; 5 PettingZoo agents
    assert int(printed[5][0]) > 1000 and (tmp_path / "run.gif").exists()
