//! Parsing the shipped sources and small pieces of each construct (rules S-n).

use mindart_lang::source::FileId;
use mindart_lang::syntax::ast::*;
use mindart_lang::syntax::{parse_expr, parse_file};

fn parse_ok(src: &str) -> File {
    let mut id = 0;
    let (f, d) = parse_file(src, FileId(0), &mut id);
    assert!(d.is_empty(), "unexpected diagnostics: {d:#?}");
    f
}

fn expr(src: &str) -> Expr {
    let mut id = 0;
    match parse_expr(src, FileId(0), &mut id) {
        Ok(e) => e,
        Err(d) => panic!("{src}: {d:#?}"),
    }
}

/// Fully parenthesised rendering, to pin precedence.
fn show(e: &Expr) -> String {
    match &e.kind {
        ExprKind::Int(v) => v.to_string(),
        ExprKind::Real(v) => format!("{v:?}"),
        ExprKind::Quantity { value, unit } => format!("{value:?}{}", unit.as_str()),
        ExprKind::Bool(b) => b.to_string(),
        ExprKind::None => "none".into(),
        ExprKind::Color(c) => format!("#{c}"),
        ExprKind::Tuple(es) => format!("<{}>", es.iter().map(show).collect::<Vec<_>>().join(",")),
        ExprKind::Paren(e) => format!("[{}]", show(e)),
        ExprKind::Name(n) => n.name.clone(),
        ExprKind::Field { base, field } => format!("{}.{}", show(base), field.name),
        ExprKind::Unary { op, operand } => format!("({op:?} {})", show(operand)),
        ExprKind::Binary { op, lhs, rhs } => {
            format!("({} {} {})", show(lhs), op.as_str(), show(rhs))
        }
        ExprKind::Call { callee, args } => format!(
            "{}({})",
            callee.name,
            args.iter().map(show).collect::<Vec<_>>().join(",")
        ),
        ExprKind::Method { recv, method, args } => format!(
            "{}.{}({})",
            show(recv),
            method.name,
            args.iter().map(show).collect::<Vec<_>>().join(",")
        ),
    }
}

#[test]
fn parses_stdlib_and_forager() {
    let std = parse_ok(include_str!("../../stdlib/mindart.mbl"));
    let fo = parse_ok(include_str!("../../examples/forager.mbl"));
    let Some(Item::Platform(p)) = std.items.first() else {
        panic!("no platform")
    };
    assert_eq!(p.name.name, "MinDART");
    assert_eq!(p.members.len(), 21);
    assert!(!std.comments.is_empty());
    assert!(matches!(fo.items.first(), Some(Item::Import(i)) if i.path == "mindart"));
    let Some(Item::Program(prog)) = fo.items.get(1) else {
        panic!("no program")
    };
    assert_eq!(prog.platform.name, "MinDART");
    let states: Vec<_> = prog
        .members
        .iter()
        .filter_map(|m| match m {
            ProgramMember::State(s) => Some((s.name.name.as_str(), s.initial, s.behaviors.len())),
            _ => None,
        })
        .collect();
    assert_eq!(
        states,
        vec![
            ("FindTarget", true, 4),
            ("GrabTarget", false, 4),
            ("ReturnTarget", false, 4)
        ]
    );
}

#[test]
fn s9_precedence_loosest_first() {
    assert_eq!(show(&expr("a or b and not c")), "(a or (b and (Not c)))");
    assert_eq!(
        show(&expr("1 + 2 * 3 < 4 - -x")),
        "((1 + (2 * 3)) < (4 - (Neg x)))"
    );
    assert_eq!(show(&expr("a - b - c")), "((a - b) - c)");
    assert_eq!(
        show(&expr("not s.empty() and p.x > 0m")),
        "((Not s.empty()) and (p.x > 0.0m))"
    );
    assert_eq!(show(&expr("(a + b) * c")), "([(a + b)] * c)");
}

#[test]
fn s9_comparisons_do_not_chain() {
    let mut id = 0;
    assert!(parse_expr("a < b < c", FileId(0), &mut id).is_err());
}

#[test]
fn s4_numbers_and_quantities() {
    assert_eq!(expr("3").kind, ExprKind::Int(3));
    assert_eq!(expr("0.8").kind, ExprKind::Real(0.8));
    assert_eq!(
        expr("200ms").kind,
        ExprKind::Quantity {
            value: 200.0,
            unit: Unit::Ms
        }
    );
    assert_eq!(
        expr("0.5m").kind,
        ExprKind::Quantity {
            value: 0.5,
            unit: Unit::M
        }
    );
    assert_eq!(show(&expr("3.x")), "3.x");
    assert_eq!(expr("#red").kind, ExprKind::Color("red".into()));
    assert_eq!(show(&expr("(1m, 2m, 90deg)")), "<1.0m,2.0m,90.0deg>");
}

/// S-4: `min` and `h` are duration suffixes (60 s and 3600 s), in the source and in quantities
/// written elsewhere (`--set`, `--until`, scripts: `types::parse_quantity`).
#[test]
fn s4_minutes_and_hours() {
    assert_eq!(
        expr("2min").kind,
        ExprKind::Quantity {
            value: 2.0,
            unit: Unit::Min
        }
    );
    assert_eq!(
        expr("0.5h").kind,
        ExprKind::Quantity {
            value: 0.5,
            unit: Unit::H
        }
    );
    assert_eq!((Unit::Min.to_si(), Unit::H.to_si()), (60.0, 3600.0));
    use mindart_lang::types::{parse_quantity, Type};
    assert_eq!(parse_quantity("20min"), Some((1200.0, Type::Duration)));
    assert_eq!(parse_quantity("1.5 h"), Some((5400.0, Type::Duration)));
    assert_eq!(parse_quantity("250ms"), Some((0.25, Type::Duration)));
    assert_eq!(parse_quantity("2 hours"), None);
    assert_eq!(parse_quantity("h"), None);
}

#[test]
fn s4_space_before_unit_is_not_a_quantity() {
    let mut id = 0;
    assert!(parse_expr("200 ms", FileId(0), &mut id).is_err());
}

#[test]
fn s2_keyword_prefix_is_a_name() {
    assert_eq!(show(&expr("notready or order")), "(notready or order)");
}

#[test]
fn expr_ids_are_unique_and_continue_across_files() {
    let mut id = 0;
    let (_, d1) = parse_file(include_str!("../../stdlib/mindart.mbl"), FileId(0), &mut id);
    let after_first = id;
    let (_, d2) = parse_file(
        include_str!("../../examples/forager.mbl"),
        FileId(1),
        &mut id,
    );
    assert!(d1.is_empty() && d2.is_empty());
    assert!(after_first > 0 && id > after_first);
}

#[test]
fn s12_behavior_clauses_in_any_order_and_else_if_chains() {
    let f = parse_ok(
        "program P on Q {\n initial state S {\n  behavior B priority 2 preserves t deadline 1s every 2s when x {\n   if a { } else if let v = o { goto S } else { wait until b }\n   drive(1, 1) for 2s\n  }\n }\n}\n",
    );
    let Some(Item::Program(p)) = f.items.first() else {
        panic!()
    };
    let Some(ProgramMember::State(s)) = p.members.first() else {
        panic!()
    };
    let b = &s.behaviors[0];
    assert_eq!(b.priority, 2);
    assert_eq!(b.preserves.len(), 1);
    assert!(b.deadline.is_some());
    assert!(matches!(
        &b.trigger,
        Some(Trigger {
            kind: TriggerKind::Every { when: Some(_), .. },
            ..
        })
    ));
    let StmtKind::If { els: Some(els), .. } = &b.body.stmts[0].kind else {
        panic!()
    };
    let Else::If(inner) = &**els else { panic!() };
    assert!(matches!(&inner.kind, StmtKind::IfLet { els: Some(_), .. }));
    assert!(matches!(&b.body.stmts[1].kind, StmtKind::For { .. }));
}

/// S-15: a block comment is a comment: skipped by the grammar, recorded verbatim with its exact
/// span, whether it is empty, spans lines, or holds `//`; and `/*` inside a line comment is
/// only text.
#[test]
fn s15_block_comments_are_comments() {
    let src = "program P on MinDART {\n    initial state GrabTarget { /* ... */ }\n    /* two\n       lines // not a line comment */\n    state Other { /**/ }\n    // a line comment /* not a block comment\n}\n";
    let f = parse_ok(src);
    let texts: Vec<&str> = f.comments.iter().map(|c| c.text.as_str()).collect();
    assert_eq!(
        texts,
        [
            "/* ... */",
            "/* two\n       lines // not a line comment */",
            "/**/",
            "// a line comment /* not a block comment",
        ]
    );
    for c in &f.comments {
        assert_eq!(&src[c.span.start as usize..c.span.end as usize], c.text);
    }
    let own: Vec<bool> = f.comments.iter().map(|c| c.own_line).collect();
    assert_eq!(own, [false, true, false, true]);
    let Some(Item::Program(p)) = f.items.first() else {
        panic!("no program")
    };
    assert_eq!(p.members.len(), 2);
}

/// S-15: a block comment between the tokens of an expression changes nothing in the AST.
#[test]
fn s15_block_comment_inside_an_expression() {
    assert_eq!(
        show(&expr("drive(/* left */ 1, /* right */ 2) /* done */")),
        show(&expr("drive(1, 2)"))
    );
    assert_eq!(show(&expr("a /* x */ + /* y */ b * c")), "(a + (b * c))");
}

/// S-2: the grammar's reserved-word test (a trie by first letter) agrees with the list: each
/// reserved word is refused as a name, and a word that extends one (`states`, `ifx`) or is a
/// prefix of one (`stat`, `i`) is a name.
#[test]
fn s2_grammar_reserved_words_match_the_list() {
    let with_name = |n: &str| {
        format!("program P on MinDART {{\n    initial state S {{\n        behavior B priority 1 always {{\n            let {n} = 1\n        }}\n    }}\n}}\n")
    };
    for kw in mindart_lang::syntax::parser::KEYWORDS {
        let mut id = 0;
        let (_, d) = parse_file(&with_name(kw), FileId(0), &mut id);
        assert!(!d.is_empty(), "`{kw}` accepted as a name");
        for n in [format!("{kw}x"), format!("{kw}_"), format!("{kw}1")] {
            parse_ok(&with_name(&n));
        }
        if kw.len() > 1 {
            let prefix = &kw[..kw.len() - 1];
            if !mindart_lang::syntax::parser::is_keyword(prefix) {
                parse_ok(&with_name(prefix));
            }
        }
    }
}

/// S-12: `after E` is a trigger (with the other clauses in any order), `after` is reserved,
/// and the formatter writes it back as it was (a fixed point).
#[test]
fn after_trigger_parses_and_formats() {
    let src = "program P on X {\n    initial state S {\n        behavior GoHome priority 3 deadline 1s after 5min {\n            wait 1s\n        }\n    }\n}\n";
    let f = parse_ok(src);
    let Some(Item::Program(p)) = f.items.first() else {
        panic!()
    };
    let Some(ProgramMember::State(s)) = p.members.first() else {
        panic!()
    };
    assert!(matches!(
        &s.behaviors[0].trigger,
        Some(Trigger {
            kind: TriggerKind::After(_),
            ..
        })
    ));
    let once = mindart_lang::syntax::format::format_source(src).unwrap();
    assert!(
        once.contains("behavior GoHome priority 3 after 5min deadline 1s {"),
        "{once}"
    );
    assert_eq!(
        mindart_lang::syntax::format::format_source(&once).unwrap(),
        once
    );
    let mut id = 0;
    let (_, errs) = parse_file(
        "program P on X {\n    var after: int = 0\n}\n",
        FileId(0),
        &mut id,
    );
    assert!(!errs.is_empty(), "`after` is reserved");
}
