//! Every diagnostic the checker emits (E0201-E0225, W0401-W0403): a small failing program with
//! an insta snapshot of its human and JSON rendering, and the fixed variant checking clean.
//! Test names carry the rule of `docs/spec.md` they pin.

use mindart_lang::check::{check_path, check_str, Compilation};
use mindart_lang::diag;

fn check(src: &str) -> Compilation {
    check_str("test.mbl", src)
}

fn render_all(c: &Compilation) -> String {
    let mut out = String::new();
    for d in &c.diagnostics {
        out.push_str(&diag::render(d, &c.sources, false));
        out.push_str(&diag::to_json(d, &c.sources));
        out.push_str("\n\n");
    }
    out
}

/// Check `src`, assert that `code` is among its diagnostics, return the rendering.
fn fails(code: &str, src: &str) -> String {
    let c = check(src);
    assert!(
        c.diagnostics.iter().any(|d| d.code == code),
        "expected {code}, got:\n{}",
        render_all(&c)
    );
    if code.starts_with('E') {
        assert!(
            c.checked.is_none(),
            "an error must withhold the checked program"
        );
    }
    for d in &c.diagnostics {
        assert!(d.help.is_some(), "{} has no help", d.code);
    }
    render_all(&c)
}

/// Check `src` and assert that it has no diagnostics at all.
fn clean(src: &str) {
    let c = check(src);
    assert!(
        c.diagnostics.is_empty(),
        "expected no diagnostics:\n{}",
        render_all(&c)
    );
    assert!(c.checked.is_some());
}

/// A program on the stdlib platform: `members` before the states, `body` inside the behavior
/// `Wander` of the initial state `Search`.
fn prog(members: &str, body: &str) -> String {
    format!(
        "import \"mindart\"\n\nprogram P on MinDART {{\n{members}\n    initial state Search {{\n        behavior Wander priority 1 always {{\n{body}\n        }}\n    }}\n}}\n"
    )
}

// ---- imports (W-13, W-14) -------------------------------------------------------------------

#[test]
fn w13_unknown_stdlib_module() {
    let bad = "import \"mindrt\"\n\nplatform R {\n    sensor s: bool\n}\n";
    insta::assert_snapshot!(fails("E0201", bad));
    clean("import \"mindart\"\n\nplatform R {\n    sensor s: bool\n}\n");
}

fn redact(s: &str, dir: &std::path::Path) -> String {
    let d = dir.display().to_string();
    let canon = std::fs::canonicalize(dir)
        .map(|p| p.display().to_string())
        .unwrap_or_else(|_| d.clone());
    s.replace(&canon, "[DIR]").replace(&d, "[DIR]")
}

#[test]
fn w13_missing_file_names_the_path_tried() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("main.mbl");
    std::fs::write(
        &root,
        "import \"lib/arena.mbl\"\n\nplatform R {\n    sensor s: bool\n}\n",
    )
    .unwrap();
    let c = check_path(&root).unwrap();
    assert!(c.diagnostics.iter().any(|d| d.code == "E0201"));
    let out = redact(&render_all(&c), dir.path());
    assert!(out.contains("[DIR]/lib/arena.mbl"), "{out}");
    // The rendered OS error text differs between systems; keep the snapshot to our words.
    let d = &c.diagnostics[0];
    insta::assert_snapshot!(format!("{}\n{}\n{:?}", d.code, d.message, d.help));
    std::fs::create_dir(dir.path().join("lib")).unwrap();
    std::fs::write(
        dir.path().join("lib/arena.mbl"),
        "platform Arena {\n    sensor t: bool\n}\n",
    )
    .unwrap();
    let c = check_path(&root).unwrap();
    assert!(c.diagnostics.is_empty(), "{}", render_all(&c));
}

#[test]
fn w14_import_cycle_labels_both_imports() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("a.mbl"),
        "import \"b.mbl\"\n\nplatform A {\n    sensor s: bool\n}\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("b.mbl"),
        "import \"a.mbl\"\n\nplatform B {\n    sensor t: bool\n}\n",
    )
    .unwrap();
    let c = check_path(&dir.path().join("a.mbl")).unwrap();
    let d = c
        .diagnostics
        .iter()
        .find(|d| d.code == "E0202")
        .expect("E0202");
    assert_eq!(d.secondary.len(), 1, "a label on the other import");
    assert_ne!(d.primary.span.file, d.secondary[0].span.file);
    insta::assert_snapshot!(redact(&render_all(&c), dir.path()));
    // Fixed: b no longer imports a.
    std::fs::write(
        dir.path().join("b.mbl"),
        "platform B {\n    sensor t: bool\n}\n",
    )
    .unwrap();
    let c = check_path(&dir.path().join("a.mbl")).unwrap();
    assert!(c.diagnostics.is_empty(), "{}", render_all(&c));
}

#[test]
fn w14_file_importing_itself_is_a_cycle() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("a.mbl"),
        "import \"a.mbl\"\n\nplatform A {\n    sensor s: bool\n}\n",
    )
    .unwrap();
    let c = check_path(&dir.path().join("a.mbl")).unwrap();
    assert!(
        c.diagnostics.iter().any(|d| d.code == "E0202"),
        "{}",
        render_all(&c)
    );
}

// ---- names (W-1, T-4) -----------------------------------------------------------------------

#[test]
fn w1_duplicate_var_labels_the_first() {
    insta::assert_snapshot!(fails(
        "E0203",
        &prog(
            "    var count: int = 0\n    var count: int = 1\n",
            "            drive(0.5, 0.5) for 1s"
        )
    ));
    clean(&prog(
        "    var count: int = 0\n    var total: int = 1\n",
        "            drive(0.5, 0.5) for 1s",
    ));
}

#[test]
fn w1_program_param_clashing_with_platform_member() {
    let out = fails(
        "E0203",
        &prog(
            "    param camera: int = 1\n",
            "            drive(0.5, 0.5) for 1s",
        ),
    );
    // The first declaration is in the stdlib: shown as a note with its file.
    assert!(out.contains("<stdlib>/mindart.mbl"), "{out}");
    insta::assert_snapshot!(out);
}

#[test]
fn w1_duplicate_behavior_and_state_names() {
    let bad = "import \"mindart\"\n\nprogram P on MinDART {\n    initial state A {\n        behavior B priority 1 always {\n            goto A\n        }\n        behavior B priority 2 always {\n            wait 1s\n        }\n    }\n    state A {\n        behavior C priority 1 always {\n            wait 1s\n        }\n    }\n}\n";
    let c = check(bad);
    let dups = c.diagnostics.iter().filter(|d| d.code == "E0203").count();
    assert_eq!(dups, 2, "{}", render_all(&c));
    insta::assert_snapshot!(render_all(&c));
}

#[test]
fn t19_local_may_not_shadow() {
    insta::assert_snapshot!(fails(
        "E0203",
        &prog("", "            let x = 1\n            if x > 0 {\n                let x = 2\n            }")
    ));
    clean(&prog("", "            let x = 1\n            if x > 0 {\n                let y = x + 2\n            }"));
}

#[test]
fn t4_undefined_name_suggests() {
    insta::assert_snapshot!(fails(
        "E0204",
        &prog(
            "",
            "            if ir_frnt {\n                drive(0, 0)\n            }"
        )
    ));
    clean(&prog(
        "",
        "            if ir_front {\n                drive(0, 0)\n            }",
    ));
}

#[test]
fn t4_let_is_block_local() {
    let out = fails(
        "E0204",
        &prog("", "            if ir_front {\n                let speed = 0.5\n            }\n            drive(speed, speed)"),
    );
    insta::assert_snapshot!(out);
}

#[test]
fn t8_if_let_binds_in_then_block_only() {
    let out = fails(
        "E0204",
        &prog(
            "    var fix: option<pose> = none\n",
            "            if let p = fix {\n                turn(p.theta)\n            } else {\n                turn(p.theta)\n            }",
        ),
    );
    insta::assert_snapshot!(out);
}

#[test]
fn w15_unknown_platform_hints_at_the_stdlib_import() {
    let bad = "program P on MinDART {\n    initial state S {\n        behavior B priority 1 always {\n            wait 1s\n        }\n    }\n}\n";
    insta::assert_snapshot!(fails("E0204", bad));
    clean(&format!("import \"mindart\"\n\n{bad}"));
}

#[test]
fn t1_unknown_type() {
    insta::assert_snapshot!(fails(
        "E0205",
        &prog(
            "    var heading: angel = 0deg\n",
            "            turn(heading)"
        )
    ));
    clean(&prog(
        "    var heading: angle = 0deg\n",
        "            turn(heading)",
    ));
}

#[test]
fn t8_option_used_as_value() {
    let out = fails(
        "E0206",
        &prog(
            "",
            "            let b: option<angle> = none\n            lock camera, turret {\n                b = find_beacon()\n            }\n            turn(b)",
        ),
    );
    insta::assert_snapshot!(out);
    clean(&prog(
        "",
        "            let b: option<angle> = none\n            lock camera, turret {\n                b = find_beacon()\n            }\n            if let a = b {\n                turn(a)\n            }",
    ));
}

#[test]
fn t18_condition_must_be_bool() {
    insta::assert_snapshot!(fails(
        "E0206",
        &prog(
            "    var n: int = 0\n",
            "            if n {\n                wait 1s\n            }"
        )
    ));
    clean(&prog(
        "    var n: int = 0\n",
        "            if n > 0 {\n                wait 1s\n            }",
    ));
}

#[test]
fn t8_none_needs_a_type() {
    insta::assert_snapshot!(fails(
        "E0206",
        &prog("", "            let b = none\n            wait 1s")
    ));
    clean(&prog(
        "",
        "            let b: option<angle> = none\n            wait 1s",
    ));
}

#[test]
fn t8_if_let_needs_an_option() {
    insta::assert_snapshot!(fails(
        "E0206",
        &prog(
            "    var at: pos = (0m, 0m)\n",
            "            if let p = at {\n                wait 1s\n            }"
        )
    ));
}

#[test]
fn t12_let_of_a_unit_call() {
    insta::assert_snapshot!(fails(
        "E0206",
        &prog("", "            let r = aim_turret(0deg)")
    ));
}

#[test]
fn t10_bearing_needs_a_pose() {
    insta::assert_snapshot!(fails(
        "E0206",
        &prog(
            "    param home: pos = (0m, 0m)\n",
            "            turn(bearing(home, home))"
        )
    ));
    clean(&prog(
        "    param home: pos = (0m, 0m)\n    var fix: option<pose> = none\n",
        "            if let p = fix {\n                turn(bearing(p, home))\n            }",
    ));
}

#[test]
fn t7_length_plus_duration() {
    insta::assert_snapshot!(fails(
        "E0207",
        &prog("", "            drive(0.5, 0.5) for 1s + 20cm")
    ));
    clean(&prog("", "            drive(0.5, 0.5) for 1s + 200ms"));
}

#[test]
fn t5_length_over_duration_is_no_speed() {
    let out = fails(
        "E0207",
        &prog("    param leg: length = 2m\n    param leg_time: duration = 4s\n    var v: real = 0.0\n", "            v = leg / leg_time"),
    );
    assert!(out.contains("speeds are not a type in MBL"), "{out}");
    insta::assert_snapshot!(out);
    clean(&prog(
        "    param leg: length = 2m\n    param leg_time: duration = 4s\n    var v: real = 0.0\n",
        "            v = leg / 1m",
    ));
}

#[test]
fn t5_length_times_length() {
    insta::assert_snapshot!(fails(
        "E0207",
        &prog(
            "    param leg: length = 2m\n    var area: length = 0m\n",
            "            area = leg * leg"
        )
    ));
    clean(&prog(
        "    param leg: length = 2m\n    var area: length = 0m\n",
        "            area = leg * 2",
    ));
}

#[test]
fn t3_number_where_a_duration_is_expected() {
    insta::assert_snapshot!(fails("E0207", &prog("", "            wait 2")));
    clean(&prog("", "            wait 2s"));
}

#[test]
fn t6_comparison_of_different_dimensions() {
    insta::assert_snapshot!(fails(
        "E0207",
        &prog("    param home: pos = (0m, 0m)\n    var fix: option<pose> = none\n",
            "            if let p = fix {\n                if distance(p, home) < 1s {\n                    wait 1s\n                }\n            }")
    ));
}

#[test]
fn w8_lock_of_an_actuator() {
    insta::assert_snapshot!(fails(
        "E0208",
        &prog(
            "",
            "            lock drive {\n                drive(0.5, 0.5) for 1s\n            }"
        )
    ));
    clean(&prog(
        "",
        "            lock camera {\n                drive(0.5, 0.5) for 1s\n            }",
    ));
}

#[test]
fn t4_sensor_called_like_a_function() {
    insta::assert_snapshot!(fails(
        "E0208",
        &prog(
            "",
            "            if ir_front() {\n                wait 1s\n            }"
        )
    ));
}

#[test]
fn t12_wrong_arity() {
    insta::assert_snapshot!(fails("E0209", &prog("", "            drive(0.5) for 1s")));
    clean(&prog("", "            drive(0.5, 0.5) for 1s"));
}

#[test]
fn t11_op_call_inside_an_expression() {
    insta::assert_snapshot!(fails(
        "E0210",
        &prog(
            "",
            "            if let p = localize() {\n                turn(p.theta)\n            }"
        )
    ));
    clean(&prog(
        "",
        "            let fix = localize()\n            if let p = fix {\n                turn(p.theta)\n            }",
    ));
}

#[test]
fn t11_pop_inside_an_expression() {
    insta::assert_snapshot!(fails(
        "E0210",
        &prog(
            "    var seen: stack<pos, 3>\n    var d: length = 0m\n",
            "            d = distance(seen.pop(), seen.top())"
        )
    ));
    clean(&prog(
        "    var seen: stack<pos, 3>\n    var d: length = 0m\n",
        "            let a = seen.pop()\n            d = distance(a, seen.top())",
    ));
}

#[test]
fn t15_deadline_reads_a_var() {
    let members = "    var slack: duration = 2s\n";
    let bad = format!(
        "import \"mindart\"\n\nprogram P on MinDART {{\n{members}\n    initial state S {{\n        behavior Stop priority 2 when ir_front deadline slack {{\n            drive(0, 0)\n        }}\n    }}\n}}\n"
    );
    insta::assert_snapshot!(fails("E0211", &bad));
    clean(&bad.replace("var slack", "param slack"));
}

#[test]
fn t16_param_default_uses_a_later_param() {
    insta::assert_snapshot!(fails(
        "E0211",
        &prog(
            "    param a: duration = b + 1s\n    param b: duration = 2s\n",
            "            wait a"
        )
    ));
    clean(&prog(
        "    param b: duration = 2s\n    param a: duration = b + 1s\n",
        "            wait a",
    ));
}

#[test]
fn t15_takes_with_random() {
    let bad = "platform R {\n    device arm\n    op lift() uses arm takes random(1s, 2s)\n}\n";
    insta::assert_snapshot!(fails("E0211", bad));
    clean("platform R {\n    device arm\n    op lift() uses arm takes 2s\n}\n");
}

#[test]
fn t14_stack_capacity_out_of_range() {
    insta::assert_snapshot!(fails(
        "E0212",
        &prog("    var seen: stack<pos, 0>\n", "            wait 1s")
    ));
    fails(
        "E0212",
        &prog("    var seen: stack<pos, 65>\n", "            wait 1s"),
    );
    clean(&prog(
        "    var seen: stack<pos, 64>\n",
        "            wait 1s",
    ));
}

#[test]
fn t13_nested_option() {
    insta::assert_snapshot!(fails(
        "E0212",
        &prog(
            "    var x: option<option<pos>> = none\n",
            "            wait 1s"
        )
    ));
    clean(&prog(
        "    var x: option<pos> = none\n",
        "            wait 1s",
    ));
}

#[test]
fn t14_stack_outside_a_var() {
    insta::assert_snapshot!(fails(
        "E0212",
        &prog(
            "    param seen: stack<pos, 3> = none\n",
            "            wait 1s"
        )
    ));
}

#[test]
fn t20_assign_to_param() {
    insta::assert_snapshot!(fails(
        "E0213",
        &prog(
            "    param revisit: duration = 30s\n",
            "            revisit = 10s"
        )
    ));
    clean(&prog(
        "    var revisit: duration = 30s\n",
        "            revisit = 10s",
    ));
}

#[test]
fn t20_assign_to_sensor() {
    let out = fails("E0213", &prog("", "            ir_front = false"));
    assert!(out.contains("cannot assign to sensor"), "{out}");
    insta::assert_snapshot!(out);
}

#[test]
fn t9_pos_has_no_theta() {
    insta::assert_snapshot!(fails(
        "E0214",
        &prog(
            "",
            "            let p: pos = (1m, 2m)\n            turn(p.theta)"
        )
    ));
    clean(&prog(
        "",
        "            let p: pose = (1m, 2m, 90deg)\n            turn(p.theta)",
    ));
}

#[test]
fn t17_unknown_stack_method() {
    insta::assert_snapshot!(fails(
        "E0214",
        &prog(
            "    var seen: stack<pos, 3>\n",
            "            if seen.is_empty() {\n                wait 1s\n            }"
        )
    ));
    clean(&prog(
        "    var seen: stack<pos, 3>\n",
        "            if seen.empty() {\n                wait 1s\n            }",
    ));
}

#[test]
fn t22_stack_is_not_a_value() {
    insta::assert_snapshot!(fails(
        "E0215",
        &prog(
            "    var seen: stack<pos, 3>\n",
            "            let last = seen"
        )
    ));
    clean(&prog(
        "    var seen: stack<pos, 3>\n",
        "            let n = seen.len()",
    ));
}

#[test]
fn w3_no_initial_state() {
    let bad = "import \"mindart\"\n\nprogram P on MinDART {\n    state S {\n        behavior B priority 1 always {\n            wait 1s\n        }\n    }\n}\n";
    insta::assert_snapshot!(fails("E0216", bad));
    clean(&bad.replace("    state S", "    initial state S"));
}

#[test]
fn w3_two_initial_states() {
    let bad = "import \"mindart\"\n\nprogram P on MinDART {\n    initial state A {\n        behavior B priority 1 always {\n            goto C\n        }\n    }\n    initial state C {\n        behavior D priority 1 always {\n            goto A\n        }\n    }\n}\n";
    insta::assert_snapshot!(fails("E0217", bad));
    clean(&bad.replace("    initial state C", "    state C"));
}

#[test]
fn w2_duplicate_priority() {
    let bad = "import \"mindart\"\n\nprogram P on MinDART {\n    initial state S {\n        behavior Avoid priority 1 when bump_front {\n            drive(-0.5, -0.5) for 1s\n        }\n        behavior Wander priority 1 always {\n            drive(0.5, 0.5) for 1s\n        }\n    }\n}\n";
    insta::assert_snapshot!(fails("E0218", bad));
    clean(&bad.replace("Avoid priority 1", "Avoid priority 2"));
}

#[test]
fn w4_goto_unknown_state() {
    let bad = "import \"mindart\"\n\nprogram P on MinDART {\n    initial state S {\n        behavior B priority 1 always {\n            goto Hom\n        }\n    }\n    state Home {\n        behavior R priority 1 always {\n            goto S\n        }\n    }\n}\n";
    insta::assert_snapshot!(fails("E0219", bad));
    clean(&bad.replace("goto Hom\n", "goto Home\n"));
}

#[test]
fn w7_loop_without_yield_point() {
    insta::assert_snapshot!(fails(
        "E0220",
        &prog(
            "",
            "            loop {\n                drive(0.5, 0.5)\n            }"
        )
    ));
    clean(&prog("", "            loop {\n                drive(0.5, 0.5)\n                wait 100ms\n            }"));
}

#[test]
fn w7_timed_op_and_nested_branches_are_yield_points() {
    clean(&prog(
        "",
        "            loop {\n                turn(10deg)\n            }",
    ));
    clean(&prog("", "            loop {\n                if ir_front {\n                    wait 1s\n                } else {\n                    drive(1, 1) for 1s\n                }\n            }"));
}

#[test]
fn w5_missing_trigger() {
    let bad = "import \"mindart\"\n\nprogram P on MinDART {\n    initial state S {\n        behavior Wander priority 1 {\n            drive(0.5, 0.5) for 1s\n        }\n    }\n}\n";
    let out = fails("E0221", bad);
    assert!(out.contains("add `always`"), "{out}");
    insta::assert_snapshot!(out);
    clean(&bad.replace("priority 1 {", "priority 1 always {"));
}

#[test]
fn w6_preserves_a_stateless_device() {
    let bad = "import \"mindart\"\n\nprogram P on MinDART {\n    initial state S {\n        behavior Look priority 1 always preserves camera {\n            lock camera, turret {\n                aim_turret(0deg)\n            }\n        }\n    }\n}\n";
    insta::assert_snapshot!(fails("E0222", bad));
    clean(&bad.replace("preserves camera", "preserves turret"));
}

#[test]
fn t21_for_needs_an_actuator() {
    insta::assert_snapshot!(fails("E0223", &prog("", "            turn(90deg) for 1s")));
    clean(&prog(
        "",
        "            turn(90deg)\n            drive(0.5, 0.5) for 1s",
    ));
}

#[test]
fn w15_two_programs() {
    let one = prog("", "            wait 1s");
    let bad = format!("{one}\nprogram Q on MinDART {{\n    initial state I {{\n        behavior R priority 1 always {{\n            wait 1s\n        }}\n    }}\n}}\n");
    insta::assert_snapshot!(fails("E0224", &bad));
    clean(&one);
}

#[test]
fn w16_nothing_to_check() {
    insta::assert_snapshot!(fails("E0225", "import \"mindart\"\n\nplatform A {\n    sensor s: bool\n}\nplatform B {\n    sensor t: bool\n}\n"));
    clean("platform A {\n    sensor s: bool\n}\n");
}

#[test]
fn w12_unreachable_state() {
    let bad = "import \"mindart\"\n\nprogram P on MinDART {\n    initial state S {\n        behavior B priority 1 always {\n            wait 1s\n        }\n    }\n    state Home {\n        behavior R priority 1 always {\n            goto S\n        }\n    }\n}\n";
    let c = check(bad);
    assert!(c.checked.is_some(), "a warning keeps the checked program");
    insta::assert_snapshot!(fails("W0401", bad));
    clean(&bad.replace("wait 1s\n", "goto Home\n"));
}

#[test]
fn w11_goto_inside_lock() {
    let bad = "import \"mindart\"\n\nprogram P on MinDART {\n    initial state S {\n        behavior B priority 1 always {\n            lock camera, turret {\n                let f = localize()\n                goto Home\n            }\n        }\n    }\n    state Home {\n        behavior R priority 1 always {\n            goto S\n        }\n    }\n}\n";
    let out = fails("W0402", bad);
    assert!(out.contains("the lock is released when the state switches at the end of the tick"));
    insta::assert_snapshot!(out);
    clean(&bad.replace(
        "                goto Home\n            }\n",
        "            }\n            goto Home\n",
    ));
}

#[test]
fn w17_statement_without_effect() {
    insta::assert_snapshot!(fails(
        "W0403",
        &prog("    var seen: stack<pos, 3>\n", "            seen.top()")
    ));
    clean(&prog(
        "    var seen: stack<pos, 3>\n",
        "            seen.pop()",
    ));
}

/// Every page `lang/explain/E02*.md` / `W040*.md`: its example fails with its code and its
/// fixed version has no errors.
#[test]
fn explain_pages_examples_fail_and_fixed_pass() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("explain");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        if !(name.starts_with("E02") || name.starts_with("W040")) || name == "E0202" {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.starts_with(&format!("# {name}: ")),
            "{name}: title line"
        );
        let blocks: Vec<&str> = text
            .split("```mbl\n")
            .skip(1)
            .map(|b| b.split("```").next().unwrap())
            .collect();
        assert_eq!(blocks.len(), 2, "{name}: an example and a fixed example");
        let bad = check(blocks[0]);
        assert!(
            bad.diagnostics.iter().any(|d| d.code == name),
            "{name}: example does not fail with its code:\n{}",
            render_all(&bad)
        );
        let good = check(blocks[1]);
        assert!(
            !good
                .diagnostics
                .iter()
                .any(|d| d.is_error() || d.code == name),
            "{name}: fixed example still fails:\n{}",
            render_all(&good)
        );
        seen += 1;
    }
    assert!(seen >= 27, "only {seen} pages");
}
