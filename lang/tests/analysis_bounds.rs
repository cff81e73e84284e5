//! B(H) on hand-computed programs (rules H-block, H-block-start, H-run, H-wcet, H-time, H-tick, H-eff): each
//! test states the numbers and why they are the worst case under rule D-winner.

use mindart_lang::analysis::{self, Analysis, BehaviorFacts};
use mindart_lang::check;
use mindart_lang::ir::{self, Bound, Module};

const PLATFORM: &str = r#"
platform Bench {
    sensor s1: bool
    sensor s2: bool
    sensor s3: bool
    sensor s4: bool
    actuator drive(left: real, right: real)
    device a
    device b
    // `scan` holds `a` for 5 s and cannot be preempted
    op scan() uses a takes 5s atomic
    op survey() uses b takes 5s atomic
    op grab_a() uses a
    op grab_b() uses b
}
"#;

fn analyze(program: &str) -> (Module, Analysis) {
    analyze_src(&format!("{PLATFORM}\n{program}"))
}

fn analyze_src(src: &str) -> (Module, Analysis) {
    let c = check::check_str("bounds.mbl", src);
    let mut sources = c.sources;
    let Some(checked) = c.checked else {
        let msgs: Vec<String> = c
            .diagnostics
            .iter()
            .map(|d| mindart_lang::diag::render(d, &sources, false))
            .collect();
        panic!("does not check:\n{}", msgs.join("\n"));
    };
    let module = match ir::lower::lower(&checked, &mut sources, &[]) {
        Ok(m) => m,
        Err(e) => panic!("does not lower: {e:?}"),
    };
    let a = analysis::analyze(&module);
    (module, a)
}

fn facts<'a>(a: &'a Analysis, name: &str) -> &'a BehaviorFacts {
    a.states[0]
        .behaviors
        .iter()
        .find(|b| b.name == name)
        .unwrap_or_else(|| panic!("no behavior {name}"))
}

fn codes(a: &Analysis) -> Vec<&'static str> {
    let mut c: Vec<&str> = a.errors().map(|d| d.code).collect();
    c.sort_unstable();
    c.dedup();
    c
}

/// Ceiling (SRP): two lower sections on `a` of 300 ms and 700 ms. When H becomes ready at
/// most one of them is in progress (the holder runs at ceiling(a) = 3, so the other cannot
/// start its own), so B(H) = max = 700 ms, not 1000 ms.
#[test]
fn h_block_ceiling_counts_one_section_the_longest() {
    let (_, a) = analyze(
        r#"program P on Bench {
    resource a: ceiling
    initial state S {
        behavior H priority 3 when s1 { lock a { grab_a() } }
        behavior L2 priority 2 when s2 { lock a { grab_a() wait 700ms } }
        behavior L1 priority 1 when s3 { lock a { grab_a() wait 300ms } }
    }
}"#,
    );
    let h = facts(&a, "H");
    assert_eq!(h.blocking, Bound::Ms(700));
    assert_eq!(h.start_blocking, Bound::Ms(700));
    assert_eq!(h.blocking_chain.len(), 1);
    assert_eq!(h.blocking_chain[0].behavior_name, "L2");
    // L2 can be blocked by L1's 300 ms section only.
    assert_eq!(facts(&a, "L2").blocking, Bound::Ms(300));
    assert_eq!(facts(&a, "L1").blocking, Bound::Ms(0));
    assert!(codes(&a).is_empty());
}

/// Ceiling: an atomic 5 s op of L2 (on `b`, not locked) and a 400 ms section of L1 on `a`.
/// They exclude each other: L1 inside its section runs at ceiling(a) = 3 > 2, so L2 cannot
/// start the op; L2 inside the op stays the winner, so L1 cannot take `a`. B(H) = 5 s.
#[test]
fn h_block_ceiling_atomic_op_and_section_do_not_add() {
    let (_, a) = analyze(
        r#"program P on Bench {
    resource a: ceiling
    initial state S {
        behavior H priority 3 when s1 { lock a { grab_a() } }
        behavior L2 priority 2 when s2 { survey() }
        behavior L1 priority 1 when s3 { lock a { grab_a() wait 400ms } }
    }
}"#,
    );
    assert_eq!(facts(&a, "H").blocking, Bound::Ms(5000));
    // L2 itself: only L1's section (ceiling 3 >= 2) = 400 ms.
    assert_eq!(facts(&a, "L2").blocking, Bound::Ms(400));
}

/// An atomic op inside a section is not counted twice: L's section is the 5 s scan, B(H) = 5 s.
#[test]
fn h_run_atomic_op_inside_section_counts_once() {
    let (_, a) = analyze(
        r#"program P on Bench {
    resource a: ceiling
    initial state S {
        behavior H priority 2 when s1 deadline 5s { lock a { grab_a() } }
        behavior L priority 1 when s2 { lock a { scan() } }
    }
}"#,
    );
    let h = facts(&a, "H");
    assert_eq!(h.blocking, Bound::Ms(5000));
    assert_eq!(h.slack_ms, Some(0));
    assert!(codes(&a).is_empty(), "a 5 s deadline is met exactly");
}

/// Two atomic calls with nothing that yields between them form one non-preemptible run:
/// 5 s + 5 s = 10 s.
#[test]
fn h_run_back_to_back_atomic_ops_add() {
    let (_, a) = analyze(
        r#"program P on Bench {
    resource a: ceiling
    initial state S {
        behavior H priority 2 when s1 deadline 6s { drive(0, 0) }
        behavior L priority 1 when s2 { lock a { scan() } survey() }
    }
}"#,
    );
    assert_eq!(facts(&a, "H").blocking, Bound::Ms(10_000));
    assert_eq!(codes(&a), vec!["E0302"]);
}

/// H-hold, ceiling: L releases `a` and retakes it with no preemption point between (the
/// same turn), so once H is ready during the first section it waits through both: 300 ms +
/// 400 ms = 700 ms, not the longer section alone.
#[test]
fn h_hold_back_to_back_sections_chain() {
    let (_, a) = analyze(
        r#"program P on Bench {
    resource a: ceiling
    initial state S {
        behavior H priority 2 when s1 { lock a { grab_a() } }
        behavior L priority 1 when s2 {
            lock a { grab_a() wait 300ms }
            lock a { grab_a() wait 400ms }
        }
    }
}"#,
    );
    assert_eq!(facts(&a, "H").blocking, Bound::Ms(700));
    assert!(codes(&a).is_empty());
}

/// H-hold, ceiling: a preemption point between the sections ends the chain: L drops to its
/// base priority at the `wait` and H runs there, so B(H) is the longer section, 400 ms.
#[test]
fn h_hold_a_wait_between_sections_breaks_the_chain() {
    let (_, a) = analyze(
        r#"program P on Bench {
    resource a: ceiling
    initial state S {
        behavior H priority 2 when s1 { lock a { grab_a() } }
        behavior L priority 1 when s2 {
            lock a { grab_a() wait 300ms }
            wait 10ms
            lock a { grab_a() wait 400ms }
        }
    }
}"#,
    );
    assert_eq!(facts(&a, "H").blocking, Bound::Ms(400));
}

/// H-hold, inherit: the atomic 5 s survey right after L's 300 ms section runs before H gets
/// the robot back (no preemption point after the `Unlock`), so the item is the sum, 5300 ms,
/// not the larger of the two.
#[test]
fn h_hold_atomic_op_after_an_inherit_section_adds() {
    let (_, a) = analyze(
        r#"program P on Bench {
    resource a: inherit
    initial state S {
        behavior H priority 2 when s1 { lock a { grab_a() } }
        behavior L priority 1 when s2 {
            lock a { grab_a() wait 300ms }
            survey()
        }
    }
}"#,
    );
    assert_eq!(facts(&a, "H").blocking, Bound::Ms(5300));
}

/// H-restart: L's section holds `a` through a 500 ms non-atomic op; M, above H, can preempt
/// L there and abort the op any number of times (D-15), so B(H) is unbounded. Without M the
/// op restarts at most once, when H itself preempts L in it and then blocks (H-resume): the
/// resume turn plus the whole op again, B(H) = 1 + 5 ticks = 600 ms.
#[test]
fn h_restart_restartable_op_under_a_higher_behavior_is_unbounded() {
    let prog = |with_m: bool| {
        format!(
            r#"platform R {{
    sensor s1: bool
    sensor s2: bool
    actuator drive(left: real, right: real)
    device a
    op slow() uses a takes 500ms
    op fast() uses a
}}
program P on R {{
    resource a: inherit
    initial state S {{
        behavior L priority 1 always {{ lock a {{ slow() }} }}
        behavior H priority 2 when s1 {{ lock a {{ fast() }} }}
        {}
    }}
}}"#,
            if with_m {
                "behavior M priority 3 when s2 { drive(0, 0) for 100ms }"
            } else {
                ""
            }
        )
    };
    let (_, a) = analyze_src(&prog(true));
    assert_eq!(facts(&a, "H").blocking, Bound::Unbounded);
    let (_, a) = analyze_src(&prog(false));
    assert_eq!(facts(&a, "H").blocking, Bound::Ms(600));
}

/// H-restore: L preserves `d`, whose restore step takes 100 ms, and can be preempted inside
/// its `ceiling` section (the wait) by M above the ceiling: every resume adds a restore step
/// while H waits, as often as M is triggered, so B(H) is unbounded. Without M: 500 ms.
#[test]
fn h_restore_steps_under_a_higher_behavior_are_unbounded() {
    let prog = |with_m: bool| {
        format!(
            r#"platform R {{
    actuator drive(left: real, right: real)
    device d stateful restore 100ms
    op put() uses d
}}
program P on R {{
    resource d: ceiling
    initial state S {{
        behavior L priority 1 every 1000ms preserves d {{ lock d {{ wait 500ms put() }} }}
        behavior H priority 2 every 700ms preserves d {{ lock d {{ put() }} }}
        {}
    }}
}}"#,
            if with_m {
                "behavior M priority 3 every 300ms { drive(0.5, 0.5) for 100ms }"
            } else {
                ""
            }
        )
    };
    let (_, a) = analyze_src(&prog(true));
    assert_eq!(facts(&a, "H").blocking, Bound::Unbounded);
    let (_, a) = analyze_src(&prog(false));
    assert_eq!(facts(&a, "H").blocking, Bound::Ms(500));
}

/// Inherit: H locks `a` and later `b`; L1 holds `a` for 300 ms, L2 holds `b` for 500 ms. H can
/// wait once on each (each lower behavior blocks once): B(H) = 800 ms. None of it can fall
/// before H starts (H waits on no lock before it runs), so the deadline sees 0.
#[test]
fn h_block_inherit_chain_sums_distinct_behaviors() {
    let (_, a) = analyze(
        r#"program P on Bench {
    resource a: inherit
    resource b: inherit
    initial state S {
        behavior H priority 3 when s1 deadline 100ms {
            lock a { grab_a() }
            lock b { grab_b() }
        }
        behavior L2 priority 2 when s2 { lock b { grab_b() wait 500ms } }
        behavior L1 priority 1 when s3 { lock a { grab_a() wait 300ms } }
    }
}"#,
    );
    let h = facts(&a, "H");
    assert_eq!(h.blocking, Bound::Ms(800));
    assert_eq!(h.start_blocking, Bound::Ms(0));
    assert!(codes(&a).is_empty());
}

/// Inherit: two lower sections on the same resource, 300 ms and 500 ms. Only one behavior
/// holds `a` when H asks for it, so the per-resource bound 500 ms beats the per-behavior 800.
#[test]
fn h_block_inherit_one_section_per_resource() {
    let (_, a) = analyze(
        r#"program P on Bench {
    resource a: inherit
    initial state S {
        behavior H priority 3 when s1 { lock a { grab_a() } }
        behavior L2 priority 2 when s2 { lock a { grab_a() wait 500ms } }
        behavior L1 priority 1 when s3 { lock a { grab_a() wait 300ms } }
    }
}"#,
    );
    assert_eq!(facts(&a, "H").blocking, Bound::Ms(500));
}

/// Inherit: a lower holder runs at the priority of a *higher* behavior blocked on it, and
/// that time counts against H too, even before H starts: X (4) and L (1) lock `a`; H (3)
/// does not. B_start(H) = L's 600 ms section.
#[test]
fn h_block_start_inherit_through_higher_waiter() {
    let (_, a) = analyze(
        r#"program P on Bench {
    resource a: inherit
    initial state S {
        behavior X priority 4 when s1 { lock a { grab_a() } }
        behavior H priority 3 when s2 deadline 500ms { drive(0, 0) }
        behavior L priority 1 when s3 { lock a { grab_a() wait 600ms } }
    }
}"#,
    );
    let h = facts(&a, "H");
    assert_eq!(h.start_blocking, Bound::Ms(600));
    assert_eq!(h.slack_ms, Some(-100));
    assert_eq!(codes(&a), vec!["E0302"]);
}

/// None: L holds `a` across a wait and M (between L and H, not locking `a`) can preempt it
/// for as long as it runs: B(H) is unbounded and E0301 is reported.
#[test]
fn h_block_none_with_a_middle_behavior_is_unbounded() {
    let (_, a) = analyze(
        r#"program P on Bench {
    initial state S {
        behavior H priority 3 when s1 { lock a { grab_a() } }
        behavior M priority 2 when s2 { drive(1, 1) for 1s }
        behavior L priority 1 when s3 { lock a { grab_a() wait 300ms } }
    }
}"#,
    );
    assert_eq!(facts(&a, "H").blocking, Bound::Unbounded);
    assert_eq!(codes(&a), vec!["E0301"]);
}

/// None with no behavior between L and H: H waits for the rest of L's section, 300 ms.
#[test]
fn h_block_none_without_a_middle_behavior_is_the_section() {
    let (_, a) = analyze(
        r#"program P on Bench {
    initial state S {
        behavior H priority 2 when s1 { lock a { grab_a() } }
        behavior L priority 1 when s3 { lock a { grab_a() wait 300ms } }
    }
}"#,
    );
    assert_eq!(facts(&a, "H").blocking, Bound::Ms(300));
    assert!(codes(&a).is_empty());
}

/// None, but L's section has no preemption point (only the atomic scan): L is never seen
/// holding `a` by a waiter, so there is no inversion; the scan itself blocks H for 5 s.
#[test]
fn h_inversion_needs_a_preemptible_section() {
    let (_, a) = analyze(
        r#"program P on Bench {
    initial state S {
        behavior H priority 3 when s1 { lock a { grab_a() } }
        behavior M priority 2 when s2 { drive(1, 1) for 1s }
        behavior L priority 1 when s3 { lock a { scan() } }
    }
}"#,
    );
    assert_eq!(facts(&a, "H").blocking, Bound::Ms(5000));
    assert!(codes(&a).is_empty());
}

/// Rule H-time: `repeat 3 { wait random(100ms, 200ms) }` is 3 x (2 ticks of wait + the
/// back-edge's tick) = 9 ticks = 900 ms in the worst case; a `wait until` is unbounded.
#[test]
fn h_wcet_repeat_random_and_wait_until() {
    let (m, a) = analyze(
        r#"program P on Bench {
    resource a: ceiling
    resource b: ceiling
    initial state S {
        behavior H priority 3 when s1 { lock a { grab_a() } }
        behavior K priority 2 when s2 { lock b { grab_b() wait until s4 } }
        behavior L priority 1 when s3 { lock a { grab_a() repeat 3 { wait random(100ms, 200ms) } } }
    }
}"#,
    );
    let l = &m.states[0].behaviors[2];
    assert_eq!(l.sections[0].wcet, Bound::Ms(900));
    assert_eq!(l.wcet, Bound::Ms(900));
    assert_eq!(m.states[0].behaviors[1].wcet, Bound::Unbounded);
    assert_eq!(facts(&a, "H").blocking, Bound::Ms(900));
    // K's unbounded section on `b` (ceiling 2) does not reach H (3).
    assert_eq!(facts(&a, "K").blocking, Bound::Ms(900));
}

/// Rule H-eff: under `ceiling` a locker runs at ceiling(R); under `inherit` at the highest
/// effective priority of a behavior that may block on what it holds.
#[test]
fn h_eff_effective_priorities() {
    let (m, a) = analyze(
        r#"program P on Bench {
    resource a: ceiling
    resource b: inherit
    initial state S {
        behavior H priority 5 when s1 { lock a { grab_a() } }
        behavior M priority 3 when s2 { lock b { grab_b() } }
        behavior L priority 1 when s3 { lock a { grab_a() } lock b { grab_b() } }
    }
}"#,
    );
    assert_eq!(m.states[0].ceilings, vec![Some(5), Some(3)]);
    assert_eq!(facts(&a, "L").effective_priority, 5);
    assert_eq!(facts(&a, "M").effective_priority, 3);
    assert_eq!(facts(&a, "H").effective_priority, 5);
}

fn lower_with(src: &str, sets: &[&str]) -> Result<Module, Vec<&'static str>> {
    let c = check::check_str("tick.mbl", src);
    let mut sources = c.sources;
    let checked = c.checked.expect("checks");
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    ir::lower::lower(&checked, &mut sources, &sets)
        .map_err(|ds| ds.iter().map(|d| d.code).collect())
}

const FIVE_WAITS: &str = r#"program P on Bench {
    resource a: ceiling
    PARAM
    initial state S {
        behavior H priority 2 when s1 { lock a { grab_a() } }
        behavior L priority 1 when s2 { lock a { wait 10ms wait 10ms wait 10ms wait 10ms wait 10ms } }
    }
}"#;

/// Rule H-time: the tick is 100 ms unless a `duration` param named `tick` says otherwise or
/// `--set tick=...` overrides it (declared or not); each `wait 10ms` is one whole tick.
#[test]
fn h_time_tick_from_param_and_set() {
    let src = |param: &str| format!("{PLATFORM}\n{}", FIVE_WAITS.replace("PARAM", param));
    let b = |m: &Module| analysis::analyze(m).states[0].behaviors[0].blocking;
    let m = lower_with(&src(""), &[]).unwrap();
    assert_eq!((m.tick_ms, b(&m)), (100, Bound::Ms(500)));
    let m = lower_with(&src(""), &["tick=50ms"]).unwrap();
    assert_eq!((m.tick_ms, b(&m)), (50, Bound::Ms(250)));
    let declared = "param tick: duration = 20ms";
    let m = lower_with(&src(declared), &[]).unwrap();
    assert_eq!((m.tick_ms, b(&m)), (20, Bound::Ms(100)));
    // the declared param counts as used (it is folded into every duration): no W0412
    assert!(m.folded_params.contains(&0));
    let m = lower_with(&src(declared), &["tick=5ms"]).unwrap();
    assert_eq!((m.tick_ms, b(&m)), (5, Bound::Ms(50)));
    assert_eq!(
        lower_with(&src(""), &["tick=3"]).unwrap_err(),
        vec!["E0602"]
    );
    assert_eq!(
        lower_with(&src(""), &["tock=3ms"]).unwrap_err(),
        vec!["E0601"]
    );
}

/// Rule H-time, issue 10: a loop back-edge ends the turn, so `lock a { repeat 20 { ... } }`
/// holds `a` for 20 ticks (it was priced 0 ms); the count is evaluated as the runtime does
/// (`i32` wrapping: `0 - 2147483647 - 2147483647 + 8` is 10 iterations, not 0).
#[test]
fn h_time_loop_back_edges_and_wrapping_counts() {
    let (m, a) = analyze(
        r#"program P on Bench {
    resource a: ceiling
    var n: int = 0
    initial state S {
        behavior H priority 3 when s1 deadline 1s { lock a { grab_a() } }
        behavior L priority 2 when s2 { lock a { repeat 20 { n = n + 1 } } }
        behavior K priority 1 when s3 { lock a { repeat 0 - 2147483647 - 2147483647 + 8 { wait 1s } } }
    }
}"#,
    );
    let bs = &m.states[0].behaviors;
    assert_eq!(bs[1].sections[0].wcet, Bound::Ms(2_000));
    assert_eq!(bs[2].sections[0].wcet, Bound::Ms(11_000));
    assert_eq!(facts(&a, "H").start_blocking, Bound::Ms(11_000));
    assert_eq!(facts(&a, "L").start_blocking, Bound::Ms(11_000));
    assert_eq!(codes(&a), vec!["E0302"]);
}
