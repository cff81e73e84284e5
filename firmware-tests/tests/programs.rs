//! The set of emitted programs is what `build.rs` was meant to emit: every example that checks
//! clean, the hand-built fixtures and the generated programs (rule F-1).

use firmware_tests::fixtures;
use std::path::Path;

#[test]
fn f1_every_clean_example_and_generated_program_is_emitted() {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let clean: Vec<String> = fixtures::all_programs(&examples)
        .into_iter()
        .filter(|(_, o)| fixtures::load(o).is_some())
        .map(|(n, _)| n)
        .collect();
    let emitted: Vec<String> = firmware_tests::PROGRAMS
        .iter()
        .map(|(n, _)| n.to_string())
        .collect();
    assert_eq!(clean, emitted);
    assert!(
        emitted.iter().any(|n| n == "ex_forager"),
        "the forager checks clean and is emitted: {emitted:?}"
    );
    assert!(
        emitted.iter().filter(|n| n.starts_with("gen_")).count() >= 4,
        "{emitted:?}"
    );
    // The expression programs check clean (a generator change that breaks them would
    // otherwise drop them silently from the value tests).
    assert_eq!(
        emitted.iter().filter(|n| n.starts_with("exprs_")).count(),
        fixtures::exprgen::EXPR_PROGRAMS.len(),
        "{emitted:?}"
    );
}

/// Rule F-3: the forager's firmware state is at most 1 KiB.
#[test]
fn f3_forager_state_fits_in_one_kib() {
    let bytes = firmware_tests::PROGRAMS
        .iter()
        .find(|(n, _)| *n == "ex_forager")
        .map(|(_, b)| *b);
    assert!(matches!(bytes, Some(b) if b <= 1024), "{bytes:?}");
}

/// Rule F-3: a `Task` keeps its `for` command as a typed `Command` (one variant per actuator,
/// its arguments in their declared types) at no more than the size of its largest variant:
/// the forager's `drive(left, right)` is two `f32`s and a tag, and `Option<Command>` costs
/// nothing more (the tag's niche).
#[test]
fn f3_a_kept_for_command_is_typed_and_small() {
    use firmware_tests::ex_forager::program::{Actuator, Command, Device, Op, Slot, State};
    assert_eq!(core::mem::size_of::<Command>(), 12);
    assert_eq!(core::mem::size_of::<Option<Command>>(), 12);
    for one_byte in [
        core::mem::size_of::<Option<Device>>(),
        core::mem::size_of::<Option<Op>>(),
        core::mem::size_of::<Option<Slot>>(),
        core::mem::size_of::<Option<State>>(),
    ] {
        assert_eq!(one_byte, 1);
    }
    let c = Command::Drive {
        left: -0.6,
        right: f32::NAN,
    };
    assert_eq!(c.actuator(), Actuator::Drive);
    assert_eq!(Actuator::Drive.name(), "drive");
    assert_eq!(Actuator::ALL[Actuator::Gripper.index()], Actuator::Gripper);
    assert_eq!(State::ALL.len(), 3);
}
