"""Griffe extension: iavoid's docstrings (reStructuredText roles, doctests) as Markdown.

The docstrings are written for ``help()`` and doctest: ``:func:`run``` roles,
````code```` literals and bare ``>>>`` examples. Rendered as Markdown, a ``>>>`` line
would nest block quotes, so each doctest block becomes a fenced ``pycon`` block, and
each role or literal becomes inline code. The docstrings themselves are not changed.
"""

from __future__ import annotations

import re
from typing import Any, List

import griffe

_ROLE = re.compile(r":(?:func|class|data|mod|meth|attr|exc|obj):`~?([^`]+)`")
_LITERAL = re.compile(r"``([^`]+)``")


def _fence_doctests(text: str) -> str:
    out: List[str] = []
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.lstrip().startswith(">>>"):
            indent = line[: len(line) - len(line.lstrip())]
            out.append(f"{indent}```pycon")
            while i < len(lines) and lines[i].strip():
                out.append(lines[i])
                i += 1
            out.append(f"{indent}```")
            continue
        out.append(line)
        i += 1
    return "\n".join(out)


def _markdown(text: str) -> str:
    parts = re.split(r"(```pycon.*?```)", _fence_doctests(text), flags=re.DOTALL)
    for k in range(0, len(parts), 2):  # outside the fenced examples only
        parts[k] = _LITERAL.sub(r"`\1`", _ROLE.sub(r"`\1`", parts[k]))
    return "".join(parts)


class RstToMarkdown(griffe.Extension):
    """Rewrite each object's docstring for rendering."""

    def on_instance(self, *, obj: Any, **kwargs: Any) -> None:
        if obj.docstring is not None:
            obj.docstring.value = _markdown(obj.docstring.value)
