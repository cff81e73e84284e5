//! No input panics the parser (DESIGN §8): arbitrary strings, and mutations of the shipped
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
