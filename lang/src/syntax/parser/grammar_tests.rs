//! The parser's word lists checked both ways against `mbl.pest`, read with pest's own grammar
//! reader: every reserved word is a `keyword` alternative and back, every `kw_*` rule is a
//! reserved or a contextual keyword and back, and the words that start an item, a member, a
//! behavior or a statement are exactly the keywords those rules can start with.

use super::{
    CONTEXTUAL_KEYWORDS, ITEM_STARTS, KEYWORDS, PLATFORM_MEMBER_STARTS, PROGRAM_MEMBER_STARTS,
    STATE_MEMBER_STARTS, STMT_KEYWORDS,
};
use pest_meta::ast::Expr;
use std::collections::{BTreeMap, BTreeSet};

const GRAMMAR: &str = include_str!("../mbl.pest");

fn rules() -> BTreeMap<String, Expr> {
    let pairs = pest_meta::parser::parse(pest_meta::parser::Rule::grammar_rules, GRAMMAR)
        .unwrap_or_else(|e| panic!("mbl.pest does not parse: {e}"));
    let rules = pest_meta::parser::consume_rules(pairs)
        .unwrap_or_else(|e| panic!("mbl.pest is not a valid grammar: {e:?}"));
    rules.into_iter().map(|r| (r.name, r.expr)).collect()
}

fn set(words: &[&str]) -> BTreeSet<String> {
    words.iter().map(|w| w.to_string()).collect()
}

/// Every string a lookahead-free expression of literals matches (predicates match "").
fn language(e: &Expr) -> BTreeSet<String> {
    match e {
        Expr::Str(s) => BTreeSet::from([s.clone()]),
        Expr::NegPred(_) | Expr::PosPred(_) => BTreeSet::from([String::new()]),
        Expr::Choice(a, b) => language(a).union(&language(b)).cloned().collect(),
        Expr::Seq(a, b) => {
            let tails = language(b);
            language(a)
                .iter()
                .flat_map(|h| tails.iter().map(move |t| format!("{h}{t}")))
                .collect()
        }
        other => panic!("`keyword` is a trie of literals; found {other:?}"),
    }
}

/// The keyword of a `kw_*` rule: `kw_X = @{ "X" ~ !ident_char }`.
fn kw_word(e: &Expr) -> Option<&str> {
    match e {
        Expr::Seq(a, b) => match (a.as_ref(), b.as_ref()) {
            (Expr::Str(s), Expr::NegPred(_)) => Some(s),
            _ => None,
        },
        _ => None,
    }
}

/// What an expression can start with: the keywords (through `kw_*` rules), whether it can start
/// with anything else (a name, a literal, punctuation), and whether it can match nothing.
#[derive(Default)]
struct First {
    keywords: BTreeSet<String>,
    other: bool,
    nullable: bool,
}

fn first(rules: &BTreeMap<String, Expr>, e: &Expr, seen: &mut Vec<String>) -> First {
    match e {
        Expr::Ident(name) => {
            if let Some(w) = name.strip_prefix("kw_") {
                return First {
                    keywords: BTreeSet::from([w.to_string()]),
                    ..First::default()
                };
            }
            match rules.get(name) {
                // `ident` is `!keyword ~ word`: it starts with a name, never a keyword.
                Some(_) if name == "ident" => First {
                    other: true,
                    ..First::default()
                },
                Some(body) if !seen.contains(name) => {
                    seen.push(name.clone());
                    let f = first(rules, body, seen);
                    seen.pop();
                    f
                }
                Some(_) => First::default(),
                None if name == "SOI" || name == "EOI" => First {
                    nullable: true,
                    ..First::default()
                },
                None => First {
                    other: true,
                    ..First::default()
                },
            }
        }
        Expr::Str(_) | Expr::Insens(_) | Expr::Range(..) => First {
            other: true,
            ..First::default()
        },
        Expr::NegPred(_) | Expr::PosPred(_) => First {
            nullable: true,
            ..First::default()
        },
        Expr::Seq(a, b) => {
            let mut f = first(rules, a, seen);
            if f.nullable {
                let g = first(rules, b, seen);
                f.keywords.extend(g.keywords);
                f.other |= g.other;
                f.nullable = g.nullable;
            }
            f
        }
        Expr::Choice(a, b) => {
            let mut f = first(rules, a, seen);
            let g = first(rules, b, seen);
            f.keywords.extend(g.keywords);
            f.other |= g.other;
            f.nullable |= g.nullable;
            f
        }
        Expr::Opt(a) | Expr::Rep(a) => First {
            nullable: true,
            ..first(rules, a, seen)
        },
        Expr::RepOnce(a) | Expr::Push(a) => first(rules, a, seen),
        other => panic!("mbl.pest uses {other:?}, which this test does not read yet"),
    }
}

fn starts(rules: &BTreeMap<String, Expr>, rule: &str) -> First {
    let body = rules
        .get(rule)
        .unwrap_or_else(|| panic!("mbl.pest has no rule `{rule}`"));
    first(rules, body, &mut vec![rule.to_string()])
}

/// S-2: the reserved words are exactly the `keyword` rule's alternatives.
#[test]
fn keywords_are_the_keyword_rule() {
    let rules = rules();
    let reserved = language(&rules["keyword"]);
    assert_eq!(set(KEYWORDS), reserved, "KEYWORDS vs mbl.pest `keyword`");
}

/// Every `kw_X` rule spells X, and the `kw_*` words are the reserved words plus the contextual
/// ones (which the `keyword` rule must not reserve).
#[test]
fn kw_rules_are_reserved_or_contextual() {
    let rules = rules();
    let mut kws = BTreeSet::new();
    for (name, body) in &rules {
        if let Some(w) = name.strip_prefix("kw_") {
            assert_eq!(
                kw_word(body),
                Some(w),
                "rule {name} should be \"{w}\" ~ !ident_char"
            );
            kws.insert(w.to_string());
        }
    }
    let reserved = set(KEYWORDS);
    let contextual = set(CONTEXTUAL_KEYWORDS);
    assert!(reserved.is_disjoint(&contextual));
    assert_eq!(
        kws,
        reserved.union(&contextual).cloned().collect(),
        "kw_* rules vs KEYWORDS + CONTEXTUAL_KEYWORDS"
    );
}

/// Recovery's piece boundaries are the keywords each container's members start with.
#[test]
fn piece_starts_are_the_grammar_first_keywords() {
    let rules = rules();
    for (rule, ours) in [
        ("item", ITEM_STARTS),
        ("platform_member", PLATFORM_MEMBER_STARTS),
        ("program_member", PROGRAM_MEMBER_STARTS),
        ("behavior", STATE_MEMBER_STARTS),
    ] {
        let f = starts(&rules, rule);
        assert_eq!(f.keywords, set(ours), "the words `{rule}` starts with");
        assert!(
            !f.other && !f.nullable,
            "`{rule}` must start with a keyword"
        );
    }
    // A statement starts with one of its own keywords or as an expression does (a name, a
    // literal, `not`); only the former are STMT_KEYWORDS.
    let f = starts(&rules, "stmt");
    let e = starts(&rules, "expr");
    let own: BTreeSet<String> = f.keywords.difference(&e.keywords).cloned().collect();
    assert_eq!(
        own,
        set(STMT_KEYWORDS),
        "the keywords only a statement starts with"
    );
    assert!(set(STMT_KEYWORDS).is_disjoint(&e.keywords));
    assert!(
        f.other,
        "a statement may start with a name (assignment, call)"
    );
}
