//! No input panics the parser (the diagnostics contract of `docs/spec.md`): arbitrary strings, and mutations of the shipped
//! programs; every diagnostic of a mutated program points inside it.

use mindart_lang::source::FileId;
use mindart_lang::syntax::{format_source, parse_expr, parse_file};
use proptest::prelude::*;

const FORAGER: &str = include_str!("../../examples/forager.mbl");
const MINDART: &str = include_str!("../../stdlib/mindart.mbl");

fn check_spans(src: &str) {
    let mut id = 0;
    let (_, diags) = parse_file(src, FileId(0), &mut id);
    for d in &diags {
        for l in std::iter::once(&d.primary).chain(d.secondary.iter()) {
            assert!(
                l.span.start <= l.span.end && l.span.end as usize <= src.len(),
                "{d:#?}"
            );
            assert!(src.is_char_boundary(l.span.start as usize));
            assert!(src.is_char_boundary(l.span.end as usize));
        }
        assert!(d.code.starts_with("E01"), "{}", d.code);
        assert!(d.help.is_some());
    }
}

#[derive(Clone, Debug)]
enum Mutation {
    Delete(usize),
    Duplicate(usize),
    Swap(usize, usize),
}

fn mutate(src: &str, muts: &[Mutation]) -> String {
    let mut toks: Vec<&str> = src.split_whitespace().collect();
    for m in muts {
        let n = toks.len();
        if n == 0 {
            break;
        }
        match *m {
            Mutation::Delete(i) => {
                toks.remove(i % n);
            }
            Mutation::Duplicate(i) => {
                let t = toks[i % n];
                toks.insert(i % n, t);
            }
            Mutation::Swap(i, j) => toks.swap(i % n, j % n),
        }
    }
    toks.join(" ")
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::Delete),
        any::<usize>().prop_map(Mutation::Duplicate),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::Swap(a, b)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn arbitrary_strings_never_panic(s in "\\PC{0,200}") {
        check_spans(&s);
        let mut id = 0;
        let _ = parse_expr(&s, FileId(0), &mut id);
        let _ = format_source(&s);
    }

    #[test]
    fn token_soup_never_panics(s in prop::collection::vec(prop::sample::select(vec![
        "{", "}", "(", ")", "behavior", "state", "priority", "1", "x", "=", "when", "\n", " ",
        "lock", "if", "else", "\"", "#", "5sec", ",", ".", "-", "not", "program", "on",
    ]), 0..80)) {
        check_spans(&s.concat());
    }

    #[test]
    fn mutated_programs_never_panic(muts in prop::collection::vec(mutation(), 1..4), which in any::<bool>()) {
        let src = mutate(if which { FORAGER } else { MINDART }, &muts);
        check_spans(&src);
        let _ = format_source(&src);
    }
}

#[test]
fn deep_nesting_is_refused_not_overflowed() {
    for src in [
        "(".repeat(10_000),
        format!("{}x", "not ".repeat(3_000)),
        format!("{}1", "-".repeat(3_000)),
        format!("a{}", ".b".repeat(3_000)),
        vec!["1"; 3_000].join(" + "),
        vec!["a"; 3_000].join(" and "),
    ] {
        check_spans(&src);
        let mut id = 0;
        assert!(parse_expr(&src, FileId(0), &mut id).is_err());
    }
}

fn prog(body: &str) -> String {
    format!(
        "import \"mindart\"\nprogram P on MinDART {{\n    var x: int = 0\n    initial state S {{\n        behavior B priority 1 always {{\n{body}\n        }}\n    }}\n}}\n"
    )
}

fn codes(src: &str) -> Vec<&'static str> {
    let mut id = 0;
    let (_, diags) = parse_file(src, FileId(0), &mut id);
    diags.iter().map(|d| d.code).collect()
}

/// Issue 18, class 1: an `else if` chain of 7,000 links overflowed the stack (S-17).
#[test]
fn s17_long_else_if_chain_is_refused_not_overflowed() {
    let mut body = String::from("            if x == 0 { x = 1 }\n");
    for i in 0..7_000 {
        body.push_str(&format!("            else if x == {i} {{ x = 1 }}\n"));
    }
    assert_eq!(codes(&prog(&body)), ["E0110"]);
    let mut lets = String::from("            if let a = none { x = 1 }\n");
    for _ in 0..7_000 {
        lets.push_str("            else if let a = none { x = 1 }\n");
    }
    assert_eq!(codes(&prog(&lets)), ["E0110"]);
    // A chain of 200 links is fine.
    let mut ok = String::from("            if x == 0 { x = 1 }\n");
    for i in 0..200 {
        ok.push_str(&format!("            else if x == {i} {{ x = 1 }}\n"));
    }
    assert_eq!(codes(&prog(&ok)), Vec::<&str>::new());
}

/// Issue 18, class 1: `option<` nested 10,000 deep in a type (S-17).
#[test]
fn s17_deep_type_is_refused_not_overflowed() {
    let ty = format!("{}int{}", "option<".repeat(10_000), ">".repeat(10_000));
    let src = prog("").replace("var x: int", &format!("var x: {ty}"));
    assert_eq!(codes(&src), ["E0110"]);
    let ty = format!("{}int{}", "stack<".repeat(300), ", 2>".repeat(300));
    let src = prog("").replace("var x: int", &format!("var x: {ty}"));
    assert_eq!(codes(&src), ["E0110"]);
}

/// Issue 18, class 2: one E0102 for a run of unclosed brackets, not one per bracket.
#[test]
fn s14_run_of_unclosed_brackets_is_one_error() {
    let src = format!("{}\n", "[".repeat(50));
    let mut id = 0;
    let (_, diags) = parse_file(&src, FileId(0), &mut id);
    assert_eq!(
        diags.iter().filter(|d| d.code == "E0102").count(),
        1,
        "{diags:#?}"
    );
    // 10,000 of them: E0110, and pairing stops there (no per-bracket error, no quadratic walk).
    let src = format!("{}{}\n", "[".repeat(10_000), ")".repeat(10_000));
    let t = std::time::Instant::now();
    let mut id = 0;
    let (_, diags) = parse_file(&src, FileId(0), &mut id);
    assert!(diags.len() <= 2, "{diags:#?}");
    assert!(t.elapsed().as_secs() < 5);
}

/// Issue 18, class 2: a file of garbage keeps a bounded number of lexical diagnostics; the
/// rest are counted (S-14).
#[test]
fn s14_lexical_errors_are_capped_and_counted() {
    let src = "@\n".repeat(100_000);
    let mut id = 0;
    let (_, diags) = parse_file(&src, FileId(0), &mut id);
    assert!(diags.len() <= 101, "{}", diags.len());
    let (errors, _) = mindart_lang::diag::counts(&diags);
    assert!(errors >= 100_000, "{errors}");
    // A run of stray characters on one line is one error.
    assert_eq!(codes("@@@@@@\n"), ["E0106"]);
}

/// Issue 18, class 1: an error past column 65,535 panicked miette; a long line is shown as
/// `file:line:col` without a snippet.
#[test]
fn s14_error_far_right_renders_without_panic() {
    let src = format!("{}@\n", " ".repeat(65_536));
    let mut sources = mindart_lang::source::SourceMap::new();
    sources.add("wide.mbl", src.clone());
    let mut id = 0;
    let (_, diags) = parse_file(&src, FileId(0), &mut id);
    assert!(!diags.is_empty());
    for d in &diags {
        let text = mindart_lang::diag::render(d, &sources, false);
        assert!(text.contains("wide.mbl:1:65537"), "{text}");
        assert!(text.len() < 2_000);
    }
}

/// The deepest chain S-17 lets through compiles (check, lower, analyze) on a test thread's
/// small stack.
#[test]
fn s17_chain_at_the_limit_compiles_on_a_small_stack() {
    let mut body = String::from("            if x == 0 { x = 1 }\n");
    for i in 0..250 {
        body.push_str(&format!("            else if x == {i} {{ x = 1 }}\n"));
    }
    let src = prog(&body);
    let c = std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(move || {
            let c = mindart_lang::pipeline::compile_str("chain.mbl", &src, &[]);
            let f = format_source(&src).is_ok();
            (c.has_errors(), f)
        })
        .map(|h| h.join());
    assert!(matches!(c, Ok(Ok((false, true)))), "{c:?}");
}

/// Issue 18, class 6: `import "mindart" /* x */ // y` gained a blank line on every run, and the
/// line comment moved to a line of its own.
#[test]
fn fmt_block_then_line_comment_stays_trailing_and_idempotent() {
    let src = "import \"mindart\" /* x */ // y\n\nprogram P on MinDART {\n    initial state S {\n        behavior B priority 1 always {\n            wait 1s // w\n        }\n    }\n}\n";
    let once = format_source(src).unwrap_or_default();
    assert!(
        once.starts_with("import \"mindart\"  /* x */  // y\n\nprogram"),
        "{once}"
    );
    let twice = format_source(&once).unwrap_or_default();
    assert_eq!(once, twice);
}

/// Issue 18, class 6: `fmt` rewrote `2.0s` as `2s`, `1.50` as `1.5` and rounded large
/// quantities through an `f64` (`9007199254740993ms` became `9007199254740992ms`); a trailing
/// line comment on a statement stays on its line.
#[test]
fn fmt_keeps_number_literal_spelling_and_trailing_comments() {
    let src = "program P on X {\n    param t: duration = 2.0s\n    param u: duration = 9223372036854775807ms\n    param v: duration = 9007199254740993ms\n    param x: real = 1.50\n    initial state S {\n        behavior B priority 1 always {\n            drive(0.50, 1.0) for 2.0s // keep\n        }\n    }\n}\n";
    let once = format_source(src).unwrap_or_else(|d| panic!("{d:?}"));
    for lit in [
        "= 2.0s\n",
        "= 9223372036854775807ms\n",
        "= 9007199254740993ms\n",
        "= 1.50\n",
        "drive(0.50, 1.0) for 2.0s  // keep\n",
    ] {
        assert!(once.contains(lit), "{lit:?} missing from\n{once}");
    }
    assert_eq!(format_source(&once).ok().as_deref(), Some(once.as_str()));
}

/// Fuzzing campaign (issue 18): a line comment after a block comment spanning lines moved to a
/// line of its own, attached to the next item, and the second `fmt` added a blank line.
#[test]
fn fmt_line_comment_after_multiline_block_comment_is_idempotent() {
    let src = "import\"\"/*\n*///\nimport\"\"";
    let once = format_source(src).unwrap_or_else(|d| panic!("{d:?}"));
    assert_eq!(
        format_source(&once).ok().as_deref(),
        Some(once.as_str()),
        "{once:?}"
    );
    assert!(once.starts_with("import \"\"  /*\n*/  //\n"), "{once:?}");
}
