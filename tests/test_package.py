"""The package imports and exposes its error types."""

import iavoid


def test_version_is_cargo_version() -> None:
    parts = iavoid.__version__.split(".")
    assert len(parts) == 3 and all(p.isdigit() for p in parts)


def test_error_types_are_value_and_runtime_errors() -> None:
    assert issubclass(iavoid.InvalidArgumentError, ValueError)
    assert issubclass(iavoid.InternalError, RuntimeError)
