//! Properties of the hazard analysis over generated programs (`analysis::gen`): the pipeline
//! never panics and accepts what the generator writes; verdicts are invariant under renaming
//! and reordering declarations; `ceiling` everywhere rules out deadlock (rule H-deadlock);
//! adding `preserves` or raising deadlines never adds an error (rules H-reentrancy,
//! H-deadline are monotone).

use mindart_lang::analysis::gen::{generate_variant, Variant};
use mindart_lang::analysis::{self};
use mindart_lang::check;
use mindart_lang::ir;
use proptest::prelude::*;

/// Sorted codes of every diagnostic (checker and analysis), with multiplicity.
fn verdict(src: &str) -> Vec<&'static str> {
    let c = check::check_str("gen.mbl", src);
    let mut sources = c.sources;
    let Some(checked) = c.checked else {
        let msgs: Vec<String> = c
            .diagnostics
            .iter()
            .map(|d| mindart_lang::diag::render(d, &sources, false))
            .collect();
        panic!(
            "generated program does not check:\n{src}\n{}",
            msgs.join("\n")
        );
    };
    let module = ir::lower::lower(&checked, &mut sources, &[]).unwrap_or_else(|e| panic!("{e:?}"));
    let a = analysis::analyze(&module);
    let _ = a.report_text(&module);
    let _ = a.report_json(&module);
    let mut v: Vec<&str> = c
        .diagnostics
        .iter()
        .chain(a.diagnostics.iter())
        .map(|d| d.code)
        .collect();
    v.sort_unstable();
    v
}

fn errors(v: &[&'static str]) -> Vec<&'static str> {
    v.iter().copied().filter(|c| c.starts_with('E')).collect()
}

/// Every code of `small` appears in `big` at least as often.
fn sub_multiset(small: &[&str], big: &[&str]) -> bool {
    let mut big = big.to_vec();
    small.iter().all(|c| {
        if let Some(i) = big.iter().position(|b| b == c) {
            big.remove(i);
            true
        } else {
            false
        }
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn h_pipeline_never_panics_and_verdicts_survive_renaming(seed in any::<u64>(), size in 1usize..5) {
        let base = verdict(&generate_variant(seed, size, &Variant::default()));
        let renamed = verdict(&generate_variant(seed, size, &Variant { prefix: "zq_".into(), ..Variant::default() }));
        prop_assert_eq!(base, renamed);
    }

    #[test]
    fn h_verdicts_survive_reordering_declarations(seed in any::<u64>(), size in 1usize..5) {
        let base = verdict(&generate_variant(seed, size, &Variant::default()));
        let reordered = verdict(&generate_variant(seed, size, &Variant { reorder: true, ..Variant::default() }));
        prop_assert_eq!(base, reordered);
    }

    #[test]
    fn h_deadlock_never_under_ceiling_everywhere(seed in any::<u64>(), size in 1usize..5) {
        let v = verdict(&generate_variant(seed, size, &Variant { all_ceiling: true, ..Variant::default() }));
        prop_assert!(!v.contains(&"E0304"), "{:?}", v);
        prop_assert!(!v.contains(&"E0301"), "{:?}", v);
    }

    #[test]
    fn h_reentrancy_adding_preserves_never_adds_an_error(seed in any::<u64>(), size in 1usize..5) {
        let base = errors(&verdict(&generate_variant(seed, size, &Variant::default())));
        let more = errors(&verdict(&generate_variant(seed, size, &Variant { add_preserves: true, ..Variant::default() })));
        prop_assert!(sub_multiset(&more, &base), "{:?} vs {:?}", more, base);
        prop_assert!(!more.contains(&"E0303"), "{:?}", more);
    }

    #[test]
    fn h_deadline_raising_deadlines_never_adds_an_error(seed in any::<u64>(), size in 1usize..5, extra in 1u32..10_000) {
        let base = errors(&verdict(&generate_variant(seed, size, &Variant::default())));
        let more = errors(&verdict(&generate_variant(seed, size, &Variant { deadline_extra_ms: extra, ..Variant::default() })));
        prop_assert!(sub_multiset(&more, &base), "{:?} vs {:?}", more, base);
    }
}
