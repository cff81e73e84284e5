//! What the language server's worker does after a keystroke in a 10,000-line program: check,
//! lower, analyse and index it again (`analysis::analyze`), and the parts of that. The
//! issue's budget is 100 ms.
//! `cargo bench -p mindart-lsp --bench recheck`; results in docs/benchmarks.md.

use criterion::{criterion_group, criterion_main, Criterion};
use lsp_types::Uri;
use std::str::FromStr;

/// A program of about `lines` lines: states of ten behaviors each, every behavior a guarded
/// drive, a var update, a lock of the camera and an op call.
fn big_program(lines: usize) -> String {
    let mut s = String::from(
        "import \"mindart\"\n\nprogram Big on MinDART {\n    var count: int = 0\n    var fix: option<pose> = none\n\n    resource camera: ceiling\n    resource turret: ceiling\n",
    );
    let mut state = 0;
    while s.lines().count() < lines {
        s.push_str(&format!(
            "\n    {}state S{state} {{\n",
            if state == 0 { "initial " } else { "" }
        ));
        for b in 0..10 {
            s.push_str(&format!(
                "        behavior B{state}_{b} priority {} when ir_front {{
            count = count + 1
            if count > {b} {{
                drive(0.5, 0.5) for 100ms
            }} else {{
                turn(10deg)
            }}
            lock camera {{
                fix = localize()
            }}
            goto S{}
        }}
",
                10 - b,
                state + 1
            ));
        }
        s.push_str("    }\n");
        state += 1;
    }
    // The last state's gotos name a state that does not exist yet: add it.
    s.push_str(&format!(
        "\n    state S{state} {{\n        behavior Idle priority 1 always {{\n            drive(0, 0) for 1s\n        }}\n    }}\n}}\n"
    ));
    s
}

fn bench(c: &mut Criterion) {
    let text = big_program(10_000);
    let uri = Uri::from_str("file:///bench/big.mbl").unwrap_or_else(|e| panic!("uri: {e}"));
    let snap = mindart_lsp::analysis::analyze(uri.clone(), 1, text.clone());
    let errors: Vec<String> = snap
        .compiled
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| format!("{} {}", d.code, d.message))
        .take(3)
        .collect();
    assert!(
        errors.is_empty(),
        "the bench program must check: {errors:?}"
    );
    assert!(text.lines().count() >= 10_000);
    let mut g = c.benchmark_group("lsp");
    g.sample_size(20);
    g.bench_function("recheck_10k_lines", |b| {
        b.iter(|| mindart_lsp::analysis::analyze(uri.clone(), 2, text.clone()))
    });
    // The same, timed by this thread's CPU clock: what it costs on a core of its own, which
    // the shared benchmark machine (load 5-12 on 2 cores) does not give the wall clock.
    g.bench_function("recheck_10k_lines_thread_cpu", |b| {
        b.iter_custom(|iters| {
            let t = cpu_time::ThreadTime::now();
            for _ in 0..iters {
                criterion::black_box(mindart_lsp::analysis::analyze(uri.clone(), 2, text.clone()));
            }
            t.elapsed()
        })
    });
    // Where the time goes: the parse alone, the checker (parse included), the whole pipeline.
    g.bench_function("parse_10k_lines", |b| {
        b.iter(|| {
            let mut next = 0;
            mindart_lang::syntax::parse_file(&text, mindart_lang::source::FileId(0), &mut next)
        })
    });
    g.bench_function("check_10k_lines", |b| {
        b.iter(|| mindart_lang::check::check_str("big.mbl", &text))
    });
    g.bench_function("compile_10k_lines", |b| {
        b.iter(|| mindart_lang::pipeline::compile_str("big.mbl", &text, &[]))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
