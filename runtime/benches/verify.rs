//! `verify` (spec Part 9) on the hazard examples at their default horizons: the whole search,
//! replays of the counterexamples included. docs/benchmarks.md records the figures.

use criterion::{criterion_group, criterion_main, Criterion};
use mindart_lang::pipeline::compile_str;
use mindart_runtime::verify::{verify, Options};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("verify");
    g.sample_size(10);
    for name in ["e0301_fail", "e0303_fail", "e0304_fail", "e0305_fail"] {
        let path = format!(
            "{}/../examples/hazards/{name}.mbl",
            env!("CARGO_MANIFEST_DIR")
        );
        let Ok(src) = std::fs::read_to_string(&path) else {
            panic!("cannot read {path}");
        };
        let compiled = compile_str(&path, &src, &[]);
        let Some(m) = compiled.module.as_ref() else {
            panic!("{path} does not lower");
        };
        g.bench_function(name, |b| {
            b.iter(|| verify(m, &Options::default(), &|_| String::new()).states)
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
