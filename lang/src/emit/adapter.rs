//! Test support: source text of a `Hal` implementation backed by a `mindart_runtime`
//! `RobotPort`, and of the map from the emitted crate's `Event` to the interpreter's, for the
//! differential tests (`firmware-tests`). Emitted beside a program module as its sibling.
//!
//! Knows the runtime's port and trace vocabulary by name only (as text); it does not link the
//! runtime.
