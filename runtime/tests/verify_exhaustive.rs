//! Bounded-exhaustive soundness of `check` against `verify` (rule V-11 of docs/spec.md) over
//! every program of the shape grammar in `verify_support`. The full run is ignored (it
//! documents where the analysis is unsound or imprecise today and prints a summary):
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

/// The subset that passes today: two behaviors under `ceiling`, the high one `when
/// ir_front`, the low one `always`, neither preserving: B(H), B_start(H) are at least the
/// exact worst case and every hazard verify shows is one check reports.
#[test]
fn v11_ceiling_two_behaviors_are_sound() {
    let mut sum = Summary::default();
    for shape in two_behaviors().into_iter().filter(|s| {
        s.protocol == "ceiling"
            && s.behaviors[0].0 == "when ir_front"
            && s.behaviors[1].0 == "always"
            && !s.behaviors[1].2
    }) {
        let src = shape.source();
        let r = compare(&src, HORIZON_MS);
        sum.add(src, r);
    }
    assert_eq!(sum.programs, 100);
    assert_eq!(sum.not_checked, 0, "{}", sum.render());
    let unsound: Vec<_> = sum
        .examples
        .iter()
        .filter(|(_, ex)| ex.iter().any(|(_, fs)| fs.iter().any(|f| f.unsound())))
        .collect();
    assert!(unsound.is_empty(), "{}", sum.render());
}
