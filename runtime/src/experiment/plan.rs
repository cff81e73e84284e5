//! The experiment plan: which conditions (team size × target layout × localization strategy)
//! to sweep, how many seeded runs of each, the master seed, the per-run time cap, and the
//! number of targets. Parsed from TOML with unknown keys refused and every error located by
//! line and column.
//!
//! Knows nothing of how a run is carried out (that is the [`super::Runner`]'s business) nor of
//! the statistics computed over the outcomes.

use std::fmt;
use std::ops::Range;

use serde::{Deserialize, Serialize};
use toml::Spanned;

use super::{Layout, Localization};
use crate::sim::scenario::{MAX_ROBOTS, MAX_TARGETS};

/// The embedded default plan: the paper's grid.
pub const DEFAULT_PLAN_TOML: &str = include_str!("../../plans/default.toml");

/// A sweep over conditions. Build one with [`Plan::paper`] or [`Plan::from_toml`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Plan {
    pub robots: Vec<u32>,
    pub layouts: Vec<Layout>,
    pub localization: Vec<Localization>,
    pub runs: u32,
    pub seed: u64,
    pub cap_s: f64,
    pub targets: u32,
    /// Also derive the 5 s and instant rows from the 18 s runs as the paper did, and compare
    /// them with the simulated ones (EXP-15).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub synthesize: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scenario: Option<String>,
    /// The program that ran (`None`: the embedded forager) and the content hashes of it and
    /// of the scenario file, recorded by the command line so `merge` refuses shards of
    /// another program or scenario (EXP-13).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub program: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub program_hash: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scenario_hash: Option<String>,
}

impl Default for Plan {
    fn default() -> Self {
        Plan::paper()
    }
}

impl Plan {
    /// The paper's grid: 1, 2, 4 robots × uniform, clumped × none, 18 s, 5 s, instant; nine
    /// targets; twenty runs per condition; a one-hour cap. Equal to the embedded
    /// `plans/default.toml` (a test holds them together).
    pub fn paper() -> Plan {
        Plan {
            robots: vec![1, 2, 4],
            layouts: vec![Layout::Uniform, Layout::Clumped],
            localization: vec![
                Localization::None,
                Localization::Secs18,
                Localization::Secs5,
                Localization::Instant,
            ],
            runs: 20,
            seed: 2002,
            cap_s: 3600.0,
            targets: 9,
            synthesize: false,
            scenario: None,
            program: None,
            program_hash: None,
            scenario_hash: None,
        }
    }

    /// Parse the embedded default plan strictly (every key required).
    pub fn embedded_default() -> Result<Plan, PlanError> {
        parse(DEFAULT_PLAN_TOML, "<default plan>", None)
    }

    /// Parse a user plan; keys it leaves out take the paper grid's values.
    /// `origin` names the file in error messages.
    pub fn from_toml(text: &str, origin: &str) -> Result<Plan, PlanError> {
        parse(text, origin, Some(&Plan::paper()))
    }

    /// The plan as TOML that [`Plan::from_toml`] reads back to an equal plan (the "plan echo"
    /// written beside each shard's runs).
    pub fn to_toml(&self) -> String {
        let list = |items: Vec<String>| format!("[{}]", items.join(", "));
        let mut s = String::new();
        s.push_str(&format!(
            "robots = {}\n",
            list(self.robots.iter().map(|r| r.to_string()).collect())
        ));
        s.push_str(&format!(
            "layouts = {}\n",
            list(self.layouts.iter().map(|l| format!("\"{l}\"")).collect())
        ));
        s.push_str(&format!(
            "localization = {}\n",
            list(
                self.localization
                    .iter()
                    .map(|l| format!("\"{l}\""))
                    .collect()
            )
        ));
        s.push_str(&format!("runs = {}\n", self.runs));
        if i64::try_from(self.seed).is_ok() {
            s.push_str(&format!("seed = {}\n", self.seed));
        } else {
            s.push_str(&format!("seed = \"{}\"\n", self.seed));
        }
        s.push_str(&format!("cap_s = {:?}\n", self.cap_s));
        s.push_str(&format!("targets = {}\n", self.targets));
        if self.synthesize {
            s.push_str("synthesize = true\n");
        }
        for (key, value) in [
            ("scenario", &self.scenario),
            ("program", &self.program),
            ("program_hash", &self.program_hash),
            ("scenario_hash", &self.scenario_hash),
        ] {
            if let Some(v) = value {
                s.push_str(&format!("{key} = {}\n", toml_string(v)));
            }
        }
        s
    }

    /// The rules a plan file is held to, for a plan changed after parsing (the CLI's
    /// `--runs`, `--cap`): at least one run, a positive finite cap, teams and targets within
    /// the resource limits (docs/spec.md EXP-2).
    pub fn validate(&self) -> Result<(), String> {
        if self.runs == 0 {
            return Err("--runs: at least one run per condition is needed".into());
        }
        if !(self.cap_s.is_finite() && self.cap_s > 0.0) {
            return Err(format!(
                "--cap: the cap must be a positive, finite number of seconds, got {}",
                self.cap_s
            ));
        }
        if self.synthesize {
            let scans = |l: &Localization| l.localize_time_ms().is_some_and(|ms| ms < 18_000);
            if !self.localization.contains(&Localization::Secs18)
                || !self.localization.iter().any(scans)
            {
                return Err(
                    "--synthesize: the synthesis derives the 5s and instant rows from the 18s \
                     runs, so `localization` must hold 18s and 5s or instant"
                        .into(),
                );
            }
        }
        Ok(())
    }

    /// Number of conditions in the grid.
    pub fn condition_count(&self) -> usize {
        self.robots.len() * self.layouts.len() * self.localization.len()
    }
}

fn toml_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if (c as u32) < 0x20 || c == '\u{7f}' => {
                out.push_str(&format!("\\u{:04X}", c as u32))
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A plan that could not be read: what is wrong and where (1-based line and column).
#[derive(Clone, Debug, PartialEq)]
pub struct PlanError {
    pub origin: String,
    pub message: String,
    pub line: usize,
    pub column: usize,
    /// Byte range in the plan text, for a renderer that underlines it.
    pub span: Option<Range<usize>>,
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}",
            self.origin, self.line, self.column, self.message
        )
    }
}

impl std::error::Error for PlanError {}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlan {
    robots: Option<Spanned<Vec<u32>>>,
    layouts: Option<Spanned<Vec<Layout>>>,
    localization: Option<Spanned<Vec<Localization>>>,
    runs: Option<Spanned<u32>>,
    seed: Option<Spanned<toml::Value>>,
    cap_s: Option<Spanned<f64>>,
    targets: Option<Spanned<u32>>,
    synthesize: Option<bool>,
    scenario: Option<Spanned<String>>,
    program: Option<String>,
    program_hash: Option<String>,
    scenario_hash: Option<String>,
}

/// TOML integers are signed 64-bit, so a seed above `i64::MAX` is written as a decimal
/// string; either form is accepted.
pub(crate) fn seed_value(v: &toml::Value) -> Result<u64, String> {
    let whole = || format!("a seed is a whole number from 0 to {}", u64::MAX);
    match v {
        toml::Value::Integer(i) => {
            u64::try_from(*i).map_err(|_| "a seed must not be negative".to_string())
        }
        toml::Value::String(t) => t
            .trim()
            .parse()
            .map_err(|_| format!("`{t}` is not a seed ({})", whole())),
        other => Err(format!(
            "got a {}; {} (above {}, write it as a string)",
            other.type_str(),
            whole(),
            i64::MAX
        )),
    }
}

pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before.get(line_start..).map_or(0, |s| s.chars().count()) + 1;
    (line, column)
}

/// A plan text and its name, for located errors (shared with the plans for any program).
pub(crate) struct Ctx<'a> {
    pub(crate) text: &'a str,
    pub(crate) origin: &'a str,
}

impl Ctx<'_> {
    pub(crate) fn error(
        &self,
        message: impl Into<String>,
        span: Option<Range<usize>>,
    ) -> PlanError {
        let (line, column) = span
            .as_ref()
            .map_or((1, 1), |s| line_col(self.text, s.start));
        PlanError {
            origin: self.origin.to_string(),
            message: message.into(),
            line,
            column,
            span,
        }
    }

    /// Take a key's value, falling back to the base plan; a strict parse (no base) requires it.
    fn take<T, U>(
        &self,
        key: &str,
        value: Option<Spanned<T>>,
        base: Option<U>,
        check: impl Fn(&T) -> Result<(), String>,
        into: impl Fn(T) -> U,
    ) -> Result<U, PlanError> {
        match value {
            Some(v) => {
                let span = v.span();
                let inner = v.into_inner();
                check(&inner).map_err(|m| self.error(format!("`{key}`: {m}"), Some(span)))?;
                Ok(into(inner))
            }
            None => base.ok_or_else(|| self.error(format!("missing key `{key}`"), None)),
        }
    }
}

fn non_empty_unique<T: PartialEq + fmt::Display>(items: &[T]) -> Result<(), String> {
    if items.is_empty() {
        return Err("the list is empty; give at least one value".into());
    }
    for (i, a) in items.iter().enumerate() {
        if items[..i].contains(a) {
            return Err(format!("`{a}` is listed twice"));
        }
    }
    Ok(())
}

fn parse(text: &str, origin: &str, base: Option<&Plan>) -> Result<Plan, PlanError> {
    let ctx = Ctx { text, origin };
    let raw: RawPlan = toml::from_str(text).map_err(|e| {
        // The toml message repeats the location and quotes the line; keep only the reason.
        let message: Vec<&str> = e.message().lines().map(str::trim).collect();
        ctx.error(message.join("; "), e.span())
    })?;
    let plan = Plan {
        robots: ctx.take(
            "robots",
            raw.robots,
            base.map(|b| b.robots.clone()),
            |v| {
                non_empty_unique(v)?;
                if v.contains(&0) {
                    return Err("a team needs at least one robot".into());
                }
                if let Some(big) = v.iter().find(|&&r| r as usize > MAX_ROBOTS) {
                    return Err(format!(
                        "a team of {big} is above the limit of {MAX_ROBOTS}"
                    ));
                }
                Ok(())
            },
            |v| v,
        )?,
        layouts: ctx.take(
            "layouts",
            raw.layouts,
            base.map(|b| b.layouts.clone()),
            |v| non_empty_unique(v),
            |v| v,
        )?,
        localization: ctx.take(
            "localization",
            raw.localization,
            base.map(|b| b.localization.clone()),
            |v| non_empty_unique(v),
            |v| v,
        )?,
        runs: ctx.take(
            "runs",
            raw.runs,
            base.map(|b| b.runs),
            |v| {
                if *v == 0 {
                    Err("at least one run per condition is needed".into())
                } else {
                    Ok(())
                }
            },
            |v| v,
        )?,
        seed: ctx.take(
            "seed",
            raw.seed,
            base.map(|b| b.seed),
            |v| seed_value(v).map(|_| ()),
            |v| seed_value(&v).unwrap_or_default(),
        )?,
        cap_s: ctx.take(
            "cap_s",
            raw.cap_s,
            base.map(|b| b.cap_s),
            |v| {
                if v.is_finite() && *v > 0.0 {
                    Ok(())
                } else {
                    Err("the cap must be a positive, finite number of seconds".into())
                }
            },
            |v| v,
        )?,
        targets: ctx.take(
            "targets",
            raw.targets,
            base.map(|b| b.targets),
            |v| {
                if *v == 0 {
                    Err("at least one target is needed".into())
                } else if *v as usize > MAX_TARGETS {
                    Err(format!("{v} targets is above the limit of {MAX_TARGETS}"))
                } else {
                    Ok(())
                }
            },
            |v| v,
        )?,
        synthesize: raw
            .synthesize
            .unwrap_or_else(|| base.is_some_and(|b| b.synthesize)),
        scenario: match raw.scenario {
            Some(s) => Some(s.into_inner()),
            None => base.and_then(|b| b.scenario.clone()),
        },
        program: raw.program,
        program_hash: raw.program_hash,
        scenario_hash: raw.scenario_hash,
    };
    Ok(plan)
}
