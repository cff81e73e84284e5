//! One small failing program per syntax error code (E0101-E0111), snapshotted in both
//! renderings, and the recovery rule: independent errors are all reported in one run.

use mindart_lang::diag::{render, to_json, Diagnostic};
use mindart_lang::source::SourceMap;
use mindart_lang::syntax::parse_file;

fn diagnose(src: &str) -> (SourceMap, Vec<Diagnostic>) {
    let mut sources = SourceMap::new();
    let file = sources.add("test.mbl", src);
    let mut next_id = 0;
    let (_, diags) = parse_file(src, file, &mut next_id);
    (sources, diags)
}

/// Human and JSON rendering of every diagnostic, after checking each has the code, a help and
/// a span inside the file.
fn report(src: &str, code: &str) -> String {
    let (sources, diags) = diagnose(src);
    assert!(
        diags.iter().any(|d| d.code == code),
        "expected {code}, got {diags:#?}"
    );
    let mut out = String::new();
    for d in &diags {
        assert!(d.help.is_some(), "{} has no help", d.code);
        assert!(d.primary.span.end as usize <= src.len());
        out.push_str(&render(d, &sources, false));
        out.push_str(&to_json(d, &sources));
        out.push('\n');
    }
    out
}

const HEAD: &str = "program P on MinDART {\n    initial state S {\n";
const TAIL: &str = "    }\n}\n";

fn in_behavior(line: &str) -> String {
    format!("{HEAD}        behavior B priority 1 always {{\n            {line}\n        }}\n{TAIL}")
}

#[test]
fn e0101_expected_priority_number() {
    let src = format!("{HEAD}        behavior B priority high when ir_front {{\n            drive(0, 0)\n        }}\n{TAIL}");
    insta::assert_snapshot!(report(&src, "E0101"));
}

#[test]
fn e0101_missing_colon_in_sensor() {
    let src = "platform Q {\n    sensor bump bool\n}\n";
    insta::assert_snapshot!(report(src, "E0101"));
}

#[test]
fn e0102_unclosed_brace() {
    let src = format!(
        "{HEAD}        behavior B priority 1 always {{\n            if ir_front {{\n                drive(0, 0)\n        }}\n{TAIL}"
    );
    insta::assert_snapshot!(report(&src, "E0102"));
}

#[test]
fn e0103_unknown_unit_suffix() {
    insta::assert_snapshot!(report(&in_behavior("wait 5sec"), "E0103"));
}

#[test]
fn e0104_reserved_word_as_name() {
    insta::assert_snapshot!(report(&in_behavior("let state = 3"), "E0104"));
}

#[test]
fn e0105_unterminated_string() {
    insta::assert_snapshot!(report("import \"mindart\n", "E0105"));
}

#[test]
fn e0106_stray_character() {
    insta::assert_snapshot!(report(&in_behavior("drive(0, 0); goto S"), "E0106"));
}

#[test]
fn e0107_literal_out_of_range() {
    insta::assert_snapshot!(report(
        &in_behavior("repeat 99999999999999999999 { wait 1s }"),
        "E0107"
    ));
}

#[test]
fn e0108_unexpected_closing_bracket() {
    insta::assert_snapshot!(report(&in_behavior("drive(0, 0))"), "E0108"));
}

#[test]
fn e0109_repeated_behavior_clause() {
    let src = format!("{HEAD}        behavior B priority 1 when ir_front when ir_left {{\n            drive(0, 0)\n        }}\n{TAIL}");
    insta::assert_snapshot!(report(&src, "E0109"));
}

#[test]
fn e0110_nesting_too_deep() {
    let deep = format!("x = {}1{}", "(".repeat(80), ")".repeat(80));
    insta::assert_snapshot!(report(&in_behavior(&deep), "E0110"));
}

/// S-15: a `/*` without `*/` is reported once, at the `/*`; the braces it swallowed are not
/// reported again as unclosed.
#[test]
fn e0111_s15_unterminated_block_comment() {
    let src = in_behavior("drive(0, 0) /* hold still");
    let (_, diags) = diagnose(&src);
    assert_eq!(diags.len(), 1, "{diags:#?}");
    assert_eq!(
        diags[0].primary.span.start as usize,
        src.find("/*").unwrap_or(0)
    );
    insta::assert_snapshot!(report(&src, "E0111"));
}

/// S-15: block comments do not nest, so the first `*/` ends the comment and what follows is
/// code (here a syntax error), not more comment.
#[test]
fn s15_block_comments_do_not_nest() {
    let src = in_behavior("drive(0, 0) /* outer /* inner */ still outer */");
    let (_, diags) = diagnose(&src);
    assert!(!diags.is_empty(), "the text after the first `*/` is code");
    assert!(diags.iter().all(|d| d.code != "E0111"), "{diags:#?}");
    let first = diags[0].primary.span.start as usize;
    assert!(first > src.find("*/").unwrap_or(0), "{diags:#?}");
}

/// The E0111 page's example fails with E0111 and its fixed example parses clean.
#[test]
fn e0111_explain_examples() {
    let page = mindart_lang::explain::page("E0111").unwrap_or_default();
    let blocks: Vec<&str> = page
        .split("```mbl\n")
        .skip(1)
        .filter_map(|b| b.split("```").next())
        .collect();
    assert_eq!(blocks.len(), 2, "{page}");
    let (_, bad) = diagnose(blocks[0]);
    assert_eq!(bad.iter().map(|d| d.code).collect::<Vec<_>>(), ["E0111"]);
    let (_, good) = diagnose(blocks[1]);
    assert!(good.is_empty(), "{good:#?}");
}

#[test]
fn three_errors_in_three_behaviors_are_all_reported() {
    let src = format!(
        "{HEAD}        behavior A priority 3 when ir_front {{\n            drive(0, 0) for\n        }}\n        behavior B priority 2 when bump_front {{\n            wait 2 sec\n        }}\n        behavior C priority 1 always {{\n            let loop = 1\n        }}\n{TAIL}"
    );
    let (_, diags) = diagnose(&src);
    let lines: Vec<usize> = diags
        .iter()
        .map(|d| src[..d.primary.span.start as usize].lines().count())
        .collect();
    assert_eq!(diags.len(), 3, "{diags:#?}");
    assert_eq!(lines, vec![5, 7, 10]);
    insta::assert_snapshot!(report(&src, "E0104"));
}

#[test]
fn errors_in_separate_items_and_members_are_all_reported() {
    let src = "platform Q {\n    sensor a bool\n    device d stateful restore\n    op f() uses d\n}\nprogram P on Q {\n    resource d: spinlock\n    var ok: int = 1\n}\n";
    let (_, diags) = diagnose(src);
    assert_eq!(diags.len(), 3, "{diags:#?}");
    assert!(diags.iter().all(|d| d.code == "E0101"));
}

#[test]
fn recovery_keeps_the_good_pieces() {
    let src = format!(
        "{HEAD}        behavior A priority 2 always {{\n            x = = 2\n            goto S\n        }}\n        behavior B priority 1 always {{\n            wait 1s\n        }}\n{TAIL}"
    );
    let mut next_id = 0;
    let (file, diags) = parse_file(&src, mindart_lang::source::FileId(0), &mut next_id);
    assert_eq!(diags.len(), 1);
    let Some(mindart_lang::syntax::ast::Item::Program(p)) = file.items.first() else {
        panic!("program lost")
    };
    let Some(mindart_lang::syntax::ast::ProgramMember::State(s)) = p.members.first() else {
        panic!("state lost")
    };
    assert_eq!(s.behaviors.len(), 2);
    assert_eq!(
        s.behaviors[0].body.stmts.len(),
        1,
        "the good `goto` survives"
    );
}

#[test]
fn every_code_has_an_explain_page() {
    for code in [
        "E0101", "E0102", "E0103", "E0104", "E0105", "E0106", "E0107", "E0108", "E0109", "E0110",
        "E0111",
    ] {
        let page =
            mindart_lang::explain::page(code).unwrap_or_else(|| panic!("no page for {code}"));
        assert!(page.starts_with(&format!("# {code}: ")), "{code} title");
        assert!(page.contains("```mbl"), "{code} example");
    }
}

/// pest's error detail is one process-wide switch: good files parse with it off, failing ones
/// are re-parsed with it on. Parses racing on several threads, good and bad interleaved, must
/// still give every bad file exactly the diagnostics it gets alone.
#[test]
fn diagnostics_do_not_depend_on_parses_on_other_threads() {
    // "expected `:`" comes from pest's detail: without it the message would differ.
    let bad = "platform Q {\n    sensor bump bool\n}\n".to_string();
    let good = in_behavior("drive(0, 0) for 1s");
    let alone = format!("{:?}", diagnose(&bad).1);
    let handles: Vec<_> = (0..4)
        .map(|t| {
            let (bad, good, alone) = (bad.clone(), good.clone(), alone.clone());
            std::thread::spawn(move || {
                for i in 0..200 {
                    if (i + t) % 2 == 0 {
                        assert!(diagnose(&good).1.is_empty());
                    } else {
                        assert_eq!(format!("{:?}", diagnose(&bad).1), alone);
                    }
                }
            })
        })
        .collect();
    for h in handles {
        assert!(h.join().is_ok(), "a thread saw other diagnostics");
    }
}
