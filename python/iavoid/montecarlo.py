"""Monte-Carlo harness: ``iavoid mc`` and :func:`monte_carlo`.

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
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import importlib
import inspect
import json
import math
import os
import re
import secrets
import socket
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import (
    Any,
    Callable,
    Dict,
    Iterator,
    List,
    Mapping,
    Optional,
    Sequence,
    Set,
    Tuple,
    Union,
    overload,
)

import numpy as np

from iavoid import scenarios as _scenarios
from iavoid import simulate as _simulate
from iavoid._native import __version__ as _VERSION

#: Bump when the row layout or the seed derivation changes: old chunks then never mix in.
SCHEMA_VERSION = 1

#: Label columns, in order, before the metric columns.
LABEL_COLUMNS = ("scenario", "method", "sensing", "run", "seed")

#: Bookkeeping columns after the metric columns.
TRAILER_COLUMNS = ("config_hash", "version")

#: Wall-clock measurements: the only columns that differ between two executions.
TIMING_COLUMNS = ("solver_ms_mean", "solver_ms_min", "solver_ms_max")

#: Runs per chunk (one runner call) unless told otherwise.
DEFAULT_CHUNK_SIZE = 500

#: The result table's file name inside the output directory.
RESULTS_FILE = "results.parquet"

#: The manifest (configs, hashes, chunk files) inside the output directory.
MANIFEST_FILE = "manifest.json"

_TMP_PREFIX = ".tmp-"

#: Temporary files of other hosts (whose processes cannot be asked) older than this are
#: removed at start-up.
_FOREIGN_TMP_SECONDS = 24 * 3600.0

#: ``runner(scenario, method, sensing=..., seed=[one seed per run], steps=..., record=False,
#: **options)`` returning an object whose ``summary()`` is a pandas DataFrame with one row
#: per seed, in order (``iavoid.run`` is the default).
Runner = Callable[..., Any]


class MissingExtraError(ImportError):
    """An optional dependency is missing; the message names the extra to install."""


def require(module: str, extra: str) -> Any:
    """Import ``module`` or raise :class:`MissingExtraError` naming ``pip install 'iavoid[extra]'``.

    >>> require("json", "mc").__name__
    'json'
    >>> require("no_such_module_xyz", "mc")
    Traceback (most recent call last):
    ...
    iavoid.montecarlo.MissingExtraError: no_such_module_xyz is needed here: pip install 'iavoid[mc]'
    """
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingExtraError(f"{module} is needed here: pip install 'iavoid[{extra}]'") from None


def _digest(text: str) -> int:
    """A stable 64-bit integer digest of ``text`` (BLAKE2b; Python's ``hash`` is salted)."""
    return int.from_bytes(hashlib.blake2b(text.encode("utf-8"), digest_size=8).digest(), "little")


def run_seed(seed: int, scenario: str, method: str, sensing: str, run: int) -> int:
    """The seed of run ``run`` of a cell: a 63-bit integer, the same on every machine.

    Derived with ``numpy.random.SeedSequence`` from the base ``seed``, stable digests of
    the three labels and the run index, so different cells and runs get independent
    streams and any run can be replayed alone from its seed.

    >>> run_seed(0, "four_agent", "ia", "representative", 0) == run_seed(
    ...     0, "four_agent", "ia", "representative", 0)
    True
    >>> len({run_seed(0, "four_agent", m, "ideal", r) for m in ("vo", "ia") for r in range(50)})
    100
    >>> 0 <= run_seed(7, "x", "y", "z", 3) < 2**63
    True
    """
    if seed < 0 or run < 0:
        raise ValueError(f"seed and run must be >= 0, got seed={seed}, run={run}")
    entropy = [int(seed), _digest(scenario), _digest(method), _digest(sensing), int(run)]
    state = np.random.SeedSequence(entropy).generate_state(1, dtype=np.uint64)
    return int(state[0] >> np.uint64(1))


def run_seeds(
    seed: int, scenario: str, method: str, sensing: str, start: int, stop: int
) -> List[int]:
    """:func:`run_seed` for runs ``start .. stop - 1``."""
    return [run_seed(seed, scenario, method, sensing, r) for r in range(start, stop)]


def _canonical(value: Any) -> Any:
    """A JSON-able canonical form of configs: dataclasses, arrays, mappings, floats."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _canonical(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, np.ndarray):
        return {"shape": list(value.shape), "data": _canonical(value.tolist())}
    if isinstance(value, Mapping):
        return {str(k): _canonical(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))}
    if isinstance(value, (list, tuple)):
        return [_canonical(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        f = float(value)
        return f.hex() if math.isfinite(f) else repr(f)
    if value is None or isinstance(value, str):
        return value
    return repr(value)


def scenario_fingerprint(scenario: str) -> Any:
    """What identifies a scenario's numbers: its full resolved definition (so an edited TOML
    file or a changed built-in gets a new config hash)."""
    return _canonical(_scenarios.get(scenario))


def _package_version() -> str:
    return str(_VERSION)


@dataclass(frozen=True)
class Cell:
    """One (scenario, method, sensing) combination of an experiment."""

    scenario: str
    method: str
    sensing: str

    @property
    def slug(self) -> str:
        """A file-name-safe label (a scenario given as a path keeps only its stem)."""
        name = Path(self.scenario).stem if self.scenario.endswith(".toml") else self.scenario
        parts = (name, self.method, self.sensing)
        return "__".join(re.sub(r"[^A-Za-z0-9_.-]+", "-", p) for p in parts)


@dataclass(frozen=True)
class ChunkTask:
    """Everything a worker needs to compute one chunk (picklable for dask)."""

    cell: Cell
    start: int
    stop: int
    seeds: Tuple[int, ...]
    steps: Optional[int]
    options: Tuple[Tuple[str, Any], ...]
    config_hash: str
    version: str
    runner: Optional[Runner] = None


def config_hash(
    cell: Cell,
    *,
    seed: int,
    steps: Optional[int],
    options: Mapping[str, Any],
    version: str,
    fingerprint: Any = None,
) -> str:
    """16 hex digits identifying everything that changes a cell's numbers (not the run count
    nor the chunk size).

    >>> c = Cell("four_agent", "ia", "ideal")
    >>> h = config_hash(c, seed=0, steps=None, options={}, version="1", fingerprint="f")
    >>> h == config_hash(c, seed=0, steps=None, options={}, version="1", fingerprint="f")
    True
    >>> h != config_hash(c, seed=1, steps=None, options={}, version="1", fingerprint="f")
    True
    """
    doc = {
        "schema": SCHEMA_VERSION,
        "scenario": cell.scenario,
        "method": cell.method,
        "sensing": cell.sensing,
        "seed": int(seed),
        "steps": steps,
        "options": _canonical(dict(options)),
        "version": version,
        "fingerprint": fingerprint,
    }
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"))
    return hashlib.blake2b(text.encode("utf-8"), digest_size=8).hexdigest()


def chunk_name(cell: Cell, digest: str, start: int, stop: int) -> str:
    """The chunk file name: labels, config hash and run range.

    >>> chunk_name(Cell("four_agent", "ia", "ideal"), "0123456789abcdef", 0, 50)
    'four_agent__ia__ideal__0123456789abcdef__r0000000-0000050.parquet'
    """
    return f"{cell.slug}__{digest}__r{start:07d}-{stop:07d}.parquet"


def chunk_ranges(runs: int, chunk_size: int) -> List[Tuple[int, int]]:
    """``[start, stop)`` of each chunk.

    >>> chunk_ranges(7, 3)
    [(0, 3), (3, 6), (6, 7)]
    """
    if runs < 1:
        raise ValueError(f"runs must be >= 1, got {runs}")
    if chunk_size < 1:
        raise ValueError(f"chunk_size must be >= 1, got {chunk_size}")
    return [(a, min(a + chunk_size, runs)) for a in range(0, runs, chunk_size)]


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory fds
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


def _host() -> str:
    return re.sub(r"[^A-Za-z0-9.]+", "_", socket.gethostname()) or "host"


def _tmp_prefix() -> str:
    """The name prefix of this process's temporary files: host and pid, so a run sharing
    the folder can tell a live writer's file from a dead one's."""
    return f"{_TMP_PREFIX}{_host()}-p{os.getpid()}-"


_TMP_NAME = re.compile(re.escape(_TMP_PREFIX) + r"(?P<host>.+)-p(?P<pid>[0-9]+)-")


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except (ProcessLookupError, OverflowError, ValueError):
        return False
    except PermissionError:  # another user's live process
        return True
    except OSError:  # pragma: no cover - e.g. a platform without signals
        return True
    return True


def atomic_write(path: Path, write: Callable[[Any], None]) -> None:
    """Write ``path`` atomically: ``write(binary_file)`` into a temporary file in the same
    directory, flush, fsync, ``os.replace`` onto ``path``, fsync the directory. On any
    error the temporary file is removed and ``path`` is untouched. The file's mode is
    ``0o666`` less the umask, as for any file the process creates."""
    path = Path(path)
    while True:
        tmp = path.parent / f"{_tmp_prefix()}{secrets.token_hex(8)}{path.suffix}"
        try:
            fd = os.open(
                tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o666
            )
        except FileExistsError:  # pragma: no cover - a 64-bit token collision
            continue
        break
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    _fsync_dir(path.parent)


def _remove_stale_temporaries(directory: Path) -> None:
    """Remove the temporary files left by killed runs (they are never read). A folder may be
    shared by concurrent runs, so a file named by a live process of this host is left
    alone, and one of another host only once it is old."""
    host = _host()
    now = time.time()
    for p in directory.glob(_TMP_PREFIX + "*"):
        m = _TMP_NAME.match(p.name)
        try:
            if m is not None and m["host"] == host:
                if _pid_alive(int(m["pid"])):
                    continue
            elif m is not None and now - p.stat().st_mtime < _FOREIGN_TMP_SECONDS:
                continue
            p.unlink()
        except OSError:  # pragma: no cover - removed meanwhile, or not ours to remove
            pass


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
    metrics = [c for c in summary.columns if c not in LABEL_COLUMNS]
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


#: Parquet key-value metadata of a chunk file: the seconds its computation took.
SECONDS_KEY = b"iavoid:chunk_seconds"

#: Parquet key-value metadata of a chunk file: the CPU seconds of its computation.
CPU_SECONDS_KEY = b"iavoid:chunk_cpu_seconds"

#: Parquet key-value metadata of a chunk file: its columns' names and types as written.
COLUMNS_KEY = b"iavoid:columns"


def _columns_stamp(schema: Any) -> bytes:
    return json.dumps([[f.name, str(f.type)] for f in schema]).encode()


def _to_table(computed: Tuple[Any, float, float]) -> Any:
    pa = require("pyarrow", "mc")
    frame, seconds, cpu = computed
    table = pa.Table.from_pandas(frame, preserve_index=False)
    meta = dict(table.schema.metadata or {})
    meta[SECONDS_KEY] = repr(float(seconds)).encode()
    meta[CPU_SECONDS_KEY] = repr(float(cpu)).encode()
    meta[COLUMNS_KEY] = _columns_stamp(table.schema)
    return table.replace_schema_metadata(meta)


def _write_table(path: Path, table: Any) -> None:
    pq = require("pyarrow.parquet", "mc")
    atomic_write(path, lambda f: pq.write_table(table, f))


def _chunk_ok(path: Path, task: ChunkTask) -> bool:
    """Whether a chunk file is complete and is the chunk ``task`` by content: its row count,
    its columns as written (labels first, bookkeeping last), its run indices, seeds and
    config hash (atomic writes make a bad one unlikely; a foreign, copied, edited or damaged
    file is recomputed, never trusted)."""
    pq = require("pyarrow.parquet", "mc")
    try:
        meta = pq.read_metadata(path)
        if meta.num_rows != task.stop - task.start:
            return False
        schema = pq.read_schema(path)
        names = schema.names
        if (
            tuple(names[: len(LABEL_COLUMNS)]) != LABEL_COLUMNS
            or tuple(names[-len(TRAILER_COLUMNS) :]) != TRAILER_COLUMNS
            or (schema.metadata or {}).get(COLUMNS_KEY) != _columns_stamp(schema)
        ):
            return False
        t = pq.read_table(path, columns=["run", "seed", "config_hash"])
        return (
            t.column("run").to_pylist() == list(range(task.start, task.stop))
            and t.column("seed").to_pylist() == list(task.seeds)
            and all(c == task.config_hash for c in t.column("config_hash").to_pylist())
        )
    except Exception:  # noqa: BLE001 - any unreadable file is recomputed
        return False


class Tasks(Sequence[ChunkTask]):
    """The chunks of a plan, cell by cell and run range by run range, made on demand (a
    task's seeds are derived when it is looked at), so a plan of any run count takes
    constant memory."""

    def __init__(
        self,
        cells: Sequence[Cell],
        hashes: Mapping[Cell, str],
        runs: int,
        chunk_size: int,
        *,
        seed: int,
        steps: Optional[int],
        options: Tuple[Tuple[str, Any], ...],
        version: str,
        runner: Optional[Runner],
    ) -> None:
        self.cells = list(cells)
        self.hashes = dict(hashes)
        self.runs = runs
        self.chunk_size = chunk_size
        self.per_cell = -(-runs // chunk_size)
        self._seed = seed
        self._steps = steps
        self._options = options
        self._version = version
        self._runner = runner

    def __len__(self) -> int:
        return len(self.cells) * self.per_cell

    @overload
    def __getitem__(self, i: int) -> ChunkTask: ...

    @overload
    def __getitem__(self, i: slice) -> List[ChunkTask]: ...

    def __getitem__(self, i: Union[int, slice]) -> Union[ChunkTask, List[ChunkTask]]:
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        n = len(self)
        k = int(i) + n if i < 0 else int(i)
        if not 0 <= k < n:
            raise IndexError(f"task index {i} out of range for {n} tasks")
        cell = self.cells[k // self.per_cell]
        a = (k % self.per_cell) * self.chunk_size
        b = min(a + self.chunk_size, self.runs)
        seeds = tuple(run_seeds(self._seed, cell.scenario, cell.method, cell.sensing, a, b))
        return ChunkTask(
            cell,
            a,
            b,
            seeds,
            self._steps,
            self._options,
            self.hashes[cell],
            self._version,
            self._runner,
        )

    def index_of(self, name: str) -> Optional[int]:
        """The index of the task whose chunk file is called ``name``, if any."""
        m = _CHUNK_NAME.search(name)
        if m is None:
            return None
        a, b = int(m["start"]), int(m["stop"])
        if a % self.chunk_size or b != min(a + self.chunk_size, self.runs) or a >= self.runs:
            return None
        for c, cell in enumerate(self.cells):
            if self.hashes[cell] == m["hash"] and name == chunk_name(cell, m["hash"], a, b):
                return c * self.per_cell + a // self.chunk_size
        return None


_CHUNK_NAME = re.compile(r"__(?P<hash>[0-9a-f]{16})__r(?P<start>[0-9]+)-(?P<stop>[0-9]+)\.parquet$")


@dataclass
class Plan:
    """The chunks of an experiment and which of them are already on disk."""

    out: Path
    chunk_dir: Path
    cells: List[Cell]
    hashes: Dict[Cell, str]
    tasks: Sequence[ChunkTask]
    done: Set[int]
    """Indices into ``tasks`` of the chunks already on disk (unless ``complete``)."""
    complete: bool = False
    """All chunks are on disk."""

    @property
    def pending(self) -> Iterator[ChunkTask]:
        """Chunks still to compute, in order (made on demand)."""
        if self.complete:
            return iter(())
        return (self.tasks[i] for i in range(len(self.tasks)) if i not in self.done)

    def _size(self, i: int) -> int:
        tasks = self.tasks
        if isinstance(tasks, Tasks):
            a = (i % tasks.per_cell) * tasks.chunk_size
            return min(a + tasks.chunk_size, tasks.runs) - a
        return tasks[i].stop - tasks[i].start

    def runs(self, *, done: bool) -> int:
        """Runs of the chunks done (or, with ``done=False``, still to compute)."""
        tasks = self.tasks
        if isinstance(tasks, Tasks):
            total = len(tasks.cells) * tasks.runs
        else:
            total = sum(t.stop - t.start for t in tasks)
        finished = total if self.complete else sum(self._size(i) for i in self.done)
        return finished if done else total - finished

    def pending_runs(self) -> int:
        """Runs still to compute."""
        return self.runs(done=False)

    def path(self, task: ChunkTask) -> Path:
        """Where a chunk lives."""
        return self.chunk_dir / chunk_name(task.cell, task.config_hash, task.start, task.stop)

    def seconds(self, cpu: bool = False) -> Dict[Cell, float]:
        """Compute seconds (wall, or CPU with ``cpu=True``) of each cell's finished chunks,
        from the chunk files (so chunks computed by earlier, interrupted or other
        executions count too)."""
        pq = require("pyarrow.parquet", "mc")
        key = CPU_SECONDS_KEY if cpu else SECONDS_KEY
        out: Dict[Cell, float] = {c: 0.0 for c in self.cells}
        for task in self.tasks:
            meta = pq.read_schema(self.path(task)).metadata or {}
            out[task.cell] += float(meta.get(key, b"nan"))
        return out


def _as_list(value: Union[str, Sequence[str]]) -> List[str]:
    items = [value] if isinstance(value, str) else list(value)
    out: List[str] = []
    for item in items:
        out.extend(s.strip() for s in str(item).split(",") if s.strip())
    if not out:
        raise ValueError("an empty list")
    return out


def cells_of(
    scenarios: Union[str, Sequence[str]],
    methods: Union[str, Sequence[str]],
    sensing: Union[str, Sequence[str]],
) -> List[Cell]:
    """Every (scenario, method, sensing) combination; each argument a name, a
    comma-separated string or a sequence.

    >>> [c.method + "/" + c.sensing for c in cells_of("four_agent", "vo,ia", ["ideal"])]
    ['vo/ideal', 'ia/ideal']
    """
    return [
        Cell(s, m, g)
        for s in _as_list(scenarios)
        for m in _as_list(methods)
        for g in _as_list(sensing)
    ]


def _check_cells(cells: Sequence[Cell], options: Mapping[str, Any]) -> None:
    """Unknown methods, scenarios or sensing conditions of ``iavoid.run``, unknown or
    invalid options and solver parameters fail here, before any work is done: each cell
    is run once with ``steps=0`` (``iavoid.run`` validates every argument, solver
    parameters through :func:`iavoid.solvers.check_params`, and simulates nothing)."""
    accepted = set(inspect.signature(_simulate.run).parameters)
    fixed = {"scenario", "method", "sensing", "seed", "runs", "steps", "record"}
    for key in options:
        if key not in accepted or key in fixed:
            known = ", ".join(sorted(accepted - fixed))
            raise ValueError(f"options: unknown option {key!r} (known: {known})")
    for cell in cells:
        if cell.method not in _simulate.METHODS:
            known = ", ".join(_simulate.METHODS)
            raise ValueError(f"unknown method {cell.method!r} (known: {known})")
        _scenarios.get(cell.scenario).sensor(cell.sensing)
        _simulate.run(
            cell.scenario, cell.method, cell.sensing, seed=[0], steps=0, record=False, **options
        )


def _is_int(value: Any) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def plan(
    cells: Sequence[Cell],
    runs: int,
    out: Union[str, Path],
    *,
    seed: int = 0,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    steps: Optional[int] = None,
    options: Optional[Mapping[str, Any]] = None,
    runner: Optional[Runner] = None,
    chunk_dir: Optional[Union[str, Path]] = None,
) -> Plan:
    """The chunk plan of an experiment (validates everything before any work is done)."""
    cells = list(dict.fromkeys(cells))  # unique, in order
    if not cells:
        raise ValueError("no cells to run (an empty list)")
    if not _is_int(seed) or not 0 <= seed < 2**63:
        raise ValueError(f"seed must be an integer in [0, 2**63), got {seed!r}")
    if steps is not None and (not _is_int(steps) or steps < 0):
        raise ValueError(f"steps must be an integer >= 0, got {steps!r}")
    for name, value in (("runs", runs), ("chunk_size", chunk_size)):
        if not _is_int(value):
            raise ValueError(f"{name} must be an integer, got {value!r}")
    if runs < 1:
        raise ValueError(f"runs must be >= 1, got {runs}")
    if chunk_size < 1:
        raise ValueError(f"chunk_size must be >= 1, got {chunk_size}")
    opts = dict(options or {})
    version = _package_version()
    fingerprints = {c.scenario: scenario_fingerprint(c.scenario) for c in cells}
    if runner is None:
        _check_cells(cells, opts)
    out_path = Path(out)
    chunks = out_path / "chunks" if chunk_dir is None else Path(chunk_dir)
    hashes: Dict[Cell, str] = {
        cell: config_hash(
            cell,
            seed=int(seed),
            steps=steps,
            options=opts,
            version=version,
            fingerprint=fingerprints[cell.scenario],
        )
        for cell in cells
    }
    tasks = Tasks(
        cells,
        hashes,
        int(runs),
        int(chunk_size),
        seed=int(seed),
        steps=steps,
        options=tuple(sorted(opts.items())),
        version=version,
        runner=runner,
    )
    p = Plan(out_path, chunks, cells, hashes, tasks, set())
    if chunks.is_dir():
        # Only the files present are looked at (the folder may be shared, the plan huge).
        for entry in os.scandir(chunks):
            i = tasks.index_of(entry.name)
            if i is not None and i not in p.done and _chunk_ok(Path(entry.path), tasks[i]):
                p.done.add(i)
    return p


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
            _write_table(p.path(task), _to_table(compute_chunk(task)))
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
        _write_table(p.path(task), _to_table(fut.result()))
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


def _iter_tables(p: Plan) -> Iterator[Any]:
    pq = require("pyarrow.parquet", "mc")
    for task in p.tasks:
        yield pq.read_table(p.path(task)).replace_schema_metadata(None)


def _write_results(p: Plan) -> Path:
    """Concatenate the chunks, in cell then run order, into ``results.parquet`` (streamed,
    atomic)."""
    pq = require("pyarrow.parquet", "mc")
    path = p.out / RESULTS_FILE

    def write(f: Any) -> None:
        writer = None
        first: Optional[Path] = None
        try:
            for task, table in zip(p.tasks, _iter_tables(p)):
                if writer is None:
                    writer = pq.ParquetWriter(f, table.schema)
                    first = p.path(task)
                elif not table.schema.equals(writer.schema):
                    raise ValueError(
                        f"chunk {p.path(task)} has the columns {table.schema.names}, but "
                        f"{first} has {writer.schema.names}: the runner's columns differ "
                        "between cells"
                    )
                writer.write_table(table)
        finally:
            if writer is not None:
                writer.close()

    atomic_write(path, write)
    return path


def replay_command(
    cell: Cell, seed: Union[int, str], steps: Optional[int], options: Mapping[str, Any]
) -> str:
    """The ``iavoid run`` command that replays one run of ``cell`` from its seed.

    Runner options with an ``iavoid run`` flag become that flag; any other is listed
    after a ``#`` (replay it with ``iavoid.run(..., key=value)``).

    >>> replay_command(Cell("four_agent", "ia", "ideal"), 12, 300, {"params": {"share": 0.5}})
    'iavoid run four_agent --method ia --sensing ideal --seed 12 --steps 300 --param share=0.5'
    >>> replay_command(Cell("x", "ia", "ideal"), 1, None, {"turn_rate": 0.5, "ignore_idle": False})
    'iavoid run x --method ia --sensing ideal --seed 1 --turn-rate 0.5 --keep-idle'
    """
    cmd = (
        f"iavoid run {cell.scenario} --method {cell.method} --sensing {cell.sensing} --seed {seed}"
    )
    if steps is not None:
        cmd += f" --steps {steps}"
    rest = []
    for key, value in options.items():
        if key == "params":
            cmd += "".join(f" --param {k}={v}" for k, v in dict(value).items())
        elif key == "turn_rate":
            cmd += f" --turn-rate {value}"
        elif key == "ignore_idle" and value is False:
            cmd += " --keep-idle"
        elif key == "perturb" and value is False:
            cmd += " --no-perturb"
        elif (key, value) not in (("ignore_idle", True), ("perturb", True)):
            rest.append(f"{key}={value!r}")
    if rest:
        cmd += "  # and iavoid.run(..., " + ", ".join(rest) + ")"
    return cmd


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
        "version": _package_version(),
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
    atomic_write(p.out / MANIFEST_FILE, lambda f: f.write(text))


def monte_carlo(
    scenarios: Union[str, Sequence[str]],
    methods: Union[str, Sequence[str]] = ("vo", "rvo", "hrvo", "orca", "vs", "ia"),
    sensing: Union[str, Sequence[str]] = ("ideal", "representative"),
    runs: int = 1000,
    out: Union[str, Path] = "results",
    **kwargs: Any,
) -> Path:
    """Run (or resume) every combination of ``scenarios`` x ``methods`` x ``sensing``
    (names, or comma-separated strings); see :func:`run_cells` for the options.
    Returns the path of ``results.parquet``."""
    return run_cells(cells_of(scenarios, methods, sensing), runs, out, **kwargs).out / RESULTS_FILE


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
        _remove_stale_temporaries(p.out)
        _remove_stale_temporaries(p.chunk_dir)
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


def load(out: Union[str, Path]) -> Any:
    """The result table of an output directory as a pandas DataFrame."""
    pq = require("pyarrow.parquet", "mc")
    return pq.read_table(Path(out) / RESULTS_FILE).to_pandas()


def deterministic(frame: Any) -> Any:
    """``frame`` without the wall-clock :data:`TIMING_COLUMNS` (what must be identical
    between executions)."""
    return frame.drop(columns=[c for c in TIMING_COLUMNS if c in frame.columns])


# --- command line -----------------------------------------------------------------------


def _parse_value(text: str) -> Any:
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def parse_params(items: Sequence[str]) -> Dict[str, Any]:
    """``["share=0.5", "selection=mid"]`` → ``{"share": 0.5, "selection": "mid"}``.

    >>> parse_params(["share=0.5", "selection=mid", "horizon=8"])
    {'share': 0.5, 'selection': 'mid', 'horizon': 8}
    """
    out: Dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--param expects key=value, got {item!r}")
        out[key.strip()] = _parse_value(value.strip())
    return out


def add_execution_arguments(parser: argparse.ArgumentParser) -> None:
    """The options shared by ``iavoid mc`` and ``iavoid reproduce``."""
    parser.add_argument("--runs", type=int, default=1000, help="runs per cell (default 1000)")
    parser.add_argument("--seed", type=int, default=0, help="base seed (default 0)")
    parser.add_argument(
        "--chunk-size",
        type=int,
        default=DEFAULT_CHUNK_SIZE,
        help=f"runs per batched call and per chunk file (default {DEFAULT_CHUNK_SIZE})",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument(
        "--scheduler", metavar="ADDRESS", help="dask.distributed scheduler, e.g. tcp://host:8786"
    )
    parser.add_argument("--dask", choices=["local"], help="run the chunks on a local dask cluster")
    parser.add_argument(
        "--workers", type=int, default=2, help="workers of --dask local (default 2)"
    )


def add_cli(sub: Any) -> None:
    """Register ``iavoid mc`` on an ``argparse`` subparsers object."""
    p = sub.add_parser(
        "mc",
        help="Monte-Carlo runs of scenarios x methods x sensing to Parquet",
        description="Monte-Carlo runs of every (scenario, method, sensing) combination, "
        "batched, resumable, one Parquet row per run.",
    )
    p.add_argument("scenarios", nargs="+", help="scenario names or TOML files")
    p.add_argument("--methods", default="vo,rvo,hrvo,orca,vs,ia", help="comma-separated")
    p.add_argument("--sensing", default="ideal,representative", help="comma-separated")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--steps", type=int, default=None, help="cycle limit (default: scenario's)")
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="solver parameter (repeatable)",
    )
    p.add_argument(
        "--option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="keyword of iavoid.run, e.g. turn_rate=0.5, ignore_idle=false, "
        "stop_when_stuck=true (repeatable)",
    )
    add_execution_arguments(p)
    p.set_defaults(func=_cli_mc)


def _cli_mc(args: argparse.Namespace) -> int:
    options: Dict[str, Any] = parse_params(args.option)
    if "params" in options:
        raise ValueError("--option params=...: give solver parameters with --param")
    params = parse_params(args.param)
    if params:
        options["params"] = params
    started = time.perf_counter()
    path = monte_carlo(
        args.scenarios,
        args.methods,
        args.sensing,
        args.runs,
        args.out,
        seed=args.seed,
        chunk_size=args.chunk_size,
        steps=args.steps,
        options=options,
        scheduler=args.scheduler,
        dask=args.dask,
        workers=args.workers,
        quiet=args.quiet,
    )
    frame = load(args.out)
    cols = [
        c for c in ("collisions", "waypoints", "min_separation", "solver_ms_mean") if c in frame
    ]
    means = frame.groupby(["scenario", "method", "sensing"], sort=False)[cols].mean()
    print(means.to_string(float_format=lambda x: f"{x:.4f}"))
    print(f"{len(frame)} runs -> {path} ({time.perf_counter() - started:.1f} s)")
    return 0
