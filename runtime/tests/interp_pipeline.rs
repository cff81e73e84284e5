//! The interpreter on programs from MBL source (parse, check, lower): the forager's golden
//! trace, and the soundness of the checker against the runtime on generated programs
//! (`generate_program`, and `generate_contended`'s accepted programs with real lock
//! contention), with the four former soundness bugs of H-block pinned by tests.

mod interp_support;

use interp_support::*;
use mindart_lang::analysis::Analysis;
use mindart_lang::analysis::{
    analyze,
    gen::{
        generate_contended, generate_contended_with, generate_program, generate_variant, Contended,
        Variant,
    },
};
use mindart_lang::ir::{Bound, Module, Value};
use mindart_runtime::interp::Interp;
use mindart_runtime::scripted::{run_scripted, Script, ScriptedPort};
use mindart_runtime::trace::{Event, NoTrace, VecTrace};
use proptest::prelude::*;

const FORAGER_SCRIPT: &str = r#"
seed = 1
[[op]]
name = "find_beacon"
results = ["none", "none", "0.3rad", "none"]
[[op]]
name = "localize"
results = [[1.0, 2.0, 0.0]]
[[sensor]]
name = "bump_front"
at = "2s"
value = true
[[sensor]]
name = "bump_front"
at = "2100ms"
value = false
[[sensor]]
name = "ir_left"
at = "9s"
value = true
[[sensor]]
name = "ir_left"
at = "9500ms"
value = false
"#;

/// D-1..D-21 on the forager: search, avoid (preempting the search), detect, then the grab
/// state's approach losing the target and going back (D-19).
#[test]
fn d19_forager_golden_trace() {
    let m = forager();
    let script = Script::parse(FORAGER_SCRIPT).unwrap();
    let (interp, _, tr) = run_scripted(&m, &script, 12_000, 100, 0).unwrap();
    let detect = (0, 0);
    assert!(tr
        .events
        .iter()
        .any(|e| e.t_ms == 9000 && e.event == Event::Start { b: detect }));
    assert!(tr
        .events
        .iter()
        .any(|e| e.t_ms == 9000 && e.event == Event::StateChange { from: 0, to: 1 }));
    assert_eq!(interp.deadlocks(), 0);
    insta::assert_snapshot!(tr.to_jsonl());
}

/// D-3 and S-4 on `examples/timers.mbl`: `every 0.25min` is due when its state is entered
/// (t = 0) and then every 15 s; `for 0.001h` holds the robot 3.6 s; after the third lap the
/// program leaves the state at 30.1 s. The firmware equivalence tests run the same example.
#[test]
fn d3_every_fires_at_entry_then_once_per_period_in_minutes() {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/timers.mbl"
    ))
    .expect("examples/timers.mbl is readable");
    let m = compile("examples/timers.mbl", &src).expect("the timers example checks");
    let script = Script::parse("seed = 1\n").unwrap();
    let (_, _, tr) = run_scripted(&m, &script, 40_000, 100, 0).unwrap();
    let starts = |b: (usize, usize)| -> Vec<u32> {
        tr.events
            .iter()
            .filter(|e| e.event == Event::Start { b })
            .map(|e| e.t_ms)
            .collect()
    };
    assert_eq!(starts((0, 1)), vec![0, 15_000, 30_000], "Turn");
    assert_eq!(
        starts((0, 2)).first(),
        Some(&3_700),
        "Cruise after the 3.6 s turn"
    );
    assert!(tr
        .events
        .iter()
        .any(|e| e.t_ms == 30_100 && e.event == Event::StateChange { from: 0, to: 1 }));
}

/// D-3 and D-19 on `examples/alarm.mbl`: an `after D` behavior starts exactly once per
/// entry of its state, at the first tick at least D after the entry (the `now` of the
/// state's first tick), and again only after the state is entered again. `Search` is entered
/// at 0, 17.2 s and 34.4 s (`Back`'s `goto` at 17.1 s; the first tick in the new state is the
/// next one), `Home` at 12.1 s and 29.3 s.
#[test]
fn d3_after_fires_once_per_entry() {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/alarm.mbl"
    ))
    .expect("examples/alarm.mbl is readable");
    let m = compile("examples/alarm.mbl", &src).expect("the alarm example checks");
    let script = Script::parse("seed = 1\n").unwrap();
    let (_, _, tr) = run_scripted(&m, &script, 50_000, 100, 0).unwrap();
    let starts = |b: (usize, usize)| -> Vec<u32> {
        tr.events
            .iter()
            .filter(|e| e.event == Event::Start { b })
            .map(|e| e.t_ms)
            .collect()
    };
    let ready = |b: (usize, usize)| -> Vec<u32> {
        tr.events
            .iter()
            .filter(|e| e.event == Event::Ready { b })
            .map(|e| e.t_ms)
            .collect()
    };
    // `after 0.2min` from 0, 17.2 s and 34.4 s.
    assert_eq!(starts((0, 0)), vec![12_000, 29_200, 46_400], "GoHome");
    assert_eq!(ready((0, 0)), vec![12_000, 29_200, 46_400], "GoHome");
    // `after 3s`: once per entry, although it finishes long before the state is left.
    assert_eq!(starts((0, 1)), vec![3_000, 20_200, 37_400], "Beep");
    assert_eq!(ready((0, 1)), vec![3_000, 20_200, 37_400], "Beep");
    // `after 5s` from 12.1 s and 29.3 s.
    assert_eq!(starts((1, 0)), vec![17_100, 34_300], "Back");
    let changes: Vec<u32> = tr
        .events
        .iter()
        .filter(|e| matches!(e.event, Event::StateChange { .. }))
        .map(|e| e.t_ms)
        .collect();
    assert_eq!(changes, vec![12_000, 17_100, 29_200, 34_300, 46_400]);
}

/// D-3: with a tick that does not divide D, `after D` starts at the first tick boundary at
/// or past entry + D (here 250 ms ticks and `after 1.1s`: 1250 ms), never earlier.
#[test]
fn d3_after_rounds_up_to_the_next_tick() {
    let src = r#"import "mindart"
program P on MinDART {
    initial state S {
        behavior Late priority 2 after 1.1s {
            drive(0, 0)
        }
        behavior Idle priority 1 always {
            wait 1s
        }
    }
}
"#;
    let m = compile("late.mbl", src).expect("checks");
    let script = Script::parse("seed = 1\n").unwrap();
    let (_, _, tr) = run_scripted(&m, &script, 10_000, 250, 0).unwrap();
    let starts: Vec<u32> = tr
        .events
        .iter()
        .filter(|e| e.event == Event::Start { b: (0, 0) })
        .map(|e| e.t_ms)
        .collect();
    assert_eq!(starts, vec![1_250]);
}

/// D-21: the same module and script give the same trace, twice.
#[test]
fn d21_forager_is_deterministic() {
    let m = forager();
    let script = Script::parse(FORAGER_SCRIPT).unwrap();
    let a = run_scripted(&m, &script, 60_000, 100, 0)
        .unwrap()
        .2
        .to_jsonl();
    let b = run_scripted(&m, &script, 60_000, 100, 0)
        .unwrap()
        .2
        .to_jsonl();
    assert_eq!(a, b);
}

/// A random sensor history: each tick, each bool sensor flips with probability 1/`flip`.
fn drive_random(
    m: &Module,
    seed: u64,
    until_ms: u32,
    flip: u64,
) -> (Interp<'_>, VecTrace, Vec<String>) {
    let mut port = ScriptedPort::new(
        m,
        &Script {
            seed,
            ..Script::default()
        },
    )
    .unwrap();
    let mut interp = Interp::new(m);
    let mut tr = VecTrace::new(0);
    let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = move || {
        // xorshift: a cheap, seeded history independent of the port's own stream
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    let mut vals: Vec<bool> = vec![false; m.platform.sensors.len()];
    let mut clobbers = Vec::new();
    let mut saved: Vec<Option<Vec<f32>>> = Vec::new();
    for now in (0..until_ms).step_by(100) {
        for (i, v) in vals.iter_mut().enumerate() {
            if next() % flip == 0 {
                *v = !*v;
            }
            if m.platform.sensors[i].ty == mindart_lang::types::Type::Bool {
                port.set_sensor(i, Value::Bool(*v));
            }
        }
        let n = tr.events.len();
        interp.tick(&mut port, now, 100, &mut tr);
        // no behavior resumes with a preserved device disturbed (D-9)
        for e in &tr.events[n..] {
            let st = &m.states[e.event_state()];
            match &e.event {
                Event::Save { b, device } => {
                    let k = interp_flat(m, *b);
                    saved.resize(saved.len().max(k + 1), None);
                    let slot = saved[k].get_or_insert_with(|| vec![0.0; m.platform.devices.len()]);
                    slot[*device] = port.device(*device).0;
                }
                Event::Restore { b, device } => {
                    let k = interp_flat(m, *b);
                    let want = saved.get(k).and_then(|s| s.as_ref()).map(|s| s[*device]);
                    if want.is_some_and(|w| w != port.device(*device).0) {
                        clobbers.push(format!("{} at {}", st.behaviors[b.1].name, e.t_ms));
                    }
                }
                _ => {}
            }
        }
    }
    (interp, tr, clobbers)
}

fn interp_flat(m: &Module, b: (usize, usize)) -> usize {
    m.states[..b.0]
        .iter()
        .map(|s| s.behaviors.len())
        .sum::<usize>()
        + b.1
}

trait EventState {
    fn event_state(&self) -> usize;
}
impl EventState for mindart_runtime::trace::TraceEvent {
    fn event_state(&self) -> usize {
        match &self.event {
            Event::Save { b, .. } | Event::Restore { b, .. } => b.0,
            _ => 0,
        }
    }
}

/// A generated program; odd seeds get the generator's repairs (every resource under
/// `ceiling`, `preserves` everywhere, loose deadlines) so that more programs with contended
/// locks pass the checker.
fn generated(seed: u64, size: usize) -> String {
    if seed & 1 == 0 {
        generate_program(seed, size)
    } else {
        let v = Variant {
            all_ceiling: true,
            add_preserves: true,
            deadline_extra_ms: 100_000,
            ..Variant::default()
        };
        generate_variant(seed, size, &v)
    }
}

/// Soundness of the blocking bound (H-block): for generated programs the checker accepts, under random sensor
/// histories for 60 s, each behavior's longest blocking within one activation never exceeds
/// the analysis' B(H) (D-20: blocking is counted in whole ticks, and so is B(H), rule
/// H-time: no allowance), no deadlock is observed, and no preserved device comes back
/// disturbed.
fn check_sound(seed: u64, size: usize, history: u64) -> Result<bool, TestCaseError> {
    let src = generated(seed, size);
    let Ok(m) = compile("gen.mbl", &src) else {
        return Ok(false);
    };
    let a = analyze(&m);
    if a.has_errors() {
        return Ok(false);
    }
    let (interp, _, clobbers) = drive_random(&m, history, 60_000, 7);
    prop_assert_eq!(
        interp.deadlocks(),
        0,
        "deadlock in an accepted program:\n{}",
        src
    );
    prop_assert!(clobbers.is_empty(), "{:?}\n{}", clobbers, src);
    for s in interp.stats() {
        let Some(f) = a.behavior(s.state, s.behavior) else {
            continue;
        };
        if let Bound::Ms(b) = f.blocking {
            prop_assert!(
                s.max_blocking_ms <= b,
                "{}: observed {} ms > bound {} ms:\n{}",
                f.name,
                s.max_blocking_ms,
                b,
                src
            );
        }
    }
    Ok(true)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn h_block_observed_blocking_within_bound(seed in 0u64..1_000_000, size in 1usize..4, history in 1u64..1_000_000) {
        check_sound(seed, size, history)?;
    }
}

/// E0304 is not a false alarm: some generated program it rejects does deadlock under some
/// random history.
#[test]
fn e0304_rejected_programs_can_deadlock() {
    let mut rejected = 0;
    for seed in 0..3000u64 {
        let src = generate_program(seed, 3);
        let Ok(m) = compile("gen.mbl", &src) else {
            continue;
        };
        let a = analyze(&m);
        if !a.errors().any(|d| d.code == "E0304") {
            continue;
        }
        rejected += 1;
        for h in 1..12u64 {
            let (interp, _, _) = drive_random(&m, h, 60_000, 5);
            if interp.deadlocks() > 0 {
                eprintln!("seed {seed} deadlocks under history {h} ({rejected} rejected tried)");
                return;
            }
        }
        if rejected >= 80 {
            break;
        }
    }
    panic!("no E0304 program deadlocked ({rejected} tried)");
}

/// The forager runs without allocation-visible surprises for long: no deadlock, no blocking
/// beyond the bounds (smoke, with the analysis of the real program).
#[test]
fn h_block_forager_within_bound() {
    let m = forager();
    let a = analyze(&m);
    for h in 1..6 {
        let (interp, _, clobbers) = drive_random(&m, h, 120_000, 9);
        assert_eq!(interp.deadlocks(), 0);
        assert!(clobbers.is_empty(), "{clobbers:?}");
        for s in interp.stats() {
            let f = a.behavior(s.state, s.behavior).unwrap();
            if let Bound::Ms(b) = f.blocking {
                assert!(
                    s.max_blocking_ms <= b,
                    "{}: {} > {}",
                    f.name,
                    s.max_blocking_ms,
                    b
                );
            }
        }
    }
    let _ = NoTrace;
}

/// The soundness property is not vacuous: the generator yields programs the checker accepts
/// and that block at run time. (Few do: most generated programs are rejected, chiefly for
/// E0305 and E0306, which is why the hazard examples are also run below.)
#[test]
fn h_block_generator_gives_accepted_programs_that_block() {
    let (mut accepted, mut blocking) = (0, 0);
    for seed in 0..120u64 {
        let Ok(m) = compile("gen.mbl", &generated(seed, 1 + (seed % 3) as usize)) else {
            continue;
        };
        if analyze(&m).has_errors() {
            continue;
        }
        accepted += 1;
        let (interp, _, _) = drive_random(&m, seed + 1, 60_000, 7);
        if interp.stats().iter().any(|s| s.max_blocking_ms > 0) {
            blocking += 1;
        }
    }
    eprintln!("accepted {accepted}, with blocking {blocking}");
    assert!(
        accepted >= 20 && blocking >= 2,
        "accepted {accepted}, blocking {blocking}"
    );
}

/// Soundness on the hand-written `examples/hazards/*_fixed.mbl` programs the checker accepts.
#[test]
fn h_block_fixed_hazard_examples_within_bound() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/hazards");
    let mut ran = 0;
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .collect();
    entries.sort();
    for path in entries {
        let name = path.display().to_string();
        if !name.ends_with("_fixed.mbl") {
            continue;
        }
        let src = std::fs::read_to_string(&path).unwrap();
        let Ok(m) = compile(&name, &src) else {
            continue;
        };
        let a = analyze(&m);
        if a.has_errors() {
            continue;
        }
        ran += 1;
        for h in 1..8 {
            let (interp, _, clobbers) = drive_random(&m, h, 60_000, 6);
            assert_eq!(interp.deadlocks(), 0, "{name}");
            assert!(clobbers.is_empty(), "{name}: {clobbers:?}");
            for s in interp.stats() {
                let f = a.behavior(s.state, s.behavior).unwrap();
                if let Bound::Ms(b) = f.blocking {
                    assert!(
                        s.max_blocking_ms <= b,
                        "{name} {}: {} > {b}",
                        f.name,
                        s.max_blocking_ms
                    );
                }
            }
        }
    }
    assert!(ran >= 3, "only {ran} fixed examples checked clean");
}

/// What one run of a contended program showed, for the vacuity and tightness checks.
#[derive(Debug, Default)]
struct Observed {
    /// Some behavior was blocked by lower-priority work (D-20) at least once.
    blocked: bool,
    /// The largest `max_blocking / B(H)` over behaviors with a bounded, non-zero B(H).
    tightest: f64,
}

/// Soundness of the analysis (H-block, D-9, H-deadlock) for one accepted program `src` under the random history `history`:
/// no deadlock; no preserved device comes back disturbed (D-9); each behavior's longest
/// blocking episode is within B(H) (H-block, exact: rule H-time); and the
/// highest-priority behavior of each state, which only lower-priority work can keep from
/// starting, starts within B_start(H) (H-block-start). `None` when the
/// checker rejects `src`.
fn check_contended(
    src: &str,
    history: u64,
    until_ms: u32,
) -> Result<Option<Observed>, TestCaseError> {
    let Ok(m) = compile("contended.mbl", src) else {
        return Ok(None);
    };
    let a = analyze(&m);
    if a.has_errors() {
        return Ok(None);
    }
    let (interp, _, clobbers) = drive_random(&m, history, until_ms, 7);
    prop_assert_eq!(
        interp.deadlocks(),
        0,
        "deadlock in an accepted program:\n{}",
        src
    );
    prop_assert!(clobbers.is_empty(), "{:?}\n{}", clobbers, src);
    let mut obs = Observed::default();
    for s in interp.stats() {
        let Some(f) = a.behavior(s.state, s.behavior) else {
            continue;
        };
        obs.blocked |= s.max_blocking_ms > 0;
        if let Bound::Ms(b) = f.blocking {
            prop_assert!(
                s.max_blocking_ms <= b,
                "H-block: {} observed {} ms > bound {} ms:\n{}",
                f.name,
                s.max_blocking_ms,
                b,
                src
            );
            if b > 0 {
                obs.tightest = obs.tightest.max(s.max_blocking_ms as f64 / b as f64);
            }
        }
        if is_top(&a, s.state, s.behavior) {
            if let Bound::Ms(b) = f.start_blocking {
                prop_assert!(
                    s.max_ready_to_start_ms <= b,
                    "H-block-start: {} ready {} ms before starting > bound {} ms:\n{}",
                    f.name,
                    s.max_ready_to_start_ms,
                    b,
                    src
                );
            }
        }
    }
    Ok(Some(obs))
}

/// Whether behavior `b` of state `s` has the highest base priority of its state.
fn is_top(a: &Analysis, s: usize, b: usize) -> bool {
    let Some(st) = a.states.get(s) else {
        return false;
    };
    let Some(me) = st.behaviors.get(b) else {
        return false;
    };
    st.behaviors
        .iter()
        .all(|o| o.base_priority <= me.base_priority)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, ..ProptestConfig::default() })]

    /// H-block, H-block-start, D-9 and no deadlock on contended generated programs.
    #[test]
    fn h_block_contended_within_bound(seed in 0u64..1_000_000, size in 1usize..4, history in 1u64..1_000_000) {
        check_contended(&generate_contended(seed, size), history, 30_000)?;
    }

    /// The same with the shapes H-block used to miscount (back-to-back sections, restarted
    /// ops, tails after sections, restore steps: H-hold, H-restart, H-restore).
    #[test]
    fn h_block_contended_all_shapes_within_bound(seed in 0u64..1_000_000, size in 1usize..4, history in 1u64..1_000_000) {
        let opts = Contended { back_to_back_sections: true, restartable_ops_in_sections: true, tail_after_sections: true, restore_steps: true };
        check_contended(&generate_contended_with(seed, size, &opts), history, 30_000)?;
    }
}

/// The contended property is not vacuous: most contended programs are accepted, most of
/// those block at run time, and the bound is not loose (for at least half of the blocking
/// programs, some behavior's observed blocking reaches half its B(H)). `SOUND_N=2000` runs more seeds (about 45 s in debug).
#[test]
fn h_block_contended_programs_are_accepted_block_and_bound_is_tight_somewhere() {
    let n: u64 = std::env::var("SOUND_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(60);
    let (mut accepted, mut blocking) = (0u32, 0u32);
    let mut ratios = Vec::new();
    for seed in 0..n {
        let src = generate_contended(seed, 1 + (seed % 3) as usize);
        let obs = match check_contended(&src, seed + 1, 30_000) {
            Ok(Some(o)) => o,
            Ok(None) => continue,
            Err(e) => panic!("seed {seed}: {e}"),
        };
        accepted += 1;
        if obs.blocked {
            blocking += 1;
            ratios.push(obs.tightest);
        }
    }
    ratios.sort_by(f64::total_cmp);
    eprintln!(
        "contended: {accepted}/{n} accepted, {blocking} block; observed/B(H) ratios {ratios:.2?}"
    );
    assert!(
        accepted as u64 * 10 >= n * 9,
        "only {accepted}/{n} accepted"
    );
    assert!(
        blocking * 3 >= accepted * 2,
        "only {blocking}/{accepted} block"
    );
    // Measured at 600 seeds: median 0.88, and about 40% of blocking programs reach their
    // bound exactly; ask for half reaching 50% so that a loosened B(H) fails here.
    let tight = ratios.iter().filter(|&&x| x >= 0.5).count();
    assert!(
        tight * 2 >= ratios.len(),
        "B(H) is loose: only {tight} of {} reach half their bound: {ratios:?}",
        ratios.len()
    );
}

/// Two critical sections of a lower behavior with no preemption point between them: L
/// releases `d0` and retakes it in the same turn (D-8 step 3, D-13, D-14), so under
/// `ceiling` it stays above H across both sections. H becomes ready at 100 ms, while L is in
/// its first section, and waits for both: 1000 ms of blocking, where H-block counts one
/// section per lower behavior ("after it releases what H waits for it drops below H and
/// cannot take a lock again while H is ready") and gives B(H) = 500 ms.
const BACK_TO_BACK_SECTIONS: &str = r#"
platform Gen {
    sensor s0: bool
    actuator drive(left: real, right: real)
    device d0
    op op0() uses d0
}

program P on Gen {
    resource d0: ceiling

    initial state S0 {
        behavior L priority 1 always {
            lock d0 {
                wait 500ms
            }
            lock d0 {
                wait 500ms
            }
        }
        behavior H priority 2 when s0 {
            lock d0 {
                op0()
            }
        }
    }
}
"#;

#[test]
fn h_block_back_to_back_sections_of_one_lower_behavior() {
    let m = compile("b2b.mbl", BACK_TO_BACK_SECTIONS).unwrap();
    let a = analyze(&m);
    assert!(!a.has_errors());
    let script =
        Script::parse("seed = 1\n[[sensor]]\nname = \"s0\"\nat = \"100ms\"\nvalue = true\n")
            .unwrap();
    let (interp, _, _) = run_scripted(&m, &script, 3_000, 100, 0).unwrap();
    let h = interp
        .stats()
        .iter()
        .find(|s| {
            a.behavior(s.state, s.behavior)
                .is_some_and(|f| f.name == "H")
        })
        .unwrap();
    let f = a.behavior(h.state, h.behavior).unwrap();
    let Bound::Ms(b) = f.blocking else {
        panic!("B(H) unbounded")
    };
    assert!(
        h.max_blocking_ms <= b,
        "observed {} ms > B(H) {} ms",
        h.max_blocking_ms,
        b
    );
}

/// A non-atomic op inside the section H waits on is aborted whenever a higher-priority
/// behavior preempts its holder, and starts again from the beginning (D-7, D-15). L holds
/// `d0` (under `inherit`) through a 500 ms op; H blocks on `d0` and L runs the op at H's
/// priority; M, above H, preempts L near the op's end and blocks on `d0` too, and L runs the
/// whole op again. The ticks L spent on the aborted attempt count against H, and so does the
/// restart: H-block's `wcet(s)` counts the op once.
const RESTARTED_OP_IN_SECTION: &str = r#"
platform Gen {
    sensor s0: bool
    sensor s1: bool
    actuator drive(left: real, right: real)
    device d0
    op slow() uses d0 takes 500ms
    op fast() uses d0
}

program P on Gen {
    resource d0: inherit

    initial state S0 {
        behavior L priority 1 always {
            lock d0 {
                slow()
            }
        }
        behavior H priority 2 when s0 {
            lock d0 {
                fast()
            }
        }
        behavior M priority 3 when s1 {
            lock d0 {
                fast()
            }
        }
    }
}
"#;

#[test]
fn h_block_h_restart_restarted_op_in_a_section_is_unbounded() {
    let m = compile("restart.mbl", RESTARTED_OP_IN_SECTION).unwrap();
    let a = analyze(&m);
    assert!(!a.has_errors());
    let script = Script::parse(
        "seed = 1\n[[sensor]]\nname = \"s0\"\nat = \"100ms\"\nvalue = true\n\
         [[sensor]]\nname = \"s1\"\nat = \"600ms\"\nvalue = true\n",
    )
    .unwrap();
    let (interp, _, tr) = run_scripted(&m, &script, 3_000, 100, 0).unwrap();
    let h = interp
        .stats()
        .iter()
        .find(|s| {
            a.behavior(s.state, s.behavior)
                .is_some_and(|f| f.name == "H")
        })
        .unwrap();
    let f = a.behavior(h.state, h.behavior).unwrap();
    // H-restart: M can abort L's op any number of times, so no finite B(H) is claimed.
    let Bound::Ms(b) = f.blocking else {
        assert!(h.max_blocking_ms > 500, "the op was not restarted");
        return;
    };
    assert!(
        h.max_blocking_ms <= b,
        "observed {} ms > B(H) {} ms\n{}",
        h.max_blocking_ms,
        b,
        tr.to_jsonl()
    );
}

/// Behavior `name`'s measured blocking and its static bound (exact: rule H-time, D-20).
fn blocking_of(m: &Module, a: &Analysis, script: &str, until_ms: u32, name: &str) -> (u64, u64) {
    let script = Script::parse(script).unwrap();
    let (interp, _, _) = run_scripted(m, &script, until_ms, 100, 0).unwrap();
    let s = interp
        .stats()
        .iter()
        .find(|s| {
            a.behavior(s.state, s.behavior)
                .is_some_and(|f| f.name == name)
        })
        .unwrap();
    let f = a.behavior(s.state, s.behavior).unwrap();
    let Bound::Ms(b) = f.blocking else {
        panic!("B({name}) unbounded")
    };
    (s.max_blocking_ms, b)
}

/// After releasing `d0`, L goes straight on to an atomic op (no preemption point between the
/// `Unlock` and the call), so H, which was blocked on `d0` under `inherit`, waits for the
/// section and the atomic op. H-block adds what follows a section only to `first(L)` and
/// only for `ceiling` sections; `item(L, s, R)` is `wcet(s)` alone, and B(H) takes the
/// larger of the two instead of their sum.
const ATOMIC_RUN_AFTER_SECTION: &str = r#"
platform Gen {
    sensor s0: bool
    actuator drive(left: real, right: real)
    device d0
    device d1
    op fast() uses d0
    op hold() uses d1 takes 1000ms atomic
}

program P on Gen {
    resource d0: inherit

    initial state S0 {
        behavior L priority 1 always {
            lock d0 {
                wait 500ms
            }
            hold()
        }
        behavior H priority 2 when s0 {
            lock d0 {
                fast()
            }
        }
    }
}
"#;

#[test]
fn h_block_atomic_run_after_a_section_is_not_counted() {
    let m = compile("tail.mbl", ATOMIC_RUN_AFTER_SECTION).unwrap();
    let a = analyze(&m);
    assert!(!a.has_errors());
    let script = "seed = 1\n[[sensor]]\nname = \"s0\"\nat = \"100ms\"\nvalue = true\n";
    let (observed, bound) = blocking_of(&m, &a, script, 3_000, "H");
    assert!(
        observed <= bound,
        "observed {observed} ms > bound {bound} ms"
    );
}

/// L holds `d1` (under `ceiling`) and `preserves` it; M, above the ceiling, preempts L every
/// 300 ms for a 100 ms drive. Each time L resumes it spends its turn on the 100 ms restore
/// step (D-9) and is preempted again before it gets further: H, blocked behind L's section,
/// accumulates those restore ticks for as long as the pattern lasts. H-block's `wcet(s)`
/// has no restore time in it, and the number of restores is bounded only by how often
/// higher behaviors preempt.
const RESTORE_STEPS_IN_SECTION: &str = r#"
platform Gen {
    actuator drive(left: real, right: real)
    device d1 stateful restore 100ms
    op put() uses d1 takes 300ms atomic
}

program P on Gen {
    resource d1: ceiling

    initial state S0 {
        behavior L priority 3 every 1000ms preserves d1 {
            lock d1 {
                wait 500ms
                put()
            }
        }
        behavior H priority 4 every 700ms preserves d1 {
            lock d1 {
                put()
            }
        }
        behavior M priority 5 every 300ms {
            drive(0.5, 0.5) for 100ms
        }
    }
}
"#;

#[test]
fn h_block_h_restore_steps_of_a_preempted_holder_make_it_unbounded() {
    let m = compile("restore.mbl", RESTORE_STEPS_IN_SECTION).unwrap();
    let a = analyze(&m);
    assert!(!a.has_errors());
    // H-restore: M can preempt L inside its section any number of times, each resume costs
    // a restore step, so no finite B(H) is claimed; the run shows why.
    let h = a.states[0]
        .behaviors
        .iter()
        .find(|f| f.name == "H")
        .unwrap();
    if h.blocking == Bound::Unbounded {
        let script = Script::parse("seed = 1\n").unwrap();
        let (interp, _, _) = run_scripted(&m, &script, 20_000, 100, 0).unwrap();
        let s = interp
            .stats()
            .iter()
            .find(|s| {
                a.behavior(s.state, s.behavior)
                    .is_some_and(|f| f.name == "H")
            })
            .unwrap();
        assert!(
            s.max_blocking_ms > 1_000,
            "restore steps did not accumulate"
        );
        return;
    }
    let (observed, bound) = blocking_of(&m, &a, "seed = 1\n", 20_000, "H");
    assert!(
        observed <= bound,
        "observed {observed} ms > bound {bound} ms"
    );
}

/// `check_sound` over the cases `off..off + n` of one deterministic sequence (the same
/// seeds in every run), printing each failure: how many failed (it stops after four).
fn sweep_sound(off: u64, n: u64) -> usize {
    let mut bad = 0;
    for i in off..off + n {
        let seed = i.wrapping_mul(2_654_435_761) % 1_000_000;
        let size = 1 + (i % 3) as usize;
        let history = 1 + (i.wrapping_mul(40503) % 999_999);
        if let Err(e) = check_sound(seed, size, history) {
            eprintln!("FAIL i={i} seed={seed} size={size} history={history}: {e}");
            bad += 1;
            if bad > 3 {
                break;
            }
        }
    }
    bad
}

/// A deterministic sweep of `check_sound` over `SWEEP_N` cases from `SWEEP_OFF` (release:
/// 100,000 in about 55 s; `h_block_sweep_first_cases` runs a slice of it in `cargo test`):
/// `SWEEP_N=100000 cargo test --release -p mindart-runtime --test interp_pipeline h_block_sweep -- --ignored`.
/// Before the H-hold/H-resume fix of issue 11 it found 4 programs whose observed blocking
/// exceeded B(H) by one or two ticks (cases 14368, 19654, 36274 and 44662: seeds 14048,
/// 446694, 794514, 957782, e.g. seed 14048: B1 observed 1400 ms > bound 1300 ms, a `none`
/// resource retaken by the lower behavior right after its release; minimized in
/// `blocking_classes.rs`); now 0 of 100,000 (and 0 of the next 100,000, `SWEEP_OFF=100000`).
#[test]
#[ignore = "slow (about 55 s in release); see the doc comment"]
fn h_block_sweep() {
    let n: u64 = std::env::var("SWEEP_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200);
    let off: u64 = std::env::var("SWEEP_OFF")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    assert_eq!(sweep_sound(off, n), 0);
}

/// The first cases of `h_block_sweep`'s sequence and the four it once found unsound (H-hold,
/// H-resume: a chained section's resume, one resume more per inner release).
#[test]
fn h_block_sweep_first_cases() {
    let mut bad = sweep_sound(0, SWEEP_DEBUG_N);
    for i in [14_368, 19_654, 36_274, 44_662] {
        bad += sweep_sound(i, 1);
    }
    assert_eq!(bad, 0);
}

/// How many cases `h_block_sweep_first_cases` runs (a debug build takes about 19 s).
const SWEEP_DEBUG_N: u64 = 2_000;
