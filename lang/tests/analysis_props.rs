//! Properties of the hazard analysis over generated programs (`analysis::gen`): the pipeline
//! never panics and accepts what the generator writes; verdicts are invariant under renaming
//! and reordering declarations; `ceiling` everywhere rules out deadlock (rule H-deadlock);
//! adding `preserves` (without a restore cost) or raising deadlines never adds an error
//! (rules H-reentrancy, H-deadline are monotone), and with a restore cost adds only E0302; the contended generator is accepted and diverse.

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

    /// Without a restore cost, `preserves` only removes hazards.
    #[test]
    fn h_reentrancy_adding_preserves_never_adds_an_error(seed in any::<u64>(), size in 1usize..5) {
        let free = Variant { no_restore_cost: true, ..Variant::default() };
        let base = errors(&verdict(&generate_variant(seed, size, &free)));
        let more = errors(&verdict(&generate_variant(seed, size, &Variant { add_preserves: true, ..free })));
        prop_assert!(sub_multiset(&more, &base), "{:?} vs {:?}", more, base);
        prop_assert!(!more.contains(&"E0303"), "{:?}", more);
    }

    /// With a restore cost, each resume of a preserving holder inside a critical section
    /// repeats the restore step (H-restore), so `preserves` may add blocking past a deadline
    /// (E0302), and nothing else.
    #[test]
    fn h_reentrancy_preserves_with_restore_cost_adds_only_blocking(seed in any::<u64>(), size in 1usize..5) {
        let base = errors(&verdict(&generate_variant(seed, size, &Variant::default())));
        let more = errors(&verdict(&generate_variant(seed, size, &Variant { add_preserves: true, ..Variant::default() })));
        let more_but_blocking: Vec<&str> = more.iter().copied().filter(|c| *c != "E0302").collect();
        prop_assert!(sub_multiset(&more_but_blocking, &base), "{:?} vs {:?}", more, base);
        prop_assert!(!more.contains(&"E0303"), "{:?}", more);
    }

    #[test]
    fn h_deadline_raising_deadlines_never_adds_an_error(seed in any::<u64>(), size in 1usize..5, extra in 1u32..10_000) {
        let base = errors(&verdict(&generate_variant(seed, size, &Variant::default())));
        let more = errors(&verdict(&generate_variant(seed, size, &Variant { deadline_extra_ms: extra, ..Variant::default() })));
        prop_assert!(sub_multiset(&more, &base), "{:?} vs {:?}", more, base);
    }
}

/// `generate_contended` is what the runtime's soundness property feeds on, so it must be
/// accepted (no error of any stage: E0301 repaired, deadlines from B_start pass H-deadline)
/// and cover what H-block has to bound: all three protocols, deadlines, atomic ops inside
/// sections (by default the only timed ops there), nested sections, and devices locked by
/// several behaviors of a state.
#[test]
fn h_block_contended_generator_is_accepted_and_diverse() {
    use mindart_lang::analysis::gen::generate_contended;
    use mindart_lang::pipeline::compile_str;
    let (mut none, mut inherit, mut ceiling, mut deadlines, mut nested) = (0, 0, 0, 0, 0);
    let (mut shared, mut atomic_calls) = (0, 0);
    for seed in 0..80u64 {
        let src = generate_contended(seed, 1 + (seed % 3) as usize);
        let c = compile_str("contended.mbl", &src, &[]);
        let errs: Vec<&str> = c
            .diagnostics
            .iter()
            .filter(|d| d.is_error())
            .map(|d| d.code)
            .collect();
        assert!(errs.is_empty(), "seed {seed}: {errs:?}\n{src}");
        let atomic_ops: Vec<String> = src
            .lines()
            .filter(|l| l.trim_start().starts_with("op ") && l.ends_with(" atomic"))
            .filter_map(|l| l.trim_start().strip_prefix("op ")?.split('(').next())
            .map(|n| format!("{n}()"))
            .collect();
        atomic_calls += src
            .lines()
            .filter(|l| atomic_ops.iter().any(|n| l.trim() == n))
            .count();
        none += src.matches(": none").count();
        inherit += src.matches(": inherit").count();
        ceiling += src.matches(": ceiling").count();
        deadlines += src.matches(" deadline ").count();
        // a behavior's body is indented 12 spaces, so a deeper `lock` is nested in another
        nested += src
            .lines()
            .filter(|l| l.starts_with("                ") && l.trim_start().starts_with("lock "))
            .count();
        let Some(a) = c.analysis.as_ref() else {
            panic!("seed {seed}: no analysis")
        };
        for st in &a.states {
            let locked = |d: usize| st.behaviors.iter().filter(|b| b.locks.contains(&d)).count();
            if (0..st.ceilings.len()).any(|d| locked(d) >= 2) {
                shared += 1;
            }
        }
    }
    eprintln!("protocols none {none} inherit {inherit} ceiling {ceiling}; deadlines {deadlines}; nested {nested}; atomic calls {atomic_calls}; shared {shared}/80");
    assert!(atomic_calls > 20, "{atomic_calls}");
    assert!(
        none > 0 && inherit > 10 && ceiling > 10,
        "{none} {inherit} {ceiling}"
    );
    assert!(deadlines > 40, "{deadlines}");
    assert!(nested > 10, "{nested}");
    assert!(shared >= 70, "{shared} of 80 programs share a lock");
}
