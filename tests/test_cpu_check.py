"""The pre-import CPU check (iavoid._cpu): a clear ImportError, not SIGILL."""

from __future__ import annotations

from pathlib import Path

import pytest

from iavoid import _cpu


def _cpuinfo(tmp_path: Path, flags: str) -> str:
    p = tmp_path / "cpuinfo"
    p.write_text(f"processor\t: 0\nflags\t\t: {flags}\n\nprocessor\t: 1\nflags\t\t: {flags}\n")
    return str(p)


def test_missing_features_reads_the_flags_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(_cpu.platform, "machine", lambda: "x86_64")
    assert _cpu.missing_features(_cpuinfo(tmp_path, "fpu sse2 avx fma avx2")) == frozenset()
    assert _cpu.missing_features(_cpuinfo(tmp_path, "fpu sse2 avx")) == {"fma"}
    assert _cpu.missing_features(_cpuinfo(tmp_path, "fpu sse2")) == {"fma", "avx"}
    # Other architectures and unreadable files: no claim, the import proceeds.
    monkeypatch.setattr(_cpu.platform, "machine", lambda: "aarch64")
    assert _cpu.missing_features(_cpuinfo(tmp_path, "fp asimd")) == frozenset()
    monkeypatch.setattr(_cpu.platform, "machine", lambda: "x86_64")
    assert _cpu.missing_features(str(tmp_path / "absent")) == frozenset()


def test_check_raises_a_clear_import_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(_cpu, "missing_features", lambda: frozenset({"fma"}))
    monkeypatch.delenv("IAVOID_PORTABLE_BUILD", raising=False)
    with pytest.raises(ImportError, match="lacks fma.*target-feature=-fma"):
        _cpu.check()
    monkeypatch.setenv("IAVOID_PORTABLE_BUILD", "1")
    _cpu.check()  # a portable build may load


def test_this_machine_passes() -> None:
    _cpu.check()
