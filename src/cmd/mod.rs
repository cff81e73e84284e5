//! One module per subcommand, plus what they share: printing diagnostics and exit codes.

pub mod build;
pub mod check;
mod cluster;
pub mod experiment;
pub mod explain;
pub mod fit;
pub mod fmt;
pub mod graph;
pub mod lsp;
pub mod replay;
pub mod run;
mod run_script;
mod study;
pub mod verify;

use mindart_lang::diag::{self, Diagnostic};
use mindart_lang::source::SourceMap;
use std::io::{IsTerminal, Write};

/// The file argument that means standard input (`check -`, `fmt -`).
pub const STDIN_ARG: &str = "-";

/// Read standard input as program text, with the limits and UTF-8 check of a file
/// (`source::read_text`): an editor's unsaved buffer.
pub fn read_stdin() -> std::io::Result<String> {
    use std::io::Read;
    let mut bytes = Vec::new();
    std::io::stdin()
        .lock()
        .take(mindart_lang::source::MAX_SOURCE_BYTES + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > mindart_lang::source::MAX_SOURCE_BYTES {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "more than {} bytes is above the limit",
                mindart_lang::source::MAX_SOURCE_BYTES
            ),
        ));
    }
    mindart_lang::source::utf8_text(bytes)
}

/// Exit code: the input program has errors.
pub const EXIT_ERRORS: u8 = 1;
/// Exit code: bad usage or an I/O error.
pub const EXIT_USAGE: u8 = 2;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// rustc-style text with source snippets
    Human,
    /// one JSON object per line (code, severity, message, file, line, column, end_line,
    /// end_column, start, end, labels, help, suggestions, notes)
    Json,
}

/// At most this many diagnostics of one compilation are printed; the rest are counted on one
/// closing line (docs/spec.md, "Diagnostics contract").
pub const MAX_SHOWN: usize = 100;

/// Print diagnostics to stderr (human) or stdout (JSON lines), at most [`MAX_SHOWN`] of
/// them, then `and N more` on stderr. Returns (errors, warnings), all of them counted.
pub fn emit_diagnostics(
    diags: &[Diagnostic],
    sources: &SourceMap,
    format: Format,
) -> (usize, usize) {
    let shown = &diags[..diags.len().min(MAX_SHOWN)];
    match format {
        Format::Human => {
            let color = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
            let mut err = std::io::stderr().lock();
            for d in shown {
                quit_if_closed(write!(err, "{}", diag::render(d, sources, color)));
                quit_if_closed(writeln!(err));
            }
        }
        Format::Json => {
            let mut out = std::io::stdout().lock();
            for d in shown {
                quit_if_closed(writeln!(out, "{}", diag::to_json(d, sources)));
            }
        }
    }
    let all = diag::counts(diags);
    let (se, sw) = (
        shown.iter().filter(|d| d.is_error()).count(),
        shown.iter().filter(|d| !d.is_error()).count(),
    );
    let (e, w) = (all.0 - se, all.1 - sw);
    if e + w > 0 {
        quit_if_closed(writeln!(
            std::io::stderr(),
            "and {} more ({} error{}, {} warning{}) not shown",
            thousands(e + w),
            thousands(e),
            plural(e),
            thousands(w),
            plural(w)
        ));
    }
    all
}

/// `4999900` as `4,999,900`.
pub fn thousands(n: usize) -> String {
    let digits: Vec<char> = n.to_string().chars().rev().collect();
    let groups: Vec<String> = digits
        .chunks(3)
        .map(|g| g.iter().rev().collect::<String>())
        .rev()
        .collect();
    groups.join(",")
}

pub fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}

/// Exit code when stdout or stderr was closed under us (`mindartc run F --json | head`): the
/// reader took what it wanted, which is success (CLI-1).
pub const EXIT_CLOSED: u8 = 0;

/// End the process quietly when output cannot be written because the reader went away.
pub fn quit_if_closed(r: std::io::Result<()>) {
    if let Err(e) = r {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(i32::from(EXIT_CLOSED));
        }
    }
}

/// `print!`/`eprint!` panic when the other end of the pipe is closed; this hook turns exactly
/// that panic into a quiet exit (code 0, nothing printed), and leaves every other panic alone.
pub fn install_closed_pipe_hook() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let msg = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if msg.starts_with("failed printing to std") && msg.contains("Broken pipe") {
            std::process::exit(i32::from(EXIT_CLOSED));
        }
        default(info);
    }));
}

/// The content hash of a compiled program's own file (the first source loaded; imports of the
/// standard library are part of mindartc's version).
pub fn program_hash(c: &mindart_lang::pipeline::Compiled) -> String {
    let text = c
        .sources
        .files()
        .next()
        .map_or("", |(_, f)| f.text.as_str());
    mindart_runtime::provenance::content_hash(text.as_bytes())
}

/// `error: ...` for usage and I/O problems, on stderr.
pub fn usage_error(msg: impl std::fmt::Display) -> u8 {
    let msg = msg.to_string();
    // Some library errors already render as `error: ...`; say it once.
    eprintln!("error: {}", msg.strip_prefix("error: ").unwrap_or(&msg));
    EXIT_USAGE
}

/// Fails, with the reason, when `path` could not be written: its directory is missing or not
/// a directory, or the path is a directory.
pub fn check_writable(path: &std::path::Path) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    if !std::fs::metadata(&dir)?.is_dir() {
        return Err(std::io::Error::other(format!(
            "{} is not a directory",
            dir.display()
        )));
    }
    if path.is_dir() {
        return Err(std::io::Error::other("it is a directory"));
    }
    // Creating (and dropping) a temporary file there proves the directory is writable.
    tempfile::NamedTempFile::new_in(&dir).map(drop)
}

#[cfg(unix)]
fn set_plain_file_mode(path: &std::path::Path) {
    use std::os::unix::fs::PermissionsExt;
    let _ = std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o644));
}

#[cfg(not(unix))]
fn set_plain_file_mode(_path: &std::path::Path) {}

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
    // A temporary file is created 0600; an output is a plain file others may read (0644, as
    // `cp` would make it), or keeps the mode of the file it replaces.
    match std::fs::metadata(path) {
        Ok(meta) => {
            let _ = std::fs::set_permissions(tmp.path(), meta.permissions());
        }
        Err(_) => set_plain_file_mode(tmp.path()),
    }
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// Replace a file's contents the way an editor would, keeping what makes it the user's file:
/// through a symlink (the link stays, its target changes), with its mode and owner; a file
/// with several hard links or without write permission is refused rather than split or
/// forced. The new contents are written atomically (a temporary file beside the target,
/// then a rename), so a failure leaves the old file whole.
pub fn rewrite_in_place(path: &std::path::Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::{Error, Write};
    let target = std::fs::canonicalize(path)?;
    let meta = std::fs::metadata(&target)?;
    if meta.permissions().readonly() {
        return Err(Error::other("it is read-only; fmt does not force it"));
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if meta.nlink() > 1 {
            return Err(Error::other(format!(
                "it has {} hard links; replacing it would split them",
                meta.nlink()
            )));
        }
    }
    let dir = target
        .parent()
        .map(std::path::Path::to_path_buf)
        .unwrap_or_else(|| std::path::PathBuf::from("."));
    let mut tmp = tempfile::NamedTempFile::new_in(&dir)?;
    tmp.write_all(bytes)?;
    tmp.as_file().sync_all()?;
    std::fs::set_permissions(tmp.path(), meta.permissions())?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let now = std::fs::metadata(tmp.path())?;
        if now.uid() != meta.uid() || now.gid() != meta.gid() {
            std::os::unix::fs::chown(tmp.path(), Some(meta.uid()), Some(meta.gid())).map_err(
                |e| {
                    Error::other(format!(
                        "cannot keep its owner and group ({e}); not changed"
                    ))
                },
            )?;
        }
    }
    tmp.persist(&target).map_err(|e| e.error)?;
    Ok(())
}
