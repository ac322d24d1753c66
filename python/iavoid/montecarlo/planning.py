"""Monte-Carlo planning: what an experiment runs and how each run is named.

A *cell* is one (scenario, method, sensing) combination; its runs are cut into chunks
of consecutive runs (:func:`chunk_ranges`), each one runner call. Run ``r`` of a cell
gets the seed :func:`run_seed`; everything that changes a cell's numbers goes into its
:func:`config_hash`, which names its chunk files (:func:`chunk_name`). :func:`plan`
validates an experiment before any work and finds the chunks already in the store
(:mod:`iavoid.montecarlo.chunk_store`); :mod:`iavoid.montecarlo.runner` computes the rest.
"""

from __future__ import annotations

import dataclasses
import hashlib
import inspect
import json
import math
import os
import re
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
from iavoid.montecarlo import chunk_store as _store

#: Bump when the row layout or the seed derivation changes: old chunks then never mix in.
SCHEMA_VERSION = 1

#: Runs per chunk (one runner call) unless told otherwise.
DEFAULT_CHUNK_SIZE = 500

#: ``runner(scenario, method, sensing=..., seed=[one seed per run], steps=..., record=False,
#: **options)`` returning an object whose ``summary()`` is a pandas DataFrame with one row
#: per seed, in order (``iavoid.run`` is the default).
Runner = Callable[..., Any]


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


def package_version() -> str:
    """The version of iavoid that computes the runs (part of every config hash)."""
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
        out: Dict[Cell, float] = {c: 0.0 for c in self.cells}
        for task in self.tasks:
            out[task.cell] += _store.chunk_seconds(self.path(task), cpu)
        return out


def _as_list(value: Union[str, Sequence[str]], keep_files: bool = False) -> List[str]:
    """Names from a name, a comma-separated string or a sequence of them; with
    ``keep_files`` an item naming an existing file is one name, as written (a path may
    hold commas or spaces, as ``iavoid run`` accepts)."""
    items = [value] if isinstance(value, str) else list(value)
    out: List[str] = []
    for item in items:
        if keep_files and (isinstance(item, Path) or Path(str(item)).is_file()):
            out.append(str(item))
            continue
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
        for s in _as_list(scenarios, keep_files=True)
        for m in _as_list(methods)
        for g in _as_list(sensing)
    ]


def _check_cells(cells: Sequence[Cell], steps: Optional[int], options: Mapping[str, Any]) -> None:
    """Unknown methods, scenarios or sensing conditions, unknown or invalid options and
    solver parameters fail here, before any work is done: each cell's arguments go
    through :func:`iavoid.simulate.check_run`, which checks what ``iavoid.run`` would
    and simulates nothing."""
    accepted = set(inspect.signature(_simulate.run).parameters)
    fixed = {"scenario", "method", "sensing", "seed", "runs", "steps", "record"}
    for key in options:
        if key not in accepted or key in fixed:
            known = ", ".join(sorted(accepted - fixed))
            raise ValueError(f"options: unknown option {key!r} (known: {known})")
    for cell in cells:
        _simulate.check_run(
            cell.scenario, cell.method, cell.sensing, steps=steps, record=False, **options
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
    version = package_version()
    fingerprints = {c.scenario: scenario_fingerprint(c.scenario) for c in cells}
    if runner is None:
        _check_cells(cells, steps, opts)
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
            if i is None or i in p.done:
                continue
            t = tasks[i]
            if _store.chunk_ok(Path(entry.path), t.start, t.stop, t.seeds, t.config_hash):
                p.done.add(i)
    return p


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
    >>> replay_command(Cell("ten_agent", "ia", "ideal"), 3, None, {"params": "thesis"})
    'iavoid run ten_agent --method ia --sensing ideal --seed 3 --preset thesis'
    """
    cmd = (
        f"iavoid run {cell.scenario} --method {cell.method} --sensing {cell.sensing} --seed {seed}"
    )
    if steps is not None:
        cmd += f" --steps {steps}"
    rest = []
    for key, value in options.items():
        if key == "params" and isinstance(value, str):
            cmd += f" --preset {value}"
        elif key == "params":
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
