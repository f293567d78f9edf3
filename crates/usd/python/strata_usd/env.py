"""The exceptions the Rust side turns into its own errors, by class name (`src/env.rs`), and
the records every module returns."""

import dataclasses


class StackError(Exception):
    """A layer of the stack that does not open or does not resolve: one line, naming it."""


class BadPrim(Exception):
    """A prim whose data cannot mean what its schema says (a mesh bound to a missing
    skeleton, a joint index past the skeleton's joints): one line, naming the prim."""


def record(cls):
    """A record the Rust side reads by field name (never by position): a frozen dataclass."""
    return dataclasses.dataclass(frozen=True, slots=True)(cls)
