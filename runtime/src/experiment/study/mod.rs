//! Experiment plans for any program (EXP-20..EXP-29 of `docs/spec.md`): the program and
//! scenario (paths relative to the plan), fixed overrides, and factors — any program param or
//! scenario key with a list of values, crossed in full — or an explicit list of named
//! conditions; runs per condition, master seed, cap, the vars whose final values are metrics,
//! and the baseline condition the others are tested against.
//!
//! Owns the plan's TOML shape and checks ([`StudyPlan`]), its conditions and jobs with their
//! seeds. The runs ([`runner`]), their CSV ([`rows`]) and the tables, plots and merge
//! ([`report`]) are submodules. Must not compile programs (the command line lowers one
//! module per condition and hands them to [`runner::StudyRunner`]).

pub mod report;
pub mod rows;
pub mod runner;

use std::fmt;
use std::ops::Range;

use serde::Deserialize;
use toml::Spanned;

use super::mix64;
use super::plan::{seed_value, Ctx, PlanError};
use crate::provenance::content_hash;

/// Top-level keys that make a plan file a plan of this kind rather than the paper's grid
/// (EXP-13); the paper's keys `robots`, `layouts`, `localization` and `targets` are not
/// allowed beside them.
pub const STUDY_KEYS: [&str; 7] = [
    "program",
    "factors",
    "conditions",
    "set",
    "baseline",
    "vars",
    "cap",
];

/// Whether plan text is a plan for any program (it uses one of [`STUDY_KEYS`]). Text that is
/// not TOML is not; the paper plan's parser reports its error.
pub fn is_study(text: &str) -> bool {
    toml::from_str::<toml::Table>(text)
        .map(|t| STUDY_KEYS.iter().any(|k| t.contains_key(*k)))
        .unwrap_or(false)
}

/// One condition: its name and the `KEY=VALUE` overrides that make it (on top of the plan's
/// fixed `set`), in the form `mindartc run --set` takes.
#[derive(Clone, Debug, PartialEq)]
pub struct Condition {
    pub name: String,
    pub sets: Vec<(String, String)>,
}

impl Condition {
    /// The fixed overrides then this condition's, as `KEY=VALUE` strings.
    pub fn all_sets(&self, fixed: &[(String, String)]) -> Vec<String> {
        fixed
            .iter()
            .chain(&self.sets)
            .map(|(k, v)| format!("{k}={v}"))
            .collect()
    }
}

/// Where the program and scenario came from, recorded in the plan echo so `merge` and
/// `--resume` can refuse outputs of another program or scenario (EXP-27).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Provenance {
    /// The program as the plan names it (`None`: the embedded forager).
    pub program_path: Option<String>,
    pub program_hash: String,
    pub scenario_path: Option<String>,
    /// `None`: the embedded default scenario.
    pub scenario_hash: Option<String>,
}

/// A checked plan for any program.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyPlan {
    /// As written, relative to the plan's directory; `None`: the embedded forager.
    pub program: Option<String>,
    pub scenario: Option<String>,
    pub runs: u32,
    pub seed: u64,
    pub cap_s: f64,
    /// Fixed overrides for every run.
    pub set: Vec<(String, String)>,
    /// The factors as written, in file order (empty with explicit conditions).
    pub factors: Vec<(String, Vec<String>)>,
    /// Every condition in job order.
    pub conditions: Vec<Condition>,
    /// Whether `conditions` were listed by name rather than crossed from `factors`.
    pub named: bool,
    /// The condition the others are tested against.
    pub baseline: String,
    /// Vars whose final values (mean over the team) are metrics.
    pub vars: Vec<String>,
    /// Filled by the command line before the runs; part of the echo.
    pub provenance: Provenance,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCondition {
    name: Spanned<String>,
    #[serde(default)]
    set: toml::Table,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStudy {
    program: Option<Spanned<String>>,
    program_hash: Option<String>,
    scenario: Option<Spanned<String>>,
    scenario_hash: Option<String>,
    runs: Option<Spanned<i64>>,
    seed: Option<Spanned<toml::Value>>,
    cap: Option<Spanned<toml::Value>>,
    baseline: Option<Spanned<String>>,
    vars: Option<Spanned<Vec<String>>>,
    set: Option<Spanned<toml::Table>>,
    factors: Option<Spanned<toml::Table>>,
    conditions: Option<Spanned<Vec<RawCondition>>>,
}

/// Runs per condition when the plan does not say.
pub const DEFAULT_RUNS: u32 = 10;
/// The cap when the plan does not say: an hour of simulated time.
pub const DEFAULT_CAP_S: f64 = 3600.0;
/// The most conditions a plan may cross (a typo'd factor list should not start a week of
/// runs).
pub const MAX_CONDITIONS: usize = 10_000;

/// A TOML value as the text `--set` takes: strings as they are (`"2s"` is `2s`), numbers and
/// booleans as TOML writes them.
fn set_value(v: &toml::Value) -> Result<String, String> {
    match v {
        toml::Value::String(s) => Ok(s.clone()),
        toml::Value::Integer(i) => Ok(i.to_string()),
        toml::Value::Float(f) if f.is_finite() => Ok(format!("{f:?}")),
        toml::Value::Boolean(b) => Ok(b.to_string()),
        other => Err(format!(
            "a {} is not a value here; write a number, a boolean or a string such as \"2s\" or \"(1m, 2m)\"",
            other.type_str()
        )),
    }
}

/// A key of `set`, a factor or a condition: a program param (`leg_time`), a scenario key
/// (`robots.count`) or a scenario alias (`robots`, `layout`).
fn check_key(key: &str) -> Result<(), String> {
    let ok_part =
        |p: &str| !p.is_empty() && p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    let parts: Vec<&str> = key.split('.').collect();
    if parts.len() > 2 || !parts.iter().all(|p| ok_part(p)) {
        return Err(format!(
            "`{key}` is not a param name or a scenario key (write `leg_time`, `robots` or \"robots.count\")"
        ));
    }
    Ok(())
}

/// A dotted scenario key in TOML is a nested table (`robots.count = [1, 2]` is `robots =
/// { count = [1, 2] }`): flatten one level back to `robots.count`.
fn flatten(table: &toml::Table) -> Vec<(String, toml::Value)> {
    let mut out = Vec::new();
    for (k, v) in table {
        match v {
            toml::Value::Table(inner) => {
                for (k2, v2) in inner {
                    out.push((format!("{k}.{k2}"), v2.clone()));
                }
            }
            v => out.push((k.clone(), v.clone())),
        }
    }
    out
}

/// Where `key` is written in `text` (its first occurrence at a line start or after `{`/`,`),
/// to keep factors in file order and locate errors. TOML tables do not keep their order.
fn key_offset(text: &str, key: &str) -> usize {
    let last = key.rsplit('.').next().unwrap_or(key);
    let mut best = usize::MAX;
    for probe in [key.to_string(), format!("\"{key}\""), last.to_string()] {
        let mut from = 0;
        while let Some(i) = text[from..].find(&probe) {
            let at = from + i;
            let before = text[..at].trim_end_matches([' ', '\t']);
            let after = text[at + probe.len()..].trim_start_matches([' ', '\t']);
            if (before.is_empty() || before.ends_with(['\n', '{', ','])) && after.starts_with('=') {
                best = best.min(at);
                break;
            }
            from = at + probe.len();
        }
    }
    if best == usize::MAX {
        0
    } else {
        best
    }
}

/// `600`, `600.0`, `"600s"`, `"10min"`, `"1h"`, `"250ms"` as seconds.
pub fn cap_of(v: &toml::Value) -> Result<f64, String> {
    let s = match v {
        toml::Value::Integer(i) => *i as f64,
        toml::Value::Float(f) => *f,
        toml::Value::String(t) => {
            let t = t.trim();
            let (num, scale) = [("ms", 0.001), ("min", 60.0), ("h", 3600.0), ("s", 1.0)]
                .iter()
                .find_map(|(u, k)| t.strip_suffix(u).map(|n| (n, *k)))
                .unwrap_or((t, 1.0));
            num.trim().parse::<f64>().map(|x| x * scale).map_err(|_| {
                format!("`{t}` is not a duration (write e.g. \"600s\", \"20min\" or \"1h\")")
            })?
        }
        other => {
            return Err(format!(
                "got a {}; write a duration such as \"600s\"",
                other.type_str()
            ))
        }
    };
    if s.is_finite() && s > 0.0 {
        Ok(s)
    } else {
        Err("the cap must be a positive, finite duration".into())
    }
}

impl StudyPlan {
    /// Parse and check a plan; `origin` names the file in errors (`plan.toml:3:1: ...`).
    pub fn from_toml(text: &str, origin: &str) -> Result<StudyPlan, PlanError> {
        let ctx = Ctx { text, origin };
        let raw: RawStudy = toml::from_str(text).map_err(|e| {
            let message: Vec<&str> = e.message().lines().map(str::trim).collect();
            let mut m = message.join("; ");
            if m.contains("unknown field") {
                m.push_str(" (a plan that names `factors` or `conditions` takes program, scenario, runs, seed, cap, set, factors, conditions, baseline and vars; the paper's robots, layouts, localization and targets are factors or scenario keys here, e.g. `robots = [1, 2, 4]`)");
            }
            ctx.error(m, e.span())
        })?;
        let runs = match raw.runs {
            None => DEFAULT_RUNS,
            Some(r) => {
                let span = r.span();
                u32::try_from(*r.get_ref())
                    .ok()
                    .filter(|&n| n >= 1)
                    .ok_or_else(|| ctx.error("`runs`: at least one run per condition is needed (and at most 4294967295)", Some(span)))?
            }
        };
        let seed = match raw.seed {
            None => 1,
            Some(s) => {
                let span = s.span();
                seed_value(s.get_ref())
                    .map_err(|m| ctx.error(format!("`seed`: {m}"), Some(span)))?
            }
        };
        let cap_s = match raw.cap {
            None => DEFAULT_CAP_S,
            Some(c) => {
                let span = c.span();
                cap_of(c.get_ref()).map_err(|m| ctx.error(format!("`cap`: {m}"), Some(span)))?
            }
        };
        let pairs = |table: &toml::Table,
                     what: &str,
                     span: Range<usize>|
         -> Result<Vec<(String, String)>, PlanError> {
            let mut out = Vec::new();
            for (k, v) in flatten(table) {
                let at = span.start + key_offset(&text[span.clone()], &k);
                check_key(&k)
                    .map_err(|m| ctx.error(format!("{what}: {m}"), Some(at..at + k.len())))?;
                let v = set_value(&v).map_err(|m| {
                    ctx.error(format!("{what}: `{k}`: {m}"), Some(at..at + k.len()))
                })?;
                out.push((k, v));
            }
            Ok(out)
        };
        let set = match &raw.set {
            None => Vec::new(),
            Some(t) => pairs(t.get_ref(), "`set`", t.span())?,
        };
        let mut factors: Vec<(String, Vec<String>, usize)> = Vec::new();
        if let Some(f) = &raw.factors {
            let span = f.span();
            for (k, v) in flatten(f.get_ref()) {
                let at = span.start + key_offset(&text[span.clone()], &k);
                let loc = Some(at..at + k.len());
                check_key(&k).map_err(|m| ctx.error(format!("`factors`: {m}"), loc.clone()))?;
                let toml::Value::Array(items) = &v else {
                    return Err(ctx.error(
                        format!("`factors`: `{k}` takes a list of values, e.g. `{k} = [1, 2]`"),
                        loc,
                    ));
                };
                let mut values = Vec::new();
                for item in items {
                    let s = set_value(item)
                        .map_err(|m| ctx.error(format!("`factors`: `{k}`: {m}"), loc.clone()))?;
                    if values.contains(&s) {
                        return Err(
                            ctx.error(format!("`factors`: `{k}`: `{s}` is listed twice"), loc)
                        );
                    }
                    values.push(s);
                }
                if values.is_empty() {
                    return Err(ctx.error(
                        format!("`factors`: `{k}`: the list is empty; give at least one value"),
                        loc,
                    ));
                }
                if set.iter().any(|(s, _)| *s == k) {
                    return Err(ctx.error(
                        format!("`{k}` is both in `set` and a factor; keep one"),
                        loc,
                    ));
                }
                factors.push((k, values, at));
            }
        }
        factors.sort_by_key(|f| f.2);
        let factors: Vec<(String, Vec<String>)> =
            factors.into_iter().map(|(k, v, _)| (k, v)).collect();
        let (conditions, named) = match (&raw.conditions, factors.is_empty()) {
            (Some(c), false) => {
                return Err(ctx.error(
                    "give either `factors` (crossed in full) or `conditions` (named), not both",
                    Some(c.span()),
                ))
            }
            (Some(list), true) => {
                let mut out: Vec<Condition> = Vec::new();
                for c in list.get_ref() {
                    let span = c.name.span();
                    let name = c.name.get_ref().trim().to_string();
                    if name.is_empty() {
                        return Err(ctx.error("a condition needs a name", Some(span)));
                    }
                    if out.iter().any(|o| o.name == name) {
                        return Err(
                            ctx.error(format!("condition `{name}` is listed twice"), Some(span))
                        );
                    }
                    let sets = pairs(&c.set, &format!("condition `{name}`"), span.clone())?;
                    out.push(Condition { name, sets });
                }
                if out.is_empty() {
                    return Err(ctx.error(
                        "`conditions` is empty; give at least one",
                        Some(list.span()),
                    ));
                }
                (out, true)
            }
            (None, _) => (cross(&factors), false),
        };
        if conditions.len() > MAX_CONDITIONS {
            return Err(ctx.error(
                format!(
                    "the factors make {} conditions, above the limit of {MAX_CONDITIONS}",
                    conditions.len()
                ),
                raw.factors.as_ref().map(|f| f.span()),
            ));
        }
        let baseline = match &raw.baseline {
            None => conditions
                .first()
                .map(|c| c.name.clone())
                .unwrap_or_default(),
            Some(b) => {
                let name = b.get_ref().trim().to_string();
                if !conditions.iter().any(|c| c.name == name) {
                    let names: Vec<&str> =
                        conditions.iter().map(|c| c.name.as_str()).take(6).collect();
                    return Err(ctx.error(
                        format!(
                            "`baseline`: no condition is named `{name}` (conditions: {})",
                            names.join("; ")
                        ),
                        Some(b.span()),
                    ));
                }
                name
            }
        };
        let vars = match raw.vars {
            None => Vec::new(),
            Some(v) => {
                let span = v.span();
                let list = v.into_inner();
                for (i, name) in list.iter().enumerate() {
                    if list[..i].contains(name) {
                        return Err(
                            ctx.error(format!("`vars`: `{name}` is listed twice"), Some(span))
                        );
                    }
                }
                list
            }
        };
        Ok(StudyPlan {
            program: raw.program.map(Spanned::into_inner),
            scenario: raw.scenario.map(Spanned::into_inner),
            runs,
            seed,
            cap_s,
            set,
            factors,
            conditions,
            named,
            baseline,
            vars,
            provenance: Provenance {
                program_path: None,
                program_hash: raw.program_hash.unwrap_or_default(),
                scenario_path: None,
                scenario_hash: raw.scenario_hash,
            },
        })
    }

    /// The plan echo written beside the runs (`plan.toml`): every key with its value, plus the
    /// program's and scenario's content hashes. [`StudyPlan::from_toml`] reads it back to an
    /// equal plan.
    pub fn to_toml(&self) -> String {
        let q = |s: &str| toml::Value::String(s.to_string()).to_string();
        let mut s = String::from("# The plan these runs were made with (mindartc experiment).\n");
        if let Some(p) = &self.program {
            s.push_str(&format!("program = {}\n", q(p)));
        }
        s.push_str(&format!(
            "program_hash = {}\n",
            q(&self.provenance.program_hash)
        ));
        if let Some(p) = &self.scenario {
            s.push_str(&format!("scenario = {}\n", q(p)));
        }
        if let Some(h) = &self.provenance.scenario_hash {
            s.push_str(&format!("scenario_hash = {}\n", q(h)));
        }
        s.push_str(&format!("runs = {}\n", self.runs));
        if i64::try_from(self.seed).is_ok() {
            s.push_str(&format!("seed = {}\n", self.seed));
        } else {
            s.push_str(&format!("seed = \"{}\"\n", self.seed));
        }
        s.push_str(&format!("cap = {}\n", q(&format!("{}s", self.cap_s))));
        s.push_str(&format!("baseline = {}\n", q(&self.baseline)));
        let list = |v: &[String]| {
            format!(
                "[{}]",
                v.iter().map(|x| q(x)).collect::<Vec<_>>().join(", ")
            )
        };
        s.push_str(&format!("vars = {}\n", list(&self.vars)));
        let inline = |sets: &[(String, String)]| {
            let items: Vec<String> = sets
                .iter()
                .map(|(k, v)| format!("{} = {}", q(k), q(v)))
                .collect();
            format!("{{ {} }}", items.join(", "))
        };
        s.push_str(&format!("set = {}\n", inline(&self.set)));
        if self.named {
            for c in &self.conditions {
                s.push_str(&format!(
                    "\n[[conditions]]\nname = {}\nset = {}\n",
                    q(&c.name),
                    inline(&c.sets)
                ));
            }
        } else if !self.factors.is_empty() {
            s.push_str("\n[factors]\n");
            for (k, values) in &self.factors {
                s.push_str(&format!("{} = {}\n", q(k), list(values)));
            }
        }
        s
    }

    /// Every (condition, run) in job order: conditions as listed or crossed, runs innermost.
    pub fn jobs(&self) -> Vec<Job> {
        let mut out = Vec::with_capacity(self.conditions.len() * self.runs as usize);
        for (c, cond) in self.conditions.iter().enumerate() {
            for run in 0..self.runs {
                out.push(Job {
                    index: out.len(),
                    condition: c,
                    run,
                    seed: run_seed(self.seed, &cond.name, run),
                });
            }
        }
        out
    }

    pub fn baseline_index(&self) -> usize {
        self.conditions
            .iter()
            .position(|c| c.name == self.baseline)
            .unwrap_or(0)
    }
}

/// The full factorial of `factors` in file order, the last factor changing fastest. Without
/// factors, one condition named `default`.
fn cross(factors: &[(String, Vec<String>)]) -> Vec<Condition> {
    let mut out = vec![Condition {
        name: String::new(),
        sets: Vec::new(),
    }];
    for (k, values) in factors {
        let mut next = Vec::with_capacity(out.len().saturating_mul(values.len()));
        for c in &out {
            for v in values {
                let mut sets = c.sets.clone();
                sets.push((k.clone(), v.clone()));
                next.push(Condition {
                    name: String::new(),
                    sets,
                });
            }
            if next.len() > MAX_CONDITIONS {
                break;
            }
        }
        out = next;
    }
    for c in &mut out {
        c.name = if c.sets.is_empty() {
            "default".into()
        } else {
            c.sets
                .iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
    }
    out
}

/// One (condition, run) of a plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Job {
    pub index: usize,
    /// Index into [`StudyPlan::conditions`].
    pub condition: usize,
    pub run: u32,
    pub seed: u64,
}

/// A run's seed (EXP-22): the master seed folded with the condition's name and the run, so a
/// condition keeps its runs when others are added or removed.
pub fn run_seed(master: u64, condition: &str, run: u32) -> u64 {
    let name = content_hash(condition.as_bytes());
    let h = u64::from_str_radix(name.trim_start_matches("fnv1a64:"), 16).unwrap_or(0);
    [h, u64::from(run)]
        .into_iter()
        .fold(mix64(master), |acc, w| mix64(acc ^ w))
}

impl fmt::Display for Condition {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name)
    }
}
