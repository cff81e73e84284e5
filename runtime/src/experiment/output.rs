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

use super::{
    merge, places, plot, render_table, synthesis, MergeError, Plan, PlanError, Results, Shard,
};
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
    Synthesis(super::synthesis::SynthesisError),
    Plot {
        path: PathBuf,
        message: String,
    },
    /// A file the output would replace that mindartc did not write (EXP-12).
    Clobber {
        path: PathBuf,
    },
    /// A non-empty directory without mindartc's marker.
    NotOurs {
        dir: PathBuf,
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
            OutputError::Synthesis(e) => write!(f, "cannot synthesize: {e}"),
            OutputError::Plot { path, message } => {
                write!(f, "{}: drawing failed: {message}", path.display())
            }
            OutputError::Clobber { path } => write!(
                f,
                "{} exists and was not written by mindartc; not overwritten (use --force to \
                 overwrite it)",
                path.display()
            ),
            OutputError::NotOurs { dir } => write!(
                f,
                "{} is not empty and holds no mindartc output (no {MARKER}); choose a new or \
                 empty directory, or use --force",
                dir.display()
            ),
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

/// The marker of a directory mindartc writes output into: the files it wrote there, one
/// relative path a line. Only those are ever replaced or removed without `--force`.
pub const MARKER: &str = ".mindartc-output";

/// A relative path of plain components (no `..`, no root): what a marker may name.
fn plain_relative(name: &str) -> bool {
    let p = Path::new(name);
    !name.is_empty()
        && p.components()
            .all(|c| matches!(c, std::path::Component::Normal(_)))
}

fn read_marker(dir: &Path) -> Option<Vec<String>> {
    let text = fs::read_to_string(dir.join(MARKER)).ok()?;
    Some(
        text.lines()
            .map(str::trim)
            .filter(|l| !l.starts_with('#') && plain_relative(l))
            .map(str::to_string)
            .collect(),
    )
}

/// Check that `names` may be written into `dir` (created if needed): the directory is new,
/// empty or marked as mindartc's, and no file to be written is one mindartc did not write.
/// `force` skips the check. Returns the files the marker lists.
pub fn claim_dir(dir: &Path, names: &[String], force: bool) -> Result<Vec<String>, OutputError> {
    create_dir(dir)?;
    let ours = read_marker(dir);
    if force {
        return Ok(ours.unwrap_or_default());
    }
    let Some(ours) = ours else {
        let mut entries = fs::read_dir(dir).map_err(io_err(dir))?;
        if entries.next().is_some() {
            return Err(OutputError::NotOurs {
                dir: dir.to_path_buf(),
            });
        }
        return Ok(Vec::new());
    };
    for n in names {
        let p = dir.join(n);
        if p.symlink_metadata().is_ok() && !ours.contains(n) {
            return Err(OutputError::Clobber { path: p });
        }
    }
    Ok(ours)
}

/// After writing `written` into `dir`: remove the files of an earlier output that this one
/// did not write again (a merged directory keeps no stale `shard.txt`), and record the marker.
pub fn finish_dir(dir: &Path, previous: &[String], written: &[PathBuf]) -> Result<(), OutputError> {
    let names: Vec<String> = written
        .iter()
        .filter_map(|p| p.strip_prefix(dir).ok())
        .map(|p| p.to_string_lossy().replace('\\', "/"))
        .collect();
    for old in previous {
        if !names.contains(old) {
            let p = dir.join(old);
            match fs::remove_file(&p) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io_err(&p)(e)),
                _ => {}
            }
        }
    }
    let mut text =
        String::from("# Files written by mindartc; it replaces or removes only these.\n");
    for n in &names {
        text.push_str(n);
        text.push('\n');
    }
    write_atomic(&dir.join(MARKER), text.as_bytes())
}

/// The files [`write_output`] writes for `plan`, relative to the directory.
pub fn output_names(plan: &Plan) -> Vec<String> {
    let mut names: Vec<String> = [
        "runs.csv",
        "plan.toml",
        "table1.txt",
        "table2.txt",
        "tables.json",
        "collisions.txt",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for number in [1, 2] {
        for &layout in &plan.layouts {
            names.push(format!("plots/table{number}_{layout}.svg"));
        }
    }
    if plan.synthesize {
        names.extend(SYNTHESIS_FILES.iter().map(|s| s.to_string()));
    }
    names
}

/// What `synthesize = true` adds (EXP-15).
const SYNTHESIS_FILES: [&str; 4] = [
    "synthesized/table1.txt",
    "synthesized/table2.txt",
    "synthesis.txt",
    "synthesis.csv",
];

/// The synthesis' files as (name, text), and its part of `tables.json`; empty unless the plan
/// asks for it.
/// Output files as (name, text).
type Files = Vec<(&'static str, String)>;

fn synthesis_files(results: &Results) -> Result<(Files, serde_json::Value), OutputError> {
    if !results.plan.synthesize {
        return Ok((Vec::new(), serde_json::Value::Null));
    }
    let (t1, t2) = synthesis::synthesized_tables(results).map_err(OutputError::Synthesis)?;
    let diffs = synthesis::differences(results).map_err(OutputError::Synthesis)?;
    let mut csv = String::from(
        "table,localization,layout,robots,simulated_s,synthesized_s,difference_s,relative,p,significant\n",
    );
    let opt = |v: Option<f64>| v.map_or_else(String::new, |v| v.to_string());
    for d in &diffs {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{}\n",
            d.table,
            d.localization,
            d.layout,
            d.robots,
            opt(d.simulated),
            opt(d.synthesized),
            opt(d.difference),
            opt(d.relative),
            opt(d.test.map(|w| w.p)),
            d.significant
        ));
    }
    let json = serde_json::json!({ "table1": t1, "table2": t2, "differences": diffs });
    Ok((
        vec![
            (SYNTHESIS_FILES[0], render_table(&t1)),
            (SYNTHESIS_FILES[1], render_table(&t2)),
            (SYNTHESIS_FILES[2], synthesis::render_differences(&diffs)),
            (SYNTHESIS_FILES[3], csv),
        ],
        json,
    ))
}

/// The files [`write_shard_output`] writes.
pub fn shard_names(shard: bool) -> Vec<String> {
    let mut names = vec!["runs.csv".to_string(), "plan.toml".to_string()];
    if shard {
        names.push("shard.txt".to_string());
    }
    names
}

fn tables_json(results: &Results, synthesized: serde_json::Value) -> String {
    let mut value = serde_json::json!({
        "plan": results.plan,
        "runs": results.runs.len(),
        "censored": results.censored_count(),
        "table1": results.table1(),
        "table2": results.table2(),
        "collisions_by_place": collisions_by_place(results),
    });
    if !synthesized.is_null() {
        value["synthesized"] = synthesized;
    }
    let mut s = serde_json::to_string_pretty(&value).unwrap_or_else(|_| "{}".to_string());
    s.push('\n');
    s
}

fn collisions_by_place(results: &Results) -> serde_json::Value {
    serde_json::to_value(places::by_condition(results)).unwrap_or(serde_json::Value::Null)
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
/// written. Refuses a directory that is not new, empty or mindartc's own ([`claim_dir`]).
pub fn write_output(results: &Results, dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    write_output_with(results, dir, false)
}

/// [`write_output`], with `force` overwriting whatever is in the way.
pub fn write_output_with(
    results: &Results,
    dir: &Path,
    force: bool,
) -> Result<Vec<PathBuf>, OutputError> {
    let previous = claim_dir(dir, &output_names(&results.plan), force)?;
    let t1 = results.table1();
    let t2 = results.table2();
    let (synthesis, synthesized) = synthesis_files(results)?;
    let mut files: Vec<(&str, String)> = vec![
        ("runs.csv", results.to_csv_string()),
        ("plan.toml", results.plan.to_toml()),
        ("table1.txt", render_table(&t1)),
        ("table2.txt", render_table(&t2)),
        ("tables.json", tables_json(results, synthesized)),
        (
            "collisions.txt",
            places::render(&places::by_condition(results)),
        ),
    ];
    files.extend(synthesis);
    if files.iter().any(|(n, _)| n.starts_with("synthesized/")) {
        create_dir(&dir.join("synthesized"))?;
    }
    let mut written = Vec::new();
    for (name, text) in files {
        let path = dir.join(name);
        write_atomic(&path, text.as_bytes())?;
        written.push(path);
    }
    written.extend(write_plots(results, &dir.join("plots"))?);
    finish_dir(dir, &previous, &written)?;
    Ok(written)
}

/// Write one shard's runs and the plan echo into `dir`, for a later [`merge_dirs`].
pub fn write_shard_output(results: &Results, dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    write_shard_output_with(results, dir, false)
}

/// [`write_shard_output`], with `force` overwriting whatever is in the way.
pub fn write_shard_output_with(
    results: &Results,
    dir: &Path,
    force: bool,
) -> Result<Vec<PathBuf>, OutputError> {
    let previous = claim_dir(dir, &shard_names(results.shard.is_some()), force)?;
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
    finish_dir(dir, &previous, &written)?;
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
