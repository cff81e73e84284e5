//! The experiment's output directory and shard directories: which files are written, how
//! (atomically: a temporary file in the same directory, then a rename, so a reader or a
//! killed job never sees half a file), and reading shard directories back for `merge`.
//!
//! Full output: `runs.csv`, `plan.toml` (the plan echo), `table1.txt`, `table2.txt`,
//! `tables.json`, `plots/table{1,2}_{layout}.svg`. Shard output: `runs.csv`, `plan.toml`,
//! `shard.txt` (`K/N`).

use std::fmt;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use super::{merge, plot, render_table, MergeError, Plan, PlanError, Results, Shard};
use super::{CsvError, ShardError};

/// Why an output or shard directory could not be written or read.
#[derive(Debug)]
pub enum OutputError {
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    Plan(PlanError),
    Csv {
        path: PathBuf,
        source: CsvError,
    },
    Shard {
        path: PathBuf,
        source: ShardError,
    },
    Merge(MergeError),
    Plot {
        path: PathBuf,
        message: String,
    },
}

impl fmt::Display for OutputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OutputError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            OutputError::Plan(e) => write!(f, "{e}"),
            OutputError::Csv { path, source } => write!(f, "{}: {source}", path.display()),
            OutputError::Shard { path, source } => write!(f, "{}: {source}", path.display()),
            OutputError::Merge(e) => write!(f, "cannot merge: {e}"),
            OutputError::Plot { path, message } => {
                write!(f, "{}: drawing failed: {message}", path.display())
            }
        }
    }
}

impl std::error::Error for OutputError {}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Write `bytes` to `path` atomically: into a fresh temporary file beside it, flushed to
/// disk, then renamed over `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let mut attempt = 0;
    let (tmp, mut file) = loop {
        let tmp = dir.join(format!(
            ".{name}.{}.{}.tmp",
            std::process::id(),
            TEMP_COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        match fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
        {
            Ok(f) => break (tmp, f),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && attempt < 16 => {
                attempt += 1;
            }
            Err(e) => return Err(io_err(&tmp)(e)),
        }
    };
    let written = file.write_all(bytes).and_then(|()| file.sync_all());
    drop(file);
    let written = written.and_then(|()| fs::rename(&tmp, path));
    if let Err(e) = written {
        let _ = fs::remove_file(&tmp);
        return Err(io_err(path)(e));
    }
    Ok(())
}

fn create_dir(dir: &Path) -> Result<(), OutputError> {
    fs::create_dir_all(dir).map_err(io_err(dir))
}

fn tables_json(results: &Results) -> String {
    let value = serde_json::json!({
        "plan": results.plan,
        "runs": results.runs.len(),
        "censored": results.censored_count(),
        "table1": results.table1(),
        "table2": results.table2(),
    });
    let mut s = serde_json::to_string_pretty(&value).unwrap_or_else(|_| "{}".to_string());
    s.push('\n');
    s
}

/// Render the plots into `dir` (created if needed); returns the files written.
pub fn write_plots(results: &Results, dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    create_dir(dir)?;
    let mut written = Vec::new();
    for table in [results.table1(), results.table2()] {
        for &layout in &results.plan.layouts {
            let path = dir.join(plot::file_name(&table, layout));
            let svg = plot::render(&table, layout).map_err(|message| OutputError::Plot {
                path: path.clone(),
                message,
            })?;
            write_atomic(&path, svg.as_bytes())?;
            written.push(path);
        }
    }
    Ok(written)
}

/// Write the full output of (complete or merged) results into `dir`; returns the files
/// written.
pub fn write_output(results: &Results, dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    create_dir(dir)?;
    let t1 = results.table1();
    let t2 = results.table2();
    let files: [(&str, String); 5] = [
        ("runs.csv", results.to_csv_string()),
        ("plan.toml", results.plan.to_toml()),
        ("table1.txt", render_table(&t1)),
        ("table2.txt", render_table(&t2)),
        ("tables.json", tables_json(results)),
    ];
    let mut written = Vec::new();
    for (name, text) in files {
        let path = dir.join(name);
        write_atomic(&path, text.as_bytes())?;
        written.push(path);
    }
    written.extend(write_plots(results, &dir.join("plots"))?);
    Ok(written)
}

/// Write one shard's runs and the plan echo into `dir`, for a later [`merge_dirs`].
pub fn write_shard_output(results: &Results, dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    create_dir(dir)?;
    let mut files = vec![
        ("runs.csv", results.to_csv_string()),
        ("plan.toml", results.plan.to_toml()),
    ];
    if let Some(s) = results.shard {
        files.push(("shard.txt", format!("{s}\n")));
    }
    let mut written = Vec::new();
    for (name, text) in files {
        let path = dir.join(name);
        write_atomic(&path, text.as_bytes())?;
        written.push(path);
    }
    Ok(written)
}

fn read_text(path: &Path) -> Result<String, OutputError> {
    fs::read_to_string(path).map_err(io_err(path))
}

/// Read a directory written by [`write_shard_output`] or [`write_output`] back.
pub fn read_dir(dir: &Path) -> Result<Results, OutputError> {
    let plan_path = dir.join("plan.toml");
    let plan = Plan::from_toml(&read_text(&plan_path)?, &plan_path.display().to_string())
        .map_err(OutputError::Plan)?;
    let shard_path = dir.join("shard.txt");
    let shard = if shard_path.exists() {
        let text = read_text(&shard_path)?;
        Some(text.parse::<Shard>().map_err(|source| OutputError::Shard {
            path: shard_path.clone(),
            source,
        })?)
    } else {
        None
    };
    let csv_path = dir.join("runs.csv");
    let file = fs::File::open(&csv_path).map_err(io_err(&csv_path))?;
    Results::read_csv(&plan, shard, file).map_err(|source| OutputError::Csv {
        path: csv_path,
        source,
    })
}

/// Read shard directories and merge them into the results of the whole plan.
pub fn merge_dirs<P: AsRef<Path>>(dirs: &[P]) -> Result<Results, OutputError> {
    let parts = dirs
        .iter()
        .map(|d| read_dir(d.as_ref()))
        .collect::<Result<Vec<_>, _>>()?;
    merge(&parts).map_err(OutputError::Merge)
}
