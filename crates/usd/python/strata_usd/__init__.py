"""usd-core side of strata-usd: authoring and reading layers for the Rust crate.

Rust calls these functions through pyo3 (every one of them is listed in the crate's
`src/bridge.rs`) and passes geometry as numpy arrays, so that every array crosses the
language boundary in one copy, never element by element. Readers return records (frozen
dataclasses) that Rust reads by field name. Nothing here decides what a scene contains; it
only turns plain data into USD and back.

One module per module of the Rust crate: `env` (the errors Rust maps by name), `write`,
`read`, `inspect` (checking the stack, validation, cat), `image`, `diff`, `why`. The package
imports none of them itself: the Rust side loads them in that order from its embedded
copies, and a Python test imports what it needs from this folder.
"""
