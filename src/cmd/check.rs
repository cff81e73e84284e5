//! `mindartc check FILES`: every diagnostic of every stage; `--report` for the blocking table.

use super::{
    emit_diagnostics, plural, read_stdin, rewrite_in_place, usage_error, Format, EXIT_ERRORS,
    STDIN_ARG,
};
use mindart_lang::pipeline::compile_str;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct CheckArgs {
    /// .mbl files to check (each is checked on its own, with its imports); `-` reads
    /// standard input
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// The name standard input (`-`) is shown as and resolves its imports from
    #[arg(long, value_name = "PATH", default_value = "<stdin>")]
    stdin_filename: String,
    /// Apply every machine-applicable suggestion, then check again (the file is rewritten
    /// atomically, like `fmt`; standard input's fixed text goes to stdout)
    #[arg(long)]
    fix: bool,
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
        let stdin = path.as_os_str() == STDIN_ARG;
        if stdin && a.fix && a.format == Format::Json {
            // Both would go to stdout: the fixed text and the JSON lines.
            worst = worst.max(usage_error(
                "`check --fix -` prints the fixed text on stdout; it cannot be combined with `--format json`",
            ));
            continue;
        }
        let (name, text) = if stdin {
            (a.stdin_filename.clone(), read_stdin())
        } else {
            (
                path.display().to_string(),
                mindart_lang::source::read_text(path),
            )
        };
        let mut text = match text {
            Ok(t) => t,
            Err(e) => {
                worst = worst.max(usage_error(format!("cannot read {name}: {e}")));
                continue;
            }
        };
        if a.fix {
            let fixed = mindart_lang::fix::fix_source(&name, &text, &a.set);
            if stdin {
                print!("{}", fixed.text);
            } else if fixed.text != text {
                if let Err(e) = rewrite_in_place(path, fixed.text.as_bytes()) {
                    worst = worst.max(usage_error(format!("cannot write {name}: {e}")));
                    continue;
                }
            }
            if a.format == Format::Human && fixed.applied > 0 {
                eprintln!(
                    "{name}: applied {} fix{}",
                    fixed.applied,
                    if fixed.applied == 1 { "" } else { "es" }
                );
            }
            text = fixed.text;
        }
        let c = compile_str(&name, &text, &a.set);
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
