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

/// Rule F-3: a `Task` keeps its `for` command's arguments as 32-bit words and a kind each
/// (`Kept`), which give back the same trace values; the forager's actuators take scalars only,
/// so one word each.
#[test]
fn f3_kept_for_arguments_round_trip() {
    use firmware_tests::ex_forager::program::{Args, Kept, Value, ARG_WORDS};
    assert_eq!(ARG_WORDS, 1);
    for pair in [
        [Value::Num(-0.6), Value::Num(f32::NAN)],
        [Value::Int(-7), Value::Bool(true)],
        [Value::Bool(false), Value::Color(3)],
        [Value::None, Value::Unit],
    ] {
        let args = Args::of(&pair);
        let back = Kept::of(&args).args();
        assert_eq!(back.len, 2);
        for (a, b) in args.as_slice().iter().zip(back.as_slice()) {
            match (a, b) {
                (Value::Num(x), Value::Num(y)) => assert_eq!(x.to_bits(), y.to_bits()),
                _ => assert_eq!(a, b),
            }
        }
    }
    let one = Args::of(&[Value::Num(1.5)]);
    assert_eq!(Kept::of(&one).args(), one);
    assert!(core::mem::size_of::<Kept>() * 3 <= core::mem::size_of::<Args>());
}
