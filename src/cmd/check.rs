//! `mindartc check FILES`: every diagnostic of every stage; `--report` for the blocking table.

use super::{emit_diagnostics, plural, usage_error, Format, EXIT_ERRORS};
use mindart_lang::pipeline::compile_path;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct CheckArgs {
    /// .mbl files to check (each is checked on its own, with its imports)
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// How to print diagnostics
    #[arg(long, value_enum, default_value = "human")]
    format: Format,
    /// Treat warnings as errors (`--deny warnings`)
    #[arg(long, value_name = "LINTS", value_parser = ["warnings"])]
    deny: Option<String>,
    /// Print, per state, each behavior's base and effective priority, locks, ceilings,
    /// worst-case blocking, deadline and slack (JSON with `--format json`)
    #[arg(long)]
    report: bool,
    /// Override a platform or program param for the analysis, e.g. `localize_time=18s`
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// For each E0301, E0302, E0303 or E0304, show the shortest schedule that realizes it,
    /// found by the engine of `mindartc verify` (default horizon) and replayed by the
    /// interpreter; says so when no schedule within the horizon shows it
    #[arg(long)]
    explain_schedule: bool,
}

pub fn run(a: CheckArgs) -> u8 {
    let mut worst = 0u8;
    for path in &a.files {
        let c = match compile_path(path, &a.set) {
            Ok(c) => c,
            Err(e) => {
                worst = worst.max(usage_error(format!("cannot read {}: {e}", path.display())));
                continue;
            }
        };
        let (errors, warnings) = emit_diagnostics(&c.diagnostics, &c.sources, a.format);
        if a.report {
            if let (Some(m), Some(an)) = (&c.module, &c.analysis) {
                match a.format {
                    Format::Human => print!("{}", an.report_text(m)),
                    Format::Json => println!("{}", an.report_json(m)),
                }
            }
        }
        if a.explain_schedule {
            if let Some(m) = &c.module {
                explain_schedules(m, &c.diagnostics, &c.sources, a.format);
            }
        }
        if a.format == Format::Human {
            let name = path.display();
            match (errors, warnings) {
                (0, 0) => eprintln!("{name}: ok"),
                (0, w) => eprintln!("{name}: ok, {w} warning{}", plural(w)),
                (e, w) => eprintln!("{name}: {e} error{}, {w} warning{}", plural(e), plural(w)),
            }
        }
        if errors > 0 || (a.deny.is_some() && warnings > 0) {
            worst = worst.max(EXIT_ERRORS);
        }
    }
    worst
}

/// `--explain-schedule`: the shortest schedule of each scheduling hazard check reported
/// (rule V-10: the same engine and replay as `mindartc verify`).
fn explain_schedules(
    m: &mindart_lang::ir::Module,
    diags: &[mindart_lang::diag::Diagnostic],
    sources: &mindart_lang::source::SourceMap,
    format: Format,
) {
    use mindart_runtime::verify::{verify, Options};
    let mut codes: Vec<&str> = diags
        .iter()
        .map(|d| d.code)
        .filter(|c| matches!(*c, "E0301" | "E0302" | "E0303" | "E0304"))
        .collect();
    codes.sort_unstable();
    codes.dedup();
    if codes.is_empty() {
        return;
    }
    let loc = |s: mindart_lang::source::Span| super::verify::locate(sources, s);
    let report = verify(m, &Options::default(), &loc);
    for code in codes {
        let v = report.violations.iter().find(|v| v.code == code);
        match format {
            Format::Human => match v {
                Some(v) => {
                    eprintln!(
                        "note[{code}]: a shortest schedule that realizes it, {} ticks ({}):",
                        v.ticks, v.message
                    );
                    for l in &v.timeline {
                        eprintln!("  {l}");
                    }
                    eprintln!(
                        "  (replay it: `mindartc verify FILE --out DIR`, then `mindartc run FILE --script DIR/{code}-N.toml`)"
                    );
                }
                None => eprintln!(
                    "note[{code}]: no schedule within {}ms shows it{} (`mindartc verify --horizon` explores further)",
                    report.horizon_ms,
                    if report.truncated {
                        ", and the search reached its state limit"
                    } else {
                        ""
                    }
                ),
            },
            Format::Json => {
                let j = serde_json::json!({
                    "schedule": {
                        "code": code,
                        "confirmed": v.is_some(),
                        "horizon_ms": report.horizon_ms,
                        "truncated": report.truncated,
                        "ticks": v.map(|v| v.ticks),
                        "timeline": v.map(|v| v.timeline.clone()),
                        "script": v.map(|v| v.script.clone()),
                    }
                });
                println!("{j}");
            }
        }
    }
}
