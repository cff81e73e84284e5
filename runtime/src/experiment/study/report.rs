//! Results of a plan for any program: per metric and condition the mean, sd and n, a
//! two-sided Welch test against the baseline condition (EXP-26), rendered as text tables,
//! JSON and one SVG plot per metric; the output and shard directories, reading them back,
//! `merge` (EXP-27) and `--resume` (EXP-28).
//!
//! Owns the files of such an output and the checks between its parts. Must not run jobs.

use super::rows;
use super::runner::Row;
use super::{Job, StudyPlan};
use crate::experiment::output::{claim_dir, finish_dir, write_atomic, OutputError};
use crate::experiment::stats::{self, summarize, Summary, ALPHA};
use crate::experiment::Shard;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The results of (a shard of) a plan, in job order.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyResults {
    pub plan: StudyPlan,
    pub shard: Option<Shard>,
    pub metrics: Vec<String>,
    pub rows: Vec<(Job, Row)>,
}

/// One (metric, condition) cell.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MetricCell {
    pub condition: String,
    pub runs: usize,
    #[serde(flatten)]
    pub summary: Summary,
    /// Two-sided Welch test against the baseline (none for the baseline itself, or when the
    /// test is undefined: fewer than two values on a side, or no spread).
    pub t: Option<f64>,
    pub df: Option<f64>,
    pub p: Option<f64>,
    pub significant: bool,
}

/// One metric over the conditions.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MetricTable {
    pub metric: String,
    pub baseline: String,
    pub cells: Vec<MetricCell>,
}

/// Two-sided Welch test of x against y: (t, df, p).
fn welch_two_sided(x: &[f64], y: &[f64]) -> Option<(f64, f64, f64)> {
    let w = stats::welch_two_sided(x, y)?;
    Some((w.t, w.df, w.p))
}

impl StudyResults {
    /// The values of metric `m` in condition `c`'s runs (runs without a value left out).
    fn values(&self, m: usize, c: usize) -> Vec<f64> {
        self.rows
            .iter()
            .filter(|(j, _)| j.condition == c)
            .filter_map(|(_, r)| r.get(m).copied().flatten())
            .collect()
    }

    /// One table per metric, conditions in plan order.
    pub fn tables(&self) -> Vec<MetricTable> {
        let base = self.plan.baseline_index();
        (0..self.metrics.len())
            .map(|m| {
                let y = self.values(m, base);
                let cells = self
                    .plan
                    .conditions
                    .iter()
                    .enumerate()
                    .map(|(c, cond)| {
                        let x = self.values(m, c);
                        let test = if c == base {
                            None
                        } else {
                            welch_two_sided(&x, &y)
                        };
                        MetricCell {
                            condition: cond.name.clone(),
                            runs: self.rows.iter().filter(|(j, _)| j.condition == c).count(),
                            summary: summarize(&x),
                            t: test.map(|t| t.0),
                            df: test.map(|t| t.1),
                            p: test.map(|t| t.2),
                            significant: test.is_some_and(|t| t.2 < ALPHA),
                        }
                    })
                    .collect();
                MetricTable {
                    metric: self.metrics[m].clone(),
                    baseline: self.plan.baseline.clone(),
                    cells,
                }
            })
            .collect()
    }

    /// Every table as text: `mean ± sd (n)`, a star when p < 0.05 against the baseline.
    /// Metrics without any value in any run (a behavior that never starts has zeros, a var
    /// not listed has no column) are still listed, as `-`.
    pub fn render(&self) -> String {
        let tables = self.tables();
        let width = self
            .plan
            .conditions
            .iter()
            .map(|c| c.name.chars().count())
            .max()
            .unwrap_or(9)
            .max(9);
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{} condition{}, {} run{} each; * = p < {ALPHA} (two-sided Welch t-test) against the baseline `{}`",
            self.plan.conditions.len(),
            if self.plan.conditions.len() == 1 { "" } else { "s" },
            self.plan.runs,
            if self.plan.runs == 1 { "" } else { "s" },
            self.plan.baseline
        );
        for t in &tables {
            let _ = writeln!(s, "\n{}", t.metric);
            for c in &t.cells {
                let value = match (c.summary.mean, c.summary.sd) {
                    (Some(m), Some(sd)) => format!("{m:.3} ± {sd:.3}"),
                    (Some(m), None) => format!("{m:.3}"),
                    _ => "-".into(),
                };
                let p = c.p.map_or_else(
                    || {
                        if c.condition == t.baseline {
                            "baseline".into()
                        } else {
                            "n/a".into()
                        }
                    },
                    |p| format!("p {p:.4}"),
                );
                let _ = writeln!(
                    s,
                    "  {:<width$}  {value:>22} (n {}){}  {p}",
                    c.condition,
                    c.summary.n,
                    if c.significant { " *" } else { "  " },
                );
            }
        }
        s
    }

    pub fn tables_json(&self) -> String {
        let v = serde_json::json!({
            "program": self.plan.program,
            "program_hash": self.plan.provenance.program_hash,
            "scenario": self.plan.scenario,
            "scenario_hash": self.plan.provenance.scenario_hash,
            "baseline": self.plan.baseline,
            "runs_per_condition": self.plan.runs,
            "runs": self.rows.len(),
            "tables": self.tables(),
        });
        let mut s = serde_json::to_string_pretty(&v).unwrap_or_else(|_| "{}".into());
        s.push('\n');
        s
    }

    pub fn csv(&self) -> String {
        rows::write(&self.plan, &self.metrics, &self.rows)
    }
}

/// A metric's plot file name: `plots/<metric>.svg` with anything but letters, digits, `_`,
/// `-` and `.` replaced by `_`.
pub fn plot_name(metric: &str) -> String {
    let clean: String = metric
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("plots/{clean}.svg")
}

fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// One metric's plot: per condition its mean with ±1 sd bars, the baseline in grey, starred
/// conditions in red.
pub fn plot(t: &MetricTable) -> String {
    let (w, h, left, bottom, top) = (
        120.0 + 70.0 * t.cells.len() as f64,
        420.0,
        70.0,
        140.0,
        40.0,
    );
    let y_max = t
        .cells
        .iter()
        .filter_map(|c| c.summary.mean.map(|m| m + c.summary.sd.unwrap_or(0.0)))
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max);
    let y_min = t
        .cells
        .iter()
        .filter_map(|c| c.summary.mean.map(|m| m - c.summary.sd.unwrap_or(0.0)))
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::min);
    let span = if y_max - y_min > 0.0 {
        (y_max - y_min) * 1.1
    } else {
        1.0
    };
    let plot_h = h - bottom - top;
    let y = |v: f64| top + plot_h - (v - y_min) / span * plot_h;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <text x=\"{left}\" y=\"24\" font-size=\"16\">{} (mean ± sd; * p &lt; {ALPHA} vs {})</text>\n\
         <line x1=\"{left}\" y1=\"{top}\" x2=\"{left}\" y2=\"{}\" stroke=\"black\"/>\n\
         <line x1=\"{left}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/>\n",
        xml(&t.metric),
        xml(&t.baseline),
        top + plot_h,
        top + plot_h,
        w - 20.0,
        top + plot_h
    );
    for k in 0..=4 {
        let v = y_min + span * f64::from(k) / 4.0;
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            left - 6.0,
            y(v) + 4.0,
            short(v)
        );
    }
    for (i, c) in t.cells.iter().enumerate() {
        let x = left + 50.0 + 70.0 * i as f64;
        let colour = if c.condition == t.baseline {
            "#555"
        } else if c.significant {
            "#c0392b"
        } else {
            "#2c6fbb"
        };
        if let Some(m) = c.summary.mean.filter(|m| m.is_finite()) {
            if let Some(sd) = c.summary.sd.filter(|s| s.is_finite()) {
                let _ = writeln!(
                    s,
                    "<line x1=\"{x}\" y1=\"{:.1}\" x2=\"{x}\" y2=\"{:.1}\" stroke=\"{colour}\"/>",
                    y(m - sd),
                    y(m + sd)
                );
            }
            let _ = writeln!(
                s,
                "<circle cx=\"{x}\" cy=\"{:.1}\" r=\"4\" fill=\"{colour}\"/>",
                y(m)
            );
        }
        let _ = writeln!(
            s,
            "<text transform=\"translate({x},{:.1}) rotate(40)\">{}{}</text>",
            top + plot_h + 14.0,
            xml(&c.condition),
            if c.significant { " *" } else { "" }
        );
    }
    s.push_str("</svg>\n");
    s
}

fn short(v: f64) -> String {
    if v.abs() >= 100.0 || v == 0.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.2}")
    }
}

/// The partial rows a run appends to as jobs finish, for `--resume`.
pub const PARTIAL: &str = "runs.partial.csv";

/// The files of a full output, relative to its directory.
pub fn output_names(metrics: &[String]) -> Vec<String> {
    let mut names: Vec<String> = ["runs.csv", "plan.toml", "tables.txt", "tables.json"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    names.extend(metrics.iter().map(|m| plot_name(m)));
    names
}

/// The files of a shard's output.
pub fn shard_names() -> Vec<String> {
    ["runs.csv", "plan.toml", "shard.txt"]
        .iter()
        .map(|s| s.to_string())
        .collect()
}

/// Write the output (full, or a shard's) into `dir`; `previous` is what [`claim_dir`] found
/// there. The partial rows file is removed.
pub fn write_output(
    results: &StudyResults,
    dir: &Path,
    previous: &[String],
) -> Result<Vec<PathBuf>, OutputError> {
    let mut files: Vec<(String, String)> = vec![
        ("runs.csv".into(), results.csv()),
        ("plan.toml".into(), results.plan.to_toml()),
    ];
    match results.shard {
        Some(s) => files.push(("shard.txt".into(), format!("{s}\n"))),
        None => {
            files.push(("tables.txt".into(), results.render()));
            files.push(("tables.json".into(), results.tables_json()));
            for t in results.tables() {
                files.push((plot_name(&t.metric), plot(&t)));
            }
        }
    }
    let mut written = Vec::new();
    for (name, text) in files {
        let path = dir.join(&name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|source| OutputError::Io {
                path: parent.to_path_buf(),
                source,
            })?;
        }
        write_atomic(&path, text.as_bytes())?;
        written.push(path);
    }
    finish_dir(dir, previous, &written)?;
    Ok(written)
}

/// Before the runs: claim `dir` for the output (and the partial rows), write the plan echo
/// and a marker that lists the partial rows, so a killed run can be resumed. Returns the
/// marker's previous list.
pub fn start_output(
    plan: &StudyPlan,
    metrics: &[String],
    shard: bool,
    dir: &Path,
    force: bool,
) -> Result<Vec<String>, OutputError> {
    let mut names = if shard {
        shard_names()
    } else {
        output_names(metrics)
    };
    names.push(PARTIAL.into());
    let previous = claim_dir(dir, &names, force)?;
    let echo = dir.join("plan.toml");
    write_atomic(&echo, plan.to_toml().as_bytes())?;
    let mut listed: Vec<PathBuf> = previous.iter().map(|n| dir.join(n)).collect();
    for n in [PARTIAL, "plan.toml"] {
        if !previous.iter().any(|p| p == n) {
            listed.push(dir.join(n));
        }
    }
    finish_dir(dir, &[], &listed)?;
    let mut all = previous;
    for n in [PARTIAL, "plan.toml"] {
        if !all.iter().any(|p| p == n) {
            all.push(n.into());
        }
    }
    Ok(all)
}

/// What `--resume` finds in `dir`: the rows of jobs already run (from `runs.csv` and the
/// partial rows), after checking that the directory's plan echo is this plan, program and
/// scenario.
pub fn resumable_rows(
    plan: &StudyPlan,
    metrics: &[String],
    dir: &Path,
) -> Result<Vec<(Job, Row)>, String> {
    let echo_path = dir.join("plan.toml");
    let Ok(text) = std::fs::read_to_string(&echo_path) else {
        return Ok(Vec::new());
    };
    let old = StudyPlan::from_toml(&text, &echo_path.display().to_string())
        .map_err(|e| format!("--resume: {e}"))?;
    if let Some(why) = differs(&old, plan) {
        return Err(format!(
            "--resume: {} holds runs of another plan ({why}); use a new --out, or drop --resume and add --force to start over",
            dir.display()
        ));
    }
    let mut rows: Vec<(Job, Row)> = Vec::new();
    for (name, lenient) in [("runs.csv", false), (PARTIAL, true)] {
        let p = dir.join(name);
        if let Ok(t) = std::fs::read_to_string(&p) {
            let got = rows::read(plan, metrics, &t, lenient)
                .map_err(|e| format!("--resume: {}: {e}", p.display()))?;
            for r in got {
                if !rows.iter().any(|(j, _)| j.index == r.0.index) {
                    rows.push(r);
                }
            }
        }
    }
    rows.sort_by_key(|(j, _)| j.index);
    Ok(rows)
}

/// Why two plans' runs cannot be combined: another program, scenario or plan.
pub fn differs(a: &StudyPlan, b: &StudyPlan) -> Option<String> {
    if a.provenance.program_hash != b.provenance.program_hash {
        return Some(format!(
            "program {} ({}) vs {} ({})",
            a.program.as_deref().unwrap_or("the embedded forager"),
            a.provenance.program_hash,
            b.program.as_deref().unwrap_or("the embedded forager"),
            b.provenance.program_hash
        ));
    }
    if a.provenance.scenario_hash != b.provenance.scenario_hash {
        let h = |p: &StudyPlan| {
            p.provenance
                .scenario_hash
                .clone()
                .unwrap_or_else(|| "the embedded default".into())
        };
        return Some(format!("scenario {} vs {}", h(a), h(b)));
    }
    let strip = |p: &StudyPlan| {
        let mut p = p.clone();
        p.provenance = Default::default();
        p.program = None;
        p.scenario = None;
        p
    };
    if strip(a) != strip(b) {
        return Some(
            "the plans differ in runs, seed, cap, set, factors, conditions, baseline or vars"
                .into(),
        );
    }
    None
}

/// Read an output or shard directory back: plan echo, shard, rows.
pub fn read_dir(
    dir: &Path,
    metrics_of: &dyn Fn(&StudyPlan) -> Option<Vec<String>>,
) -> Result<StudyResults, String> {
    let echo = dir.join("plan.toml");
    let text = std::fs::read_to_string(&echo).map_err(|e| format!("{}: {e}", echo.display()))?;
    let plan =
        StudyPlan::from_toml(&text, &echo.display().to_string()).map_err(|e| e.to_string())?;
    let shard_path = dir.join("shard.txt");
    let shard = match std::fs::read_to_string(&shard_path) {
        Ok(t) => Some(
            t.parse::<Shard>()
                .map_err(|e| format!("{}: {e}", shard_path.display()))?,
        ),
        Err(_) => None,
    };
    let csv_path = dir.join("runs.csv");
    let csv =
        std::fs::read_to_string(&csv_path).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let metrics = match metrics_of(&plan) {
        Some(m) => m,
        None => csv_metrics(&csv),
    };
    let rows = rows::read(&plan, &metrics, &csv, false)
        .map_err(|e| format!("{}: {e}", csv_path.display()))?;
    Ok(StudyResults {
        plan,
        shard,
        metrics,
        rows,
    })
}

/// The metric columns a `runs.csv` header names.
fn csv_metrics(csv: &str) -> Vec<String> {
    csv.lines()
        .next()
        .map(|h| {
            h.split(',')
                .skip(4)
                .map(|s| s.trim_matches('"').to_string())
                .collect()
        })
        .unwrap_or_default()
}

/// Merge the parts (EXP-27): same plan, program, scenario and columns; every job exactly
/// once. Refusals name the parts, and list every missing and duplicated run.
pub fn merge(parts: &[(String, StudyResults)]) -> Result<StudyResults, String> {
    let Some((first_name, first)) = parts.first() else {
        return Err("nothing to merge".into());
    };
    for (name, p) in &parts[1..] {
        if let Some(why) = differs(&first.plan, &p.plan) {
            return Err(format!(
                "{name} and {first_name} were not run with the same plan: {why}"
            ));
        }
        if p.metrics != first.metrics {
            return Err(format!(
                "{name} and {first_name} have different runs.csv columns"
            ));
        }
    }
    let jobs = first.plan.jobs();
    let mut seen: Vec<Option<(usize, Row)>> = vec![None; jobs.len()];
    let mut duplicated: Vec<String> = Vec::new();
    for (k, (name, p)) in parts.iter().enumerate() {
        for (job, row) in &p.rows {
            match &seen[job.index] {
                Some((other, _)) => duplicated.push(format!(
                    "job {} (`{}` run {}) is in {} and {name}",
                    job.index, first.plan.conditions[job.condition].name, job.run, parts[*other].0
                )),
                None => seen[job.index] = Some((k, row.clone())),
            }
        }
    }
    let missing: Vec<String> = jobs
        .iter()
        .filter(|j| seen[j.index].is_none())
        .map(|j| {
            format!(
                "job {} (`{}` run {})",
                j.index, first.plan.conditions[j.condition].name, j.run
            )
        })
        .collect();
    if !duplicated.is_empty() || !missing.is_empty() {
        let mut s = String::from("cannot merge:");
        let list = |v: &[String]| {
            let mut t = v.iter().take(10).cloned().collect::<Vec<_>>().join("; ");
            if v.len() > 10 {
                let _ = write!(t, "; and {} more", v.len() - 10);
            }
            t
        };
        if !missing.is_empty() {
            let _ = write!(s, " {} run(s) missing: {}.", missing.len(), list(&missing));
        }
        if !duplicated.is_empty() {
            let _ = write!(
                s,
                " {} run(s) duplicated: {}.",
                duplicated.len(),
                list(&duplicated)
            );
        }
        s.push_str(" (Is a shard absent or given twice? `experiment --resume --shard K/N` reruns only a shard's missing runs.)");
        return Err(s);
    }
    let rows = jobs
        .into_iter()
        .zip(seen)
        .filter_map(|(j, s)| s.map(|(_, r)| (j, r)))
        .collect();
    Ok(StudyResults {
        plan: first.plan.clone(),
        shard: None,
        metrics: first.metrics.clone(),
        rows,
    })
}
