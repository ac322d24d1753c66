"""The chunk store: the files of a Monte-Carlo experiment on disk.

A chunk file is a Parquet table of consecutive runs of one cell (:data:`LABEL_COLUMNS`
first, the metrics, :data:`TRAILER_COLUMNS` last) with its compute seconds in the
metadata. Every file is written atomically (:func:`atomic_write`: a temporary file
named by host and process, fsynced, renamed over its final name), so a reader sees
either no file or the whole file, and a chunk is trusted only if its content is the
chunk asked for (:func:`chunk_ok`). The result table concatenates the chunks
(:func:`write_results`); :func:`load` reads it. Names and validation of *which* chunks
an experiment needs are :mod:`iavoid.montecarlo.planning`'s.
"""

from __future__ import annotations

import json
import os
import re
import secrets
import socket
import time
from pathlib import Path
from typing import Any, Callable, Iterable, Optional, Sequence, Tuple, Union

from iavoid._extras import require

#: Label columns, in order, before the metric columns.
LABEL_COLUMNS = ("scenario", "method", "sensing", "run", "seed")

#: Bookkeeping columns after the metric columns.
TRAILER_COLUMNS = ("config_hash", "version")

#: Wall-clock measurements: the only columns that differ between two executions.
TIMING_COLUMNS = ("solver_ms_mean", "solver_ms_min", "solver_ms_max")

#: The result table's file name inside the output directory.
RESULTS_FILE = "results.parquet"

#: The manifest (configs, hashes, chunk files) inside the output directory.
MANIFEST_FILE = "manifest.json"

_TMP_PREFIX = ".tmp-"

#: Temporary files of other hosts (whose processes cannot be asked) older than this are
#: removed at start-up.
_FOREIGN_TMP_SECONDS = 24 * 3600.0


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


def remove_stale_temporaries(directory: Path) -> None:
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


#: Parquet key-value metadata of a chunk file: the seconds its computation took.
SECONDS_KEY = b"iavoid:chunk_seconds"

#: Parquet key-value metadata of a chunk file: the CPU seconds of its computation.
CPU_SECONDS_KEY = b"iavoid:chunk_cpu_seconds"

#: Parquet key-value metadata of a chunk file: its columns' names and types as written.
COLUMNS_KEY = b"iavoid:columns"


def _columns_stamp(schema: Any) -> bytes:
    return json.dumps([[f.name, str(f.type)] for f in schema]).encode()


def chunk_table(computed: Tuple[Any, float, float]) -> Any:
    """A computed chunk (rows, wall and CPU seconds) as an Arrow table with its metadata."""
    pa = require("pyarrow", "mc")
    frame, seconds, cpu = computed
    table = pa.Table.from_pandas(frame, preserve_index=False)
    meta = dict(table.schema.metadata or {})
    meta[SECONDS_KEY] = repr(float(seconds)).encode()
    meta[CPU_SECONDS_KEY] = repr(float(cpu)).encode()
    meta[COLUMNS_KEY] = _columns_stamp(table.schema)
    return table.replace_schema_metadata(meta)


def write_chunk(path: Path, table: Any) -> None:
    """Write a :func:`chunk_table` to ``path`` atomically."""
    pq = require("pyarrow.parquet", "mc")
    atomic_write(path, lambda f: pq.write_table(table, f))


def chunk_ok(path: Path, start: int, stop: int, seeds: Sequence[int], config_hash: str) -> bool:
    """Whether a chunk file is complete and holds runs ``start .. stop - 1`` with these
    ``seeds`` and ``config_hash``, by content: its row count,
    its columns as written (labels first, bookkeeping last), its run indices, seeds and
    config hash (atomic writes make a bad one unlikely; a foreign, copied, edited or damaged
    file is recomputed, never trusted)."""
    pq = require("pyarrow.parquet", "mc")
    try:
        meta = pq.read_metadata(path)
        if meta.num_rows != stop - start:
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
            t.column("run").to_pylist() == list(range(start, stop))
            and t.column("seed").to_pylist() == list(seeds)
            and all(c == config_hash for c in t.column("config_hash").to_pylist())
        )
    except Exception:  # noqa: BLE001 - any unreadable file is recomputed
        return False


def chunk_seconds(path: Path, cpu: bool = False) -> float:
    """The compute seconds (wall, or CPU with ``cpu=True``) recorded in a chunk file."""
    pq = require("pyarrow.parquet", "mc")
    meta = pq.read_schema(path).metadata or {}
    return float(meta.get(CPU_SECONDS_KEY if cpu else SECONDS_KEY, b"nan"))


def write_results(path: Path, chunks: Iterable[Path]) -> Path:
    """Concatenate the chunk files ``chunks``, in order, into the result table ``path``
    (streamed, atomic); every chunk must have the first one's columns."""
    pq = require("pyarrow.parquet", "mc")

    def write(f: Any) -> None:
        writer = None
        first: Optional[Path] = None
        try:
            for chunk in chunks:
                table = pq.read_table(chunk).replace_schema_metadata(None)
                if writer is None:
                    writer = pq.ParquetWriter(f, table.schema)
                    first = chunk
                elif not table.schema.equals(writer.schema):
                    raise ValueError(
                        f"chunk {chunk} has the columns {table.schema.names}, but "
                        f"{first} has {writer.schema.names}: the runner's columns differ "
                        "between cells"
                    )
                writer.write_table(table)
        finally:
            if writer is not None:
                writer.close()

    atomic_write(path, write)
    return path


def load(out: Union[str, Path]) -> Any:
    """The result table of an output directory as a pandas DataFrame."""
    pq = require("pyarrow.parquet", "mc")
    return pq.read_table(Path(out) / RESULTS_FILE).to_pandas()


def deterministic(frame: Any) -> Any:
    """``frame`` without the wall-clock :data:`TIMING_COLUMNS` (what must be identical
    between executions)."""
    return frame.drop(columns=[c for c in TIMING_COLUMNS if c in frame.columns])
