//! `mindartc fmt [--check] FILES`: canonical layout, written atomically.

use super::{emit_diagnostics, usage_error, write_atomic, Format, EXIT_ERRORS};
use mindart_lang::source::SourceMap;
use mindart_lang::syntax::format::format_source;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct FmtArgs {
    /// Files to format
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Do not write; exit 1 and list the files that are not formatted
    #[arg(long)]
    check: bool,
}

pub fn run(a: FmtArgs) -> u8 {
    let mut worst = 0u8;
    for path in &a.files {
        let text = match mindart_lang::source::read_text(path) {
            Ok(t) => t,
            Err(e) => {
                worst = worst.max(usage_error(format!("cannot read {}: {e}", path.display())));
                continue;
            }
        };
        match format_source(&text) {
            Ok(formatted) => {
                if formatted == text {
                    continue;
                }
                if a.check {
                    println!("{}", path.display());
                    worst = worst.max(EXIT_ERRORS);
                } else if let Err(e) = write_atomic(path, formatted.as_bytes()) {
                    worst = worst.max(usage_error(format!("cannot write {}: {e}", path.display())));
                }
            }
            Err(diags) => {
                // The diagnostics' spans point into this one file (FileId 0).
                let mut sources = SourceMap::new();
                sources.add(path.display().to_string(), text);
                emit_diagnostics(&diags, &sources, Format::Human);
                eprintln!(
                    "error: {} not formatted: it has syntax errors",
                    path.display()
                );
                worst = worst.max(EXIT_ERRORS);
            }
        }
    }
    worst
}
