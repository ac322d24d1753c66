"""Inputs that size an allocation or a loop: each case runs in a subprocess under an
address-space limit (``resource.setrlimit``) and a timeout, so a regression fails the
test instead of taking the machine down; the child prints what it caught."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from typing import Any

import numpy as np
import pytest

import iavoid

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


# --- issue 18: allocations sized by the caller fail cleanly, panics are InternalError ------


def test_neighbors_with_a_huge_k_is_a_clean_error() -> None:
    out = run_limited(
        """
        for k in (2**32 - 1, 2**28):
            try:
                iavoid.neighbors(np.zeros((2, 2)), 1.0, k)
            except (MemoryError, iavoid.InvalidArgumentError) as e:
                print(type(e).__name__, e)
        """
    )
    lines = out.splitlines()
    assert len(lines) == 2, out
    assert all(line.startswith("InvalidArgumentError max_neighbors: a table of") for line in lines)


def test_observations_with_a_huge_k_are_a_clean_error() -> None:
    # The caller's arrays fit in the limit; iavoid's copies of them (and its results)
    # do not: a MemoryError naming what it was for, not an abort.
    out = run_limited(
        """
        from iavoid import _native
        n, k = 1, 12_500_000
        v, pv = np.zeros((n, 2, 2)), np.zeros((n, 2))
        rp = np.zeros((n, k, 2, 2))
        nr = np.broadcast_to(np.ones((1, 1, 2)), (n, k, 2))
        m = np.broadcast_to(np.zeros((1, 1), bool), (n, k))
        calls = {
            "avoid": lambda: _native.avoid("vo", v, pv, rp, rp, nr, m, 0.5, 1.0, 0.1),
            "ia_explain": lambda: _native.ia_explain(v, pv, rp, rp, nr, m, 0.5, 1.0, 0.1),
        }
        for name, call in calls.items():
            try:
                call()
                print(name, "ok")
            except MemoryError as e:
                print(name, str(e).split(":")[0].replace(" ", "_"))
        """
    )
    got = dict(line.split() for line in out.splitlines())
    assert set(got) == {"avoid", "ia_explain"}, out
    assert got["avoid"] in ("rel_position", "rel_velocity", "neighbor_radius"), out
    assert got["ia_explain"] in ("rel_position", "rel_velocity", "neighbor_radius") or got[
        "ia_explain"
    ].startswith("ia_explain"), out


@pytest.mark.parametrize("length", ["10**9", "2**62"])
def test_obstacles_claiming_a_huge_length_are_not_presized(length: str) -> None:
    out = run_limited(
        f"""
        z = np.zeros((2, 2))
        try:
            iavoid.orca(np.array([[0.0, 0], [3, 0]]), z, z, radius=0.5, max_speed=1.0,
                        neighbor_dist=10.0, max_neighbors=5, time_horizon=2.0, dt=0.1,
                        obstacles=range({length}))
        except iavoid.InvalidArgumentError as e:
            print(e.argument, e.index)
        """
    )
    assert out.strip() == "obstacles [0]"


def test_a_large_convex_obstacle_is_built_once_not_per_call() -> None:
    import time

    import numpy as np

    import iavoid

    t = np.linspace(0.0, 2.0 * np.pi, 600, endpoint=False)
    poly = np.stack([np.cos(t), np.sin(t)], axis=1) * 3.0  # counter-clockwise, convex
    p = np.array([[-10.0, 0.0], [10.0, 0.0]])
    v = np.array([[1.0, 0.0], [-1.0, 0.0]])
    kw = dict(radius=0.5, max_speed=2.0, neighbor_dist=5.0, max_neighbors=1)
    kw.update(time_horizon=2.0, dt=0.25)
    t0 = time.perf_counter()
    first = iavoid.orca(p, v, v, obstacles=[poly], **kw)
    built = time.perf_counter() - t0
    t0 = time.perf_counter()
    for _ in range(5):
        again = iavoid.orca(p, v, v, obstacles=[poly.copy()], **kw)
    reused = (time.perf_counter() - t0) / 5
    np.testing.assert_array_equal(first, again)
    assert reused < built / 5, (built, reused)


def test_a_convex_obstacle_of_4000_vertices_builds_in_quadratic_time() -> None:
    # Issue 18, item 3: RVO2's BSP build is a chain of lopsided nodes for a convex
    # polygon; searched afresh at every node it was cubic (76 s for m = 4000).
    out = run_limited(
        """
        import time
        t = np.linspace(0.0, 2.0 * np.pi, 4000, endpoint=False)
        poly = np.stack([np.cos(t), np.sin(t)], axis=1) * 3.0
        p = np.array([[-10.0, 0.0], [10.0, 0.0]])
        v = np.array([[1.0, 0.0], [-1.0, 0.0]])
        t0 = time.process_time()
        new = iavoid.orca(p, v, v, obstacles=[poly], radius=0.5, max_speed=2.0,
                          neighbor_dist=5.0, max_neighbors=1, time_horizon=2.0, dt=0.25)
        print(time.process_time() - t0, bool(np.isfinite(new).all()))
        """,
        timeout=60.0,
    )
    seconds, finite = out.split()
    assert finite == "True" and float(seconds) < 10.0, out


def test_ctrl_c_stops_a_long_obstacle_build() -> None:
    # Issue 18, item 3: the build runs without the GIL; it asks for pending signals
    # now and then, so Ctrl-C stops it (before, only after it returned: minutes here).
    import signal
    import time

    code = textwrap.dedent(
        """
        import numpy as np, iavoid
        t = np.linspace(0.0, 2.0 * np.pi, 60000, endpoint=False)
        poly = np.stack([np.cos(t), np.sin(t)], axis=1) * 3.0
        p = np.array([[-10.0, 0.0], [10.0, 0.0]])
        v = np.array([[1.0, 0.0], [-1.0, 0.0]])
        print("start", flush=True)
        try:
            iavoid.orca(p, v, v, obstacles=[poly], radius=0.5, max_speed=2.0,
                        neighbor_dist=5.0, max_neighbors=1, time_horizon=2.0, dt=0.25)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted")
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == "start"
        time.sleep(1.0)
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=60)
        assert out.strip() == "interrupted" and time.monotonic() - sent < 20.0, out
    finally:
        proc.kill()
        proc.wait()


_LONG_CALLS = {
    # Uninterrupted, on 2 loaded cores: ~13 s, ~10 s, ~7 s (SIGINT handled after 11, 4
    # and 5 s before the change); now ~0.3 s after the signal.
    "world step": """
        p = rng.uniform(0.0, 2000.0, (2_000_000, 2)); v = rng.normal(size=p.shape)
        call = lambda: iavoid.orca(p, v, v, radius=0.5, max_speed=2.0, neighbor_dist=10.0,
                                   max_neighbors=10, time_horizon=2.0, dt=0.25)
        """,
    "neighbours": """
        p = rng.uniform(0.0, 2000.0, (4, 1_000_000, 2))
        call = lambda: iavoid.neighbors(p, 10.0, 4)
        """,
    "interval array": """
        x = rng.uniform(1e299, 1e300, 8_000_000); a = np.stack([x, x], axis=1)
        call = lambda: iavoid.interval.sin(a)
        """,
}


@pytest.mark.parametrize("call", list(_LONG_CALLS))
def test_ctrl_c_stops_a_long_native_call(call: str) -> None:
    # Issue 18: long native calls ran to the end before a KeyboardInterrupt was
    # delivered. Calls of 2^16 units of work or more now run on a helper thread while
    # the caller asks for signals every 20 ms; the work's chunks stop once asked.
    import signal
    import time

    code = (
        textwrap.dedent(
            """
        import time, numpy as np, iavoid, iavoid.interval
        rng = np.random.default_rng(0)
        """
        )
        + textwrap.dedent(_LONG_CALLS[call])
        + textwrap.dedent(
            """
        print("start", flush=True)
        t = time.monotonic()
        try:
            call()
            print("finished", time.monotonic() - t)
        except KeyboardInterrupt:
            print("interrupted", time.monotonic() - t)
        """
        )
    )
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == "start"
        time.sleep(1.0)
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=120)
        waited = time.monotonic() - sent
        assert out.split()[0] == "interrupted" and waited < 2.0, (out, waited)
    finally:
        proc.kill()
        proc.wait()


def test_a_watched_call_gives_the_same_result_on_any_thread() -> None:
    # Calls above the watch threshold run on a helper thread; from a Python thread
    # other than the main one (where no signal is delivered) as from the main one.
    import threading

    rng = np.random.default_rng(1)
    p = rng.uniform(0.0, 300.0, (2, 20_000, 2))
    v = rng.normal(size=p.shape)
    kw: dict[str, Any] = dict(
        radius=0.5, max_speed=2.0, neighbor_dist=10.0, max_neighbors=8, time_horizon=2.0, dt=0.25
    )
    want = (iavoid.neighbors(p, 10.0, 8), iavoid.orca(p, v, v, **kw))
    got: list[Any] = []
    t = threading.Thread(
        target=lambda: got.append((iavoid.neighbors(p, 10.0, 8), iavoid.orca(p, v, v, **kw)))
    )
    t.start()
    t.join()
    np.testing.assert_array_equal(got[0][0], want[0])
    np.testing.assert_array_equal(got[0][1], want[1])
