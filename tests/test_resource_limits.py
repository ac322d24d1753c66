"""Inputs that size an allocation or a loop: each case runs in a subprocess under an
address-space limit (``resource.setrlimit``) and a timeout, so a regression fails the
test instead of taking the machine down; the child prints what it caught."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

resource = pytest.importorskip("resource")

LIMIT_BYTES = 2**30


def run_limited(code: str, timeout: float = 120.0) -> str:
    """Run ``code`` in a fresh interpreter with a 3 GiB address space; its stdout."""
    prelude = textwrap.dedent(
        f"""
        import resource
        resource.setrlimit(resource.RLIMIT_AS, ({LIMIT_BYTES}, {LIMIT_BYTES}))
        import numpy as np
        import iavoid
        """
    )
    proc = subprocess.run(
        [sys.executable, "-c", prelude + textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    assert proc.returncode == 0, (proc.returncode, proc.stdout, proc.stderr[-3000:])
    return proc.stdout


def test_run_with_a_billion_runs_fails_up_front() -> None:
    out = run_limited(
        """
        try:
            iavoid.run("direct2d", "orca", runs=10**9, steps=0)
        except MemoryError as e:
            print("MemoryError", e)
        """
    )
    assert out.startswith("MemoryError runs=1000000000") and "montecarlo" in out


def test_recording_a_huge_run_fails_up_front() -> None:
    out = run_limited(
        """
        try:
            iavoid.run("ten_agent", "orca", runs=1000, steps=10**7)
        except MemoryError as e:
            print("MemoryError", e)
        """
    )
    assert out.startswith("MemoryError runs=1000")


def test_max_neighbors_is_clamped_to_the_other_agents() -> None:
    out = run_limited(
        """
        from iavoid import scenarios
        sc = scenarios.get("direct2d")
        big = iavoid.run(sc.with_params(max_neighbors=10**6), "orca", steps=40, seed=2)
        ref = iavoid.run(sc, "orca", steps=40, seed=2)
        assert np.array_equal(big.trajectories, ref.trajectories)
        print("same")
        """
    )
    assert out.strip() == "same"
