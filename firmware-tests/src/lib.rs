//! The emitted firmware of the example and test programs, compiled as modules of this crate
//! (each `program` module under `#[deny(warnings)]`), with a `Hal` over the runtime's
//! `RobotPort` for the differential tests against the interpreter.
//!
//! Owns nothing of the compiler: it only includes what `build.rs` emitted.

#[path = "../fixtures.rs"]
pub mod fixtures;

/// A deterministic stream of board answers and a hash of what the program does (for the
/// qemu comparison, `tests/qemu_equivalence.rs`).
#[path = "../qemu/det.rs"]
pub mod det;

include!(concat!(env!("OUT_DIR"), "/programs.rs"));

/// Where `build.rs` wrote the stand-alone crate of a program.
pub fn crate_dir(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("OUT_DIR"))
        .join("crates")
        .join(name)
}

/// Where `build.rs` wrote the link test's `Hal` of a program (`adapter::probe_board`).
pub fn probe_board_file(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("OUT_DIR"))
        .join(name)
        .join("board.rs")
}

/// Where two traces first differ (the interpreter's first), or `None` when they are equal
/// event for event: the comparison every differential test makes.
pub fn first_difference(
    interp: &[mindart_runtime::trace::TraceEvent],
    firmware: &[mindart_runtime::trace::TraceEvent],
) -> Option<String> {
    let i = interp
        .iter()
        .zip(firmware)
        .position(|(x, y)| x != y)
        .unwrap_or(interp.len().min(firmware.len()));
    (i < interp.len().max(firmware.len())).then(|| {
        format!(
            "event {i} of {}/{}:\n  interp:   {:?}\n  firmware: {:?}",
            interp.len(),
            firmware.len(),
            interp.get(i).map(|e| e.to_json_line()),
            firmware.get(i).map(|e| e.to_json_line())
        )
    })
}
