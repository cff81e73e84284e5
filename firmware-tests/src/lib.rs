//! The emitted firmware of the example and test programs, compiled as modules of this crate
//! (each `program` module under `#[deny(warnings)]`), with a `Hal` over the runtime's
//! `RobotPort` for the differential tests against the interpreter.
//!
//! Owns nothing of the compiler: it only includes what `build.rs` emitted.

#[path = "../fixtures.rs"]
pub mod fixtures;

include!(concat!(env!("OUT_DIR"), "/programs.rs"));

/// Where `build.rs` wrote the stand-alone crate of a program.
pub fn crate_dir(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("OUT_DIR"))
        .join("crates")
        .join(name)
}
