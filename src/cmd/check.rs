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
