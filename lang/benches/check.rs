//! Parse + check of generated programs of about 1,000, 10,000 and 100,000 lines (many states
//! and behaviors on the stdlib platform). Target: 10,000 lines in under 250 ms, growing
//! linearly. And the checker alone on one behavior with 10,000 to 100,000 locals (issue 18:
//! 100,000 in under 100 ms).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use mindart_lang::check::{check_parsed, check_str};

/// A program of `states` states with four behaviors each (about 37 lines per state), every
/// state reachable: state i goes to i+1, the last back to the first.
fn program(states: usize) -> String {
    let mut s = String::from(
        "import \"mindart\"\n\nprogram Big on MinDART {\n    param home: pos = (0m, 0m)\n    param revisit_every: duration = 30s\n    var seen: stack<pos, 8>\n    var fix: option<pose> = none\n    var count: int = 0\n\n    resource camera: ceiling\n    resource turret: ceiling\n\n",
    );
    for i in 0..states {
        let next = (i + 1) % states;
        let initial = if i == 0 { "initial " } else { "" };
        s.push_str(&format!(
            "    {initial}state S{i} {{
        behavior Detect{i} priority 4 when ir_front or ir_left deadline localize_time + 1s {{
            drive(0, 0)
            count = count + 1
            goto S{next}
        }}
        behavior Avoid{i} priority 3 when bump_front or bump_rear {{
            drive(-0.6, -0.2) for 1s
            drive(0.2, 0.6) for 500ms + 250ms
        }}
        behavior Orient{i} priority 2 every revisit_every when not seen.empty() preserves turret {{
            lock camera, turret {{
                fix = localize()
            }}
            if let p = fix {{
                if distance(p, seen.top()) < 70cm {{
                    seen.pop()
                }} else {{
                    turn(bearing(p, seen.top()))
                }}
            }}
        }}
        behavior Search{i} priority 1 always {{
            let b: option<angle> = none
            lock camera, turret {{
                aim_turret(0deg)
                b = find_beacon()
            }}
            if let a = b {{
                turn(a)
            }} else if random(0, 10) == 0 {{
                turn(random(-90deg, 90deg))
            }} else {{
                drive(0.8, 0.8) for 2s
            }}
        }}
    }}
"
        ));
    }
    s.push_str("}\n");
    s
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("parse_and_check");
    g.sample_size(10);
    // About 37 lines per state: 1,012, 10,003 and 99,913 lines.
    for states in [27usize, 270, 2700] {
        let src = program(states);
        let lines = src.lines().count();
        // The generated program must be valid, or the figure measures error paths.
        let probe = check_str("big.mbl", &src);
        assert!(
            probe.checked.is_some(),
            "{:?}",
            probe.diagnostics.first().map(|d| &d.message)
        );
        g.throughput(Throughput::Elements(lines as u64));
        g.bench_with_input(BenchmarkId::new("lines", lines), &src, |b, src| {
            b.iter(|| check_str("big.mbl", src))
        });
    }
    g.finish();
    // Parsing alone, to split the figure between the parser and the checker.
    let mut g = c.benchmark_group("parse_only");
    g.sample_size(10);
    for states in [27usize, 270] {
        let src = program(states);
        let lines = src.lines().count();
        g.throughput(Throughput::Elements(lines as u64));
        g.bench_with_input(BenchmarkId::new("lines", lines), &src, |b, src| {
            b.iter(|| {
                let mut next = 0;
                mindart_lang::syntax::parser::parse_file(
                    src,
                    mindart_lang::source::FileId(0),
                    &mut next,
                )
            })
        });
    }
    g.finish();
}

/// One behavior declaring `n` locals, each read by the next, on a platform of its own.
fn locals_program(n: usize) -> String {
    let mut s = String::from("platform L {\n    sensor s: bool\n}\n\nprogram P on L {\n    initial state S {\n        behavior B priority 1 always {\n            let v0 = 0\n");
    for i in 1..n {
        s.push_str(&format!("            let v{i} = v{} + 1\n", i - 1));
    }
    s.push_str("        }\n    }\n}\n");
    s
}

fn locals(c: &mut Criterion) {
    let mut g = c.benchmark_group("check_locals");
    g.sample_size(10);
    for n in [10_000usize, 50_000, 100_000] {
        let src = locals_program(n);
        let mut next = 0;
        let (file, diags) = mindart_lang::syntax::parser::parse_file(
            &src,
            mindart_lang::source::FileId(0),
            &mut next,
        );
        assert!(diags.is_empty(), "{:?}", diags.first().map(|d| &d.message));
        let files = vec![file];
        assert!(check_parsed(&files).iter().all(|d| !d.is_error()));
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("locals", n), &files, |b, files| {
            b.iter(|| check_parsed(files))
        });
    }
    g.finish();
}

criterion_group!(benches, bench, locals);
criterion_main!(benches);
