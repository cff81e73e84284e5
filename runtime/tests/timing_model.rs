//! The timing model (rule H-time) against the interpreter: every critical section and body
//! the interpreter runs takes at most the ticks lowering computed for it (`wcet`), exactly
//! that many on a path with no branch and no `random`; a turn ends only at an instruction the
//! model says can end it, and stays there no more ticks than the model's `ticks` (exactly
//! that many on a straight-line path); and the four programs of issue 10 whose bounds used to
//! disagree with the run are now bounded exactly (D-20, no allowance).

mod interp_support;

use interp_support::compile;
use mindart_lang::analysis::analyze;
use mindart_lang::analysis::gen::Rng;
use mindart_lang::ir::timing::Clock;
use mindart_lang::ir::{Bound, Instr, Module};
use mindart_runtime::interp::Interp;
use mindart_runtime::scripted::{run_scripted_at_tick, Script, ScriptedPort};
use mindart_runtime::trace::{Event, NoTrace};
use proptest::prelude::*;

const PLATFORM: &str = r#"
platform T {
    sensor s0: bool
    actuator drive(left: real, right: real)
    device d0
    device d1
    device d2
    op quick() uses d0
    op slow() uses d1 takes 250ms
    op hold() uses d2 takes 300ms atomic
    param tick: duration = TICKms
}
"#;

/// A random body for one behavior: waits, `for`, ops, assignments, `repeat` (including a
/// count that wraps), nested `lock`s (one device per depth) and, unless `straight`, `if`,
/// `random` durations and `repeat 0`.
fn body(rng: &mut Rng, depth: usize, budget: &mut usize, straight: bool, out: &mut String) {
    let n = if depth == 0 {
        3 + rng.below(4)
    } else {
        1 + rng.below(3)
    };
    for _ in 0..n {
        if *budget == 0 {
            return;
        }
        *budget -= 1;
        let ms = [0, 10, 50, 100, 130, 250][rng.below(6)];
        match rng.below(if straight { 9 } else { 11 }) {
            0 => out.push_str(&format!("wait {ms}ms\n")),
            1 => out.push_str(&format!("drive(0.5, 0.5) for {ms}ms\n")),
            2 => out.push_str("drive(0, 0)\nn = n + 1\n"),
            3 => out.push_str("quick()\n"),
            4 => out.push_str("slow()\n"),
            5 => out.push_str("hold()\n"),
            6 | 7 if depth < 3 => {
                if rng.chance(50) {
                    out.push_str(&format!("lock d{depth} {{\n"));
                } else {
                    let count = match rng.below(4) {
                        0 => "0 - 2147483647 - 2147483647 + 3".to_string(),
                        // a straight-line path runs every section at least once
                        k if straight => k.to_string(),
                        k => (k - 1).to_string(),
                    };
                    out.push_str(&format!("repeat {count} {{\n"));
                }
                body(rng, depth + 1, budget, straight, out);
                out.push_str("}\n");
            }
            9 => out.push_str(&format!("wait random({ms}ms, {}ms)\n", ms + 90)),
            10 if depth < 3 => {
                out.push_str("if s0 {\n");
                body(rng, depth + 1, budget, straight, out);
                out.push_str("} else {\n");
                body(rng, depth + 1, budget, straight, out);
                out.push_str("}\n");
            }
            _ => out.push_str("n = n - 1\n"),
        }
    }
}

fn program(seed: u64, tick: u32, straight: bool) -> String {
    let mut rng = Rng::new(seed);
    let mut b = String::new();
    let mut budget = 16;
    body(&mut rng, 0, &mut budget, straight, &mut b);
    format!(
        "{}\nprogram P on T {{\n    var n: int = 0\n    initial state S {{\n        behavior B priority 1 every 100000s {{\n{b}        }}\n    }}\n}}\n",
        PLATFORM.replace("TICK", &tick.to_string())
    )
}

/// Ticks between the `Start` and `Finish` of the one behavior, and per device the most ticks
/// between a `LockTake` whose first resource it is and its `LockRelease`.
fn measured(m: &Module, until_ms: u32) -> (Option<u64>, Vec<Option<u64>>) {
    let script = Script::parse("seed = 1\n").expect("script");
    let (_, _, tr) = run_scripted_at_tick(m, &script, until_ms, 0).expect("binds");
    let tick = u64::from(m.tick_ms);
    let (mut start, mut body) = (None, None);
    let mut taken: Vec<Option<u32>> = vec![None; 3];
    let mut held: Vec<Option<u64>> = vec![None; 3];
    for e in &tr.events {
        match &e.event {
            Event::Start { .. } => start = Some(e.t_ms),
            Event::Finish { .. } => {
                body = start.map(|s| u64::from(e.t_ms - s) / tick);
            }
            Event::LockTake { resources, .. } => {
                if let Some(&d) = resources.first() {
                    taken[d] = Some(e.t_ms);
                }
            }
            Event::LockRelease { resources, .. } => {
                for &d in resources {
                    if let Some(t) = taken[d].take() {
                        let ticks = u64::from(e.t_ms - t) / tick;
                        held[d] = Some(held[d].map_or(ticks, |h| h.max(ticks)));
                    }
                }
            }
            _ => {}
        }
    }
    (body, held)
}

fn ticks(b: Bound, tick: u32) -> Option<u64> {
    match b {
        Bound::Ms(ms) => {
            assert_eq!(
                ms % u64::from(tick),
                0,
                "{ms} ms is not whole ticks of {tick}"
            );
            Some(ms / u64::from(tick))
        }
        Bound::Unbounded => None,
    }
}

fn check_model(seed: u64, tick: u32, straight: bool) -> Result<(), TestCaseError> {
    let src = program(seed, tick, straight);
    let m =
        compile("timing.mbl", &src).map_err(|e| TestCaseError::fail(format!("{e:?}\n{src}")))?;
    prop_assert_eq!(m.tick_ms, tick);
    let b = &m.states[0].behaviors[0];
    let wcet = ticks(b.wcet, tick);
    let Some(w) = wcet else {
        return Err(TestCaseError::fail(format!("unbounded body:\n{src}")));
    };
    let until = u32::try_from((w + 3) * u64::from(tick)).unwrap_or(u32::MAX);
    let (body, held) = measured(&m, until);
    prop_assert!(
        body.is_some(),
        "did not finish within its wcet {} ticks:\n{}",
        w,
        src
    );
    let got = body.unwrap_or(0);
    prop_assert!(got <= w, "body: {} ticks > wcet {}:\n{}", got, w, src);
    if straight {
        prop_assert_eq!(got, w, "straight-line body not exact:\n{}", src);
    }
    for (d, &seen) in held.iter().enumerate() {
        let bound = b
            .sections
            .iter()
            .filter(|s| s.resources.first() == Some(&d))
            .filter_map(|s| ticks(s.wcet, tick))
            .max();
        if let (Some(h), Some(bd)) = (seen, bound) {
            prop_assert!(
                h <= bd,
                "section on d{}: {} ticks > wcet {}:\n{}",
                d,
                h,
                bd,
                src
            );
            if straight {
                prop_assert_eq!(h, bd, "straight-line section on d{} not exact:\n{}", d, src);
            }
        }
    }
    Ok(())
}

/// H-time against D-8..D-17 turn by turn: each tick the behavior's turn ends, if it does
/// not finish, at an instruction whose `ends_turn` the model sets and which takes ticks; one
/// visit of a timed step, op or wait there lasts at most the model's `ticks` turns, and
/// exactly that many on a straight-line path (a back-edge's visits run together when the
/// loop body ends no turn, so only its classification is checked).
fn check_turn_ends(seed: u64, tick: u32, straight: bool) -> Result<(), TestCaseError> {
    let src = program(seed, tick, straight);
    let m =
        compile("timing.mbl", &src).map_err(|e| TestCaseError::fail(format!("{e:?}\n{src}")))?;
    let b = &m.states[0].behaviors[0];
    let model = Clock::of(&m).body(b);
    let script = Script::parse("seed = 1\n").expect("script");
    let mut port = ScriptedPort::new(&m, &script).expect("binds");
    let mut interp = Interp::new(&m);
    let until = ticks(b.wcet, tick).unwrap_or(200) + 3;
    // (pc, consecutive turns ended there)
    let mut run: Option<(usize, u64)> = None;
    let close = |run: Option<(usize, u64)>, last: bool| -> Result<(), TestCaseError> {
        let Some((pc, n)) = run else { return Ok(()) };
        if matches!(b.code[pc], Instr::Yield { .. }) {
            return Ok(());
        }
        let t = model[pc];
        if let Some(k) = t.ticks {
            prop_assert!(n <= k, "pc {}: {} turns > model {}:\n{}", pc, n, k, src);
            if straight && !last {
                prop_assert_eq!(n, k, "pc {}: straight-line visit not exact:\n{}", pc, src);
            }
        }
        Ok(())
    };
    for k in 0..until {
        let now = u32::try_from(k * u64::from(tick)).unwrap_or(u32::MAX);
        port.set_time(now);
        interp.tick(&mut port, now, tick, &mut NoTrace);
        let at = interp.turn_stopped_at().map(|(_, pc)| pc);
        if let Some(pc) = at {
            let t = model[pc];
            prop_assert!(
                t.ends_turn && t.ticks != Some(0),
                "turn ended at pc {} ({:?}), which the model says does not end a turn:\n{}",
                pc,
                b.code[pc],
                src
            );
        }
        run = match (run, at) {
            (Some((p, n)), Some(pc)) if p == pc => Some((p, n + 1)),
            (r, at) => {
                close(r, false)?;
                at.map(|pc| (pc, 1))
            }
        };
    }
    close(run, true)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, failure_persistence: None, ..ProptestConfig::default() })]

    /// H-time: the interpreter's turns end exactly where the model's `ends_turn` says.
    #[test]
    fn h_time_turns_end_where_the_model_says(seed in any::<u64>(), tick in prop::sample::select(vec![50u32, 70, 100, 120]), straight in any::<bool>()) {
        check_turn_ends(seed, tick, straight)?;
    }

    /// H-time: no run of a section or body exceeds its wcet in ticks.
    #[test]
    fn h_time_sections_and_bodies_within_wcet(seed in any::<u64>(), tick in prop::sample::select(vec![50u32, 70, 100, 120])) {
        check_model(seed, tick, false)?;
    }

    /// H-time: on a path with no branch and no `random`, the wcet is what the run takes.
    #[test]
    fn h_time_straight_line_is_exact(seed in any::<u64>(), tick in prop::sample::select(vec![50u32, 70, 100, 120])) {
        check_model(seed, tick, true)?;
    }
}

/// The shape of issue 10: L takes the camera (a `ceiling` resource H also locks), makes H
/// ready in the same turn, and runs `section`; H's deadline is checked against B_start(H).
fn issue10(section: &str, deadline: &str) -> String {
    format!(
        r#"import "mindart"
program P on MinDART {{
    resource camera: ceiling
    var go: bool = false
    var n: int = 0
    initial state S {{
        behavior H priority 2 when go deadline {deadline} {{
            go = false
            lock camera {{ drive(0, 0) }}
        }}
        behavior L priority 1 every 60s {{
            lock camera {{
                go = true
                {section}
            }}
        }}
    }}
}}
"#
    )
}

/// H's measured longest ready-to-start time and deadline misses in a 20 s run.
fn run_h(m: &Module) -> (u64, u64) {
    let script = Script::parse("seed = 1\n").expect("script");
    let (interp, _, _) = run_scripted_at_tick(m, &script, 20_000, 0).expect("binds");
    let h = &interp.stats()[0];
    (h.max_ready_to_start_ms, h.deadline_misses)
}

/// H-time and D-20 on the four programs of issue 10: B_start(H) is exactly what the run
/// measures; with the deadline the old bound accepted, E0302 is raised and the run misses.
#[test]
fn h_time_issue10_examples_are_bounded_exactly() {
    // (section, the old bound's deadline that used to check clean, the tick-counted bound)
    let cases = [
        ("repeat 20 { n = n + 1 }", "1s", 2_000),
        ("repeat 3 { wait 1s }", "3s", 3_300),
        (
            "wait 10ms wait 10ms wait 10ms wait 10ms wait 10ms",
            "100ms",
            500,
        ),
        (
            "repeat 0 - 2147483647 - 2147483647 + 8 { wait 1s }",
            "1s",
            11_000,
        ),
    ];
    for (section, deadline, bound) in cases {
        let m = compile("issue10.mbl", &issue10(section, deadline)).expect("checks");
        let a = analyze(&m);
        let h = a.behavior(0, 0).expect("H");
        assert_eq!(h.start_blocking, Bound::Ms(bound), "{section}");
        let codes: Vec<&str> = a.errors().map(|d| d.code).collect();
        assert_eq!(codes, vec!["E0302"], "{section}");
        let (waited, misses) = run_h(&m);
        assert_eq!(waited, bound, "{section}: measured ready-to-start");
        assert_eq!(misses, 1, "{section}");
        // At the bound itself the deadline holds and the run meets it.
        let ok = format!("{bound}ms");
        let m = compile("issue10.mbl", &issue10(section, &ok)).expect("checks");
        assert!(!analyze(&m).has_errors(), "{section} with deadline {ok}");
        assert_eq!(run_h(&m), (bound, 0), "{section} with deadline {ok}");
    }
}
