//! `mindartc replay TRACE.jsonl -o run.html`: the trace of a run as one self-contained HTML
//! page (`mindart_runtime::replay`), and what `run --trace`/`--html` add to a trace's header
//! so the page can show a pc's source line (TEAM-5b).

use super::{usage_error, write_atomic};
use mindart_lang::ir::Module;
use mindart_lang::pipeline::Compiled;
use mindart_runtime::replay::{html_from_trace, ReplayOptions, DEFAULT_MAX_POSES};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct ReplayArgs {
    /// The trace (`mindartc run PROGRAM --trace FILE.jsonl`, or `run --script`)
    trace: PathBuf,
    /// The page to write
    #[arg(short = 'o', long = "out", value_name = "FILE.html")]
    out: PathBuf,
    /// Embed at most this many robot poses (robots × frames); longer or larger runs keep
    /// every k-th pose record, and the page states the rate
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_POSES, value_parser = parse_max_poses)]
    max_poses: usize,
}

fn parse_max_poses(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if n >= 2 => Ok(n),
        _ => Err(format!("`{s}`: give a count of at least 2")),
    }
}

pub fn run(a: ReplayArgs) -> u8 {
    let text = match read_trace(&a.trace) {
        Ok(t) => t,
        Err(e) => return usage_error(format!("cannot read {}: {e}", a.trace.display())),
    };
    write_page(&text, &a.out, a.max_poses, &a.trace.display().to_string())
}

/// Traces above this size are refused before they are read (a 100-robot, one-hour run at
/// every tick is about 200 MB).
pub const MAX_TRACE_BYTES: u64 = 2 << 30;

/// A trace file's text: a regular file within [`MAX_TRACE_BYTES`], UTF-8.
fn read_trace(path: &Path) -> std::io::Result<String> {
    use std::io::{Error, ErrorKind};
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(Error::new(ErrorKind::InvalidInput, "not a regular file"));
    }
    if meta.len() > MAX_TRACE_BYTES {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            format!("{} bytes is above the limit of {MAX_TRACE_BYTES} bytes (write it with a larger `--trace-every`)", meta.len()),
        ));
    }
    std::fs::read_to_string(path)
}

/// Builds the page of a trace's text and writes it atomically; `what` names the trace in errors.
pub fn write_page(trace: &str, out: &Path, max_poses: usize, what: &str) -> u8 {
    let html = match html_from_trace(trace, ReplayOptions { max_poses }) {
        Ok(h) => h,
        Err(e) => return usage_error(format!("{what}: {e}")),
    };
    if let Err(e) = write_atomic(out, html.as_bytes()) {
        return usage_error(format!("cannot write {}: {e}", out.display()));
    }
    0
}

/// The header's `source` (TEAM-5b): the text of every file a behavior's code comes from and,
/// per state and behavior, that file and the 1-based line of each pc.
pub fn source_header(c: &Compiled, m: &Module) -> serde_json::Value {
    let mut files: Vec<u32> = Vec::new();
    let behaviors: Vec<Vec<serde_json::Value>> = m
        .states
        .iter()
        .map(|s| {
            s.behaviors
                .iter()
                .map(|b| {
                    let file = b.span.file;
                    let f = c.sources.get(file);
                    let idx = match files.iter().position(|&x| x == file.0) {
                        Some(i) => i,
                        None => {
                            files.push(file.0);
                            files.len() - 1
                        }
                    };
                    let lines: Vec<usize> = b
                        .spans
                        .iter()
                        .map(|sp| f.line_index(sp.start as usize) + 1)
                        .collect();
                    serde_json::json!({ "file": idx, "lines": lines })
                })
                .collect()
        })
        .collect();
    let files: Vec<serde_json::Value> = files
        .iter()
        .map(|&id| {
            let f = c.sources.get(mindart_lang::source::FileId(id));
            serde_json::json!({ "name": f.name, "text": f.text })
        })
        .collect();
    serde_json::json!({ "files": files, "behaviors": behaviors })
}
