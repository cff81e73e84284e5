//! `verify` on the hazard examples and on small programs with hand-derived worst cases
//! (rules V-1..V-10 of docs/spec.md). Each counterexample is replayed here once more on a
//! fresh scripted port, independently of the report's own replay.

use mindart_lang::ir::Module;
use mindart_lang::pipeline::compile_str;
use mindart_runtime::verify::{verify, Options, Report};

fn module(name: &str, src: &str) -> Module {
    let c = compile_str(name, src, &[]);
    match c.module {
        Some(m) => m,
        None => panic!("{name} does not lower: {:?}", c.diagnostics),
    }
}

fn example(path: &str) -> Module {
    let full = format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("{full}: {e}"));
    module(path, &src)
}

fn run(m: &Module, horizon: Option<u32>) -> Report {
    let opts = Options {
        horizon_ms: horizon,
        ..Options::default()
    };
    verify(m, &opts, &|_| String::new())
}

fn codes(r: &Report) -> Vec<&'static str> {
    let mut c: Vec<_> = r.violations.iter().map(|v| v.code).collect();
    c.dedup();
    c
}

/// V-10: the exported script, replayed by the interpreter on the scripted port, shows the
/// same violation at the same tick.
fn assert_replays(m: &Module, r: &Report) {
    for v in &r.violations {
        let s = match mindart_runtime::scripted::Script::parse(&v.script) {
            Ok(s) => s,
            Err(e) => panic!("{}: the script does not parse: {e}\n{}", v.code, v.script),
        };
        let rep = match mindart_runtime::verify::script::replay(m, &s, None, None) {
            Ok(r) => r,
            Err(e) => panic!("{}: the script does not bind: {e}", v.code),
        };
        let seen = rep
            .ticks
            .iter()
            .any(|t| t.t_ms == v.at_ms && t.found.contains(&v.kind));
        assert!(seen, "{} not reproduced:\n{}", v.code, v.script);
    }
    assert!(r.spurious.is_empty(), "spurious: {:?}", r.spurious);
}

#[test]
fn v5a_e0301_fail_shows_an_inversion_with_a_3_tick_schedule() {
    let m = example("examples/hazards/e0301_fail.mbl");
    let r = run(&m, Some(2000));
    assert_eq!(codes(&r), ["E0301"]);
    // Scan takes the locks, Detect preempts and waits, Avoid runs: three ticks.
    assert_eq!(r.violations[0].ticks, 3);
    assert_replays(&m, &r);
}

#[test]
fn v5a_e0301_fixed_has_no_inversion() {
    let m = example("examples/hazards/e0301_fixed.mbl");
    let r = run(&m, Some(2000));
    assert!(r.violations.is_empty(), "{:?}", codes(&r));
}

#[test]
fn v6_e0302_fail_misses_the_deadline_and_fixed_does_not() {
    let m = example("examples/hazards/e0302_fail.mbl");
    let r = run(&m, Some(3000));
    assert_eq!(codes(&r), ["E0302"]);
    assert_replays(&m, &r);
    let fixed = example("examples/hazards/e0302_fixed.mbl");
    assert!(run(&fixed, Some(3000)).violations.is_empty());
}

#[test]
fn v5_e0303_fail_shows_the_turret_clobber_and_fixed_does_not() {
    let m = example("examples/hazards/e0303_fail.mbl");
    let r = run(&m, None);
    assert_eq!(codes(&r), ["E0303"]);
    assert_replays(&m, &r);
    let fixed = example("examples/hazards/e0303_fixed.mbl");
    assert!(run(&fixed, None).violations.is_empty());
}

/// E0304's example deadlocks (Sweep aims the turret between its two locks: a preemption
/// point, H-deadlock), with a replayable schedule; the fixed example (one lock order) cannot.
#[test]
fn v7_e0304_fail_deadlocks_and_fixed_does_not() {
    let m = example("examples/hazards/e0304_fail.mbl");
    let r = run(&m, None);
    assert_eq!(codes(&r), ["E0304"]);
    assert_replays(&m, &r);
    let fixed = run(&example("examples/hazards/e0304_fixed.mbl"), None);
    assert!(fixed.violations.is_empty(), "{:?}", codes(&fixed));
    assert!(!fixed.truncated);
}

/// Opposite lock orders with no preemption point between the acquisitions cannot deadlock
/// under the tick semantics: each behavior takes both locks in one turn (D-13: a free `Lock`
/// continues). verify finds none, and `check` gives only the W0415 warning (H-closed-cycle).
#[test]
fn v7_a_lock_order_cycle_with_no_gap_cannot_deadlock() {
    let m = example("lang/tests/programs/hazards/e0304_no_gap.mbl");
    let r = run(&m, None);
    assert!(r.violations.is_empty(), "{:?}", codes(&r));
    assert!(!r.truncated);
}

#[test]
fn v7_a_deadlock_with_a_preemption_point_between_the_locks_is_found() {
    let src = "import \"mindart\"\nprogram D on MinDART {\n    resource camera: inherit\n    resource turret: inherit\n    initial state S {\n        behavior A priority 2 when ir_front {\n            lock camera {\n                wait 100ms\n                lock turret {\n                    aim_turret(0deg)\n                }\n            }\n        }\n        behavior B priority 1 always {\n            lock turret {\n                wait 100ms\n                lock camera {\n                    aim_turret(0deg)\n                }\n            }\n        }\n    }\n}\n";
    let m = module("d.mbl", src);
    let r = run(&m, Some(1000));
    assert_eq!(codes(&r), ["E0304"]);
    // B locks turret (0), A preempts and locks camera (100), A waits (200): B resumes and
    // blocks on camera, A blocks on turret.
    assert!(r.violations[0].ticks <= 4, "{}", r.violations[0].ticks);
    assert_replays(&m, &r);
}

#[test]
fn v8_e0305_fail_shows_the_race_in_two_ticks_and_fixed_does_not() {
    let m = example("examples/hazards/e0305_fail.mbl");
    let r = run(&m, None);
    assert_eq!(codes(&r), ["E0305"]);
    assert_eq!(r.violations[0].ticks, 2);
    assert_replays(&m, &r);
    let fixed = example("examples/hazards/e0305_fixed.mbl");
    assert!(run(&fixed, None).violations.is_empty());
}

fn blocking(r: &Report, b: &str) -> (u64, u64) {
    match r.behaviors.iter().find(|x| x.behavior == b) {
        Some(x) => (x.blocking_ms, x.start_blocking_ms),
        None => panic!("no {b} in {:?}", r.behaviors),
    }
}

/// V-2, hand-derived: L holds the turret (ceiling 2: H locks it too) for `aim_turret`'s
/// 300 ms, so it keeps H out (D-6: the holder wins the tie at eff 2). H becomes
/// ready at the earliest one tick after L started it (in L's own start tick no lock is
/// held, so H would win); it is kept out in the ticks L polls the op, 100, 200 and 300 ms
/// after the start, L releasing in the last: 3 ticks = 300 ms, all before H starts.
#[test]
fn v2_worst_blocking_of_a_ceiling_section_is_its_op_time() {
    let src = "import \"mindart\"\nprogram B on MinDART {\n    resource turret: ceiling\n    initial state S {\n        behavior H priority 2 when ir_front {\n            lock turret {\n                aim_turret(90deg)\n            }\n        }\n        behavior L priority 1 always {\n            lock turret {\n                aim_turret(0deg)\n            }\n            wait 1s\n        }\n    }\n}\n";
    let r = run(&module("b.mbl", src), Some(3000));
    assert_eq!(blocking(&r, "H"), (300, 300));
    // Without H locking the turret its ceiling is L's priority: H preempts L, no blocking.
    let free = src.replace(
        "lock turret {\n                aim_turret(90deg)\n            }",
        "drive(0, 0)",
    );
    assert_eq!(
        blocking(&run(&module("f.mbl", &free), Some(3000)), "H"),
        (0, 0)
    );
    assert!(r.behaviors.iter().all(|b| b.blocking_confirmed));
}

/// V-2, hand-derived: the atomic `localize` (5 s) keeps L the winner until it ends: H ready
/// one tick after L started it waits 49 ticks of the scan plus the tick it ends in = 5 s.
/// `--set localize_time=1s` gives 1 s: the bound follows the op's `takes`.
#[test]
fn v2_worst_blocking_of_an_atomic_op_is_its_takes() {
    let src = "import \"mindart\"\nprogram A on MinDART {\n    var fix: option<pose> = none\n    initial state S {\n        behavior H priority 2 when ir_front {\n            drive(0, 0)\n        }\n        behavior L priority 1 always {\n            fix = localize()\n            wait 1s\n        }\n    }\n}\n";
    let c = compile_str("a.mbl", src, &["localize_time=1s".to_string()]);
    let Some(m) = c.module else {
        panic!("{:?}", c.diagnostics)
    };
    let r = run(&m, Some(3000));
    assert_eq!(blocking(&r, "H"), (1000, 1000));
}

#[test]
fn v4_the_forager_has_no_violation_within_a_short_horizon() {
    let m = example("examples/forager.mbl");
    let r = run(&m, Some(1000));
    assert!(r.violations.is_empty(), "{:?}", codes(&r));
    assert!(!r.truncated);
}

/// V-1/V-2 on `after`: verify explores the delay like the interpreter runs it. In
/// `examples/alarm.mbl`, `Beep` (`after 3s`) and `GoHome` (`after 0.2min`) start in no
/// schedule below their delay and in the schedules that reach it; the key's capped time
/// since entry keeps the search finite.
#[test]
fn after_starts_no_earlier_than_its_delay() {
    let m = example("examples/alarm.mbl");
    let started = |r: &Report, b: &str| {
        r.behaviors
            .iter()
            .find(|x| x.behavior == b)
            .is_some_and(|x| x.started)
    };
    let r = run(&m, Some(3_000));
    assert!(!started(&r, "Beep") && !started(&r, "GoHome"), "{r:?}");
    let r = run(&m, Some(3_100));
    assert!(started(&r, "Beep") && !started(&r, "GoHome"), "{r:?}");
    let r = run(&m, Some(12_100));
    assert!(started(&r, "Beep") && started(&r, "GoHome"), "{r:?}");
    assert!(!r.truncated && r.violations.is_empty(), "{r:?}");
}
