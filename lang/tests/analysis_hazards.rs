//! The whole pipeline (check → lower → analyze) on the hazard examples: every failing example
//! fails with exactly its code, every fixed one is clean, and each hazard's diagnostics are
//! pinned by snapshot, human and JSON (rules H-inversion, H-deadline, H-reentrancy,
//! H-deadlock, H-race, H-relock). Also the forager's report and `--set` errors (E0601-E0603).

use mindart_lang::analysis::{self, Analysis};
use mindart_lang::check;
use mindart_lang::diag::{self, Diagnostic};
use mindart_lang::ir::{self, Module};
use mindart_lang::source::SourceMap;

fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

struct Run {
    sources: SourceMap,
    module: Module,
    analysis: Analysis,
    /// Checker and analysis diagnostics together, sorted.
    diags: Vec<Diagnostic>,
}

fn run_src(
    name: &str,
    src: &str,
    overrides: &[String],
) -> Result<Run, (SourceMap, Vec<Diagnostic>)> {
    let c = check::check_str(name, src);
    let mut sources = c.sources;
    let Some(checked) = c.checked else {
        return Err((sources, c.diagnostics));
    };
    let module = match ir::lower::lower(&checked, &mut sources, overrides) {
        Ok(m) => m,
        Err(e) => return Err((sources, e)),
    };
    let analysis = analysis::analyze(&module);
    let mut diags = c.diagnostics;
    diags.extend(analysis.diagnostics.iter().cloned());
    diag::sort(&mut diags);
    Ok(Run {
        sources,
        module,
        analysis,
        diags,
    })
}

fn run_file(rel: &str) -> Run {
    let text = std::fs::read_to_string(root().join(rel)).unwrap_or_default();
    match run_src(rel, &text, &[]) {
        Ok(r) => r,
        Err((s, d)) => panic!("{rel} does not check:\n{}", rendered(&d, &s)),
    }
}

fn rendered(diags: &[Diagnostic], sources: &SourceMap) -> String {
    diags
        .iter()
        .map(|d| diag::render(d, sources, false))
        .collect::<Vec<_>>()
        .join("\n")
}

fn json(diags: &[Diagnostic], sources: &SourceMap) -> String {
    diags
        .iter()
        .map(|d| diag::to_json(d, sources))
        .collect::<Vec<_>>()
        .join("\n")
}

fn codes(r: &Run) -> Vec<&'static str> {
    let mut c: Vec<&str> = r.diags.iter().map(|d| d.code).collect();
    c.sort_unstable();
    c.dedup();
    c
}

fn fail_case(code: &str) {
    let lower = code.to_ascii_lowercase();
    let r = run_file(&format!("examples/hazards/{lower}_fail.mbl"));
    assert_eq!(codes(&r), vec![code], "{}", rendered(&r.diags, &r.sources));
    insta::assert_snapshot!(format!("{lower}_human"), rendered(&r.diags, &r.sources));
    insta::assert_snapshot!(format!("{lower}_json"), json(&r.diags, &r.sources));
    let fixed = run_file(&format!("examples/hazards/{lower}_fixed.mbl"));
    assert!(
        fixed.diags.is_empty(),
        "{lower}_fixed is not clean:\n{}",
        rendered(&fixed.diags, &fixed.sources)
    );
}

/// Rule H-inversion.
#[test]
fn h_inversion_e0301_example() {
    fail_case("E0301");
}

/// Rule H-deadline: the paper's 5 s atomic scan against a 1 s deadline.
#[test]
fn h_deadline_e0302_example() {
    fail_case("E0302");
}

/// Rule H-reentrancy: the paper's turret.
#[test]
fn h_reentrancy_e0303_example() {
    fail_case("E0303");
}

/// Rule H-deadlock.
#[test]
fn h_deadlock_e0304_example() {
    fail_case("E0304");
}

/// Rule H-race.
#[test]
fn h_race_e0305_example() {
    fail_case("E0305");
}

/// Rule H-relock.
#[test]
fn h_relock_e0306_example() {
    fail_case("E0306");
}

/// H-deadline: the faithful paper forager is rejected with E0302 (and the other hazards its
/// comment lists).
#[test]
fn h_deadline_paper_forager_is_rejected() {
    let r = run_file("examples/hazards/paper_forager.mbl");
    let c = codes(&r);
    assert!(c.contains(&"E0302"), "{c:?}");
    insta::assert_snapshot!("paper_forager_codes", format!("{c:?}"));
    insta::assert_snapshot!("paper_forager_human", rendered(&r.diags, &r.sources));
    insta::assert_snapshot!("paper_forager_json", json(&r.diags, &r.sources));
}

/// The forager checks clean, and its report (priorities, ceilings, B(H), slack) is pinned.
#[test]
fn h_block_forager_is_clean_and_reported() {
    let r = run_file("examples/forager.mbl");
    assert!(r.diags.is_empty(), "{}", rendered(&r.diags, &r.sources));
    insta::assert_snapshot!("forager_report_text", r.analysis.report_text(&r.module));
    insta::assert_json_snapshot!("forager_report_json", r.analysis.report_json(&r.module));
}

const SET_PROGRAM: &str = r#"import "mindart"

program P on MinDART {
    param speed: real = 0.8
    param count: int = 2
    initial state S {
        behavior Go priority 1 always {
            repeat count {
                drive(speed, speed) for localize_time
            }
        }
    }
}
"#;

fn set_errors(overrides: &[&str]) -> (SourceMap, Vec<Diagnostic>) {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    match run_src("set.mbl", SET_PROGRAM, &o) {
        Ok(r) => panic!("no error; module params {:?}", r.module.params),
        Err(e) => e,
    }
}

#[test]
fn set_applies_overrides_to_params_and_bounds() {
    let o = vec![
        "localize_time=18s".to_string(),
        "count=3".into(),
        "speed=1".into(),
    ];
    let r =
        run_src("set.mbl", SET_PROGRAM, &o).unwrap_or_else(|(s, d)| panic!("{}", rendered(&d, &s)));
    let p = |n: &str| {
        r.module
            .params
            .iter()
            .find(|p| p.name == n)
            .map(|p| p.value)
    };
    assert_eq!(p("localize_time"), Some(ir::Value::Num(18.0)));
    assert_eq!(p("count"), Some(ir::Value::Int(3)));
    assert_eq!(p("speed"), Some(ir::Value::Num(1.0)));
    // localize's `takes` and the body's worst case follow the override: 3 x (18 s and the
    // `repeat` back-edge's tick), rule H-time.
    let op = r.module.platform.ops.iter().find(|o| o.name == "localize");
    assert_eq!(op.map(|o| o.takes_ms), Some(18_000));
    assert_eq!(r.module.states[0].behaviors[0].wcet, ir::Bound::Ms(54_300));
}

#[test]
fn set_e0601_unknown_param_suggests() {
    let (s, d) = set_errors(&["localise_time=18s"]);
    assert_eq!(d.iter().map(|d| d.code).collect::<Vec<_>>(), vec!["E0601"]);
    insta::assert_snapshot!(
        "set_e0601",
        format!("{}\n{}", rendered(&d, &s), json(&d, &s))
    );
}

/// `--set`'s did-you-mean is the checker's (`check::suggest`): a swap of two neighbours is
/// one edit, and a name that differs only in case is suggested.
#[test]
fn set_e0601_suggests_like_the_checker() {
    for (typo, want) in [("lcoalize_time=18s", "localize_time"), ("COUNT=3", "count")] {
        let (_, d) = set_errors(&[typo]);
        assert_eq!(d.iter().map(|d| d.code).collect::<Vec<_>>(), vec!["E0601"]);
        assert_eq!(
            d[0].help.as_deref(),
            Some(format!("did you mean `{want}`?").as_str()),
            "{typo}"
        );
    }
}

#[test]
fn set_e0602_wrong_type() {
    let (s, d) = set_errors(&["localize_time=18m", "count=1.5"]);
    assert_eq!(
        d.iter().map(|d| d.code).collect::<Vec<_>>(),
        vec!["E0602", "E0602"]
    );
    insta::assert_snapshot!(
        "set_e0602",
        format!("{}\n{}", rendered(&d, &s), json(&d, &s))
    );
}

#[test]
fn set_e0603_not_a_literal() {
    let (s, d) = set_errors(&["speed", "count=2*3"]);
    assert_eq!(
        d.iter().map(|d| d.code).collect::<Vec<_>>(),
        vec!["E0603", "E0603"]
    );
    insta::assert_snapshot!(
        "set_e0603",
        format!("{}\n{}", rendered(&d, &s), json(&d, &s))
    );
}

/// The lints of rules H-shadow and H-unused, on one program with its platform in the file.
#[test]
fn h_shadow_and_h_unused_lints() {
    let src = r#"platform Bot {
    sensor bump: bool
    sensor light: bool
    actuator drive(left: real, right: real)
    device arm
    device cam
    op look() uses cam takes 100ms
}

program P on Bot {
    param speed: real = 0.8
    param unused_time: duration = 1s
    var backed: bool = false
    resource arm: ceiling
    initial state S {
        behavior Wander priority 2 always {
            drive(speed, speed) for 1s
            look()
        }
        behavior Back priority 1 when bump {
            backed = true
            drive(-0.5, -0.5) for 1s
        }
    }
}
"#;
    let r = run_src("lints.mbl", src, &[]).unwrap_or_else(|(s, d)| panic!("{}", rendered(&d, &s)));
    assert_eq!(codes(&r), vec!["W0410", "W0411", "W0412", "W0413", "W0414"]);
    insta::assert_snapshot!("lints_human", rendered(&r.diags, &r.sources));
}

/// Graphviz views of the forager: the state machine and the resource graph.
#[test]
fn dot_views_of_the_forager() {
    let r = run_file("examples/forager.mbl");
    let fsm = analysis::dot(&r.module, analysis::GraphKind::Fsm);
    assert!(fsm.contains("FindTarget (initial)"), "{fsm}");
    insta::assert_snapshot!("forager_dot_fsm", fsm);
    let res = analysis::dot(&r.module, analysis::GraphKind::Resources);
    assert!(res.contains("FindTarget.OrientToTarget (2)"), "{res}");
    let locks = analysis::dot(&r.module, analysis::GraphKind::Locks);
    assert!(locks.contains("camera"), "{locks}");
}

// ---- issue 11, classes 6 and 7: the precise rules H-reentrancy, H-deadlock and H-race ----
//
// The programs live in `lang/tests/programs/hazards/` (outside `examples/`, so the firmware
// tests do not build them); `runtime/tests/hazards_dynamic.rs` runs the same files and
// confirms each verdict on the interpreter.

fn program(name: &str) -> Run {
    run_file(&format!("lang/tests/programs/hazards/{name}.mbl"))
}

/// Fails with exactly `code`; both renderings of its diagnostics are pinned.
fn fails_with(name: &str, code: &str) {
    let r = program(name);
    assert_eq!(codes(&r), vec![code], "{}", rendered(&r.diags, &r.sources));
    insta::assert_snapshot!(format!("{name}_human"), rendered(&r.diags, &r.sources));
    insta::assert_snapshot!(format!("{name}_json"), json(&r.diags, &r.sources));
}

fn accepted(name: &str) {
    let r = program(name);
    assert!(
        r.diags.is_empty(),
        "{name} is not clean:\n{}",
        rendered(&r.diags, &r.sources)
    );
}

/// Rule H-reentrancy, H-meanwhile: a lower-priority user of the turret runs while Scan is
/// blocked on the camera (class 6: this was missed when only higher users counted). The
/// diagnostic names Sweep and the `lock` Scan blocks at.
#[test]
fn h_reentrancy_lower_priority_user_while_blocked() {
    fails_with("e0303_lower_fail", "E0303");
    let r = program("e0303_lower_fail");
    let d = &r.diags[0];
    assert!(d.message.contains("moved by Sweep"), "{}", d.message);
}

/// Rule H-reentrancy: `preserves` fixes the lower-priority shape (the hazard is real).
#[test]
fn h_reentrancy_lower_priority_user_fixed_by_preserves() {
    accepted("e0303_lower_preserves");
}

/// Rule H-ceiling-only: under `ceiling` everywhere no behavior blocks, and a lower behavior
/// cannot run while Scan is started, so the same shape is not a hazard.
#[test]
fn h_reentrancy_lower_priority_user_under_ceiling_is_accepted() {
    accepted("e0303_lower_ceiling");
}

/// Rule H-deadlock (class 7): opposite lock orders with no suspension point between the two
/// acquisitions cannot close the cycle; the shape of the former `e0304_fail.mbl` is accepted,
/// with the warning W0415 saying what would make it a deadlock.
#[test]
fn h_deadlock_no_preemption_point_between_locks_is_accepted() {
    let r = program("e0304_no_gap");
    assert!(
        !r.diags.iter().any(|d| d.is_error()),
        "{}",
        rendered(&r.diags, &r.sources)
    );
    assert_eq!(codes(&r), vec!["W0415"]);
    insta::assert_snapshot!("e0304_no_gap_human", rendered(&r.diags, &r.sources));
}

/// Rule H-deadlock (a) with H-meanwhile (a V-11 false alarm, minimized): a suspension point
/// between the higher behavior's two locks opens no cycle when no other member can run
/// there (a behavior at a `wait` stays the winner) and the lower member takes both locks in
/// one turn; accepted with W0415.
#[test]
fn h_deadlock_a_gap_in_the_higher_behavior_alone_is_accepted() {
    let r = program("e0304_higher_gap");
    assert_eq!(
        codes(&r),
        vec!["W0415"],
        "{}",
        rendered(&r.diags, &r.sources)
    );
    insta::assert_snapshot!("e0304_higher_gap_human", rendered(&r.diags, &r.sources));
}

/// The same under `inherit` (H-eff-hi while not blocked): the lower behavior inherits from
/// the higher one only while that one is blocked, not while it waits; W0415, no E0304.
#[test]
fn h_deadlock_a_gap_in_the_higher_behavior_alone_is_accepted_under_inherit() {
    let r = program("e0304_higher_gap_inherit");
    assert_eq!(
        codes(&r),
        vec!["W0415"],
        "{}",
        rendered(&r.diags, &r.sources)
    );
}

/// Rules H-meanwhile, H-block-at and H-reentrancy (the V-11 harness' largest false-alarm
/// class, E0303): the higher user waits between two sections on the turret; nobody lower
/// runs during the wait (it stays the D-6 winner, and nobody inherits from it unless it is
/// blocked), so its second `lock` cannot block and no lower user of the turret runs
/// between its two uses. Accepted under `none` and `inherit`.
#[test]
fn h_reentrancy_a_waiting_higher_user_keeps_the_robot() {
    accepted("e0303_wait_keeps_robot_none");
    accepted("e0303_wait_keeps_robot_inherit");
}

/// Rule H-deadlock: blocking on the inner lock while holding the outer one is itself the
/// suspension, when a third behavior can hold the inner resource across a turn.
#[test]
fn h_deadlock_blocking_on_the_inner_lock_is_a_suspension() {
    fails_with("e0304_inner_block_fail", "E0304");
    let r = program("e0304_inner_block_fail");
    let human = rendered(&r.diags, &r.sources);
    assert!(human.contains("Hold can be suspended here"), "{human}");
}

/// Rule H-deadlock on the example: the label points at the preemption point between Sweep's
/// two locks (its non-atomic `aim_turret`).
#[test]
fn h_deadlock_example_names_the_preemption_point() {
    let r = run_file("examples/hazards/e0304_fail.mbl");
    let human = rendered(&r.diags, &r.sources);
    assert!(
        human.contains("Sweep can be suspended here holding `turret` before it takes `camera`"),
        "{human}"
    );
}

/// Rule H-race (class 7): an unlocked atomic op of the lower behavior cannot overlap Look's
/// locked aim (D-6 keeps Fix the winner while it runs; Fix cannot run while Look aims).
#[test]
fn h_race_unlocked_atomic_op_is_not_a_race() {
    accepted("e0305_atomic_ok");
}

/// Rule H-race: an unlocked atomic op of a higher behavior can run while the lower one's
/// non-atomic op is under way inside its lock: that is a race, reported on the atomic use with
/// the interrupted op as the other party.
#[test]
fn h_race_atomic_op_interrupting_an_op_under_way() {
    fails_with("e0305_atomic_fail", "E0305");
    let r = program("e0305_atomic_fail");
    let human = rendered(&r.diags, &r.sources);
    assert!(
        human.contains("Center (priority 1) can be suspended in this op"),
        "{human}"
    );
}

/// `mindartc explain E0303/E0304/E0305`: each page's example is its `examples/hazards/*_fail`
/// program and fails with the code; its fixed version is clean.
#[test]
fn h_reentrancy_h_deadlock_h_race_explain_pages_match_the_examples() {
    for code in ["E0303", "E0304", "E0305"] {
        let page = std::fs::read_to_string(root().join(format!("lang/explain/{code}.md")))
            .unwrap_or_default();
        let blocks: Vec<&str> = page
            .split("```mbl\n")
            .skip(1)
            .filter_map(|b| b.split("```").next())
            .collect();
        assert_eq!(blocks.len(), 2, "{code}: an example and a fixed example");
        let lower = code.to_ascii_lowercase();
        for (block, half) in blocks.iter().zip(["fail", "fixed"]) {
            let file = std::fs::read_to_string(
                root().join(format!("examples/hazards/{lower}_{half}.mbl")),
            )
            .unwrap_or_default();
            let body: String = file
                .lines()
                .skip_while(|l| l.starts_with("//"))
                .map(|l| format!("{l}\n"))
                .collect();
            assert_eq!(*block, body, "{code}: the page's {half} example");
            let r = run_src(&format!("{code}.md"), block, &[])
                .unwrap_or_else(|(s, d)| panic!("{code}: {}", rendered(&d, &s)));
            let got = codes(&r);
            if half == "fail" {
                assert_eq!(got, vec![code], "{code}");
            } else {
                assert!(got.is_empty(), "{code} fixed: {got:?}");
            }
        }
    }
}

/// `mindartc explain W0415` (rule H-closed-cycle): its example warns with W0415 and nothing
/// else; its fixed version (one lock order) is clean.
#[test]
fn h_closed_cycle_w0415_explain_page() {
    let page = std::fs::read_to_string(root().join("lang/explain/W0415.md")).unwrap_or_default();
    let blocks: Vec<&str> = page
        .split("```mbl\n")
        .skip(1)
        .filter_map(|b| b.split("```").next())
        .collect();
    assert_eq!(blocks.len(), 2, "an example and a fixed example");
    let run = |src: &str| {
        run_src("W0415.md", src, &[]).unwrap_or_else(|(s, d)| panic!("{}", rendered(&d, &s)))
    };
    assert_eq!(codes(&run(blocks[0])), vec!["W0415"]);
    let fixed = run(blocks[1]);
    assert!(
        fixed.diags.is_empty(),
        "{}",
        rendered(&fixed.diags, &fixed.sources)
    );
}

/// H-inversion, the derived case (issue 11 class 5): H waits on `camera` (inherit) held by
/// L1, which waits on `turret` (none) held by L2, which M starves. Neither H nor M locks
/// `turret` and M is above L1, so the direct rule does not apply; the bound's inversion does.
#[test]
fn h_inversion_e0301_through_a_chain() {
    let src = r#"import "mindart"
program P on MinDART {
    resource camera: inherit
    resource turret: none
    var go: bool = false
    initial state S {
        behavior H priority 4 when go { lock camera { drive(0, 0) } }
        behavior M priority 3 when go { drive(0.5, 0.5) for 5s }
        behavior L1 priority 2 when go { lock camera { lock turret { wait 100ms } } }
        behavior L2 priority 1 always { lock turret { go = true  wait 1s } }
    }
}
"#;
    let r = run_src("chain.mbl", src, &[]).unwrap_or_else(|(s, d)| panic!("{}", rendered(&d, &s)));
    assert_eq!(codes(&r), vec!["E0301"]);
    insta::assert_snapshot!("e0301_chain_human", rendered(&r.diags, &r.sources));
}
