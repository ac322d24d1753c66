"""Refuse to load the native core on an x86-64 CPU without FMA and AVX.

The default build compiles the Rust core for x86-64 with FMA (and the AVX it
implies, see ``.cargo/config.toml``): exact interval products are then one
instruction. Every x86-64 CPU since 2013 has both, but on an older one the
native module would die with SIGILL at import; this check, run before it is
loaded, raises a clear ``ImportError`` instead. A portable build (``RUSTFLAGS=
"-C target-feature=-fma" pip install .``) gives identical results; set
``IAVOID_PORTABLE_BUILD=1`` to load such a build on an old CPU.
"""

from __future__ import annotations

import os
import platform

REQUIRED = frozenset({"fma", "avx"})


def missing_features(cpuinfo: str = "/proc/cpuinfo") -> frozenset[str]:
    """The required x86-64 features this CPU lacks (empty when unknown).

    >>> missing_features("/nonexistent")
    frozenset()
    """
    if platform.machine().lower() not in {"x86_64", "amd64"}:
        return frozenset()
    try:
        with open(cpuinfo, encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("flags"):
                    return REQUIRED - set(line.partition(":")[2].split())
    except OSError:
        pass  # not Linux: cannot tell, let the import proceed
    return frozenset()


def check() -> None:
    """Raise ``ImportError`` if the CPU cannot run the default (FMA) build."""
    if os.environ.get("IAVOID_PORTABLE_BUILD") == "1":
        return
    missing = missing_features()
    if missing:
        raise ImportError(
            "iavoid's native core is built for x86-64 CPUs with FMA and AVX (2013 and "
            f"later); this CPU lacks {', '.join(sorted(missing))}. Build a portable copy "
            "with RUSTFLAGS='-C target-feature=-fma' pip install . and set "
            "IAVOID_PORTABLE_BUILD=1 to load it."
        )


check()
