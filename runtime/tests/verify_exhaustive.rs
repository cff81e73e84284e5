//! Bounded-exhaustive soundness of `check` against `verify` (rule V-11 of docs/spec.md) over
//! every program of the shape grammar in `verify_support`. `v11_every_program_is_sound` asserts
//! soundness; the ignored summary prints the imprecision and the tightness of B(H):
//! `cargo test --release -p mindart-runtime --test verify_exhaustive -- --ignored --nocapture`.

mod verify_support;

use verify_support::{compare, three_behaviors, two_behaviors, Summary};

const HORIZON_MS: u32 = 2000;

#[test]
#[ignore = "slow; prints the findings for the analysis fixes"]
fn exhaustive_summary() {
    let mut sum = Summary::default();
    for shape in two_behaviors().into_iter().chain(three_behaviors()) {
        let src = shape.source();
        let r = compare(&src, HORIZON_MS);
        sum.add(src, r);
    }
    println!("{}", sum.render());
}

/// Every program of both grammars (2,200 with two behaviors, 1,100 with three; each protocol):
/// B(H) and B_start(H) are at least verify's exact worst case with no allowance (bounds are
/// whole ticks, H-time, D-20), every hazard verify shows is one check reports, and no
/// counterexample is spurious. What check reports and verify does not confirm within the
/// horizon is imprecision, counted by the ignored summary above (docs/benchmarks.md).
#[test]
fn v11_every_program_is_sound() {
    let mut sum = Summary::default();
    for shape in two_behaviors().into_iter().chain(three_behaviors()) {
        let src = shape.source();
        let r = compare(&src, HORIZON_MS);
        sum.add(src, r);
    }
    assert_eq!(sum.programs, 3300);
    assert_eq!(sum.not_checked, 0, "{}", sum.render());
    let unsound: Vec<_> = sum
        .examples
        .iter()
        .filter(|(_, ex)| ex.iter().any(|(_, fs)| fs.iter().any(|f| f.unsound())))
        .collect();
    assert!(unsound.is_empty(), "{}", sum.render());
}
