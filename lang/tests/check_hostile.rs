//! Issue 18, the checker's side: literal durations and counts out of range are E0226 (T-23)
//! instead of being clamped silently; locals stay near-linear. Each case is the fuzz
//! campaign's minimized reproducer.

use mindart_lang::check::{check_str, Compilation};
use mindart_lang::diag;

fn render_all(c: &Compilation) -> String {
    let mut out = String::new();
    for d in &c.diagnostics {
        out.push_str(&diag::render(d, &c.sources, false));
        out.push_str(&diag::to_json(d, &c.sources));
        out.push_str("\n\n");
    }
    out
}

fn prog(members: &str, body: &str) -> String {
    format!(
        "import \"mindart\"\n\nprogram P on MinDART {{\n{members}\n    initial state Search {{\n        behavior Wander priority 1 always {{\n{body}\n        }}\n    }}\n}}\n"
    )
}

fn codes(src: &str) -> Vec<&'static str> {
    check_str("test.mbl", src)
        .diagnostics
        .iter()
        .map(|d| d.code)
        .collect()
}

#[test]
fn t23_negative_wait_is_e0226() {
    let c = check_str("test.mbl", &prog("", "            wait -5s"));
    insta::assert_snapshot!(render_all(&c));
}

#[test]
fn t23_deadline_divided_by_zero_is_e0226() {
    let src = "import \"mindart\"\n\nprogram P on MinDART {\n    initial state S {\n        behavior B priority 1 always deadline 1s / 0 {\n            wait 1s\n        }\n    }\n}\n";
    let c = check_str("test.mbl", src);
    insta::assert_snapshot!(render_all(&c));
}

/// T-15/T-23 for `after`: a length is not a duration (`5m` is metres, not minutes), and a
/// literal delay out of range is E0226 like every other duration.
#[test]
fn after_takes_a_duration_not_a_length() {
    let src = "import \"mindart\"\n\nprogram P on MinDART {\n    initial state S {\n        behavior B priority 1 after 5m {\n            wait 1s\n        }\n    }\n}\n";
    let c = check_str("test.mbl", src);
    insta::assert_snapshot!(render_all(&c));
}

#[test]
fn after_delay_is_constant_and_in_range() {
    let after = |d: &str| {
        format!("import \"mindart\"\n\nprogram P on MinDART {{\n    var n: int = 0\n    initial state S {{\n        behavior B priority 1 after {d} {{\n            n = n + 1\n        }}\n    }}\n}}\n")
    };
    assert_eq!(codes(&after("-1s")), ["E0226"]);
    assert_eq!(codes(&after("5000000s")), ["E0226"]);
    assert_eq!(codes(&after("2min + 30s")), Vec::<&str>::new());
    assert_eq!(codes(&after("n * 1s")), ["E0211"]);
}

#[test]
fn t23_every_site_is_checked() {
    let deadline = |d: &str| {
        format!("import \"mindart\"\n\nprogram P on MinDART {{\n    initial state S {{\n        behavior B priority 1 always deadline {d} {{\n            wait 1s\n        }}\n    }}\n}}\n")
    };
    assert_eq!(codes(&deadline("-1s")), ["E0226"]);
    assert_eq!(codes(&deadline("5000000s")), ["E0226"]);
    assert_eq!(codes(&deadline("(1s - 2s) * 3")), ["E0226"]);
    assert_eq!(codes(&deadline("1s - 500ms")), Vec::<&str>::new());
    assert_eq!(
        codes(&prog(
            "",
            "            repeat -5 {\n                wait 1s\n            }"
        )),
        ["E0226"]
    );
    assert_eq!(
        codes(&prog("", "            drive(1, 1) for -2s")),
        ["E0226"]
    );
    let platform = "platform Q {\n    device d\n    op f() uses d takes -5s\n}\n";
    assert_eq!(codes(platform), ["E0226"]);
    let platform = "platform Q {\n    device d stateful restore 0s - 1ms\n}\n";
    assert_eq!(codes(platform), ["E0226"]);
}

/// S-4: a quantity's number is a 64-bit int at most (it printed back as another number).
#[test]
fn s4_quantity_beyond_64_bits_is_e0107() {
    assert_eq!(
        codes(&prog("", "            wait 18446744073709551615ms")),
        ["E0107"]
    );
    assert_eq!(
        codes(&prog("", "            wait 9223372036854775807ms")),
        ["E0226"]
    );
}

/// Locals were a linear scan per lookup (40,000 `let`: 1.9 s in release); now a map. Not a
/// timing target (that is the criterion bench of `docs/benchmarks.md`) but the shape of the
/// cost: four times the locals must cost well under the sixteen times a quadratic scan takes
/// (best of three runs each, so a loaded machine does not decide it).
#[test]
fn t19_many_locals_check_in_near_linear_time() {
    let time = |n: usize| {
        let body: Vec<String> = (0..n)
            .map(|i| format!("            let v{i} = {i}"))
            .collect();
        let src = prog("", &body.join("\n"));
        (0..3)
            .map(|_| {
                let t = std::time::Instant::now();
                let c = check_str("test.mbl", &src);
                assert!(!c.has_errors(), "{}", render_all(&c));
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let (small, big) = (time(10_000), time(40_000));
    assert!(
        big < 10.0 * small,
        "10,000 locals: {small:.3} s, 40,000: {big:.3} s"
    );
    // Shadowing inside a nested block is still refused.
    let src = prog(
        "",
        "            let a = 1\n            if true {\n                let a = 2\n            }",
    );
    assert_eq!(codes(&src), ["E0203"]);
}

/// W0412/W0413 "declared here" ended after the newline and the next line's indentation: a
/// span ends at its last token.
#[test]
fn w0413_declared_here_ends_at_the_declaration() {
    let src = prog(
        "    var unread: bool = false\n    param unused: duration = 1s",
        "            wait 1s",
    );
    let c = mindart_lang::pipeline::compile_str("test.mbl", &src, &[]);
    let mut seen = Vec::new();
    for d in &c.diagnostics {
        if d.code == "W0413" || d.code == "W0412" {
            seen.push(c.sources.snippet(d.primary.span).to_string());
        }
    }
    seen.sort();
    assert_eq!(
        seen,
        ["param unused: duration = 1s", "var unread: bool = false"]
    );
}

/// T-23 with D-arith: the checker evaluates a literal count with the run-time semantics
/// (`crate::sem`, `i32` wrapping), so a count that wraps to a positive `i32` is accepted as
/// the count the interpreter and the firmware run (10 here), and one that wraps negative is
/// refused; the folder, the timing model and the runtime agree on both.
#[test]
fn t23_counts_are_checked_as_the_i32_they_wrap_to() {
    let rep = |n: &str| {
        prog(
            "",
            &format!("            repeat {n} {{\n                wait 1s\n            }}"),
        )
    };
    assert_eq!(
        codes(&rep("0 - 2147483647 - 2147483647 + 8")),
        Vec::<&str>::new()
    );
    assert_eq!(codes(&rep("2147483647 + 1")), ["E0226"]);
}

/// T-23: the run-time `repeat` counter is an `i32`, so a literal count above `i32::MAX` (a
/// real one, which is also a type error, E0207; an int literal wraps first) is refused
/// rather than run a different number of times than written.
#[test]
fn t23_count_above_i32_max_is_e0226() {
    let rep = |n: &str| {
        prog(
            "",
            &format!("            repeat {n} {{\n                wait 1s\n            }}"),
        )
    };
    assert!(codes(&rep("3000000000.0")).contains(&"E0226"));
    assert_eq!(codes(&rep("2147483647")), Vec::<&str>::new());
}

/// Thousands of misspelled uses among thousands of locals searched every local for each
/// did-you-mean (quadratic in the file). The search has a per-compilation budget (CLI-3): the
/// first typos get their suggestion, the rest the plain help, and every one is still E0204.
#[test]
fn cli3_did_you_mean_has_a_budget() {
    let n = 4_000;
    let mut body: Vec<String> = (0..n)
        .map(|i| format!("            let count_of_{i:05} = {i}"))
        .collect();
    body.extend((0..n).map(|i| format!("            let u{i} = count_of_{i:05}x")));
    let c = check_str("test.mbl", &prog("", &body.join("\n")));
    let e0204: Vec<_> = c.diagnostics.iter().filter(|d| d.code == "E0204").collect();
    assert_eq!(e0204.len(), n);
    let helps: Vec<&str> = e0204.iter().filter_map(|d| d.help.as_deref()).collect();
    assert_eq!(
        helps.first().copied(),
        Some("did you mean `count_of_00000`?")
    );
    assert!(
        helps
            .last()
            .is_some_and(|h| h.starts_with("declare it first")),
        "{:?}",
        helps.last()
    );
}

/// E0219 listed every state of the program in its help, once per bad `goto`.
#[test]
fn cli3_unknown_state_help_lists_at_most_twenty_states() {
    let mut s = String::from("import \"mindart\"\n\nprogram P on MinDART {\n");
    for i in 0..300 {
        let init = if i == 0 { "initial " } else { "" };
        s.push_str(&format!(
            "    {init}state S{i} {{\n        behavior B priority 1 always {{\n            goto Nowhere{i}\n        }}\n    }}\n"
        ));
    }
    s.push_str("}\n");
    let c = check_str("test.mbl", &s);
    let helps: Vec<&str> = c
        .diagnostics
        .iter()
        .filter(|d| d.code == "E0219")
        .filter_map(|d| d.help.as_deref())
        .collect();
    assert_eq!(helps.len(), 300);
    for h in helps {
        assert!(h.len() < 300, "{h}");
        assert!(h.ends_with("and 280 more"), "{h}");
    }
}
