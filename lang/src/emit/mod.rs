//! Firmware emitter: IR + analysis in, a `#![no_std]` Rust crate out. Reads only
//! [`crate::ir`] and [`crate::analysis`] data.
