//! Bounded-exhaustive soundness of `check` against `verify` (rule V-11 of docs/spec.md) over
//! every program of the shape grammar in `verify_support`. `v11_every_program_is_sound` asserts
//! soundness; the ignored summary prints the imprecision and the tightness of B(H) over the
//! bigger sweep (every second-state pair, both four-behavior middles), at the horizon
//! `V11_HORIZON_MS` (default 2000), then the programs with an unconfirmed hazard again at
//! `V11_LONGER_MS` (6000) and those still unconfirmed at `V11_LONGEST_MS` (12000):
//! `cargo test --release -p mindart-runtime --test verify_exhaustive -- --ignored --nocapture`.

mod verify_support;

use verify_support::{
    compare, four_behaviors, three_behaviors, two_behaviors, two_states, Finding, Shape, Summary,
};

const HORIZON_MS: u32 = 2000;

fn sweep(shapes: Vec<Shape>, horizon_ms: u32) -> Summary {
    let mut sum = Summary::default();
    for shape in shapes {
        let src = shape.source();
        let r = compare(&src, horizon_ms);
        sum.add(src, r);
    }
    sum
}

#[test]
#[ignore = "slow; prints the findings for the analysis fixes"]
fn exhaustive_summary() {
    let env = |k: &str, d: u32| {
        std::env::var(k)
            .ok()
            .and_then(|h| h.parse().ok())
            .unwrap_or(d)
    };
    let horizon = env("V11_HORIZON_MS", HORIZON_MS);
    let longer = [env("V11_LONGER_MS", 6000), env("V11_LONGEST_MS", 12000)];
    let shapes: Vec<Shape> = two_behaviors()
        .into_iter()
        .chain(three_behaviors())
        .chain(two_states(true))
        .chain(four_behaviors(true))
        .collect();
    let mut sum = Summary::default();
    let mut unconfirmed = Vec::new();
    for shape in shapes {
        let src = shape.source();
        let r = compare(&src, horizon);
        if let Ok(fs) = &r {
            if fs.iter().any(|f| matches!(f, Finding::Unconfirmed(_))) {
                unconfirmed.push(src.clone());
            }
        }
        sum.add(src, r);
    }
    println!("horizon {horizon}ms\n{}", sum.render());
    // Imprecision or a horizon too short: what the longer horizons confirm was real.
    for h in longer {
        let mut again = Summary::default();
        let mut still = Vec::new();
        for src in unconfirmed {
            let r = compare(&src, h);
            if let Ok(fs) = &r {
                if fs.iter().any(|f| matches!(f, Finding::Unconfirmed(_))) {
                    still.push(src.clone());
                }
            }
            again.add(src, r);
        }
        println!(
            "\n=== the {} programs with an unconfirmed hazard at {horizon}ms, again at {h}ms\n{}",
            again.programs,
            again.render()
        );
        unconfirmed = still;
    }
}

/// Every program of the grammars (2,400 with two behaviors, 900 with three, 600 in two
/// states with `goto`, 300 with four; each protocol): B(H) and B_start(H) are at least
/// verify's exact worst case with no allowance (bounds are whole ticks, H-time, D-20), every
/// hazard verify shows is one check reports, and no counterexample is spurious. What check
/// reports and verify does not confirm within the horizon is imprecision, counted by the
/// ignored summary above (docs/benchmarks.md).
#[test]
fn v11_every_program_is_sound() {
    let shapes: Vec<Shape> = two_behaviors()
        .into_iter()
        .chain(three_behaviors())
        .chain(two_states(false))
        .chain(four_behaviors(false))
        .collect();
    let sum = sweep(shapes, HORIZON_MS);
    assert_eq!(sum.programs, 4200);
    assert_eq!(sum.not_checked, 0, "{}", sum.render());
    let unsound: Vec<_> = sum
        .examples
        .iter()
        .filter(|(_, ex)| ex.iter().any(|(_, fs)| fs.iter().any(|f| f.unsound())))
        .collect();
    assert!(unsound.is_empty(), "{}", sum.render());
}
