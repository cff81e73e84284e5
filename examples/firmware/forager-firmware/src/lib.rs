//! Firmware for MBL program `Forager`, emitted by mindartc. No heap, no unsafe, no dependencies.
//! Static RAM: 424 bytes (`STATE_BYTES`).
#![no_std]
#![forbid(unsafe_code)]

pub mod mathf;
pub mod sem;
mod program;
/// A mock board for host tests (rule F-8): the crate's own tests and feature `mock`.
#[cfg(any(test, feature = "mock"))]
pub mod mock;

pub use program::*;
