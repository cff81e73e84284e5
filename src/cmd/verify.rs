//! `mindartc verify FILE`: every schedule of one robot's program up to a horizon (Part 9 of
//! docs/spec.md), with exact worst-case blocking per behavior and a shortest, replayed
//! counterexample for each hazard; `--out DIR` writes each counterexample as a script for
//! `mindartc run --script`.

use super::{emit_diagnostics, usage_error, write_atomic, Format, EXIT_ERRORS};
use mindart_lang::diag::Severity;
use mindart_lang::pipeline::compile_path;
use mindart_runtime::verify::{verify, Options};
use std::path::PathBuf;

/// `mindartc verify --help`: what is explored, reported and replayed; the exit codes.
pub const LONG_ABOUT: &str =
    "Explore every schedule of the tick semantics for one robot: every sensor \
        value a behavior reads (bool sensors exactly, other types by representatives), every \
        op duration up to its `takes` (tick by tick), every op result and random draw \
        (representatives), nondeterministic at every tick, up to the horizon.\n\n\
        Reports per behavior the exact worst-case blocking within the horizon (D-20: whole \
        activation, and before start), and every priority inversion (E0301), deadline miss (E0302), re-entrancy (E0303), \
        deadlock (E0304) and device race (E0305), each with its shortest schedule as a \
        timeline. Every counterexample is replayed by the interpreter on the scripted port; \
        one it does not reproduce is listed as spurious, never as a violation.\n\n\
        Exit codes: 0 no violation, 1 a violation (or the program does not compile), 2 usage \
        or I/O error, or the state limit was reached (the result is incomplete).";

#[derive(clap::Args)]
pub struct VerifyArgs {
    /// The program (syntax, names and types must check; hazard errors are what verify
    /// examines)
    file: PathBuf,
    /// Explore ticks below this time (e.g. `10s`, `2500ms`); default: the sum of every
    /// initial-state behavior's bounded worst case plus a tick per instruction, plus the
    /// longest constant `every` period when at most twice that sum, clamped to [1s, 60s]
    #[arg(long, value_parser = super::run::parse_duration_ms)]
    horizon: Option<u32>,
    /// Report only this behavior (the search still explores all of them)
    #[arg(long, value_name = "NAME")]
    behavior: Option<String>,
    /// Human report, or one JSON object on stdout (behaviors, violations with `script` and
    /// `timeline`, spurious, states, transitions, truncated)
    #[arg(long, value_enum, default_value = "human")]
    format: Format,
    /// Stop after this many distinct states (exit 2: incomplete)
    #[arg(long, default_value_t = 2_000_000)]
    max_states: usize,
    /// Write each counterexample to DIR/<code>-<n>.toml (a `run --script` sensor script)
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Override a program or platform param, e.g. `localize_time=18s`
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
}

pub fn run(a: VerifyArgs) -> u8 {
    let c = match compile_path(&a.file, &a.set) {
        Ok(c) => c,
        Err(e) => return usage_error(format!("cannot read {}: {e}", a.file.display())),
    };
    // Hazards (E03xx) are what verify examines; anything earlier stops it.
    let blocking: Vec<_> = c
        .diagnostics
        .iter()
        .filter(|d| d.severity == Severity::Error && !d.code.starts_with("E03"))
        .cloned()
        .collect();
    let Some(module) = c.module.as_ref().filter(|_| blocking.is_empty()) else {
        emit_diagnostics(&blocking, &c.sources, Format::Human);
        eprintln!(
            "error: {}: not verified: the program does not compile",
            a.file.display()
        );
        return EXIT_ERRORS;
    };
    if let Some(b) = &a.behavior {
        if !module
            .states
            .iter()
            .flat_map(|s| &s.behaviors)
            .any(|x| x.name == *b)
        {
            return usage_error(format!("--behavior {b}: the program has no such behavior"));
        }
    }
    let sources = &c.sources;
    let loc = |s: mindart_lang::source::Span| locate(sources, s);
    let opts = Options {
        horizon_ms: a.horizon,
        behavior: a.behavior.clone(),
        max_states: a.max_states,
        ..Options::default()
    };
    let report = verify(module, &opts, &loc);
    if let Some(dir) = &a.out {
        if let Err(e) = std::fs::create_dir_all(dir) {
            return usage_error(format!("cannot create {}: {e}", dir.display()));
        }
        for (n, v) in report.violations.iter().enumerate() {
            let path = dir.join(format!("{}-{}.toml", v.code, n + 1));
            if let Err(e) = write_atomic(&path, v.script.as_bytes()) {
                return usage_error(format!("cannot write {}: {e}", path.display()));
            }
        }
    }
    match a.format {
        Format::Human => print!("{}", report.render_text()),
        Format::Json => println!("{}", report.to_json()),
    }
    if report.truncated {
        2
    } else if report.has_violations() {
        EXIT_ERRORS
    } else {
        0
    }
}

/// `FILE:LINE:COL` of a span, for verify's timelines (like the checker's labels).
pub fn locate(sources: &mindart_lang::source::SourceMap, s: mindart_lang::source::Span) -> String {
    match sources.files().nth(s.file.0 as usize) {
        Some((_, f)) => {
            let (l, col) = f.line_col(s.start as usize);
            format!("{}:{l}:{col}", f.name)
        }
        None => String::new(),
    }
}
