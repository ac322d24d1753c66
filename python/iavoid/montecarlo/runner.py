"""The Monte-Carlo runner: :func:`run_cells` and :func:`monte_carlo`.

Computes the pending chunks of a :func:`~iavoid.montecarlo.planning.plan` — here, one
after the other, or on a dask.distributed cluster (``scheduler=`` / ``dask="local"``) with
a bounded number in flight — writes each into the chunk store as it finishes, then the
manifest and the result table.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from iavoid import simulate as _simulate
from iavoid._extras import require
from iavoid.montecarlo import chunk_store as _store
from iavoid.montecarlo.planning import (
    DEFAULT_CHUNK_SIZE,
    SCHEMA_VERSION,
    Cell,
    ChunkTask,
    Plan,
    Runner,
    Tasks,
    _canonical,
    _is_int,
    cells_of,
    package_version,
    plan,
    replay_command,
)
from iavoid.solvers import METHODS


def compute_chunk(task: ChunkTask) -> Tuple[Any, float, float]:
    """Run one chunk (what a worker runs): its rows as a pandas DataFrame, the wall
    seconds it took and the process's CPU seconds meanwhile (all threads; exact when
    chunks run one at a time, as locally)."""
    pd = require("pandas", "mc")
    started = time.perf_counter()
    cpu = time.process_time()
    runner = task.runner
    if runner is None:
        runner = _simulate.run
    result = runner(
        task.cell.scenario,
        task.cell.method,
        sensing=task.cell.sensing,
        seed=list(task.seeds),
        steps=task.steps,
        record=False,
        **dict(task.options),
    )
    summary = result.summary()
    n = task.stop - task.start
    if len(summary) != n:
        raise RuntimeError(f"runner returned {len(summary)} rows for {n} seeds ({task.cell})")
    metrics = [c for c in summary.columns if c not in _store.LABEL_COLUMNS]
    frame = pd.DataFrame(
        {
            "scenario": pd.Series([task.cell.scenario] * n, dtype=object),
            "method": pd.Series([task.cell.method] * n, dtype=object),
            "sensing": pd.Series([task.cell.sensing] * n, dtype=object),
            "run": np.arange(task.start, task.stop, dtype=np.int64),
            "seed": np.asarray(task.seeds, dtype=np.int64),
        }
    )
    for c in metrics:
        frame[c] = np.asarray(summary[c].to_numpy(), dtype=np.float64)
    frame["config_hash"] = pd.Series([task.config_hash] * n, dtype=object)
    frame["version"] = pd.Series([task.version] * n, dtype=object)
    return frame, time.perf_counter() - started, time.process_time() - cpu


def _progress(total: int, initial: int, quiet: bool) -> Any:
    tqdm = require("tqdm", "mc").tqdm
    return tqdm(
        total=total,
        initial=initial,
        unit="run",
        desc="iavoid mc",
        disable=quiet,
        dynamic_ncols=True,
        smoothing=0.1,
        file=sys.stderr,
    )


def _dask_client(scheduler: Optional[str], dask: Optional[str], workers: int) -> Tuple[Any, Any]:
    distributed = require("dask.distributed", "dask")
    if scheduler is not None:
        return distributed.Client(scheduler), None
    if dask != "local":
        raise ValueError(f"dask must be 'local' (or give scheduler=...), got {dask!r}")
    cluster = distributed.LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
    )
    return distributed.Client(cluster), cluster


#: Chunks in flight on a dask cluster at a time, per worker thread (the rest are
#: submitted as these finish, so the scheduler's memory does not grow with ``runs``).
_IN_FLIGHT_PER_WORKER = 4


def _execute(p: Plan, bar: Any, *, client: Any) -> None:
    pending = p.pending
    if client is None:
        for task in pending:
            _store.write_chunk(p.path(task), _store.chunk_table(compute_chunk(task)))
            bar.update(task.stop - task.start)
        return
    distributed = require("dask.distributed", "dask")
    try:
        threads = sum(client.nthreads().values())
    except Exception:  # noqa: BLE001 - an old or unusual client: a fixed window
        threads = 0
    window = _IN_FLIGHT_PER_WORKER * max(int(threads), 4)
    futures: Dict[Any, ChunkTask] = {}

    def submit(i: int, t: ChunkTask) -> Any:
        key = f"iavoid-mc-{t.config_hash}-{t.start}-{t.stop}-{i}"
        fut = client.submit(compute_chunk, t, pure=False, key=key)
        futures[fut] = t
        return fut

    numbered = enumerate(pending)
    queue = distributed.as_completed([submit(i, t) for i, t in _take(numbered, window)])
    for fut in queue:
        task = futures.pop(fut)
        _store.write_chunk(p.path(task), _store.chunk_table(fut.result()))
        bar.update(task.stop - task.start)
        for i, t in _take(numbered, 1):
            queue.add(submit(i, t))


def _take(it: Iterator[Tuple[int, ChunkTask]], n: int) -> List[Tuple[int, ChunkTask]]:
    out = []
    for item in it:
        out.append(item)
        if len(out) >= n:
            break
    return out


def _write_results(p: Plan) -> Path:
    """Concatenate the chunks, in cell then run order, into ``results.parquet``."""
    return _store.write_results(p.out / _store.RESULTS_FILE, (p.path(t) for t in p.tasks))


def _chunk_listing(p: Plan, cell: Cell) -> Any:
    """The chunk files of a cell: their names, or for a huge plan their count, first and
    last (a name's pattern is :func:`chunk_name`)."""
    tasks = p.tasks
    if not isinstance(tasks, Tasks) or tasks.per_cell <= _MANIFEST_NAMES:
        return [p.path(t).name for t in tasks if t.cell == cell]
    base = p.cells.index(cell) * tasks.per_cell
    return {
        "count": tasks.per_cell,
        "first": p.path(tasks[base]).name,
        "last": p.path(tasks[base + tasks.per_cell - 1]).name,
    }


#: Up to this many chunks per cell the manifest lists every chunk file's name.
_MANIFEST_NAMES = 10_000


def _write_manifest(
    p: Plan,
    *,
    runs: int,
    seed: int,
    chunk_size: int,
    steps: Optional[int],
    options: Mapping[str, Any],
) -> None:
    doc = {
        "schema": SCHEMA_VERSION,
        "version": package_version(),
        "runs": runs,
        "seed": seed,
        "chunk_size": chunk_size,
        "steps": steps,
        "options": _canonical(dict(options)),
        "cells": [
            {
                "scenario": c.scenario,
                "method": c.method,
                "sensing": c.sensing,
                "config_hash": p.hashes[c],
                "chunks": _chunk_listing(p, c),
                "replay": replay_command(c, "<seed column>", steps, options),
            }
            for c in p.cells
        ],
    }
    text = json.dumps(doc, indent=2, sort_keys=False).encode("utf-8")
    _store.atomic_write(p.out / _store.MANIFEST_FILE, lambda f: f.write(text))


def monte_carlo(
    scenarios: Union[str, Sequence[str]],
    methods: Union[str, Sequence[str]] = METHODS,
    sensing: Union[str, Sequence[str]] = ("ideal", "representative"),
    runs: int = 1000,
    out: Union[str, Path] = "results",
    **kwargs: Any,
) -> Path:
    """Run (or resume) every combination of ``scenarios`` x ``methods`` x ``sensing``
    (names, or comma-separated strings; every method of ``iavoid.METHODS`` by default);
    see :func:`run_cells` for the options. Returns the path of ``results.parquet``."""
    p = run_cells(cells_of(scenarios, methods, sensing), runs, out, **kwargs)
    return p.out / _store.RESULTS_FILE


def run_cells(
    cells: Sequence[Cell],
    runs: int,
    out: Union[str, Path],
    *,
    seed: int = 0,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    steps: Optional[int] = None,
    options: Optional[Mapping[str, Any]] = None,
    runner: Optional[Runner] = None,
    scheduler: Optional[str] = None,
    dask: Optional[str] = None,
    client: Any = None,
    workers: int = 2,
    quiet: bool = False,
    chunk_dir: Optional[Union[str, Path]] = None,
) -> Plan:
    """Run (or resume) a Monte-Carlo experiment over ``cells``; returns its :class:`Plan`
    (all chunks done; the table is ``plan.out / RESULTS_FILE``).

    Args:
        cells: the (scenario, method, sensing) combinations.
        runs: runs per cell. seed: the base seed (see :func:`run_seed`).
        out: output directory (``chunks/``, ``manifest.json``, ``results.parquet``).
        chunk_dir: where the chunk files live (default ``out/chunks``); several
            experiments may share one (a chunk is named by its config hash).
        chunk_size: runs per runner call (results do not depend on it).
        steps: cycle limit (default: the scenario's).
        options: extra keyword arguments of the runner (part of the config hash).
        runner: the simulation function (default ``iavoid.run``).
        scheduler: a dask.distributed scheduler address (``tcp://host:port``).
        dask: ``"local"`` to start a ``LocalCluster`` of ``workers`` processes.
        client: an existing ``dask.distributed.Client`` to use instead.
        quiet: no progress bar.
    """
    if scheduler is not None and dask is not None:
        raise ValueError("give either scheduler=... or dask='local', not both")
    if scheduler is not None or dask is not None:
        require("dask.distributed", "dask")
        if dask is not None and dask != "local":
            raise ValueError(f"dask must be 'local', got {dask!r}")
    if not _is_int(workers) or workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    require("pyarrow", "mc")
    require("pandas", "mc")
    require("tqdm", "mc")
    p = plan(
        cells,
        runs,
        out,
        seed=seed,
        chunk_size=chunk_size,
        steps=steps,
        options=options,
        runner=runner,
        chunk_dir=chunk_dir,
    )
    # A cluster is reached (or started) before anything is written, so an unreachable
    # scheduler leaves no output folder behind.
    own_client, cluster = None, None
    if client is None and (scheduler is not None or dask is not None) and p.pending_runs():
        own_client, cluster = _dask_client(scheduler, dask, workers)
    try:
        p.chunk_dir.mkdir(parents=True, exist_ok=True)
        p.out.mkdir(parents=True, exist_ok=True)
        _store.remove_stale_temporaries(p.out)
        _store.remove_stale_temporaries(p.chunk_dir)
        _write_manifest(
            p, runs=runs, seed=seed, chunk_size=chunk_size, steps=steps, options=options or {}
        )
        bar = _progress(p.runs(done=True) + p.pending_runs(), p.runs(done=True), quiet)
        try:
            _execute(p, bar, client=client if client is not None else own_client)
        finally:
            bar.close()
    finally:
        if own_client is not None:
            own_client.close()
        if cluster is not None:
            cluster.close()
    p.complete = True
    _write_results(p)
    return p
