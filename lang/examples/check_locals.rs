//! Profiling driver for the checker on one behavior with many locals (the program of the
//! `check_locals` benchmark): `cargo build --release -p mindart-lang --example check_locals`,
//! then e.g. `valgrind --tool=callgrind --toggle-collect='*check_parsed*'
//! target/release/examples/check_locals 100000`. Not a benchmark: the figures are criterion's
//! (`cargo bench -p mindart-lang --bench check -- check_locals`, docs/benchmarks.md).

use mindart_lang::check::check_parsed;
use mindart_lang::source::FileId;
use mindart_lang::syntax::parser::parse_file;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(100_000);
    let mut src = String::from("platform L {\n    sensor s: bool\n}\n\nprogram P on L {\n    initial state S {\n        behavior B priority 1 always {\n            let v0 = 0\n");
    for i in 1..n {
        src.push_str(&format!("            let v{i} = v{} + 1\n", i - 1));
    }
    src.push_str("        }\n    }\n}\n");
    let mut next = 0;
    let (file, diags) = parse_file(&src, FileId(0), &mut next);
    if let Some(d) = diags.first() {
        eprintln!("the generated program does not parse: {}", d.message);
        std::process::exit(2);
    }
    let files = vec![file];
    let t = std::time::Instant::now();
    let diags = check_parsed(&files);
    eprintln!(
        "{n} locals: {} diagnostics in {:?}",
        diags.len(),
        t.elapsed()
    );
}
