//! Simulator cost per robot-tick: `World::step` for 100, 1,000 and 10,000 robots with a fixed
//! drive command, in an arena scaled so each 8 m x 8 m holds 4 robots (the paper's largest
//! team in the lab arena). Results: docs/benchmarks.md.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use mindart_lang::ir::Value;
use mindart_runtime::port::RobotPort;
use mindart_runtime::sim::{Layout, Scenario, World};

const DRIVE: usize = 0;

fn platform_binding() -> mindart_runtime::sim::Binding {
    use mindart_lang::ir::{ActuatorIr, PlatformIr};
    use mindart_lang::types::Type;
    let p = PlatformIr {
        name: "MinDART".into(),
        sensors: vec![],
        actuators: vec![ActuatorIr {
            name: "drive".into(),
            params: vec![("left".into(), Type::Real), ("right".into(), Type::Real)],
            span: Default::default(),
        }],
        devices: vec![],
        ops: vec![],
    };
    match World::bind(&p) {
        Ok(b) => b,
        Err(e) => panic!("{e}"),
    }
}

fn world(n: usize) -> World {
    let mut s = Scenario::default_scenario().scaled_for(n, 4);
    if let Err(e) = s.set("robots.start", "scattered") {
        panic!("{e}");
    }
    let mut w = World::new(&s, n, Layout::Uniform, 1);
    w.set_path_recording(false);
    let b = platform_binding();
    for r in 0..n {
        // A gentle left arc: robots meet walls, obstacles and each other.
        w.port(&b, r, 0)
            .command(DRIVE, &[Value::Num(0.7), Value::Num(0.8)]);
    }
    // Settle into steady state (contacts, wall pile-ups).
    for t in 0..50 {
        w.step(t * 100, 100);
    }
    w
}

fn bench_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("world_step");
    g.sample_size(20);
    for n in [100usize, 1_000, 10_000] {
        let mut w = world(n);
        let mut t = 5_000u32;
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |bch, _| {
            bch.iter(|| {
                w.step(black_box(t), 100);
                t = t.wrapping_add(100);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_step);
criterion_main!(benches);
