//! Team runs with the forager (interpreter + simulator together): robot-ticks per second for
//! a 4-robot team, cost per robot-tick at 100, 1,000 and 10,000 robots in an arena scaled to
//! keep the lab's density (each size over the same stretch of simulated time), and the full default sweep (24 conditions x 20 runs) on 2 threads.
//! Results and commands: docs/benchmarks.md.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use mindart_lang::ir::Module;
use mindart_lang::pipeline::compile_path;
use mindart_runtime::experiment::runner::SimRunner;
use mindart_runtime::experiment::{execute, Localization, Plan};
use mindart_runtime::sim::{Layout, Scenario};
use mindart_runtime::team::{Team, TeamConfig};
use mindart_runtime::trace::NoTrace;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The allocator `mindartc` runs with (src/main.rs), so the figures are the CLI's.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn forager(sets: &[String]) -> Module {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/forager.mbl");
    let c = match compile_path(&path, sets) {
        Ok(c) => c,
        Err(e) => panic!("{e}"),
    };
    match c.module {
        Some(m) if !c.has_errors() => m,
        _ => panic!("the forager must check clean"),
    }
}

fn cfg(robots: usize, seed: u64) -> TeamConfig {
    TeamConfig {
        robots,
        layout: Layout::Uniform,
        seed,
        until_ms: u32::MAX,
        dt_ms: Some(100),
        record_paths: false,
    }
}

/// A team settled into steady state (searching, grabbing, returning) before measuring.
fn settled<'m>(
    m: &'m Module,
    sc: &Scenario,
    robots: usize,
    warm_ticks: u32,
    seed: u64,
) -> Team<'m> {
    let mut team = match Team::new(m, sc, &cfg(robots, seed)) {
        Ok(t) => t,
        Err(e) => panic!("{e}"),
    };
    for _ in 0..warm_ticks {
        team.tick(&mut NoTrace);
    }
    team
}

fn bench_forager(c: &mut Criterion) {
    let m = forager(&[]);
    let sc = Scenario::default_scenario();
    let mut g = c.benchmark_group("team_forager");
    g.sample_size(20);
    // 4 robots, 100 ticks per iteration: 400 robot-ticks.
    let mut team = settled(&m, &sc, 4, 600, 1);
    g.throughput(Throughput::Elements(400));
    g.bench_function("4_robots_100_ticks", |b| {
        b.iter(|| {
            for _ in 0..100 {
                team.tick(&mut NoTrace);
            }
        })
    });
    g.finish();
}

/// The scaled scenario for `n` robots: the arena grows so each 8 m x 8 m holds 4 robots,
/// scattered starts, and the lab's target density (9 targets per 4 robots' arena).
fn scaled(n: usize) -> Scenario {
    let mut sc = Scenario::default_scenario().scaled_for(n, 4);
    if let Err(e) = sc.set("robots.start", "scattered") {
        panic!("{e}");
    }
    sc.targets.count = (n * 9 / 4).max(9);
    sc
}

/// Ticks measured in each team before a fresh one is built: every team size is measured over
/// the same stretch of simulated time (5 s to 35 s), so the comparison is of the same work
/// (early search, first grabs and returns) and not of a small team that has run for hours
/// against a large one that has just started.
const SCALE_WARM: u32 = 50;
const SCALE_WINDOW: u32 = 300;

fn bench_scale(c: &mut Criterion) {
    let m = forager(&[]);
    let mut g = c.benchmark_group("team_scale");
    g.sample_size(10);
    for n in [100usize, 1_000, 10_000] {
        let sc = scaled(n);
        let mut seed = 1;
        let mut team = settled(&m, &sc, n, SCALE_WARM, seed);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter_custom(|iters| {
                let mut spent = Duration::ZERO;
                for _ in 0..iters {
                    if team.now_ms() >= (SCALE_WARM + SCALE_WINDOW) * 100 {
                        seed += 1;
                        team = settled(&m, &sc, n, SCALE_WARM, seed);
                    }
                    let t = Instant::now();
                    team.tick(&mut NoTrace);
                    spent += t.elapsed();
                }
                spent
            })
        });
    }
    g.finish();
}

fn bench_sweep(c: &mut Criterion) {
    let modules: Vec<(Localization, Module)> = Localization::ALL
        .into_iter()
        .map(|l| {
            let sets: Vec<String> = l
                .param_overrides()
                .into_iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect();
            (l, forager(&sets))
        })
        .collect();
    let plan = match Plan::embedded_default() {
        Ok(p) => p,
        Err(e) => panic!("{e}"),
    };
    let runner = SimRunner::new(
        modules,
        Scenario::default_scenario(),
        plan.cap_s,
        plan.targets,
    );
    let mut g = c.benchmark_group("team_sweep");
    g.sample_size(10);
    g.bench_function("default_plan_480_runs_2_threads", |b| {
        b.iter(|| execute(&plan, &runner, None, 2, &|_, _| {}))
    });
    g.finish();
}

criterion_group!(benches, bench_forager, bench_scale, bench_sweep);
criterion_main!(benches);
