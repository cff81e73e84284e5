//! `runs.csv` of a plan for any program (EXP-25): one row per run, `job,condition,run,seed`
//! then one column per metric, floats in the shortest form that reads back exactly, empty
//! where a run has no value. Reading checks each row against the plan's job of its index.
//!
//! Owns the CSV text (quoting included); must not know how rows are measured.

use super::runner::Row;
use super::{Job, StudyPlan};
use std::fmt::Write as _;

/// A CSV field, quoted when it holds a comma, quote or line break.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The header line (without newline).
pub fn header(metrics: &[String]) -> String {
    let mut h = String::from("job,condition,run,seed");
    for m in metrics {
        h.push(',');
        h.push_str(&field(m));
    }
    h
}

/// One row as a CSV line (without newline).
pub fn line(plan: &StudyPlan, job: &Job, row: &Row) -> String {
    let name = plan
        .conditions
        .get(job.condition)
        .map_or("", |c| c.name.as_str());
    let mut s = format!("{},{},{},{}", job.index, field(name), job.run, job.seed);
    for v in row {
        s.push(',');
        if let Some(x) = v {
            let _ = write!(s, "{x}");
        }
    }
    s
}

/// The whole file.
pub fn write(plan: &StudyPlan, metrics: &[String], rows: &[(Job, Row)]) -> String {
    let mut s = header(metrics);
    s.push('\n');
    for (job, row) in rows {
        s.push_str(&line(plan, job, row));
        s.push('\n');
    }
    s
}

/// Split a CSV line into fields (RFC 4180 quoting within one line).
fn split(line: &str) -> Option<Vec<String>> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    let mut at_start = true;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (false, '"') if at_start => quoted = true,
            (true, '"') => {
                if chars.peek() == Some(&'"') {
                    chars.next();
                    cur.push('"');
                } else {
                    quoted = false;
                }
            }
            (false, ',') => {
                out.push(std::mem::take(&mut cur));
                at_start = true;
                continue;
            }
            (_, c) => cur.push(c),
        }
        at_start = false;
    }
    if quoted {
        return None;
    }
    out.push(cur);
    Some(out)
}

/// Read rows back: the header must name `metrics`, each row must be the plan's job of its
/// index. With `lenient`, a line that does not parse (a run killed mid-write in
/// `runs.partial.csv`) is skipped instead of refused. Errors name the line.
pub fn read(
    plan: &StudyPlan,
    metrics: &[String],
    text: &str,
    lenient: bool,
) -> Result<Vec<(Job, Row)>, String> {
    let jobs = plan.jobs();
    let mut lines = text.lines().enumerate();
    let want = header(metrics);
    match lines.next() {
        Some((_, h)) if h == want => {}
        Some((_, h)) => {
            return Err(format!(
                "line 1: the header is `{h}`, but this plan's program has the columns `{want}`"
            ))
        }
        None => return Err("the file is empty (no header)".into()),
    }
    let mut out = Vec::new();
    for (i, l) in lines {
        if l.trim().is_empty() {
            continue;
        }
        let parsed = (|| -> Result<(Job, Row), String> {
            let f = split(l).ok_or("an unclosed quote")?;
            if f.len() != 4 + metrics.len() {
                return Err(format!(
                    "{} fields, expected {}",
                    f.len(),
                    4 + metrics.len()
                ));
            }
            let index: usize = f[0]
                .parse()
                .map_err(|_| format!("job `{}` is not a number", f[0]))?;
            let job = *jobs.get(index).ok_or(format!(
                "job {index} is not in the plan ({} jobs)",
                jobs.len()
            ))?;
            let name = plan
                .conditions
                .get(job.condition)
                .map_or("", |c| c.name.as_str());
            if f[1] != name || f[2] != job.run.to_string() || f[3] != job.seed.to_string() {
                return Err(format!(
                    "job {index} is `{}` run {} seed {} here, but the plan's job {index} is `{name}` run {} seed {}",
                    f[1], f[2], f[3], job.run, job.seed
                ));
            }
            let mut row = Vec::with_capacity(metrics.len());
            for (m, v) in metrics.iter().zip(&f[4..]) {
                if v.is_empty() {
                    row.push(None);
                } else {
                    let x: f64 = v
                        .parse()
                        .map_err(|_| format!("`{m}`: `{v}` is not a number"))?;
                    row.push(Some(x));
                }
            }
            Ok((job, row))
        })();
        match parsed {
            Ok(r) => out.push(r),
            Err(_) if lenient => {}
            Err(e) => return Err(format!("line {}: {e}", i + 1)),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::split;

    #[test]
    fn quoted_fields_split() {
        assert_eq!(
            split("1,\"a=1, b=\"\"x\"\"\",2"),
            Some(vec!["1".into(), "a=1, b=\"x\"".into(), "2".into()])
        );
        assert_eq!(
            split("1,,3"),
            Some(vec!["1".into(), String::new(), "3".into()])
        );
        assert_eq!(split("\"open"), None);
    }
}
