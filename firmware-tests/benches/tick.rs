//! Per-tick cost of the forager: the interpreter vs the emitted firmware, on the same scripted
//! port and sensor pattern (the bar in `docs/benchmarks.md`: the interpreter within 3x). Results in
//! `docs/benchmarks.md`.

use criterion::{criterion_group, criterion_main, Criterion};
use firmware_tests::ex_forager::{adapter::PortHal, program};
use firmware_tests::fixtures;
use mindart_lang::ir::{Module, Value};
use mindart_runtime::interp::Interp;
use mindart_runtime::scripted::ScriptedPort;
use mindart_runtime::trace::NoTrace;
use std::hint::black_box;
use std::path::Path;

const SCRIPT: &str = r#"
seed = 3
[[op]]
name = "localize"
results = ["none", [1.0, 2.0, 0.5], [0.3, 0.2, 0.0]]
[[op]]
name = "find_beacon"
results = ["none", "none", 0.4]
"#;

fn forager() -> Module {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/forager.mbl");
    match fixtures::load(&fixtures::Origin::File(path)) {
        Some((m, _)) => m,
        None => panic!("the forager must check clean"),
    }
}

/// A sensor pattern that keeps every state busy: targets seen, bumps, the gripper filling.
fn drive(port: &mut ScriptedPort, tick: u64) {
    port.set_time((tick * 100) as u32);
    let phase = tick % 400;
    port.set_sensor(0, Value::Bool((37..60).contains(&phase))); // ir_front
    port.set_sensor(1, Value::Bool(phase % 97 < 3)); // ir_left
    port.set_sensor(3, Value::Bool(phase % 53 < 2)); // bump_front
    port.set_sensor(5, Value::Bool((55..70).contains(&phase))); // in_gripper
}

fn port(m: &Module) -> ScriptedPort {
    let mut p = ScriptedPort::from_toml(m, SCRIPT).unwrap_or_else(|e| panic!("script: {e:?}"));
    p.record = false;
    p
}

fn bench(c: &mut Criterion) {
    let m = forager();
    let mut g = c.benchmark_group("forager_tick");
    g.bench_function("interpreter", |b| {
        let mut p = port(&m);
        let mut interp = Interp::new(&m);
        let mut tick = 0u64;
        b.iter(|| {
            drive(&mut p, tick);
            interp.tick(&mut p, (tick * 100) as u32, 100, &mut NoTrace);
            tick = (tick + 1) % 40_000_000;
        })
    });
    g.bench_function("firmware", |b| {
        let mut p = port(&m);
        let mut fw = program::Program::new(program::Params::default());
        let mut tick = 0u64;
        b.iter(|| {
            drive(&mut p, tick);
            let mut hal = PortHal {
                port: &mut p,
                record: false,
                events: Vec::new(),
                robot: 0,
            };
            fw.tick(black_box(&mut hal), (tick * 100) as u32);
            tick = (tick + 1) % 40_000_000;
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
