//! The verdicts of rules H-reentrancy (E0303), H-deadlock (E0304) and H-race (E0305) confirmed
//! on the interpreter (rules D-4..D-15): each rejected program is run with a sensor script that
//! realizes its hazard, and the trace shows it (the device moved by the other behavior between
//! two uses, the `Deadlock` event, two uses of a device under way at once); each accepted
//! program is run over many schedules (scripted trigger times and random sensor histories)
//! without it. The programs are `examples/hazards/e030[345]_*.mbl` and
//! `lang/tests/programs/hazards/*.mbl`, the same files `lang/tests/analysis_hazards.rs` checks.

mod interp_support;

use interp_support::compile;
use mindart_lang::analysis::analyze;
use mindart_lang::ir::{DeviceId, Module, OpId, SensorId, Value};
use mindart_runtime::interp::Interp;
use mindart_runtime::port::{DeviceState, OpStatus, RobotPort};
use mindart_runtime::scripted::ScriptedPort;
use mindart_runtime::trace::{BehaviorRef, Event, VecTrace};
use std::collections::HashMap;

fn source(rel: &str) -> String {
    let path = format!("{}/../{rel}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The program, lowered, with the codes of the analysis' errors.
fn load(rel: &str) -> (Module, Vec<&'static str>) {
    let m = compile(rel, &source(rel)).unwrap_or_else(|c| panic!("{rel} does not check: {c:?}"));
    let mut codes: Vec<&'static str> = analyze(&m).errors().map(|d| d.code).collect();
    codes.dedup();
    (m, codes)
}

fn example(name: &str) -> String {
    format!("examples/hazards/{name}.mbl")
}

fn program(name: &str) -> String {
    format!("lang/tests/programs/hazards/{name}.mbl")
}

/// A scripted port that also records the turret's state at every op start and every op
/// completion: the k-th entry belongs to the k-th `OpStart` (`OpEnd`) event of the trace.
struct Recording {
    port: ScriptedPort,
    dev: DeviceId,
    at_start: Vec<f32>,
    at_done: Vec<f32>,
}

impl RobotPort for Recording {
    fn read_sensor(&mut self, sensor: SensorId) -> Value {
        self.port.read_sensor(sensor)
    }
    fn command(&mut self, actuator: usize, args: &[Value]) {
        self.port.command(actuator, args)
    }
    fn op_start(&mut self, op: OpId, args: &[Value], now_ms: u32, bound_ms: u32) {
        self.at_start.push(self.port.device(self.dev).0);
        self.port.op_start(op, args, now_ms, bound_ms)
    }
    fn op_poll(&mut self, op: OpId, now_ms: u32) -> OpStatus {
        let s = self.port.op_poll(op, now_ms);
        if let OpStatus::Done(_) = s {
            self.at_done.push(self.port.device(self.dev).0);
        }
        s
    }
    fn op_abort(&mut self, op: OpId) {
        self.port.op_abort(op)
    }
    fn save_device(&mut self, device: DeviceId) -> DeviceState {
        self.port.save_device(device)
    }
    fn restore_device(&mut self, device: DeviceId, state: DeviceState) {
        self.port.restore_device(device, state)
    }
    fn random_unit(&mut self) -> f32 {
        self.port.random_unit()
    }
}

/// How the sensors move: a scripted timeline (TOML `[[sensor]]` steps), or a random history
/// (each tick each bool sensor flips with probability 1/`flip`).
enum Schedule<'a> {
    Script(&'a str),
    Random { seed: u64, flip: u64 },
}

/// `aim_turret` and `localize` leave the turret at their first argument (0 for `localize`).
const OPS: &str = r#"
[[op]]
name = "aim_turret"
sets = "turret"
[[op]]
name = "localize"
sets = "turret"
"#;

struct Observed {
    trace: VecTrace,
    at_start: Vec<f32>,
    at_done: Vec<f32>,
    deadlocks: u64,
}

fn run(m: &Module, schedule: &Schedule, until_ms: u32) -> Observed {
    let script = match schedule {
        Schedule::Script(s) => format!("{OPS}\n{s}"),
        Schedule::Random { seed, .. } => format!("seed = {seed}\n{OPS}"),
    };
    let port = ScriptedPort::from_toml(m, &script).expect("test script binds");
    let dev = m
        .platform
        .devices
        .iter()
        .position(|d| d.name == "turret")
        .expect("a turret");
    let mut rec = Recording {
        port,
        dev,
        at_start: Vec::new(),
        at_done: Vec::new(),
    };
    let mut interp = Interp::new(m);
    let mut trace = VecTrace::new(0);
    let mut x = match schedule {
        Schedule::Random { seed, .. } => seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1,
        Schedule::Script(_) => 1,
    };
    let mut vals = vec![false; m.platform.sensors.len()];
    for now in (0..until_ms).step_by(100) {
        rec.port.set_time(now);
        if let Schedule::Random { flip, .. } = schedule {
            for (i, v) in vals.iter_mut().enumerate() {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                if x % flip == 0 {
                    *v = !*v;
                }
                rec.port.set_sensor(i, Value::Bool(*v));
            }
        }
        interp.tick(&mut rec, now, 100, &mut trace);
    }
    Observed {
        deadlocks: interp.deadlocks(),
        trace,
        at_start: rec.at_start,
        at_done: rec.at_done,
    }
}

fn uses_turret(m: &Module, op: OpId) -> bool {
    m.platform.ops.get(op).is_some_and(|o| {
        o.devices
            .iter()
            .any(|&d| m.platform.devices[d].name == "turret")
    })
}

fn name(m: &Module, b: BehaviorRef) -> &str {
    m.states[b.0].behaviors[b.1].name.as_str()
}

/// E0303 observed: a behavior starts a use of the turret with the turret not where its own
/// previous use in the same activation left it. Each clobber is `(time, victim, the behaviors
/// that used the turret in between)`.
fn clobbers(m: &Module, o: &Observed) -> Vec<(u32, String, Vec<String>)> {
    let (mut ks, mut kd) = (0, 0);
    let mut left: HashMap<BehaviorRef, f32> = HashMap::new();
    let mut between: HashMap<BehaviorRef, Vec<String>> = HashMap::new();
    let mut out = Vec::new();
    for e in &o.trace.events {
        match &e.event {
            Event::Start { b } | Event::Finish { b } | Event::Stop { b } => {
                left.remove(b);
                between.remove(b);
            }
            Event::OpStart { b, op } => {
                let v = o.at_start.get(ks).copied();
                ks += 1;
                if !uses_turret(m, *op) {
                    continue;
                }
                if let (Some(&l), Some(v)) = (left.get(b), v) {
                    if l != v {
                        let who = between.get(b).cloned().unwrap_or_default();
                        out.push((e.t_ms, name(m, *b).to_string(), who));
                    }
                }
                for (c, w) in between.iter_mut() {
                    if c != b {
                        w.push(name(m, *b).to_string());
                    }
                }
            }
            Event::OpEnd { b, op } => {
                let v = o.at_done.get(kd).copied();
                kd += 1;
                if uses_turret(m, *op) {
                    if let Some(v) = v {
                        left.insert(*b, v);
                        between.insert(*b, Vec::new());
                    }
                }
            }
            _ => {}
        }
    }
    out
}

/// E0305 observed: a behavior starts a use of the turret while another behavior's use is under
/// way (started, not ended: an op aborted by D-7 is still under way, its `Call` starts it again
/// on resume). Each overlap is `(time, the behavior whose use was under way, the other)`.
fn overlaps(m: &Module, o: &Observed) -> Vec<(u32, String, String)> {
    let mut under_way: HashMap<BehaviorRef, ()> = HashMap::new();
    let mut out = Vec::new();
    for e in &o.trace.events {
        match &e.event {
            Event::Start { b } | Event::Finish { b } | Event::Stop { b } => {
                under_way.remove(b);
            }
            Event::OpStart { b, op } if uses_turret(m, *op) => {
                for c in under_way.keys() {
                    if c != b {
                        out.push((e.t_ms, name(m, *c).to_string(), name(m, *b).to_string()));
                    }
                }
                under_way.insert(*b, ());
            }
            Event::OpEnd { b, op } if uses_turret(m, *op) => {
                under_way.remove(b);
            }
            _ => {}
        }
    }
    out
}

/// Many schedules: the trigger sensor `sensor` turns on at each tick of the first 3 s (and off
/// 2 s later), then random histories.
fn schedules(sensor: &str) -> Vec<String> {
    (0..30u32)
        .map(|k| {
            format!(
                "[[sensor]]\nname = \"{sensor}\"\nat = {}\nvalue = true\n[[sensor]]\nname = \"{sensor}\"\nat = {}\nvalue = false\n",
                k * 100,
                k * 100 + 2000
            )
        })
        .collect()
}

fn for_all_schedules(m: &Module, sensor: &str, mut check: impl FnMut(&Observed, &str)) {
    for s in schedules(sensor) {
        check(&run(m, &Schedule::Script(&s), 20_000), &s);
    }
    for seed in 1..9 {
        let label = format!("random history {seed}");
        check(&run(m, &Schedule::Random { seed, flip: 6 }, 60_000), &label);
    }
}

// ---- E0303 ----

/// H-reentrancy, example (higher-priority user): Watch aims the turret while Scan waits
/// between its uses; with `preserves` the turret is put back.
#[test]
fn h_reentrancy_e0303_example_clobbers_and_fixed_does_not() {
    let (m, codes) = load(&example("e0303_fail"));
    assert_eq!(codes, vec!["E0303"]);
    let o = run(&m, &Schedule::Script(""), 60_000);
    let c = clobbers(&m, &o);
    assert!(
        c.iter()
            .any(|(_, v, who)| v == "Scan" && who.iter().any(|w| w == "Watch")),
        "{c:?}"
    );
    let (m, codes) = load(&example("e0303_fixed"));
    assert!(codes.is_empty(), "{codes:?}");
    let o = run(&m, &Schedule::Script(""), 60_000);
    assert!(clobbers(&m, &o).is_empty());
    assert!(o
        .trace
        .events
        .iter()
        .any(|e| matches!(e.event, Event::Restore { .. })));
}

const SCAN_AT_300: &str = "[[sensor]]\nname = \"ir_front\"\nat = \"300ms\"\nvalue = true\n";

/// H-reentrancy with a lower-priority user (class 6): Scan blocks on the camera Sweep holds;
/// the runtime records `Preempt` of Scan by Sweep, Sweep aims the turret, and Scan's frame
/// starts with the turret where Sweep left it.
#[test]
fn h_reentrancy_lower_priority_user_clobbers_while_blocked() {
    let (m, codes) = load(&program("e0303_lower_fail"));
    assert_eq!(codes, vec!["E0303"]);
    let o = run(&m, &Schedule::Script(SCAN_AT_300), 3_000);
    let (scan, sweep) = ((0, 0), (0, 1));
    let ev = |p: &dyn Fn(&Event) -> bool| o.trace.events.iter().any(|e| p(&e.event));
    assert!(ev(&|e| matches!(e, Event::Block { b, .. } if *b == scan)));
    assert!(ev(
        &|e| matches!(e, Event::Preempt { b, by } if *b == scan && *by == sweep)
    ));
    let c = clobbers(&m, &o);
    assert_eq!(
        c,
        vec![(1400, "Scan".to_string(), vec!["Sweep".to_string()])],
        "{}",
        o.trace.to_jsonl()
    );
}

/// H-reentrancy: `preserves turret` fixes the lower-priority shape, over many schedules.
#[test]
fn h_reentrancy_lower_priority_user_fixed_by_preserves_over_schedules() {
    let (m, codes) = load(&program("e0303_lower_preserves"));
    assert!(codes.is_empty(), "{codes:?}");
    let o = run(&m, &Schedule::Script(SCAN_AT_300), 3_000);
    assert!(o
        .trace
        .events
        .iter()
        .any(|e| matches!(e.event, Event::Restore { b: (0, 0), .. })));
    for_all_schedules(&m, "ir_front", |o, s| {
        assert!(clobbers(&m, o).is_empty(), "{s}");
    });
}

/// H-ceiling-only: under `ceiling` Sweep never runs between two of Scan's uses, over many
/// schedules (and nobody ever blocks).
#[test]
fn h_reentrancy_lower_priority_user_under_ceiling_never_clobbers() {
    let (m, codes) = load(&program("e0303_lower_ceiling"));
    assert!(codes.is_empty(), "{codes:?}");
    for_all_schedules(&m, "ir_front", |o, s| {
        assert!(clobbers(&m, o).is_empty(), "{s}");
        assert!(
            !o.trace
                .events
                .iter()
                .any(|e| matches!(e.event, Event::Block { .. })),
            "{s}"
        );
    });
}

// ---- E0304 ----

/// H-deadlock, example: Track preempts Sweep while it aims between its two locks; each then
/// holds what the other waits for (D-13 records `Deadlock`).
#[test]
fn h_deadlock_e0304_example_deadlocks() {
    let (m, codes) = load(&example("e0304_fail"));
    assert_eq!(codes, vec!["E0304"]);
    let s = "[[sensor]]\nname = \"ir_front\"\nat = \"100ms\"\nvalue = true\n";
    let o = run(&m, &Schedule::Script(s), 3_000);
    assert!(o.deadlocks > 0, "{}", o.trace.to_jsonl());
    assert!(o
        .trace
        .events
        .iter()
        .any(|e| e.t_ms == 500 && e.event == Event::Deadlock { b: (0, 1) }));
}

/// H-deadlock: blocking on the inner lock is itself the suspension (Hold keeps the turret
/// across a turn): the cycle closes without any preemption point between the two locks.
#[test]
fn h_deadlock_inner_block_deadlocks() {
    let (m, codes) = load(&program("e0304_inner_block_fail"));
    assert_eq!(codes, vec!["E0304"]);
    let s = "[[sensor]]\nname = \"ir_front\"\nat = \"100ms\"\nvalue = true\n[[sensor]]\nname = \"ir_left\"\nat = \"300ms\"\nvalue = true\n";
    let o = run(&m, &Schedule::Script(s), 3_000);
    assert!(o.deadlocks > 0, "{}", o.trace.to_jsonl());
}

/// H-deadlock: the accepted shapes (no suspension between the two locks; locks taken at once)
/// never deadlock, over many schedules.
#[test]
fn h_deadlock_accepted_cycles_never_deadlock() {
    for rel in [program("e0304_no_gap"), example("e0304_fixed")] {
        let (m, codes) = load(&rel);
        assert!(codes.is_empty(), "{rel}: {codes:?}");
        for_all_schedules(&m, "ir_front", |o, s| {
            assert_eq!(o.deadlocks, 0, "{rel}: {s}");
        });
    }
}

// ---- E0305 ----

/// H-race, example: Look starts aiming while Center's unlocked aim is under way (aborted by
/// D-7, to be started again).
#[test]
fn h_race_e0305_example_overlaps() {
    let (m, codes) = load(&example("e0305_fail"));
    assert_eq!(codes, vec!["E0305"]);
    let s = "[[sensor]]\nname = \"ir_left\"\nat = \"100ms\"\nvalue = true\n[[sensor]]\nname = \"ir_left\"\nat = \"200ms\"\nvalue = false\n";
    let o = run(&m, &Schedule::Script(s), 3_000);
    let v = overlaps(&m, &o);
    assert_eq!(
        v,
        vec![(100, "Center".to_string(), "Look".to_string())],
        "{}",
        o.trace.to_jsonl()
    );
}

/// H-race: Look's unlocked atomic `localize` runs while Center's locked aim is under way.
#[test]
fn h_race_atomic_op_interrupting_an_op_under_way_overlaps() {
    let (m, codes) = load(&program("e0305_atomic_fail"));
    assert_eq!(codes, vec!["E0305"]);
    let s = "[[sensor]]\nname = \"ir_left\"\nat = \"100ms\"\nvalue = true\n";
    let o = run(&m, &Schedule::Script(s), 3_000);
    let v = overlaps(&m, &o);
    assert!(
        v.contains(&(100, "Center".to_string(), "Look".to_string())),
        "{v:?}\n{}",
        o.trace.to_jsonl()
    );
}

/// H-race: the accepted programs (all uses locked; the only unlocked use an atomic op that
/// nothing can interleave) never have two uses of the turret under way at once.
#[test]
fn h_race_accepted_uses_never_overlap() {
    for rel in [example("e0305_fixed"), program("e0305_atomic_ok")] {
        let (m, codes) = load(&rel);
        assert!(codes.is_empty(), "{rel}: {codes:?}");
        for_all_schedules(&m, "ir_left", |o, s| {
            let v = overlaps(&m, o);
            assert!(v.is_empty(), "{rel}: {s}: {v:?}");
        });
    }
}
