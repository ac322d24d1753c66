"""Monte-Carlo harness: :func:`monte_carlo` and :func:`run_cells` (``iavoid mc``).

Runs every (scenario, method, sensing) *cell* for ``runs`` Monte-Carlo runs and
writes one Parquet row per run: the labels, the run's seed, every metric of the
simulation layer, the cell's config hash and the package version.

How it stays fast, reproducible and resumable:

- **Batched.** A chunk of runs is one call of the runner (``iavoid.run`` with one
  seed per run): the runs are the B axis of every solver call, so a 1000-run cell
  is a handful of native calls per step, not 1000 Python loops.
- **Seeds.** Run ``r`` of a cell gets the seed :func:`run_seed` ``(seed, scenario,
  method, sensing, r)``: a 63-bit integer from a ``numpy.random.SeedSequence`` over
  a stable (BLAKE2b, not Python's salted ``hash``) digest of the labels. It is
  recorded in the row, and ``iavoid run <scenario> --method <m> --sensing <s>
  --seed <that seed>`` replays that run alone (``iavoid.run(..., seed=[s])`` draws
  run 0 from the same stream as any batch containing ``s``).
- **Chunks.** Each chunk ``[start, stop)`` of a cell is a Parquet file under
  ``<out>/chunks/`` whose name carries the cell's config hash; it is written to a
  temporary file in the same directory, fsynced, then renamed over its final name
  (``os.replace``), so a reader sees either no file or the whole file. Re-running
  skips every chunk whose file holds that chunk by content (its run indices, seeds,
  config hash and columns as written; any other file is recomputed), so a killed
  run resumes where it was and the final table equals an uninterrupted run's.
  Temporary files are named by host and process, so runs sharing a chunk folder
  never remove each other's; files get the usual ``0o666`` less the umask.
- **Config hash.** Everything that changes a run's numbers goes into the cell's
  hash (the scenario's full definition, method, sensing, base seed, cycle limit,
  solver and runner options, package version, row schema); the run count and the
  chunk size do not (a run's numbers do not depend on its chunk). Chunks of another
  config are never read, so changed settings never mix with old results.
- **Timing columns.** ``solver_ms_*`` are wall-clock measurements: they differ
  between any two executions. Every other column is a pure function of the config
  and the run's seed (bit for bit); :data:`TIMING_COLUMNS` lists the exceptions.
- **Memory.** The plan makes each chunk's seeds when the chunk is run, chunks are
  streamed to disk, trajectories are not recorded, and the final table is written
  chunk by chunk, so memory does not grow with ``runs``.
- **Distributed.** With ``scheduler="tcp://host:port"`` (or ``dask="local"`` for a
  ``LocalCluster``) the chunks are computed by dask.distributed workers and written
  by this process, with the same results (``pip install 'iavoid[dask]'``).

Needs the ``mc`` extra (``pip install 'iavoid[mc]'``: pyarrow, tqdm, pandas).

The package in three parts, each importing only the ones before it:

- :mod:`iavoid.montecarlo.chunk_store`: the files on disk (atomic writes, the chunk
  file format and its check, the result table);
- :mod:`iavoid.montecarlo.planning`: cells, seeds, config hashes, chunk names and the
  :class:`Plan` of an experiment (what is done, what is pending);
- :mod:`iavoid.montecarlo.runner`: computing the pending chunks, here or on dask.

Every public name of the three is importable from ``iavoid.montecarlo``.
"""

from __future__ import annotations

from iavoid._extras import MissingExtraError, require
from iavoid.montecarlo.chunk_store import (
    COLUMNS_KEY,
    CPU_SECONDS_KEY,
    LABEL_COLUMNS,
    MANIFEST_FILE,
    RESULTS_FILE,
    SECONDS_KEY,
    TIMING_COLUMNS,
    TRAILER_COLUMNS,
    atomic_write,
    chunk_ok,
    chunk_seconds,
    chunk_table,
    deterministic,
    load,
    remove_stale_temporaries,
    write_chunk,
    write_results,
)
from iavoid.montecarlo.planning import (
    DEFAULT_CHUNK_SIZE,
    SCHEMA_VERSION,
    Cell,
    ChunkTask,
    Plan,
    Runner,
    Tasks,
    cells_of,
    chunk_name,
    chunk_ranges,
    config_hash,
    package_version,
    plan,
    replay_command,
    run_seed,
    run_seeds,
    scenario_fingerprint,
)
from iavoid.montecarlo.runner import compute_chunk, monte_carlo, run_cells

__all__ = [
    "COLUMNS_KEY",
    "CPU_SECONDS_KEY",
    "DEFAULT_CHUNK_SIZE",
    "LABEL_COLUMNS",
    "MANIFEST_FILE",
    "RESULTS_FILE",
    "SCHEMA_VERSION",
    "SECONDS_KEY",
    "TIMING_COLUMNS",
    "TRAILER_COLUMNS",
    "Cell",
    "ChunkTask",
    "MissingExtraError",
    "Plan",
    "Runner",
    "Tasks",
    "atomic_write",
    "cells_of",
    "chunk_name",
    "chunk_ok",
    "chunk_ranges",
    "chunk_seconds",
    "chunk_table",
    "compute_chunk",
    "config_hash",
    "deterministic",
    "load",
    "monte_carlo",
    "package_version",
    "plan",
    "remove_stale_temporaries",
    "replay_command",
    "require",
    "run_cells",
    "run_seed",
    "run_seeds",
    "scenario_fingerprint",
    "write_chunk",
    "write_results",
]
