"""The Monte-Carlo harness: resumable, atomic, chunk-size independent, seed-replayable,
and the same through dask.

Most tests use the stand-in runner of ``mc_standin`` (same contract as ``iavoid.run``,
metrics a pure function of each run's seed), so they test the harness alone; the
``real`` tests drive ``iavoid.run`` on small scenarios.
"""

from __future__ import annotations

import inspect
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import mc_standin
import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import iavoid
from iavoid import montecarlo as mc
from iavoid.montecarlo import chunk_store

TESTS = Path(__file__).resolve().parent
HAS_RUN = hasattr(iavoid, "run")
needs_run = pytest.mark.skipif(not HAS_RUN, reason="iavoid.run (simulation layer) not built")


def _mc(out: Path, **kw: Any) -> pd.DataFrame:
    args: dict[str, Any] = dict(
        scenarios="four_agent",
        methods="vo,ia",
        sensing="ideal,representative",
        runs=10,
        seed=3,
        chunk_size=4,
        runner=mc_standin.run,
        quiet=True,
    )
    args.update(kw)
    mc.monte_carlo(out=out, **args)
    return mc.load(out)


def _same(a: pd.DataFrame, b: pd.DataFrame) -> None:
    pd.testing.assert_frame_equal(
        mc.deterministic(a).reset_index(drop=True),
        mc.deterministic(b).reset_index(drop=True),
        check_exact=True,
    )


def _chunk_files(out: Path) -> dict[str, int]:
    return {p.name: p.stat().st_ino for p in sorted((out / "chunks").iterdir())}


def test_table_layout_and_seeds(tmp_path: Path) -> None:
    df = _mc(tmp_path)
    assert list(df.columns[:5]) == list(mc.LABEL_COLUMNS)
    assert list(df.columns[-2:]) == list(mc.TRAILER_COLUMNS)
    for m in mc_standin.METRICS:
        assert m in df.columns
    assert len(df) == 2 * 2 * 10
    for (s, m, g), grp in df.groupby(["scenario", "method", "sensing"], sort=False):
        assert grp["run"].tolist() == list(range(10))
        assert grp["seed"].tolist() == mc.run_seeds(3, s, m, g, 0, 10)
        assert grp["config_hash"].nunique() == 1
    assert df["config_hash"].nunique() == 4
    assert set(df["version"]) == {iavoid.__version__}
    # All seeds distinct across cells and runs.
    assert df["seed"].nunique() == len(df)


def test_seed_independent_of_python_hash_salt() -> None:
    code = (
        "from iavoid.montecarlo import run_seed;"
        "print(run_seed(5, 'four_agent', 'ia', 'representative', 17))"
    )
    outs = set()
    for salt in ("0", "1", "12345"):
        env = dict(os.environ, PYTHONHASHSEED=salt)
        res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
        assert res.returncode == 0, res.stderr
        outs.add(res.stdout.strip())
    assert len(outs) == 1
    assert outs == {str(mc.run_seed(5, "four_agent", "ia", "representative", 17))}


def test_seeds_differ_by_every_label() -> None:
    base = mc.run_seed(0, "a", "b", "c", 0)
    assert base != mc.run_seed(1, "a", "b", "c", 0)
    assert base != mc.run_seed(0, "x", "b", "c", 0)
    assert base != mc.run_seed(0, "a", "x", "c", 0)
    assert base != mc.run_seed(0, "a", "b", "x", 0)
    assert base != mc.run_seed(0, "a", "b", "c", 1)
    # Labels are not simply concatenated: ("ab", "c") and ("a", "bc") differ.
    assert mc.run_seed(0, "ab", "c", "d", 0) != mc.run_seed(0, "a", "bc", "d", 0)


def test_chunk_size_does_not_change_the_table(tmp_path: Path) -> None:
    a = _mc(tmp_path / "a", chunk_size=3, runs=13)
    b = _mc(tmp_path / "b", chunk_size=7, runs=13)
    c = _mc(tmp_path / "c", chunk_size=100, runs=13)
    _same(a, b)
    _same(a, c)
    # The timing columns are real measurements, not derived from the seed.
    assert "solver_ms_mean" in a.columns


def test_runner_gets_chunks_without_trajectories(tmp_path: Path) -> None:
    seen: list[dict[str, Any]] = []

    def spy(*args: Any, **kwargs: Any) -> Any:
        seen.append(dict(kwargs))
        return mc_standin.run(*args, **kwargs)

    _mc(tmp_path, runner=spy, runs=10, chunk_size=4, steps=77, options={"turn_rate": 0.5})
    assert len(seen) == 4 * 3  # cells x chunks
    assert all(k["record"] is False for k in seen)
    assert all(k["steps"] == 77 and k["turn_rate"] == 0.5 for k in seen)
    assert sorted(len(k["seed"]) for k in seen) == sorted([4, 4, 2] * 4)


def test_rerun_skips_finished_chunks_and_gives_the_same_table(tmp_path: Path) -> None:
    first = _mc(tmp_path)
    files = _chunk_files(tmp_path)
    assert len(files) == 4 * 3
    mc_standin.CALLS.clear()
    again = _mc(tmp_path)
    assert mc_standin.CALLS == []  # nothing recomputed
    assert _chunk_files(tmp_path) == files  # same files, not rewritten
    pd.testing.assert_frame_equal(first, again, check_exact=True)  # timing included
    # Remove two chunks: only those are recomputed, the rest are kept.
    gone = sorted(files)[1:3]
    for name in gone:
        (tmp_path / "chunks" / name).unlink()
    resumed = _mc(tmp_path)
    assert sorted(mc_standin.CALLS) == sorted(
        [len(pq.read_table(tmp_path / "chunks" / n)) for n in gone]
    )
    now = _chunk_files(tmp_path)
    assert {k: v for k, v in now.items() if k not in gone} == {
        k: v for k, v in files.items() if k not in gone
    }
    _same(first, resumed)


def test_more_runs_reuse_the_earlier_chunks(tmp_path: Path) -> None:
    _mc(tmp_path, runs=8, chunk_size=4)
    mc_standin.CALLS.clear()
    longer = _mc(tmp_path, runs=12, chunk_size=4)
    assert mc_standin.CALLS == [4] * 4  # only the new chunk of each cell
    _same(longer, _mc(tmp_path / "fresh", runs=12, chunk_size=4))


def test_changed_config_never_mixes_with_old_chunks(tmp_path: Path) -> None:
    old = _mc(tmp_path, steps=100)
    old_files = set(_chunk_files(tmp_path))
    mc_standin.CALLS.clear()
    new = _mc(tmp_path, steps=200)
    assert sum(mc_standin.CALLS) == 40  # everything recomputed
    assert set(new["config_hash"]).isdisjoint(set(old["config_hash"]))
    assert old_files < set(_chunk_files(tmp_path))  # old chunks kept, not read
    # Each knob that changes results changes the hash.
    for kw in ({"seed": 4}, {"options": {"turn_rate": 0.5}}, {"steps": 100}):
        other = _mc(tmp_path / str(len(kw)) / str(sorted(kw)), **kw)
        assert set(other["config_hash"]).isdisjoint(set(new["config_hash"]))
    # The run count and the chunk size do not.
    same = _mc(tmp_path / "cs", steps=200, chunk_size=3, runs=5)
    assert set(same["config_hash"]) == set(new["config_hash"])


def test_scenario_definition_is_in_the_hash(tmp_path: Path) -> None:
    scenarios = pytest.importorskip("iavoid.scenarios")
    if not hasattr(scenarios, "get"):
        pytest.skip("iavoid.scenarios.get not available")
    src = Path(scenarios.__file__).parent / "four_agent.toml"
    text = src.read_text()
    a = tmp_path / "a" / "four_agent.toml"
    a.parent.mkdir()
    a.write_text(text)
    h1 = set(_mc(tmp_path / "o", scenarios=str(a), methods="vo", sensing="ideal")["config_hash"])
    a.write_text(text.replace("max_speed = 4.0", "max_speed = 3.0"))
    h2 = set(_mc(tmp_path / "o", scenarios=str(a), methods="vo", sensing="ideal")["config_hash"])
    assert h1 != h2


def test_chunk_write_is_atomic(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    real = pq.write_table
    calls = {"n": 0}

    def failing(table: Any, where: Any, **kw: Any) -> None:
        calls["n"] += 1
        if calls["n"] == 3:
            where.write(b"PAR1 partial garbage")
            raise OSError("disk full (simulated)")
        real(table, where, **kw)

    monkeypatch.setattr(pq, "write_table", failing)
    with pytest.raises(OSError, match="simulated"):
        _mc(tmp_path)
    monkeypatch.setattr(pq, "write_table", real)
    names = [p.name for p in (tmp_path / "chunks").iterdir()]
    assert len(names) == 2  # the two finished chunks, nothing else
    assert not any(n.startswith(".tmp") for n in names)
    for n in names:
        assert pq.read_table(tmp_path / "chunks" / n).num_rows == 4
    assert not (tmp_path / mc.RESULTS_FILE).exists()
    _same(_mc(tmp_path), _mc(tmp_path / "ref"))


def test_damaged_or_foreign_chunk_is_recomputed(tmp_path: Path) -> None:
    ref = _mc(tmp_path)
    names = sorted(_chunk_files(tmp_path))
    (tmp_path / "chunks" / names[0]).write_bytes(b"not parquet")
    # A chunk of another config copied under this config's name.
    other = tmp_path / "other"
    _mc(other, seed=99)
    other_name = sorted(_chunk_files(other))[1]
    (tmp_path / "chunks" / names[1]).write_bytes((other / "chunks" / other_name).read_bytes())
    mc_standin.CALLS.clear()
    again = _mc(tmp_path)
    assert len(mc_standin.CALLS) == 2
    _same(ref, again)


def test_stale_temporaries_are_removed_and_never_read(tmp_path: Path) -> None:
    ref = _mc(tmp_path)
    junk = tmp_path / "chunks" / ".tmp-abc.parquet"
    junk.write_bytes(b"half a file")
    again = _mc(tmp_path)
    assert not junk.exists()
    pd.testing.assert_frame_equal(ref, again, check_exact=True)


def test_bad_arguments_fail_before_any_work(tmp_path: Path) -> None:
    for kw, msg in (
        ({"runs": 0}, "runs"),
        ({"chunk_size": 0}, "chunk_size"),
        ({"seed": -1}, "seed"),
        ({"methods": ""}, "empty"),
        ({"dask": "remote"}, "dask"),
        ({"workers": 0}, "workers"),
    ):
        with pytest.raises(ValueError, match=msg):
            _mc(tmp_path / "x", **kw)
    assert not (tmp_path / "x").exists()


@needs_run
def test_unknown_names_fail_before_any_work(tmp_path: Path) -> None:
    for kw, msg in (
        ({"methods": "vo,nope"}, "unknown method 'nope'"),
        ({"sensing": "perfect"}, "no sensing condition 'perfect'"),
        ({"scenarios": "no_such_scenario"}, "no_such_scenario"),
    ):
        with pytest.raises(ValueError, match=msg):
            _mc(tmp_path / "x", runner=None, **kw)
    assert not (tmp_path / "x").exists()


@needs_run
def test_cells_are_checked_once_each_without_a_simulation(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The plan checks each cell's arguments once, through ``check_run``: no
    Simulation is built (no dry run), and a bad solver parameter still fails first."""
    checked: list[tuple[str, str, str]] = []
    real_check = iavoid.simulate.check_run

    def check(scenario: str, method: str, sensing: str, **kw: Any) -> None:
        checked.append((scenario, method, sensing))
        real_check(scenario, method, sensing, **kw)

    def no_simulation(*args: Any, **kwargs: Any) -> None:
        raise AssertionError("a Simulation was built to check the arguments")

    monkeypatch.setattr(iavoid.simulate, "check_run", check)
    monkeypatch.setattr(iavoid.simulate, "Simulation", no_simulation)
    cells = mc.cells_of("four_agent", "vo,orca", "ideal,representative")
    plan = mc.plan(cells, 4, tmp_path / "ok", chunk_size=2)
    assert len(plan.tasks) == 8
    assert checked == [(c.scenario, c.method, c.sensing) for c in cells]
    with pytest.raises(iavoid.InvalidArgumentError, match="horizon"):
        mc.plan(cells, 4, tmp_path / "bad", options={"params": {"horizon": 1.0}})
    assert len(checked) == 5  # the first cell fails, nothing else is checked
    assert not (tmp_path / "bad").exists()


def test_check_run_takes_run_s_arguments() -> None:
    """``check_run`` checks exactly what ``run`` accepts (same names, defaults, kinds)."""
    run = inspect.signature(iavoid.simulate.run)
    check = inspect.signature(iavoid.simulate.check_run)
    assert list(check.parameters.values()) == list(run.parameters.values())


def test_dask_missing_gives_a_clear_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(mc.MissingExtraError, match=r"pip install 'iavoid\[dask\]'"):
        _mc(tmp_path, dask="local")
    with pytest.raises(ImportError, match=r"iavoid\[dask\]"):
        _mc(tmp_path, scheduler="tcp://127.0.0.1:1")
    assert not (tmp_path / "chunks").exists()


def test_dask_local_cluster_gives_the_same_table(tmp_path: Path) -> None:
    distributed = pytest.importorskip("dask.distributed", reason="dask[distributed] not installed")
    local = _mc(tmp_path / "local", runs=9, chunk_size=2)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        remote = _mc(tmp_path / "dask", runs=9, chunk_size=2, client=client)
        # Through the scheduler address as well, resuming what the first pass left.
        (tmp_path / "dask" / "chunks" / sorted(_chunk_files(tmp_path / "dask"))[0]).unlink()
        resumed = _mc(tmp_path / "dask", runs=9, chunk_size=2, scheduler=cluster.scheduler_address)
    _same(local, remote)
    _same(local, resumed)


def test_dask_worker_killed_mid_way_gives_the_same_table(tmp_path: Path) -> None:
    """An existing cluster (``scheduler=ADDRESS``, worker processes under nannies): one
    worker SIGKILLed while chunks are in flight; its chunks run again elsewhere and
    the table is the one computed without dask."""
    import functools
    import threading

    distributed = pytest.importorskip("dask.distributed", reason="dask[distributed] not installed")
    runner = functools.partial(mc_standin.run, delay=0.05)
    kw: dict[str, Any] = dict(runs=24, chunk_size=2, runner=runner)
    local = _mc(tmp_path / "local", **kw)
    chunks = tmp_path / "dask" / "chunks"
    total = len(_chunk_files(tmp_path / "local"))
    killed: list[tuple[int, int]] = []  # (pid, chunks written before the kill)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        with distributed.Client(cluster) as client:
            pids = list(client.run(os.getpid).values())

        def kill_one() -> None:
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline:
                done = len(list(chunks.glob("*.parquet"))) if chunks.exists() else 0
                if done >= 3:
                    os.kill(pids[0], signal.SIGKILL)
                    killed.append((pids[0], done))
                    return
                time.sleep(0.01)

        # The run's own client is the only one in the process, as under the CLI.
        killer = threading.Thread(target=kill_one)
        killer.start()
        remote = _mc(tmp_path / "dask", scheduler=cluster.scheduler_address, **kw)
        killer.join()
        with distributed.Client(cluster) as client:
            after = set(client.run(os.getpid).values())
    assert killed and killed[0][1] < total, (killed, total)  # killed mid-way
    assert pids[0] not in after  # the nanny started a new worker process
    _same(local, remote)


# --- kill -9 and resume ----------------------------------------------------------------

_KILL_SCRIPT = """
import sys
import mc_standin
from iavoid import montecarlo as mc
mc.monte_carlo("four_agent", "vo,ia", "ideal,representative", 24, sys.argv[1],
               seed=1, chunk_size=3, runner=mc_standin.slow_run, quiet=True)
"""


def _valid_chunks(out: Path) -> set[str]:
    """Every file visible under chunks/ is a complete chunk (or a temporary)."""
    names = set()
    d = out / "chunks"
    if not d.exists():
        return names
    for p in d.iterdir():
        if p.name.startswith(".tmp-"):
            continue  # a killed writer's temporary: never read, removed on resume
        table = pq.read_table(p)  # raises on a corrupt file
        assert table.num_rows == 3
        names.add(p.name)
    return names


def test_sigkill_at_random_points_then_resume_gives_the_same_table(tmp_path: Path) -> None:
    env = dict(
        os.environ, PYTHONPATH=os.pathsep.join([str(TESTS), os.environ.get("PYTHONPATH", "")])
    )
    ref = tmp_path / "ref"
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", _KILL_SCRIPT, str(ref)], env=env, check=True)
    duration = time.perf_counter() - t0
    out = tmp_path / "killed"
    rng = random.Random(20240601)
    seen: set[str] = set()
    kills = 0
    for _ in range(5):
        proc = subprocess.Popen([sys.executable, "-c", _KILL_SCRIPT, str(out)], env=env)
        time.sleep(rng.uniform(0.05, 0.45) * duration)
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            kills += 1
        proc.wait()
        now = _valid_chunks(out)
        assert seen <= now, "a finished chunk was lost"
        seen = now
        if (out / mc.RESULTS_FILE).exists():  # only ever complete
            assert pq.read_table(out / mc.RESULTS_FILE).num_rows == 96
    assert kills >= 3
    subprocess.run([sys.executable, "-c", _KILL_SCRIPT, str(out)], env=env, check=True)
    assert not any(p.name.startswith(".tmp-") for p in (out / "chunks").iterdir())
    _same(mc.load(ref), mc.load(out))


# --- the real simulation -----------------------------------------------------------------


@needs_run
def test_real_runs_chunk_independent_and_replayable(tmp_path: Path) -> None:
    kw: dict[str, Any] = dict(
        scenarios="direct2d",
        methods="orca,ia",
        sensing="representative",
        runs=5,
        seed=11,
        quiet=True,
        steps=120,
    )
    mc.monte_carlo(out=tmp_path / "a", chunk_size=2, **kw)
    mc.monte_carlo(out=tmp_path / "b", chunk_size=5, **kw)
    a, b = mc.load(tmp_path / "a"), mc.load(tmp_path / "b")
    _same(a, b)
    # Any single run replays alone from its seed.
    row = a[(a["method"] == "ia")].iloc[3]
    alone = iavoid.run("direct2d", "ia", sensing="representative", seed=int(row["seed"]), steps=120)
    one = alone.summary().iloc[0]
    for col in a.columns:
        if col in one.index and col not in mc.TIMING_COLUMNS and col not in ("run", "seed"):
            x, y = row[col], one[col]
            if isinstance(x, float) and np.isnan(x):
                assert np.isnan(y), col
            else:
                assert x == y, col


@needs_run
def test_cli_mc_row_replays_with_iavoid_run(tmp_path: Path) -> None:
    """`iavoid run four_agent --method ia --seed <row's seed> --plot` gives that row: the
    command exactly as the manifest prints it (here with a runner option)."""
    import json
    import shlex

    from iavoid import cli

    out = tmp_path / "mc"
    argv = "mc four_agent --methods ia --sensing representative --runs 4 --chunk-size 3"
    argv += " --steps 90 --seed 2 --option turn_rate=0.5 --quiet --out"
    assert cli.main([*argv.split(), str(out)]) == 0
    table = mc.load(out)
    row = table.iloc[3]  # in the second chunk
    manifest = json.loads((out / mc.MANIFEST_FILE).read_text())
    replay = manifest["cells"][0]["replay"]
    assert replay.startswith("iavoid run four_agent --method ia --sensing representative --seed")
    assert "--turn-rate 0.5" in replay and "#" not in replay
    csv, png = tmp_path / "one.csv", tmp_path / "one.png"
    words = shlex.split(replay.replace("<seed column>", str(row["seed"])))[1:]
    assert cli.main([*words, "--plot", str(png), "--csv", str(csv)]) == 0
    assert png.read_bytes()[:4] == b"\x89PNG"
    one = pd.read_csv(csv).iloc[0]
    compared = 0
    for col in table.columns:
        if col in one.index and col not in mc.TIMING_COLUMNS + ("run", "seed", "scenario"):
            x, y = row[col], one[col]
            if isinstance(x, float) and np.isnan(x):
                assert np.isnan(y), col
            elif isinstance(x, float):
                assert float(y) == pytest.approx(x, rel=1e-12, abs=1e-12), col  # CSV round trip
            else:
                assert x == y, col
            compared += 1
    assert compared >= 10
    # Without the option the runs differ (the option is in the config and is applied).
    plain = tmp_path / "plain"
    argv = "mc four_agent --methods ia --sensing representative --runs 4 --chunk-size 3"
    argv += " --steps 90 --seed 2 --quiet --out"
    assert cli.main([*argv.split(), str(plain)]) == 0
    other = mc.load(plain)
    assert set(other["config_hash"]).isdisjoint(set(table["config_hash"]))
    assert (other["seed"] == table["seed"]).all()


@needs_run
def test_dask_local_process_cluster_with_the_real_runner(tmp_path: Path) -> None:
    """`--dask local`: worker processes import iavoid and run the chunks; same table."""
    pytest.importorskip("dask.distributed", reason="dask[distributed] not installed")
    kw: dict[str, Any] = dict(runs=6, seed=4, chunk_size=2, steps=40, quiet=True)
    mc.monte_carlo("direct2d", "orca,ia", "representative", out=tmp_path / "local", **kw)
    mc.monte_carlo(
        "direct2d",
        "orca,ia",
        "representative",
        out=tmp_path / "dask",
        dask="local",
        workers=2,
        **kw,
    )
    _same(mc.load(tmp_path / "local"), mc.load(tmp_path / "dask"))


# --- issue 18: chunks validated by content, shared folders, modes, lazy plans ----------


def _cell_chunks(out: Path, cell: str = "four_agent__vo__ideal") -> list[Path]:
    return sorted((out / "chunks").glob(cell + "__*"))


def test_chunk_copied_over_another_chunks_name_is_recomputed(tmp_path: Path) -> None:
    ref = _mc(tmp_path)
    first, second = _cell_chunks(tmp_path)[:2]  # runs 0-4 and 4-8: same hash, same rows
    second.write_bytes(first.read_bytes())
    mc_standin.CALLS.clear()
    again = _mc(tmp_path)
    assert mc_standin.CALLS == [4]  # only the impostor
    _same(ref, again)
    cell = again[(again.method == "vo") & (again.sensing == "ideal")]
    assert cell.run.tolist() == list(range(10))


def test_chunk_with_edited_seeds_or_renamed_column_is_recomputed(tmp_path: Path) -> None:
    ref = _mc(tmp_path)
    a, b = _cell_chunks(tmp_path)[:2]
    t = pq.read_table(a)
    pq.write_table(
        t.rename_columns(["collisionz" if n == "collisions" else n for n in t.column_names]), a
    )
    t = pq.read_table(b)
    seeds = t.column("seed").to_numpy().copy()
    seeds[0] += 1
    pq.write_table(t.set_column(t.column_names.index("seed"), "seed", pa.array(seeds)), b)
    mc_standin.CALLS.clear()
    again = _mc(tmp_path)  # no schema error from the results writer
    assert mc_standin.CALLS == [4, 4]
    _same(ref, again)


def test_a_live_runs_temporary_file_is_left_alone(tmp_path: Path) -> None:
    # Two runs may share a chunk folder: one's start-up must not delete the other's
    # in-flight file (a live process of this host), only a dead one's or an unnamed one's.
    chunks = tmp_path / "shared"
    chunks.mkdir()
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    dead = subprocess.run([sys.executable, "-c", "pass"])  # noqa: PLW1510
    try:
        prefix = chunk_store._tmp_prefix().rsplit("-p", 1)[0]
        mine = chunks / f"{prefix}-p{live.pid}-abc.parquet"
        mine.write_bytes(b"half")
        gone = chunks / f"{prefix}-p{2**22 + 7}-xyz.parquet"
        gone.write_bytes(b"half")
        _mc(tmp_path / "out", chunk_dir=chunks)
        assert mine.exists() and not gone.exists()
    finally:
        live.kill()
        live.wait()
    assert dead.returncode == 0


_SHARED_SCRIPT = """
import sys
import mc_standin
from iavoid import montecarlo as mc
mc.monte_carlo("four_agent", "vo,ia", "ideal", 24, sys.argv[1], seed=1, chunk_size=3,
               runner=mc_standin.slow_run, quiet=True, chunk_dir=sys.argv[2])
"""


def test_two_runs_sharing_a_chunk_folder_both_finish(tmp_path: Path) -> None:
    env = dict(
        os.environ, PYTHONPATH=os.pathsep.join([str(TESTS), os.environ.get("PYTHONPATH", "")])
    )
    shared = tmp_path / "chunks"
    procs = []
    for k in range(2):
        procs.append(
            subprocess.Popen(
                [sys.executable, "-c", _SHARED_SCRIPT, str(tmp_path / f"out{k}"), str(shared)],
                env=env,
                stderr=subprocess.PIPE,
                text=True,
            )
        )
        time.sleep(0.3)
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err[-2000:]
    _same(mc.load(tmp_path / "out0"), mc.load(tmp_path / "out1"))


@pytest.mark.parametrize("umask", [0o022, 0o077, 0o002])
def test_written_files_follow_the_umask(tmp_path: Path, umask: int) -> None:
    old = os.umask(umask)
    try:
        _mc(tmp_path)
    finally:
        os.umask(old)
    files = [*(tmp_path / "chunks").iterdir(), tmp_path / mc.RESULTS_FILE]
    files.append(tmp_path / mc.MANIFEST_FILE)
    for f in files:
        assert f.stat().st_mode & 0o777 == 0o666 & ~umask, f


def test_a_billion_run_plan_is_made_lazily(tmp_path: Path) -> None:
    import tracemalloc

    cells = mc.cells_of("four_agent", "vo,ia", "ideal")
    tracemalloc.start()
    p = mc.plan(cells, 10**9, tmp_path, chunk_size=50, runner=mc_standin.run)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 2_000_000, peak
    assert len(p.tasks) == 2 * 2 * 10**7 and p.pending_runs() == 2 * 10**9
    last = p.tasks[len(p.tasks) - 1]
    assert (last.start, last.stop) == (10**9 - 50, 10**9)
    assert list(last.seeds) == mc.run_seeds(0, "four_agent", "ia", "ideal", 10**9 - 50, 10**9)
    assert not tmp_path.joinpath("chunks").exists()


@pytest.mark.parametrize("seed", [2**63, -1, 1.5])
def test_seed_out_of_range_is_a_value_error_before_any_work(tmp_path: Path, seed: Any) -> None:
    with pytest.raises(ValueError, match=r"seed must be an integer in \[0, 2\*\*63\)"):
        _mc(tmp_path / "x", seed=seed)
    assert not (tmp_path / "x").exists()


def test_unreachable_scheduler_fails_before_anything_is_written(tmp_path: Path) -> None:
    pytest.importorskip("dask.distributed")
    import dask

    with dask.config.set({"distributed.comm.timeouts.connect": "2s"}), pytest.raises(OSError):
        _mc(tmp_path / "x", scheduler="tcp://127.0.0.1:1")
    assert not (tmp_path / "x").exists()


@needs_run
def test_cli_scenario_paths_with_commas_and_spaces_are_one_scenario(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from iavoid import scenarios
    from iavoid.cli import main

    text = (Path(scenarios.__file__).parent / "four_agent.toml").read_text()
    monkeypatch.chdir(tmp_path)
    for name in ("my,scen.toml", " lead.toml"):
        (tmp_path / name).write_text(text)
        args = ["mc", name, "--methods", "vo", "--sensing", "ideal", "--runs", "2"]
        assert main([*args, "--steps", "5", "--out", "o", "--quiet"]) == 0, name
        assert set(mc.load(tmp_path / "o")["scenario"]) == {name}
        assert main(["run", name, "--method", "vo", "--steps", "5"]) == 0
    capsys.readouterr()
    # A comma-separated list of names still splits.
    assert [c.scenario for c in mc.cells_of("four_agent, direct2d", "vo", "ideal")] == [
        "four_agent",
        "direct2d",
    ]
