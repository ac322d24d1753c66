"""The `iavoid` command line."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import iavoid


def main(argv: Sequence[str] | None = None) -> int:
    """Parse `argv` and run the chosen command; returns the exit status.

    >>> main(["--version"])  # doctest: +ELLIPSIS
    iavoid ...
    0
    """
    parser = argparse.ArgumentParser(prog="iavoid", description=iavoid.__doc__)
    parser.add_argument("--version", action="store_true", help="print the version")
    sub = parser.add_subparsers(dest="command")
    sub.add_parser("demo", help="run the built-in demonstration")
    args = parser.parse_args(argv)
    if args.version or args.command is None:
        print(f"iavoid {iavoid.__version__}")
        return 0
    if args.command == "demo":
        print(f"iavoid {iavoid.__version__}: demo not yet available")
    return 0
