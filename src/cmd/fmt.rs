//! `mindartc fmt [--check] FILES`: canonical layout, written atomically.

use super::{emit_diagnostics, usage_error, Format, EXIT_ERRORS};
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
                } else if let Err(e) = rewrite_in_place(path, formatted.as_bytes()) {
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

/// Replace a file's contents the way an editor would, keeping what makes it the user's file:
/// through a symlink (the link stays, its target changes), with its mode and owner; a file
/// with several hard links or without write permission is refused rather than split or
/// forced. The new contents are written atomically (a temporary file beside the target,
/// then a rename), so a failure leaves the old file whole.
fn rewrite_in_place(path: &std::path::Path, bytes: &[u8]) -> std::io::Result<()> {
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
