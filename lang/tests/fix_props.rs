//! Properties of `check --fix` (rule CLI-5, `fix::fix_source`): applying every machine-applicable
//! suggestion to a mutated example (a `==` written `=`, a dropped `initial`, a dropped
//! `resource` or `preserves`) never produces a syntax error, and fixing is idempotent.

use mindart_lang::diag::Applicability;
use mindart_lang::fix::fix_source;
use mindart_lang::pipeline::compile_str;
use proptest::prelude::*;
use std::path::PathBuf;

fn corpus() -> Vec<(String, String)> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut out = Vec::new();
    for dir in [
        "examples",
        "examples/hazards",
        "lang/tests/programs/hazards",
    ] {
        let Ok(rd) = std::fs::read_dir(root.join(dir)) else {
            continue;
        };
        let mut paths: Vec<PathBuf> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
        paths.sort();
        for p in paths
            .into_iter()
            .filter(|p| p.extension().is_some_and(|x| x == "mbl"))
        {
            if let Ok(text) = std::fs::read_to_string(&p) {
                out.push((p.display().to_string(), text));
            }
        }
    }
    assert!(out.len() >= 10, "corpus not found: {}", out.len());
    out
}

/// Every place a mutation can apply: `(start, end, replacement)` in `src`.
fn sites(src: &str) -> Vec<(usize, usize, String)> {
    let mut out = Vec::new();
    for (i, _) in src.match_indices(" == ") {
        out.push((i + 1, i + 3, "=".to_string()));
    }
    for (i, _) in src.match_indices("initial state") {
        out.push((i, i + "initial ".len(), String::new()));
    }
    let mut at = 0;
    for line in src.split_inclusive('\n') {
        let t = line.trim_start();
        if t.starts_with("resource ") {
            out.push((at, at + line.len(), String::new()));
        }
        if let Some(p) = line.find(" preserves ") {
            let rest = &line[p + " preserves ".len()..];
            let len = rest
                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                .unwrap_or(rest.len());
            out.push((at + p, at + p + " preserves ".len() + len, String::new()));
        }
        at += line.len();
    }
    out
}

fn syntax_errors(name: &str, src: &str) -> Vec<String> {
    compile_str(name, src, &[])
        .diagnostics
        .iter()
        .filter(|d| d.code.starts_with("E01"))
        .map(|d| format!("{} {}", d.code, d.message))
        .collect()
}

/// Syntax errors that no machine-applicable suggestion addresses.
fn unfixable_syntax_errors(name: &str, src: &str) -> usize {
    compile_str(name, src, &[])
        .diagnostics
        .iter()
        .filter(|d| d.code.starts_with("E01"))
        .filter(|d| {
            !d.suggestions
                .iter()
                .any(|s| s.applicability == Applicability::MachineApplicable)
        })
        .count()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn fixing_mutated_examples_never_makes_a_syntax_error(
        pick in any::<prop::sample::Index>(),
        mask in any::<u64>(),
    ) {
        let files = corpus();
        let (name, src) = &files[pick.index(files.len())];
        let chosen: Vec<(usize, usize, String)> = sites(src)
            .into_iter()
            .enumerate()
            .filter(|(i, _)| mask >> (i % 64) & 1 == 1)
            .map(|(_, s)| s)
            .collect();
        let edits: Vec<(std::ops::Range<usize>, &str)> =
            chosen.iter().map(|(a, b, r)| (*a..*b, r.as_str())).collect();
        let (mutated, _) = mindart_lang::fix::apply_edits(src, &edits);
        prop_assume!(unfixable_syntax_errors(name, &mutated) == 0);
        let fixed = fix_source(name, &mutated, &[]);
        let left = syntax_errors(name, &fixed.text);
        prop_assert!(left.is_empty(), "{left:?} in\n{}", fixed.text);
        let again = fix_source(name, &fixed.text, &[]);
        prop_assert_eq!(again.applied, 0);
        prop_assert_eq!(&again.text, &fixed.text);
    }
}

#[test]
fn every_example_is_a_fixed_point() {
    for (name, src) in corpus() {
        let clean = compile_str(&name, &src, &[])
            .diagnostics
            .iter()
            .all(|d| d.code.starts_with('W'));
        if clean {
            let f = fix_source(&name, &src, &[]);
            assert_eq!(f.applied, 0, "{name}");
        }
    }
}
