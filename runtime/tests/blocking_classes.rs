//! Issue 11, classes 1, 2 and 5: programs whose B(H) or E0301 the analysis used to get wrong,
//! each checked by the analysis (rules H-reach, H-block, H-inversion) and confirmed on the
//! interpreter with the worst case the run shows (D-20, at the module's tick).

mod interp_support;

use interp_support::compile;
use mindart_lang::analysis::{analyze, Analysis};
use mindart_lang::ir::{Bound, Module};
use mindart_runtime::interp::BehaviorStats;
use mindart_runtime::scripted::{run_scripted_at_tick, Script};
use mindart_runtime::verify::{verify, Options};

fn program(resources: &str, vars: &[&str], behaviors: &str) -> String {
    let vars: String = vars
        .iter()
        .map(|v| format!("    var {v}: bool = false\n"))
        .collect();
    format!(
        "import \"mindart\"\nprogram P on MinDART {{\n{resources}\n{vars}    initial state S {{\n{behaviors}\n    }}\n}}\n"
    )
}

fn stats(m: &Module, until_ms: u32, name: &str) -> BehaviorStats {
    let script = Script::parse("seed = 1\n").expect("script");
    let (interp, _, _) = run_scripted_at_tick(m, &script, until_ms, 0).expect("binds");
    let i = m.states[0]
        .behaviors
        .iter()
        .position(|b| b.name == name)
        .expect("behavior");
    interp.stats()[i].clone()
}

fn facts<'a>(m: &Module, a: &'a Analysis, name: &str) -> &'a mindart_lang::analysis::BehaviorFacts {
    let i = m.states[0]
        .behaviors
        .iter()
        .position(|b| b.name == name)
        .expect("behavior");
    a.behavior(0, i).expect("facts")
}

fn codes(a: &Analysis) -> Vec<&'static str> {
    let mut c: Vec<&str> = a.errors().map(|d| d.code).collect();
    c.sort_unstable();
    c.dedup();
    c
}

/// Class 1, inheritance through a ceiling waiter (H-reach): W holds `camera` (ceiling 3 = H)
/// and waits on `turret` (inherit) held by L; L inherits W's priority 3 and wins the D-6 tie
/// against a ready H, so H waits for L's 2 s section before it starts, then for W's 300 ms.
/// The analysis used to say B_start(H) = 300 ms and accept the 1 s deadline.
#[test]
fn h_reach_start_follows_inheritance_through_a_ceiling_waiter() {
    let src = program(
        "    resource camera: ceiling\n    resource turret: inherit",
        &["go_h", "go_w"],
        r#"
        behavior H priority 3 when go_h deadline 1s { go_h = false  lock camera { drive(0, 0) } }
        behavior W priority 2 when go_w { go_w = false  go_h = true  lock camera { lock turret { wait 300ms } } }
        behavior L priority 1 every 60s { lock turret { go_w = true  wait 2s } }"#,
    );
    let m = compile("class1.mbl", &src).expect("checks");
    let a = analyze(&m);
    let h = facts(&m, &a, "H");
    assert_eq!(h.start_blocking, Bound::Ms(2_300));
    assert_eq!(codes(&a), vec!["E0302"]);
    let s = stats(&m, 10_000, "H");
    // ready at 200 ms, started at 2500 ms: exactly the bound
    assert_eq!(s.max_ready_to_start_ms, 2_300);
    assert_eq!(s.deadline_misses, 1);
}

/// Class 2, a ceiling section that nests a lock which can block (H-reach): W holds `camera`
/// (ceiling 4 = H) and waits on `turret` (none) held by L; H, which locks only `camera`,
/// waits for W and so for L, which M (between L and H, above W) starves for its whole 5 s
/// drive. B(H) used to be W's section alone, with no E0301.
#[test]
fn h_reach_follows_a_lock_nested_in_a_ceiling_section() {
    let src = |drive: &str| {
        program(
            "    resource camera: ceiling\n    resource turret: none",
            &["go_h", "go_w", "go_m"],
            &format!(
                r#"
        behavior H priority 4 when go_h {{ go_h = false  lock camera {{ drive(0, 0) }} }}
        behavior M priority 3 when go_m {{ go_m = false  drive(0.5, 0.5) for {drive} }}
        behavior W priority 2 when go_w {{ go_w = false  go_m = true  go_h = true  lock camera {{ lock turret {{ wait 300ms }} }} }}
        behavior L priority 1 every 60s {{ lock turret {{ go_w = true  wait 1s }} }}"#
            ),
        )
    };
    let m = compile("class2.mbl", &src("5s")).expect("checks");
    let a = analyze(&m);
    assert_eq!(facts(&m, &a, "H").blocking, Bound::Unbounded);
    assert!(codes(&a).contains(&"E0301"), "{:?}", codes(&a));
    let e = a.errors().find(|d| d.code == "E0301").expect("E0301");
    assert!(
        e.message.contains("H can wait on `turret`"),
        "{}",
        e.message
    );
    // The run: H's blocking grows with M's drive.
    let b5 = stats(&m, 20_000, "H").max_blocking_ms;
    let m10 = compile("class2.mbl", &src("10s")).expect("checks");
    let b10 = stats(&m10, 30_000, "H").max_blocking_ms;
    assert!(b5 > 5_000 && b10 > b5 + 4_000, "{b5} {b10}");
}

/// Class 5, the middle behavior locks R only after a loop: M can run its 30 iterations while
/// L holds `camera` (none) and H waits, and only then block on `camera`. B(H) was unbounded
/// but the E0301 rule skipped M because M locks `camera` somewhere.
#[test]
fn h_inversion_fires_when_the_middle_locks_only_later() {
    let src = program(
        "    resource camera: none",
        &["go_h", "go_m"],
        r#"
        behavior H priority 3 when go_h { go_h = false  lock camera { drive(0, 0) } }
        behavior M priority 2 when go_m { go_m = false  repeat 30 { drive(0.5, 0.5) }  lock camera { drive(0, 0) } }
        behavior L priority 1 every 60s { lock camera { go_h = true  go_m = true  wait 1s } }"#,
    );
    let m = compile("class5a.mbl", &src).expect("checks");
    let a = analyze(&m);
    assert_eq!(facts(&m, &a, "H").blocking, Bound::Unbounded);
    assert_eq!(codes(&a), vec!["E0301"]);
    // H waits through M's 30 iterations, far beyond L's 1 s section.
    let b = stats(&m, 10_000, "H").max_blocking_ms;
    assert!(b >= 3_000, "{b}");
}

/// Class 5, an inversion through a chain: H waits on `camera` (inherit) held by L1, which
/// waits on `turret` (none) held by L2, which M starves (M is above L1, so the E0301 rule for
/// L1 and L2 did not apply, and H does not lock `turret`).
#[test]
fn h_inversion_fires_through_a_chain() {
    let src = program(
        "    resource camera: inherit\n    resource turret: none",
        &["go_h", "go_m", "go_l1"],
        r#"
        behavior H priority 4 when go_h { go_h = false  lock camera { drive(0, 0) } }
        behavior M priority 3 when go_m { go_m = false  drive(0.5, 0.5) for 5s }
        behavior L1 priority 2 when go_l1 { go_l1 = false  go_h = true  go_m = true  lock camera { lock turret { wait 100ms } } }
        behavior L2 priority 1 every 60s { lock turret { go_l1 = true  wait 1s } }"#,
    );
    let m = compile("class5b.mbl", &src).expect("checks");
    let a = analyze(&m);
    assert_eq!(facts(&m, &a, "H").blocking, Bound::Unbounded);
    assert_eq!(codes(&a), vec!["E0301"]);
    let b = stats(&m, 10_000, "H").max_blocking_ms;
    assert!(b > 5_000, "{b}");
}

/// Class 7, a false alarm removed (rule H-middle): M, between L and H, locks `camera` (none)
/// before it does anything that takes time, so while L holds `camera` M runs only the tick
/// in which it blocks. B(H) is L's 1 s section plus that tick, not unbounded, and no E0301.
#[test]
fn h_middle_that_blocks_at_once_costs_one_tick() {
    let src = program(
        "    resource camera: none",
        &["go_h", "go_m"],
        r#"
        behavior H priority 3 when go_h { go_h = false  lock camera { drive(0, 0) } }
        behavior M priority 2 when go_m { go_m = false  lock camera { drive(0.5, 0.5) for 200ms } }
        behavior L priority 1 every 60s { lock camera { go_h = true  go_m = true  wait 1s } }"#,
    );
    let m = compile("class7.mbl", &src).expect("checks");
    let a = analyze(&m);
    assert_eq!(facts(&m, &a, "H").blocking, Bound::Ms(1_100));
    assert!(codes(&a).is_empty(), "{:?}", codes(&a));
    let s = stats(&m, 10_000, "H");
    assert!(
        s.max_blocking_ms > 0 && s.max_blocking_ms <= 1_100,
        "{}",
        s.max_blocking_ms
    );
}

/// Class 7, H-restart's false alarm removed: X (above H) preempts L inside its section while
/// H waits, aborting L's 400 ms `find_beacon` (D-15), but X then blocks on `camera` at once
/// and stays blocked until L releases it: one more restart, not unboundedly many. B(H) is
/// the 4-tick op + H's own preemption's restart (1) + X's lost progress (4) = 9 ticks.
#[test]
fn h_restart_by_a_behavior_that_blocks_at_once_is_bounded() {
    let src = program(
        "    resource camera: inherit",
        &["go_h"],
        r#"
        behavior X priority 3 when ir_front { lock camera { drive(0, 0) } }
        behavior H priority 2 when go_h { go_h = false  lock camera { drive(0, 0) } }
        behavior L priority 1 every 60s { let b: option<angle> = none  lock camera { go_h = true  b = find_beacon() } }"#,
    );
    let m = compile("restart.mbl", &src).expect("checks");
    let a = analyze(&m);
    assert_eq!(facts(&m, &a, "H").blocking, Bound::Ms(900));
    assert!(codes(&a).is_empty(), "{:?}", codes(&a));
    let script = Script::parse(
        "seed = 1\n[[sensor]]\nname = \"ir_front\"\nat = \"400ms\"\nvalue = true\n[[sensor]]\nname = \"ir_front\"\nat = \"500ms\"\nvalue = false\n",
    )
    .expect("script");
    let (interp, port, _) = run_scripted_at_tick(&m, &script, 5_000, 0).expect("binds");
    let h = &interp.stats()[1];
    assert!(port.op_aborts >= 2, "{}", port.op_aborts);
    assert!(
        h.max_blocking_ms > 500 && h.max_blocking_ms <= 900,
        "{}",
        h.max_blocking_ms
    );
}

/// A program of the `h_block_sweep` findings (`interp_pipeline.rs`), minimized: its
/// platform, then the program's resources and behaviors.
fn gen_program(platform: &str, resources: &str, behaviors: &str) -> String {
    format!(
        "platform Gen {{\n    sensor s0: bool\n{platform}\n}}\nprogram P on Gen {{\n{resources}\n    initial state S0 {{\n{behaviors}\n    }}\n}}\n"
    )
}

/// Asserts B(H) of `name` is `bound` and at least verify's exact worst case, which is
/// `exact` and which the interpreter reproduces (V-10's replay of the worst schedule).
fn bound_covers_exact(src: &str, name: &str, bound: u64, exact: u64) {
    let m = compile("sweep.mbl", src).expect("checks");
    let a = analyze(&m);
    assert!(codes(&a).is_empty(), "{:?}", codes(&a));
    let r = verify(&m, &Options::default(), &|_| String::new());
    assert!(!r.truncated);
    let v = r
        .behaviors
        .iter()
        .find(|b| b.behavior == name)
        .expect("verified behavior");
    assert_eq!(v.blocking_ms, exact, "verify's exact worst case");
    assert!(v.blocking_confirmed, "the interpreter reproduces it");
    let f = facts(&m, &a, name);
    assert_eq!(f.blocking, Bound::Ms(bound));
    assert!(bound >= exact);
}

/// `h_block_sweep` seed 14048 (rules H-hold, H-resume): L's atomic op holds the robot while
/// H becomes ready (3 ticks), then L releases and retakes `d0` in the same turn and starts a
/// non-atomic op; H preempts it there and blocks on `d0`, so L's resume starts the op over
/// (11 ticks). A chained section costs its holder's resume like a section H waits on from
/// the start; B(H) was 13 ticks.
#[test]
fn h_hold_a_chained_section_pays_its_resume() {
    let src = gen_program(
        "    device d0\n    op op1() uses d0 takes 1000ms\n    op op2() uses d0 takes 300ms atomic",
        "    resource d0: none",
        r#"
        behavior B0 priority 6 every 4000ms { lock d0 { op2() }  lock d0 { op1() } }
        behavior B1 priority 8 when s0 { lock d0 { wait 100ms } }"#,
    );
    bound_covers_exact(&src, "B1", 1_400, 1_400);
    // The interpreter's schedule: H ready at 100 ms, waits 300..400 and 500..1500.
    let m = compile("sweep.mbl", &src).expect("checks");
    let script =
        Script::parse("seed = 1\n[[sensor]]\nname = \"s0\"\nat = \"100ms\"\nvalue = true\n")
            .expect("script");
    let (interp, _, _) = run_scripted_at_tick(&m, &script, 3_000, 0).expect("binds");
    assert_eq!(interp.stats()[1].max_blocking_ms, 1_400);
}

/// `h_block_sweep` seed 794514 (H-hold after a ceiling section): L's `d2` section (ceiling
/// 7 = H) keeps a ready H out for 2 ticks; L then takes `d1` (none) in the same turn and
/// starts its op; H preempts it, blocks on `d1`, and L starts the op over: 4 ticks, not 3.
#[test]
fn h_hold_after_a_ceiling_section_pays_the_next_sections_resume() {
    let src = gen_program(
        "    device d1\n    device d2\n    op op3() uses d1 takes 100ms",
        "    resource d1: none\n    resource d2: ceiling",
        r#"
        behavior H priority 7 when s0 { lock d2 { wait 100ms }  lock d1 { op3() } }
        behavior L priority 5 every 10s { lock d2 { wait 200ms }  lock d1 { op3() } }"#,
    );
    bound_covers_exact(&src, "H", 400, 400);
}

/// `h_block_sweep` seeds 446694 (`none`) and 957782 (`inherit`) (rule H-resume): H waits on
/// the inner `d0`/`d1` of L's nest, L releases it, H runs, preempts L inside the outer
/// section and blocks on its resource: L pays a second resume (its 100 ms restore step and
/// the restart of `op0`). Each release inside of a section H's waits reach is one more
/// resume; B(H) was the section's 8 ticks plus one resume (2 ticks).
#[test]
fn h_resume_once_more_per_release_inside_the_section() {
    let none = gen_program(
        "    device d0 stateful restore 100ms\n    device d2\n    op op3() uses d0 takes 300ms\n    op op2() uses d0 takes 500ms\n    op op0() uses d2 takes 300ms",
        "    resource d0: none\n    resource d2: none",
        r#"
        behavior H priority 8 when s0 { lock d0 { op3() }  lock d2 { op0() } }
        behavior L priority 4 every 10s preserves d0 { lock d2 { lock d0 { op2() }  op0() } }"#,
    );
    bound_covers_exact(&none, "H", 1_200, 1_200);
    let inherit = gen_program(
        "    device d0 stateful restore 100ms\n    device d1\n    op op0() uses d0 takes 300ms\n    op op1() uses d1 takes 500ms\n    op op3() uses d1 takes 300ms",
        "    resource d0: inherit\n    resource d1: none",
        r#"
        behavior H priority 8 when s0 { lock d1 { op3() }  lock d0 { op0() } }
        behavior L priority 7 every 10s preserves d0 { lock d0 { lock d1 { op1() }  op0() } }"#,
    );
    bound_covers_exact(&inherit, "H", 1_200, 1_200);
}
