//! Interpreter speed: forager robot-ticks per second on the scripted port, trace off (the
//! simulator's bar is 1,000,000 robot-ticks/s on one core). Results: docs/benchmarks.md.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use mindart_lang::ir::{Module, Value};
use mindart_runtime::interp::Interp;
use mindart_runtime::scripted::{Script, ScriptedPort};
use mindart_runtime::trace::NoTrace;
use std::hint::black_box;

fn forager() -> Module {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/forager.mbl");
    let src = std::fs::read_to_string(path).expect("forager source");
    let mut comp = mindart_lang::check::check_str(path, &src);
    let checked = comp.checked.take().expect("the forager checks");
    mindart_lang::ir::lower::lower(&checked, &mut comp.sources, &[]).expect("the forager lowers")
}

/// A repeating sensor pattern (600 ticks) that drives the forager through all three states:
/// bumps, IR sightings, a target in the gripper.
fn pattern(m: &Module) -> Vec<Vec<(usize, Value)>> {
    let id = |n: &str| m.platform.sensors.iter().position(|s| s.name == n);
    let mut ticks = vec![Vec::new(); 600];
    let mut set = |t: usize, n: &str, v: bool| {
        if let Some(i) = id(n) {
            ticks[t].push((i, Value::Bool(v)));
        }
    };
    for k in 0..6 {
        set(k * 100 + 20, "bump_front", true);
        set(k * 100 + 21, "bump_front", false);
        set(k * 100 + 50, "ir_front", true);
        set(k * 100 + 55, "in_gripper", true);
        set(k * 100 + 60, "in_gripper", false);
        set(k * 100 + 61, "ir_front", false);
        set(k * 100 + 80, "ir_left", true);
        set(k * 100 + 83, "ir_left", false);
    }
    ticks
}

fn bench(c: &mut Criterion) {
    let m = forager();
    let pat = pattern(&m);
    let mut port = ScriptedPort::new(&m, &Script::default()).expect("script binds");
    port.record = false;
    let mut interp = Interp::new(&m);
    let mut now = 0u32;
    let mut k = 0usize;
    const N: u64 = 1000;
    let mut g = c.benchmark_group("interp");
    g.throughput(Throughput::Elements(N));
    g.bench_function("forager_1000_ticks", |b| {
        b.iter(|| {
            for _ in 0..N {
                for &(s, v) in &pat[k] {
                    port.set_sensor(s, v);
                }
                k = (k + 1) % pat.len();
                interp.tick(&mut port, now, 100, &mut NoTrace);
                now = now.wrapping_add(100);
            }
            black_box(interp.state())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
