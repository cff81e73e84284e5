//! `verify` (spec Part 9): the hazard examples at their default horizons, and the forager at
//! 4 s (its 14 s run, the horizon covering every bounded longest path, is timed with the CLI:
//! docs/benchmarks.md). The whole search, replays of the counterexamples included.

use criterion::{criterion_group, criterion_main, Criterion};
use mindart_lang::pipeline::compile_str;
use mindart_runtime::verify::{verify, Options};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("verify");
    g.sample_size(10);
    let cases: &[(&str, Option<u32>)] = &[
        ("hazards/e0301_fail", None),
        ("hazards/e0302_fail", None),
        ("hazards/e0303_fail", None),
        ("hazards/e0304_fail", None),
        ("hazards/e0305_fail", None),
        ("forager", Some(4000)),
    ];
    for &(name, horizon_ms) in cases {
        let path = format!("{}/../examples/{name}.mbl", env!("CARGO_MANIFEST_DIR"));
        let Ok(src) = std::fs::read_to_string(&path) else {
            panic!("cannot read {path}");
        };
        let compiled = compile_str(&path, &src, &[]);
        let Some(m) = compiled.module.as_ref() else {
            panic!("{path} does not lower");
        };
        let opts = Options {
            horizon_ms,
            ..Options::default()
        };
        g.bench_function(name.trim_start_matches("hazards/"), |b| {
            b.iter(|| verify(m, &opts, &|_| String::new()).states)
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
