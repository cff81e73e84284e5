//! `runs.csv`: one row per run, the raw data behind both tables, readable by any statistics
//! package and read back by `merge`. Floats are written in Rust's shortest round-trip form,
//! so writing, reading and writing again gives the same bytes.
//!
//! Columns: `job,robots,layout,localization,run,seed,censored,last_return_s,returned,
//! collisions,sim_time_s,drop_to_grab_mean_s,drop_to_grab_s` — `last_return_s` is empty for
//! a censored run, `drop_to_grab_mean_s` is empty for a run with no interval, and
//! `drop_to_grab_s` lists the run's intervals separated by spaces; then
//! `collisions_home,collisions_cache,collisions_elsewhere` (the contacts by place) and
//! `timeline`, the run's grabs and returns as `g0@12.5#1` (grab by robot 0 at 12.5 s after
//! its first localization) and `r0@40#2` (return), separated by spaces. A file with the
//! first thirteen columns only (written before they existed) reads with them empty.
//!
//! Knows the row format only; the plan's jobs are the authority the rows are checked against.

use std::fmt;
use std::io::{self, BufRead, BufReader, Read, Write};

use super::{
    jobs, Condition, JobResult, Milestone, MilestoneKind, Places, Plan, Results, RunOutcome, Shard,
};

pub const HEADER: &str = "job,robots,layout,localization,run,seed,censored,last_return_s,returned,collisions,sim_time_s,drop_to_grab_mean_s,drop_to_grab_s,collisions_home,collisions_cache,collisions_elsewhere,timeline";

/// The header of files written before the places and the timeline were recorded.
const HEADER_V1: &str = "job,robots,layout,localization,run,seed,censored,last_return_s,returned,collisions,sim_time_s,drop_to_grab_mean_s,drop_to_grab_s";

fn milestone_text(m: &Milestone) -> String {
    let kind = match m.kind {
        MilestoneKind::Grab => 'g',
        MilestoneKind::Return => 'r',
    };
    format!("{kind}{}@{}#{}", m.robot, m.t_s, m.localizations)
}

fn milestone_field(line: usize, s: &str) -> Result<Milestone, CsvError> {
    let bad = || CsvError {
        line,
        message: format!(
            "`{s}` is not a timeline entry (`g` or `r`, robot, `@` time, `#` localizations, \
             e.g. `g0@12.5#1`)"
        ),
    };
    let kind = match s.chars().next() {
        Some('g') => MilestoneKind::Grab,
        Some('r') => MilestoneKind::Return,
        _ => return Err(bad()),
    };
    let rest = s.get(1..).ok_or_else(bad)?;
    let (robot, rest) = rest.split_once('@').ok_or_else(bad)?;
    let (t, locs) = rest.split_once('#').ok_or_else(bad)?;
    let t_s: f64 = t.parse().map_err(|_| bad())?;
    if !t_s.is_finite() {
        return Err(bad());
    }
    Ok(Milestone {
        robot: robot.parse().map_err(|_| bad())?,
        kind,
        t_s,
        localizations: locs.parse().map_err(|_| bad())?,
    })
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(String::new, |v| v.to_string())
}

pub fn write<W: Write>(results: &Results, mut w: W) -> io::Result<()> {
    writeln!(w, "{HEADER}")?;
    for r in &results.runs {
        let o = &r.outcome;
        let intervals: Vec<String> = o.drop_to_grab_s.iter().map(|v| v.to_string()).collect();
        let timeline: Vec<String> = o.timeline.iter().map(milestone_text).collect();
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.job,
            o.condition.robots,
            o.condition.layout,
            o.condition.localization,
            o.run,
            o.seed,
            o.censored(),
            opt(o.last_return_s),
            o.returned,
            o.collisions,
            o.sim_time_s,
            opt(o.mean_drop_to_grab_s()),
            intervals.join(" "),
            o.collisions_at.home,
            o.collisions_at.cache,
            o.collisions_at.elsewhere,
            timeline.join(" "),
        )?;
    }
    w.flush()
}

/// A `runs.csv` that could not be read back, with its 1-based line.
#[derive(Debug)]
pub struct CsvError {
    pub line: usize,
    pub message: String,
}

impl fmt::Display for CsvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

impl std::error::Error for CsvError {}

fn field<T: std::str::FromStr>(line: usize, name: &str, s: &str) -> Result<T, CsvError> {
    s.parse().map_err(|_| CsvError {
        line,
        message: format!("`{s}` is not a valid {name}"),
    })
}

fn opt_field(line: usize, name: &str, s: &str) -> Result<Option<f64>, CsvError> {
    if s.is_empty() {
        Ok(None)
    } else {
        field(line, name, s).map(Some)
    }
}

/// Read rows back; each must be the plan's job of its index (same condition, run and seed)
/// and, for a shard, belong to it. Rows come back sorted by job index.
pub fn read<R: Read>(plan: &Plan, shard: Option<Shard>, r: R) -> Result<Results, CsvError> {
    let expected = jobs(plan);
    let mut runs = Vec::new();
    let mut seen_at: Vec<Option<usize>> = vec![None; expected.len()];
    let mut lines = BufReader::new(r).lines();
    let err = |line: usize, message: String| CsvError { line, message };
    let fields = match lines.next() {
        Some(Ok(h)) if h.trim_end() == HEADER => 17,
        Some(Ok(h)) if h.trim_end() == HEADER_V1 => 13,
        Some(Ok(h)) => {
            return Err(err(
                1,
                format!("unexpected header `{h}`; expected `{HEADER}`"),
            ))
        }
        Some(Err(e)) => return Err(err(1, e.to_string())),
        None => return Err(err(1, "the file is empty".to_string())),
    };
    for (i, line) in lines.enumerate() {
        let ln = i + 2;
        let line = line.map_err(|e| err(ln, e.to_string()))?;
        let line = line.trim_end();
        if line.is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != fields {
            return Err(err(
                ln,
                format!("expected {fields} fields, found {}", f.len()),
            ));
        }
        let job: usize = field(ln, "job index", f[0])?;
        let condition = Condition {
            robots: field(ln, "team size", f[1])?,
            layout: f[2].parse().map_err(|m| err(ln, m))?,
            localization: f[3].parse().map_err(|m| err(ln, m))?,
        };
        let run: u32 = field(ln, "run number", f[4])?;
        let seed: u64 = field(ln, "seed", f[5])?;
        let censored: bool = field(ln, "censored flag (true/false)", f[6])?;
        let last_return_s = opt_field(ln, "last return time", f[7])?;
        if censored != last_return_s.is_none() {
            return Err(err(
                ln,
                "`censored` must be true exactly when `last_return_s` is empty".to_string(),
            ));
        }
        let drop_to_grab_s = f[12]
            .split_whitespace()
            .map(|v| field(ln, "drop-to-grab interval", v))
            .collect::<Result<Vec<f64>, _>>()?;
        let outcome = RunOutcome {
            condition,
            run,
            seed,
            last_return_s,
            returned: field(ln, "returned count", f[8])?,
            collisions: field(ln, "collision count", f[9])?,
            sim_time_s: field(ln, "simulated time", f[10])?,
            drop_to_grab_s,
            collisions_at: if fields == 17 {
                Places {
                    home: field(ln, "collision count at home", f[13])?,
                    cache: field(ln, "collision count at the cache", f[14])?,
                    elsewhere: field(ln, "collision count elsewhere", f[15])?,
                }
            } else {
                Places::default()
            },
            timeline: match f.get(16) {
                Some(t) => t
                    .split_whitespace()
                    .map(|m| milestone_field(ln, m))
                    .collect::<Result<Vec<_>, _>>()?,
                None => Vec::new(),
            },
        };
        let Some(j) = expected.get(job) else {
            return Err(err(
                ln,
                format!("job {job} is not in the plan (it has {})", expected.len()),
            ));
        };
        if j.condition != condition || j.run != run || j.seed != seed {
            return Err(err(
                ln,
                format!("job {job} does not match the plan (condition, run or seed differ); was it run with another plan?"),
            ));
        }
        if let Some(s) = shard {
            if !s.contains(job) {
                return Err(err(ln, format!("job {job} is not in shard {s}")));
            }
        }
        if let Some(first) = seen_at.get(job).copied().flatten() {
            return Err(err(
                ln,
                format!("job {job} appears twice (first on line {first})"),
            ));
        }
        if let Some(slot) = seen_at.get_mut(job) {
            *slot = Some(ln);
        }
        runs.push(JobResult { job, outcome });
    }
    runs.sort_by_key(|r| r.job);
    Ok(Results {
        plan: plan.clone(),
        shard,
        runs,
    })
}
