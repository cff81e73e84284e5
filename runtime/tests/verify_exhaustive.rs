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

/// The subset that passes today: every program of both grammars under `ceiling` (800 with
/// two behaviors, 300 with three): B(H), B_start(H) are at least the exact worst case and
/// every hazard verify shows is one check reports. (Under `none` and `inherit` B(H) is
/// below the exact worst case in 242 programs today: the restore step and the restarted op
/// of a preserving holder that H itself preempted are not counted.)
#[test]
fn v11_every_ceiling_program_is_sound() {
    let mut sum = Summary::default();
    for shape in two_behaviors()
        .into_iter()
        .chain(three_behaviors())
        .filter(|s| s.protocol == "ceiling")
    {
        let src = shape.source();
        let r = compare(&src, HORIZON_MS);
        sum.add(src, r);
    }
    assert_eq!(sum.programs, 1100);
    assert_eq!(sum.not_checked, 0, "{}", sum.render());
    let unsound: Vec<_> = sum
        .examples
        .iter()
        .filter(|(_, ex)| ex.iter().any(|(_, fs)| fs.iter().any(|f| f.unsound())))
        .collect();
    assert!(unsound.is_empty(), "{}", sum.render());
}
