//! Differential tests (rule F-2): the emitted firmware, driven through a `Hal` backed by the
//! interpreter's `RobotPort` (the scripted port), produces exactly the interpreter's event trace
//! for the same scenario and seed; and a different program does not.

use firmware_tests::{first_difference, fixtures, mini, mini_altered};
use mindart_lang::ir::{Module, Value};
use mindart_runtime::interp::Interp;
use mindart_runtime::scripted::ScriptedPort;
use mindart_runtime::trace::{TraceEvent, VecTrace};
use proptest::prelude::*;

const DT: u32 = 100;

/// A scenario: targets seen now and then, a bump, localization that fails once then succeeds.
const SCRIPT: &str = r#"
seed = 7
[[sensor]]
name = "bump_front"
at = "1500ms"
value = true
[[sensor]]
name = "bump_front"
at = "1800ms"
value = false
[[sensor]]
name = "ir_front"
at = "6s"
value = true
[[sensor]]
name = "ir_front"
at = "6200ms"
value = false
[[op]]
name = "localize"
results = ["none", [1.0, 2.0, 0.5], [3.0, -1.0, 0.0]]
sets = "turret"
[[op]]
name = "aim_turret"
duration = "200ms"
sets = "turret"
[[device]]
name = "turret"
at = "2500ms"
value = 0.7
"#;

/// A per-tick sensor history: `(ir_front, bump_front)` for tick `i`.
type History = Vec<(bool, bool)>;

fn apply(port: &mut ScriptedPort, history: &History, now: u32) {
    port.set_time(now);
    if let Some(&(ir, bump)) = history.get((now / DT) as usize) {
        port.set_sensor(0, Value::Bool(ir));
        port.set_sensor(1, Value::Bool(bump));
    }
}

fn interp_trace(module: &Module, script: &str, history: &History, until: u32) -> Vec<TraceEvent> {
    let mut port = ScriptedPort::from_toml(module, script).expect("test script binds");
    let mut interp = Interp::new(module);
    let mut trace = VecTrace::new(0);
    let mut now = 0;
    while now < until {
        apply(&mut port, history, now);
        interp.tick(&mut port, now, DT, &mut trace);
        now += DT;
    }
    trace.events
}

fn mini_firmware_trace(script: &str, history: &History, until: u32) -> Vec<TraceEvent> {
    let module = fixtures::mini();
    let mut port = ScriptedPort::from_toml(&module, script).expect("test script binds");
    mini::adapter::run(&mut port, until, DT, 0, &mut |p, now| {
        apply(p, history, now)
    })
}

#[test]
fn f2_mini_firmware_matches_the_interpreter_on_the_script() {
    let module = fixtures::mini();
    let want = interp_trace(&module, SCRIPT, &Vec::new(), 30_000);
    let got = mini_firmware_trace(SCRIPT, &Vec::new(), 30_000);
    // The scenario exercises the scheduler: preemption, restore, locks, ops, state changes.
    for kind in [
        "Preempt",
        "Resume",
        "Restore",
        "LockTake",
        "OpEnd",
        "StateChange",
        "Command",
    ] {
        assert!(
            want.iter()
                .any(|e| e.to_json_line().contains(&format!("\"event\":\"{kind}\""))),
            "scenario never produces {kind}"
        );
    }
    if let Some(d) = first_difference(&want, &got) {
        panic!("{d}");
    }
}

#[test]
fn f2_a_different_program_does_not_match() {
    let module = fixtures::mini();
    let want = interp_trace(&module, SCRIPT, &Vec::new(), 30_000);
    let altered = fixtures::mini_altered();
    let mut port = ScriptedPort::from_toml(&altered, SCRIPT).expect("test script binds");
    let got = mini_altered::adapter::run(&mut port, 30_000, DT, 0, &mut |p, now| {
        apply(p, &Vec::new(), now)
    });
    assert!(
        first_difference(&want, &got).is_some(),
        "an altered program produced the same trace"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Random sensor histories and random streams: same trace, event for event.
    #[test]
    fn f2_mini_firmware_matches_the_interpreter_on_random_histories(
        seed in 0u64..1_000,
        history in proptest::collection::vec((proptest::bool::weighted(0.1), proptest::bool::weighted(0.15)), 50..300),
    ) {
        let script = SCRIPT.replace("seed = 7", &format!("seed = {seed}"));
        let until = history.len() as u32 * DT;
        let module = fixtures::mini();
        let want = interp_trace(&module, &script, &history, until);
        let got = mini_firmware_trace(&script, &history, until);
        prop_assert!(first_difference(&want, &got).is_none(), "{}", first_difference(&want, &got).unwrap_or_default());
    }
}

/// F-2, the port's side: on the scenario the firmware makes exactly the interpreter's calls
/// of the port (commands with their arguments, op starts, polls and aborts, device saves and
/// restores, random draws, sensor reads), bit for bit; the scenario produces each kind.
#[test]
fn f2_mini_firmware_makes_the_interpreters_port_calls() {
    use firmware_tests::{first_log_difference, LogPort, PortCall};
    let module = fixtures::mini();
    let new_port =
        || LogPort::new(ScriptedPort::from_toml(&module, SCRIPT).expect("test script binds"));
    let mut port = new_port();
    let mut interp = Interp::new(&module);
    let mut now = 0;
    while now < 30_000 {
        port.log.push(PortCall::Tick(now));
        apply(&mut port.inner, &Vec::new(), now);
        interp.tick(&mut port, now, DT, &mut mindart_runtime::trace::NoTrace);
        now += DT;
    }
    let want = port.log;
    let mut port = new_port();
    mini::adapter::run(&mut port, 30_000, DT, 0, &mut |p, now| {
        p.log.push(PortCall::Tick(now));
        apply(&mut p.inner, &Vec::new(), now)
    });
    for kind in [
        "command", "op_start", "op_poll", "save", "restore", "random",
    ] {
        assert!(
            want.iter().any(|c| c.key().starts_with(kind)),
            "scenario never makes a {kind} call"
        );
    }
    if let Some(d) = first_log_difference(&want, &port.log) {
        panic!("{d}");
    }
}

/// D-3 and S-4 in the firmware: `examples/timers.mbl`'s `every 0.25min` behavior starts at
/// state entry and then every 15 s (0, 15 s, 30 s), its `for 0.001h` lasts 3.6 s, and the
/// trace equals the interpreter's.
#[test]
fn f2_timers_fire_on_time_in_the_firmware() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/timers.mbl");
    let (module, _) = fixtures::load(&fixtures::Origin::File(path)).expect("timers checks");
    let script = "seed = 1\n";
    let mut port = ScriptedPort::from_toml(&module, script).expect("binds");
    let got = firmware_tests::ex_timers::adapter::run(&mut port, 40_000, DT, 0, &mut |p, now| {
        p.set_time(now)
    });
    let starts: Vec<u32> = got
        .iter()
        .filter(|e| e.event == mindart_runtime::trace::Event::Start { b: (0, 1) })
        .map(|e| e.t_ms)
        .collect();
    assert_eq!(starts, vec![0, 15_000, 30_000]);
    let want = interp_trace(&module, script, &History::new(), 40_000);
    assert_eq!(first_difference(&want, &got), None);
}

/// Runs `examples/stuck_op.mbl` on `script` in the interpreter and in its firmware, asserts
/// equal traces and equal port-call logs, and gives the firmware's trace and call log.
fn stuck_op_both_ways(script: &str, until: u32) -> (Vec<TraceEvent>, Vec<String>) {
    use firmware_tests::{first_log_difference, LogPort, PortCall};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/stuck_op.mbl");
    let (module, _) = fixtures::load(&fixtures::Origin::File(path)).expect("stuck_op checks");
    let want = interp_trace(&module, script, &History::new(), until);
    let mut port = ScriptedPort::from_toml(&module, script).expect("binds");
    let got = firmware_tests::ex_stuck_op::adapter::run(&mut port, until, DT, 0, &mut |p, now| {
        p.set_time(now)
    });
    assert_eq!(first_difference(&want, &got), None);

    let new_port = || LogPort::new(ScriptedPort::from_toml(&module, script).expect("binds"));
    let mut port = new_port();
    let mut interp = Interp::new(&module);
    let mut now = 0;
    while now < until {
        port.log.push(PortCall::Tick(now));
        port.inner.set_time(now);
        interp.tick(&mut port, now, DT, &mut mindart_runtime::trace::NoTrace);
        now += DT;
    }
    let want = port.log;
    let mut port = new_port();
    firmware_tests::ex_stuck_op::adapter::run(&mut port, until, DT, 0, &mut |p, now| {
        p.log.push(PortCall::Tick(now));
        p.inner.set_time(now)
    });
    if let Some(d) = first_log_difference(&want, &port.log) {
        panic!("{d}");
    }
    (got, port.log.iter().map(PortCall::key).collect())
}

/// D-takes in the firmware: `examples/stuck_op.mbl` on a port whose atomic `localize` never
/// completes. The kernel cuts it off at its bound (5 s) exactly as the interpreter does: the
/// same trace (`OpFault` at 5 s, the failure value's `else` arm, Avoid started within its
/// proven 5 s) and the same port calls, the HAL's abort included.
#[test]
fn f2_a_stuck_op_faults_in_the_firmware_as_in_the_interpreter() {
    use mindart_runtime::trace::Event;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let script = std::fs::read_to_string(dir.join("stuck_op.toml")).expect("script file");
    let (got, calls) = stuck_op_both_ways(&script, 12_000);
    let faults: Vec<u32> = got
        .iter()
        .filter(|e| e.event == Event::OpFault { b: (0, 1), op: 0 })
        .map(|e| e.t_ms)
        .collect();
    assert_eq!(faults, vec![5_000]);
    let avoid_start = got
        .iter()
        .find(|e| e.event == Event::Start { b: (0, 0) })
        .map(|e| e.t_ms);
    assert!(
        avoid_start.is_some_and(|t| t <= 2_000 + 5_000),
        "{avoid_start:?}"
    );
    assert_eq!(calls.iter().filter(|c| *c == "op_abort 0").count(), 1);
}

/// D-op-fault in both runtimes: on a port whose `localize` reports failure when it is done
/// (5 s, its duration in the script), the interpreter and the firmware record `OpFault` at
/// 5 s, do not abort the op (it is over), take the failure value's `else` arm
/// (`drive(0, 0)`), and make the same port calls.
#[test]
fn f2_a_failed_op_faults_in_the_firmware_as_in_the_interpreter() {
    use firmware_tests::{first_log_difference, FailingOp, LogPort, PortCall};
    use mindart_runtime::trace::Event;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/stuck_op.mbl");
    let (module, _) = fixtures::load(&fixtures::Origin::File(path)).expect("stuck_op checks");
    let script = "seed = 1\n[[op]]\nname = \"localize\"\nresults = [[1.0, 2.0, 0.5]]\n";
    let until = 8_000;
    let new_port = || {
        LogPort::new(FailingOp {
            inner: ScriptedPort::from_toml(&module, script).expect("binds"),
            op: 0,
        })
    };
    let mut port = new_port();
    let mut interp = Interp::new(&module);
    let mut trace = VecTrace::default();
    let mut now = 0;
    while now < until {
        port.log.push(PortCall::Tick(now));
        port.inner.inner.set_time(now);
        interp.tick(&mut port, now, DT, &mut trace);
        now += DT;
    }
    let want = trace.events;
    let want_calls = port.log;
    let mut port = new_port();
    let got = firmware_tests::ex_stuck_op::adapter::run(&mut port, until, DT, 0, &mut |p, now| {
        p.log.push(PortCall::Tick(now));
        p.inner.inner.set_time(now)
    });
    assert_eq!(first_difference(&want, &got), None);
    if let Some(d) = first_log_difference(&want_calls, &port.log) {
        panic!("{d}");
    }
    let faults: Vec<u32> = want
        .iter()
        .filter(|e| e.event == Event::OpFault { b: (0, 1), op: 0 })
        .map(|e| e.t_ms)
        .collect();
    assert_eq!(faults, vec![5_000]);
    assert!(!want.iter().any(|e| matches!(e.event, Event::OpEnd { .. })));
    let keys: Vec<String> = port.log.iter().map(PortCall::key).collect();
    assert_eq!(keys.iter().filter(|c| *c == "op_abort 0").count(), 0);
    assert_eq!(keys.iter().filter(|c| c.ends_with(" failed")).count(), 1);
    let stop = want.iter().find(|e| {
        matches!(&e.event, Event::Command { b: (0, 1), actuator: 0, args }
            if args == &[Value::Num(0.0), Value::Num(0.0)])
    });
    assert_eq!(
        stop.map(|e| e.t_ms),
        Some(5_000),
        "the else arm runs at once"
    );
}

/// D-sensor-fault in the firmware: `bump_front` fails from 1 s to 3 s; the HAL's `Err` is
/// recorded as `SensorFault` each tick and the zero stands in, as in the interpreter (same
/// trace, same port calls).
#[test]
fn f2_a_failing_sensor_faults_in_the_firmware_as_in_the_interpreter() {
    use mindart_runtime::trace::Event;
    let script = "seed = 1\n[[sensor]]\nname = \"bump_front\"\nat = \"1s\"\nvalue = \"fail\"\n[[sensor]]\nname = \"bump_front\"\nat = \"3s\"\nvalue = true\n";
    let (got, calls) = stuck_op_both_ways(script, 4_000);
    let faults = got
        .iter()
        .filter(|e| matches!(e.event, Event::SensorFault { .. }))
        .count();
    assert_eq!(faults, 20);
    assert_eq!(calls.iter().filter(|c| c.ends_with(" fault")).count(), 20);
    let ready = got
        .iter()
        .find(|e| e.event == Event::Ready { b: (0, 0) })
        .map(|e| e.t_ms);
    assert_eq!(ready, Some(3_000));
}

/// D-3 and D-19 in the firmware: `examples/alarm.mbl`'s `after` behaviors start once per
/// entry of their state, at the first tick at least D after it (`GoHome`, `after 0.2min`, at
/// 12 s, 29.2 s and 46.4 s; `Beep`, `after 3s`, at 3 s, 20.2 s and 37.4 s), and the trace
/// equals the interpreter's.
#[test]
fn f2_after_fires_once_per_entry_in_the_firmware() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/alarm.mbl");
    let (module, _) = fixtures::load(&fixtures::Origin::File(path)).expect("alarm checks");
    let script = "seed = 1\n";
    let mut port = ScriptedPort::from_toml(&module, script).expect("binds");
    let got = firmware_tests::ex_alarm::adapter::run(&mut port, 50_000, DT, 0, &mut |p, now| {
        p.set_time(now)
    });
    let starts = |b: (usize, usize)| -> Vec<u32> {
        got.iter()
            .filter(|e| e.event == mindart_runtime::trace::Event::Start { b })
            .map(|e| e.t_ms)
            .collect()
    };
    assert_eq!(starts((0, 0)), vec![12_000, 29_200, 46_400], "GoHome");
    assert_eq!(starts((0, 1)), vec![3_000, 20_200, 37_400], "Beep");
    assert_eq!(starts((1, 0)), vec![17_100, 34_300], "Back");
    let want = interp_trace(&module, script, &History::new(), 50_000);
    assert_eq!(first_difference(&want, &got), None);
}
