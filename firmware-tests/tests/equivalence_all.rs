//! Differential tests over every emitted program (rule F-2): the examples that check clean, the
//! generated programs and the fixtures, each driven by random sensor histories and seeds through
//! the scripted port, must give the interpreter's trace event for event and make the same
//! calls of the port: the full command log (actuator commands with their arguments, op
//! starts, polls and aborts, device saves and restores, random draws, sensor reads).

use firmware_tests::{
    first_difference, first_log_difference, fixtures, run_firmware, LogPort, PortCall, PROGRAMS,
};
use mindart_lang::ir::{Module, Value};
use mindart_lang::types::Type;
use mindart_runtime::interp::Interp;
use mindart_runtime::scripted::ScriptedPort;
use mindart_runtime::trace::{TraceEvent, VecTrace};
use proptest::prelude::*;
use std::path::Path;

const DT: u32 = 100;

fn modules() -> &'static [(String, Module)] {
    static MODULES: std::sync::OnceLock<Vec<(String, Module)>> = std::sync::OnceLock::new();
    MODULES.get_or_init(|| {
        let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
        fixtures::all_programs(&examples)
            .into_iter()
            .filter_map(|(n, o)| fixtures::load(&o).map(|(m, _)| (n, m)))
            .collect()
    })
}

/// A script for any platform: every op that returns an option sometimes fails, ops that use a
/// stateful device move it (so clobbering and restoring show in the device state).
fn script_for(module: &Module, seed: u64) -> String {
    let mut s = format!("seed = {seed}\n");
    for op in &module.platform.ops {
        let results = match &op.ret {
            Some(Type::Option(inner)) => match **inner {
                Type::Pose => {
                    r#"["none", [1.0, 2.0, 0.5], [0.2, -0.3, 1.0], "none", [3.0, 0.5, -2.0]]"#
                }
                Type::Pos => r#"["none", [1.0, 2.0], [0.2, -0.3]]"#,
                Type::Bool => r#"["none", true, false]"#,
                Type::Int => r#"["none", 1, 2]"#,
                _ => r#"["none", 0.4, -0.2, 1.1]"#,
            },
            Some(Type::Bool) => "[true, false]",
            Some(Type::Int) => "[1, 3, 0]",
            Some(Type::Real | Type::Length | Type::Angle | Type::Duration) => "[0.3, 0.1, 0.7]",
            _ => "[]",
        };
        s.push_str(&format!(
            "[[op]]\nname = \"{}\"\nresults = {results}\n",
            op.name
        ));
        let stateful = op
            .devices
            .iter()
            .find(|&&d| module.platform.devices[d].stateful);
        if let (Some(&d), false) = (stateful, op.params.is_empty()) {
            s.push_str(&format!("sets = \"{}\"\n", module.platform.devices[d].name));
        }
    }
    s
}

/// Sensor values per tick from a seed: each sensor toggles now and then (bools) or wanders
/// (numbers), so triggers fire, go away, and fire again.
struct Driver {
    state: u64,
}

impl Driver {
    fn next(&mut self) -> u64 {
        self.state = self
            .state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.state >> 33
    }
    fn apply(&mut self, module: &Module, port: &mut ScriptedPort, now: u32) {
        port.set_time(now);
        for (i, s) in module.platform.sensors.iter().enumerate() {
            let r = self.next();
            if r % 100 >= 12 {
                continue;
            }
            let v = match s.ty {
                Type::Bool => Value::Bool(r & 1 == 0),
                Type::Int => Value::Int((r % 7) as i32 - 3),
                _ => Value::Num((r % 1000) as f32 / 250.0 - 2.0),
            };
            port.set_sensor(i, v);
        }
    }
}

/// The interpreter's and the firmware's trace and port log for one run.
struct Run {
    trace: Vec<TraceEvent>,
    log: Vec<PortCall>,
}

fn both(name: &str, module: &Module, seed: u64, history: u64, until: u32) -> (Run, Run) {
    let script = script_for(module, seed);
    let new_port =
        || LogPort::new(ScriptedPort::from_toml(module, &script).expect("generic script binds"));
    let mut port = new_port();
    let mut interp = Interp::new(module);
    let mut trace = VecTrace::new(0);
    let mut d = Driver { state: history };
    let mut now = 0;
    while now < until {
        port.log.push(PortCall::Tick(now));
        d.apply(module, &mut port.inner, now);
        interp.tick(&mut port, now, DT, &mut trace);
        now += DT;
    }
    let want = Run {
        trace: trace.events,
        log: port.log,
    };
    let mut port = new_port();
    let mut d = Driver { state: history };
    let fw = run_firmware(name, &mut port, until, DT, &mut |p, now| {
        p.log.push(PortCall::Tick(now));
        d.apply(module, &mut p.inner, now)
    })
    .expect("every program has a firmware runner");
    (
        want,
        Run {
            trace: fw,
            log: port.log,
        },
    )
}

fn difference(want: &Run, got: &Run) -> Option<String> {
    first_difference(&want.trace, &got.trace).or_else(|| first_log_difference(&want.log, &got.log))
}

#[test]
fn f2_every_program_matches_the_interpreter() {
    let ms = modules();
    assert_eq!(ms.len(), PROGRAMS.len());
    for (name, m) in ms {
        for seed in [1, 2, 3] {
            // (some programs command nothing; their logs still hold reads, ops and draws)
            let (want, got) = both(name, m, seed, seed * 77 + 5, 60_000);
            assert!(!want.trace.is_empty(), "{name}: empty trace");
            if let Some(d) = difference(&want, &got) {
                panic!("{name} (seed {seed}): {d}");
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn f2_random_program_seed_and_history_match(pick in 0usize..64, seed in 0u64..10_000, history in any::<u64>()) {
        let ms = modules();
        let (name, m) = &ms[pick % ms.len()];
        let (want, got) = both(name, m, seed, history, 30_000);
        prop_assert!(difference(&want, &got).is_none(), "{}: {}", name, difference(&want, &got).unwrap_or_default());
    }
}
