"""Type stubs for the Rust extension `iavoid._native`."""

__version__: str

class InvalidArgumentError(ValueError):
    """An argument failed validation; `.argument` names it, `.index` is the first bad element."""

    argument: str
    index: list[int] | None

class InternalError(RuntimeError):
    """A bug inside iavoid (a caught panic)."""
