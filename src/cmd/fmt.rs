//! `mindartc fmt [--check] FILES`: canonical layout, written atomically.

use super::{
    emit_diagnostics, read_stdin, rewrite_in_place, usage_error, Format, EXIT_ERRORS, STDIN_ARG,
};
use mindart_lang::source::SourceMap;
use mindart_lang::syntax::format::format_source;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct FmtArgs {
    /// Files to format; `-` formats standard input to stdout
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// The name standard input (`-`) is shown as in messages
    #[arg(long, value_name = "PATH", default_value = "<stdin>")]
    stdin_filename: String,
    /// Do not write; exit 1 and list the files that are not formatted
    #[arg(long)]
    check: bool,
}

pub fn run(a: FmtArgs) -> u8 {
    let mut worst = 0u8;
    for path in &a.files {
        let stdin = path.as_os_str() == STDIN_ARG;
        let (name, text) = if stdin {
            (a.stdin_filename.clone(), read_stdin())
        } else {
            (
                path.display().to_string(),
                mindart_lang::source::read_text(path),
            )
        };
        let text = match text {
            Ok(t) => t,
            Err(e) => {
                worst = worst.max(usage_error(format!("cannot read {name}: {e}")));
                continue;
            }
        };
        match format_source(&text) {
            Ok(formatted) => {
                if stdin && !a.check {
                    print!("{formatted}");
                    continue;
                }
                if formatted == text {
                    continue;
                }
                if a.check {
                    println!("{name}");
                    worst = worst.max(EXIT_ERRORS);
                } else if let Err(e) = rewrite_in_place(path, formatted.as_bytes()) {
                    worst = worst.max(usage_error(format!("cannot write {name}: {e}")));
                }
            }
            Err(diags) => {
                // The diagnostics' spans point into this one file (FileId 0).
                let mut sources = SourceMap::new();
                sources.add(name.clone(), text);
                emit_diagnostics(&diags, &sources, Format::Human);
                eprintln!("error: {name} not formatted: it has syntax errors");
                worst = worst.max(EXIT_ERRORS);
            }
        }
    }
    worst
}
