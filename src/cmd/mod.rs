//! One module per subcommand, plus what they share: printing diagnostics and exit codes.

pub mod build;
pub mod check;
pub mod experiment;
pub mod explain;
pub mod fmt;
pub mod graph;
pub mod run;
mod run_script;
pub mod verify;

use mindart_lang::diag::{self, Diagnostic};
use mindart_lang::source::SourceMap;
use std::io::{IsTerminal, Write};

/// Exit code: the input program has errors.
pub const EXIT_ERRORS: u8 = 1;
/// Exit code: bad usage or an I/O error.
pub const EXIT_USAGE: u8 = 2;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// rustc-style text with source snippets
    Human,
    /// one JSON object per line (code, severity, message, file, line, column, start, end, labels, help, notes)
    Json,
}

/// Print diagnostics to stderr (human) or stdout (JSON lines). Returns (errors, warnings).
pub fn emit_diagnostics(
    diags: &[Diagnostic],
    sources: &SourceMap,
    format: Format,
) -> (usize, usize) {
    match format {
        Format::Human => {
            let color = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
            let mut err = std::io::stderr().lock();
            for d in diags {
                let _ = write!(err, "{}", diag::render(d, sources, color));
                let _ = writeln!(err);
            }
        }
        Format::Json => {
            let mut out = std::io::stdout().lock();
            for d in diags {
                let _ = writeln!(out, "{}", diag::to_json(d, sources));
            }
        }
    }
    diag::counts(diags)
}

/// `error: ...` for usage and I/O problems, on stderr.
pub fn usage_error(msg: impl std::fmt::Display) -> u8 {
    let msg = msg.to_string();
    // Some library errors already render as `error: ...`; say it once.
    eprintln!("error: {}", msg.strip_prefix("error: ").unwrap_or(&msg));
    EXIT_USAGE
}

/// Write a file atomically: a temporary file in the same directory, then rename, so a reader
/// never sees a half-written file and a failure leaves the old file intact.
pub fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let mut tmp = tempfile::NamedTempFile::new_in(&dir)?;
    tmp.write_all(bytes)?;
    tmp.as_file().sync_all()?;
    if let Ok(meta) = std::fs::metadata(path) {
        let _ = std::fs::set_permissions(tmp.path(), meta.permissions());
    }
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}
