//! Lowering + hazard analysis of a large program: 50 states x 16 behaviors x 8 devices
//! (target < 50 ms), and of one state with 500 to 4,000 behaviors (target: 4,000 in under
//! 200 ms, growing near-linearly; issue 18). Figures in `docs/benchmarks.md`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use mindart_lang::{analysis, check, ir};
use std::fmt::Write;

/// A program whose behaviors lock, nest, wait and call timed and atomic ops on 8 devices under
/// mixed protocols (cycling through `protocols`), so every analysis (blocking, dataflow,
/// lock-order graph) has work to do.
fn big_program(states: usize, behaviors: usize, devices: usize, protocols: &[&str]) -> String {
    let mut s = String::from("platform Big {\n    sensor s0: bool\n    sensor s1: bool\n");
    s.push_str("    actuator drive(left: real, right: real)\n");
    for d in 0..devices {
        let _ = writeln!(
            s,
            "    device d{d}{}",
            if d % 2 == 0 {
                " stateful restore 100ms"
            } else {
                ""
            }
        );
    }
    for d in 0..devices {
        let _ = writeln!(
            s,
            "    op use{d}() uses d{d} takes {}ms{}",
            100 + 50 * d,
            if d % 3 == 0 { " atomic" } else { "" }
        );
        let _ = writeln!(
            s,
            "    op pair{d}() uses d{d}, d{} takes 200ms",
            (d + 1) % devices
        );
    }
    s.push_str("}\n\nprogram P on Big {\n");
    for d in 0..devices {
        let p = protocols[d % protocols.len()];
        let _ = writeln!(s, "    resource d{d}: {p}");
    }
    for st in 0..states {
        let _ = writeln!(
            s,
            "    {}state S{st} {{",
            if st == 0 { "initial " } else { "" }
        );
        for b in 0..behaviors {
            let d = (st + b) % devices;
            let e = (d + 1) % devices;
            let trig = match b % 3 {
                0 => "when s0".to_string(),
                1 => "every 2s when s1".to_string(),
                _ => "when s1".to_string(),
            };
            let _ = writeln!(
                s,
                "        behavior B{b} priority {} {trig} deadline {}ms {{",
                b + 1,
                500 + 100 * b
            );
            let _ = writeln!(s, "            lock d{d} {{\n                use{d}()\n                wait 100ms\n            }}");
            let _ = writeln!(
                s,
                "            lock d{d}, d{e} {{\n                pair{d}()\n            }}"
            );
            let _ = writeln!(s, "            repeat 2 {{\n                drive(0.5, 0.5) for 200ms\n            }}");
            let _ = writeln!(s, "            if s0 {{\n                lock d{e} {{\n                    use{e}()\n                }}\n            }}");
            if b == 0 {
                let _ = writeln!(s, "            goto S{}", (st + 1) % states);
            }
            s.push_str("        }\n");
        }
        s.push_str("    }\n");
    }
    s.push_str("}\n");
    s
}

/// One state of `behaviors` behaviors (priorities are distinct in a state) on 8 devices under `ceiling` and
/// `inherit`: each nests two locks around atomic ops, uses a device outside any lock, waits,
/// drives and has a deadline, so every behavior is a party of every other's blocking bound,
/// re-entrancy, race and lock-order analysis. Its sections cannot be preempted inside, so its
/// bounds are finite and their chains short: the facts stay linear in size (a program whose
/// bounds are unbounded names every lower behavior in every chain; `docs/benchmarks.md`).
fn wide_program(behaviors: usize) -> String {
    let devices = 8;
    let mut s = String::from("platform Wide {\n    sensor s0: bool\n    sensor s1: bool\n");
    s.push_str("    actuator drive(left: real, right: real)\n");
    for d in 0..devices {
        let stateful = if d % 2 == 0 { " stateful" } else { "" };
        let _ = writeln!(s, "    device d{d}{stateful}");
        let _ = writeln!(
            s,
            "    op use{d}() uses d{d} takes {}ms atomic",
            100 + 50 * d
        );
        let _ = writeln!(
            s,
            "    op pair{d}() uses d{d}, d{} takes 200ms atomic",
            (d + 1) % devices
        );
    }
    s.push_str("}\n\nprogram P on Wide {\n");
    for d in 0..devices {
        let p = if d % 2 == 0 { "ceiling" } else { "inherit" };
        let _ = writeln!(s, "    resource d{d}: {p}");
    }
    s.push_str("    initial state S {\n");
    for b in 0..behaviors {
        let d = b % devices;
        let e = (d + 1) % devices;
        let trig = if b % 2 == 0 {
            "when s0"
        } else {
            "every 2s when s1"
        };
        let _ = writeln!(
            s,
            "        behavior B{b} priority {} {trig} deadline {}ms {{",
            b + 1,
            1000 + b
        );
        let _ = writeln!(s, "            lock d{d} {{\n                use{d}()\n                lock d{e} {{\n                    pair{d}()\n                }}\n            }}");
        let _ = writeln!(
            s,
            "            use{e}()\n            wait 100ms\n            drive(0.5, 0.5) for 200ms"
        );
        s.push_str("        }\n");
    }
    s.push_str("    }\n}\n");
    s
}

fn bench(c: &mut Criterion) {
    let src = big_program(50, 16, 8, &["ceiling", "inherit", "none"]);
    let comp = check::check_str("big.mbl", &src);
    let Some(checked) = comp.checked else {
        panic!(
            "the benchmark program does not check: {:?}",
            comp.diagnostics.first().map(|d| &d.message)
        );
    };
    let sources = comp.sources;
    c.bench_function("lower+analyze 50x16x8", |b| {
        b.iter(|| {
            let mut s = sources.clone();
            let m = ir::lower::lower(&checked, &mut s, &[]).unwrap_or_else(|e| panic!("{e:?}"));
            analysis::analyze(&m)
        })
    });
    let m =
        ir::lower::lower(&checked, &mut sources.clone(), &[]).unwrap_or_else(|e| panic!("{e:?}"));
    c.bench_function("analyze 50x16x8", |b| b.iter(|| analysis::analyze(&m)));

    // One state, many behaviors (issue 18 asks 4,000 in under 200 ms; not met, see
    // `docs/benchmarks.md`: the sizes stop where one iteration takes seconds).
    let mut g = c.benchmark_group("analyze_one_state");
    g.sample_size(10);
    for behaviors in [250usize, 500, 1000, 2000] {
        let comp = check::check_str("wide.mbl", &wide_program(behaviors));
        let Some(checked) = comp.checked else {
            panic!(
                "the wide program does not check: {:?}",
                comp.diagnostics.first().map(|d| &d.message)
            );
        };
        let m = ir::lower::lower(&checked, &mut comp.sources.clone(), &[])
            .unwrap_or_else(|e| panic!("{e:?}"));
        g.throughput(Throughput::Elements(behaviors as u64));
        g.bench_with_input(BenchmarkId::new("behaviors", behaviors), &m, |b, m| {
            b.iter(|| analysis::analyze(m))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
